//! C1 interpolation of gridded heights: cubic Hermite with Catmull–Rom tangents along x
//! (uniform or irregular nodes), its tensor product for a uniform 2-D grid, and the smooth
//! blend across y between the two track centre lines.
//!
//! Ends: the tangent at a grid's first and last node is zero (for a uniform grid this is a
//! mirror-image ghost node), and outside the grid the end value holds with zero slope. So
//! the interpolant and its continuation are C1 for any data, and `eval` returns the exact
//! derivative of the interpolant.

/// Cubic Hermite on one cell of width `h` at `t ∈ [0, 1]`: value and d/dx.
fn hermite(t: f64, h: f64, z0: f64, z1: f64, m0: f64, m1: f64) -> (f64, f64) {
    let t2 = t * t;
    let t3 = t2 * t;
    let z = (2.0 * t3 - 3.0 * t2 + 1.0) * z0
        + (t3 - 2.0 * t2 + t) * h * m0
        + (3.0 * t2 - 2.0 * t3) * z1
        + (t3 - t2) * h * m1;
    let dz = ((6.0 * t2 - 6.0 * t) * (z0 - z1)
        + (3.0 * t2 - 4.0 * t + 1.0) * h * m0
        + (3.0 * t2 - 2.0 * t) * h * m1)
        / h;
    (z, dz)
}

/// Where a coordinate falls on a uniform axis of `n ≥ 2` nodes: cell index, fraction
/// `t ∈ [0, 1]` and whether it lies inside `[x0, x_last]` (outside, the slope is zero).
fn locate_uniform(x: f64, x0: f64, inv_dx: f64, n: usize) -> (usize, f64, bool) {
    let u = (x - x0) * inv_dx;
    let last = (n - 1) as f64;
    if u.is_nan() || u <= 0.0 {
        (0, 0.0, u == 0.0)
    } else if u >= last {
        (n - 2, 1.0, u == last)
    } else {
        let i = (u.floor() as usize).min(n - 2);
        (i, u - i as f64, true)
    }
}

#[derive(Debug, Clone, PartialEq)]
enum Nodes {
    Uniform { x0: f64, dx: f64, inv_dx: f64 },
    Irregular(Vec<f64>),
}

/// One cell's cubic in its fraction `t ∈ [0, 1]`, `z = c₀ + t(c₁ + t(c₂ + t·c₃))`, and the
/// reciprocal of its width: the Hermite form multiplied out once, so an evaluation is two
/// Horner sums (the road's height was half of a ground point's instructions).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Cell {
    c: [f64; 4],
    inv_h: f64,
}

impl Cell {
    /// The Hermite cubic of width `h` from `(z0, m0)` to `(z1, m1)`.
    fn hermite(h: f64, z0: f64, z1: f64, m0: f64, m1: f64) -> Self {
        let (s0, s1) = (h * m0, h * m1);
        Self {
            c: [
                z0,
                s0,
                3.0 * (z1 - z0) - 2.0 * s0 - s1,
                2.0 * (z0 - z1) + s0 + s1,
            ],
            inv_h: 1.0 / h,
        }
    }

    /// Value and d/dx at fraction `t`.
    fn eval(&self, t: f64) -> (f64, f64) {
        let [c0, c1, c2, c3] = self.c;
        (
            c0 + t * (c1 + t * (c2 + t * c3)),
            (c1 + t * (2.0 * c2 + t * 3.0 * c3)) * self.inv_h,
        )
    }
}

/// A C1 curve z(x) through sampled heights.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    nodes: Nodes,
    z: Vec<f64>,
    /// The cubic of each cell between neighbouring nodes.
    cells: Vec<Cell>,
}

impl Curve {
    /// Nodes at `x0 + i·dx`; `z.len() ≥ 2`, `dx > 0`.
    pub fn uniform(x0: f64, dx: f64, z: Vec<f64>) -> Self {
        assert!(z.len() >= 2 && dx > 0.0);
        let n = z.len();
        let mut m = vec![0.0; n];
        for i in 1..n - 1 {
            m[i] = (z[i + 1] - z[i - 1]) / (2.0 * dx);
        }
        let cells = (0..n - 1)
            .map(|i| Cell::hermite(dx, z[i], z[i + 1], m[i], m[i + 1]))
            .collect();
        Curve {
            nodes: Nodes::Uniform {
                x0,
                dx,
                inv_dx: 1.0 / dx,
            },
            z,
            cells,
        }
    }

    /// Strictly increasing nodes `x` (checked by the caller), `x.len() == z.len() ≥ 2`.
    /// Tangents are the central chord slopes (z_{i+1} − z_{i−1}) / (x_{i+1} − x_{i−1}).
    pub fn irregular(x: Vec<f64>, z: Vec<f64>) -> Self {
        assert!(z.len() >= 2 && x.len() == z.len());
        let n = z.len();
        let mut m = vec![0.0; n];
        for i in 1..n - 1 {
            m[i] = (z[i + 1] - z[i - 1]) / (x[i + 1] - x[i - 1]);
        }
        let cells = (0..n - 1)
            .map(|i| Cell::hermite(x[i + 1] - x[i], z[i], z[i + 1], m[i], m[i + 1]))
            .collect();
        Curve {
            nodes: Nodes::Irregular(x),
            z,
            cells,
        }
    }

    /// First and last node.
    pub fn x_range(&self) -> (f64, f64) {
        match &self.nodes {
            Nodes::Uniform { x0, dx, .. } => (*x0, x0 + dx * (self.z.len() - 1) as f64),
            Nodes::Irregular(x) => (x[0], x[x.len() - 1]),
        }
    }

    /// An upper bound of the interpolant (see [`node_ceiling`]).
    pub fn ceiling(&self) -> f64 {
        node_ceiling(&self.z)
    }

    /// Height and slope at `x`.
    pub fn eval(&self, x: f64) -> (f64, f64) {
        let n = self.z.len();
        let (i, t, inside) = match &self.nodes {
            Nodes::Uniform { x0, inv_dx, .. } => locate_uniform(x, *x0, *inv_dx, n),
            Nodes::Irregular(xs) => {
                if x.is_nan() || x <= xs[0] {
                    (0, 0.0, x == xs[0])
                } else if x >= xs[n - 1] {
                    (n - 2, 1.0, x == xs[n - 1])
                } else {
                    let i = xs.partition_point(|&xi| xi <= x) - 1;
                    (i, (x - xs[i]) * self.cells[i].inv_h, true)
                }
            }
        };
        let (z, dz) = self.cells[i].eval(t);
        // The last node exactly (the multiplied-out cubic rounds there), as the held end.
        let z = if t == 1.0 { self.z[i + 1] } else { z };
        (z, if inside { dz } else { 0.0 })
    }
}

/// An upper bound of a Catmull–Rom interpolant through the nodes `z`: the highest node plus
/// half the node range R. A Hermite cell adds at most (4/27)·h·(|m₀| + |m₁|) to its nodes,
/// and a Catmull–Rom tangent gives h·|m| ≤ R (≤ R/2 on uniform nodes, so ≤ 0.15·R per
/// axis and ≤ 0.34·R for a uniform bicubic grid).
pub fn node_ceiling(z: &[f64]) -> f64 {
    let (lo, hi) = z
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
    hi + 0.5 * (hi - lo)
}

/// Index of row/column `i` (may lie one beyond either end) with mirror-image ghosts.
fn mirror(i: isize, n: usize) -> usize {
    let last = n as isize - 1;
    let j = if i < 0 {
        -i
    } else if i > last {
        2 * last - i
    } else {
        i
    };
    j.clamp(0, last) as usize
}

/// Catmull–Rom on a uniform axis through `v[i−1..=i+2]` (ghosts mirrored by the caller):
/// value and d/dx at fraction `t` of cell `i`.
fn catmull_rom(t: f64, h: f64, v: [f64; 4]) -> (f64, f64) {
    let m0 = (v[2] - v[0]) / (2.0 * h);
    let m1 = (v[3] - v[1]) / (2.0 * h);
    hermite(t, h, v[1], v[2], m0, m1)
}

/// Heights on a uniform 2-D grid (rows along x at `y0 + j·dy`), answered by the tensor
/// product of Catmull–Rom cubics: C1 in (x, y), with zero normal slope at the grid's edges
/// and the edge values held beyond them.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid2 {
    pub x0: f64,
    pub dx: f64,
    pub nx: usize,
    pub y0: f64,
    pub dy: f64,
    pub ny: usize,
    /// Row-major: `z[j·nx + i]` at (x0 + i·dx, y0 + j·dy).
    pub z: Vec<f64>,
}

impl Grid2 {
    pub fn new(x0: f64, dx: f64, nx: usize, y0: f64, dy: f64, ny: usize, z: Vec<f64>) -> Self {
        assert!(nx >= 2 && ny >= 2 && z.len() == nx * ny && dx > 0.0 && dy > 0.0);
        Grid2 {
            x0,
            dx,
            nx,
            y0,
            dy,
            ny,
            z,
        }
    }

    /// Height and gradient (∂z/∂x, ∂z/∂y) at (x, y).
    pub fn eval(&self, x: f64, y: f64) -> (f64, [f64; 2]) {
        let (i, tx, in_x) = locate_uniform(x, self.x0, 1.0 / self.dx, self.nx);
        let (j, ty, in_y) = locate_uniform(y, self.y0, 1.0 / self.dy, self.ny);
        let mut v = [0.0; 4];
        let mut dv = [0.0; 4];
        for (r, dj) in (-1..=2).enumerate() {
            let row = mirror(j as isize + dj, self.ny) * self.nx;
            let col = |di: isize| self.z[row + mirror(i as isize + di, self.nx)];
            let (a, da) = catmull_rom(tx, self.dx, [col(-1), col(0), col(1), col(2)]);
            v[r] = a;
            dv[r] = da;
        }
        let (z, dzdy) = catmull_rom(ty, self.dy, v);
        let (dzdx, _) = catmull_rom(ty, self.dy, dv);
        (
            z,
            [if in_x { dzdx } else { 0.0 }, if in_y { dzdy } else { 0.0 }],
        )
    }
}

/// Smoothstep weight of the left track at `y` for track centre lines at ±`half_width`: 0 on
/// and right of the right line, 1 on and left of the left line, `3s² − 2s³` between
/// (s = (y + b/2)/b). Returns the weight and its y-derivative (zero at both lines: C1).
pub fn left_weight(y: f64, half_width: f64) -> (f64, f64) {
    let b = 2.0 * half_width;
    let s = (y + half_width) / b;
    if s <= 0.0 {
        (0.0, 0.0)
    } else if s >= 1.0 {
        (1.0, 0.0)
    } else {
        (s * s * (3.0 - 2.0 * s), 6.0 * s * (1.0 - s) / b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Central difference of `f` at `x` with step `h`.
    fn fd(f: impl Fn(f64) -> f64, x: f64, h: f64) -> f64 {
        (f(x + h) - f(x - h)) / (2.0 * h)
    }

    /// The interpolant passes through its nodes, and its slope is the central difference
    /// of its height (1e-6 relative: the O(h²) error of a 1e-6 step on O(1) curvature).
    #[test]
    fn curve_hits_nodes_and_slope_is_derivative() {
        let z: Vec<f64> = (0..12).map(|i| (i as f64 * 0.7).sin()).collect();
        let xs: Vec<f64> = (0..12)
            .map(|i| i as f64 * 0.5 + 0.01 * (i * i) as f64)
            .collect();
        for c in [
            Curve::uniform(-1.0, 0.5, z.clone()),
            Curve::irregular(xs.clone(), z.clone()),
        ] {
            let (a, b) = c.x_range();
            for k in 0..12 {
                let x = match &c.nodes {
                    Nodes::Uniform { x0, dx, .. } => x0 + dx * k as f64,
                    Nodes::Irregular(xs) => xs[k],
                };
                assert!((c.eval(x).0 - z[k]).abs() < 1e-14);
            }
            for k in 0..400 {
                let x = a - 1.0 + (b - a + 2.0) * k as f64 / 399.0 + 1e-3;
                let g = fd(|x| c.eval(x).0, x, 1e-6);
                assert!((c.eval(x).1 - g).abs() < 1e-6, "x = {x}");
            }
        }
    }

    /// Across every node the height and slope from both sides agree (1e-9), including the
    /// two ends, where the slope is zero and the end value holds.
    #[test]
    fn curve_is_c1_across_nodes_and_ends() {
        let z: Vec<f64> = (0..8).map(|i| ((i * 37 % 11) as f64) * 0.1).collect();
        let c = Curve::uniform(2.0, 0.25, z.clone());
        for k in 0..8 {
            let x = 2.0 + 0.25 * k as f64;
            let (l, r) = (c.eval(x - 1e-12), c.eval(x + 1e-12));
            assert!((l.0 - r.0).abs() < 1e-9 && (l.1 - r.1).abs() < 1e-9);
        }
        assert_eq!(c.eval(1.0), (z[0], 0.0));
        assert_eq!(c.eval(10.0), (z[7], 0.0));
        assert!(c.eval(2.0 + 1e-9).1.abs() < 1e-6);
    }

    /// The 2-D grid's gradient is the finite difference of its height everywhere, inside
    /// and beyond the edges (1e-5 on O(1) data with 1e-6 steps), and it hits its nodes.
    #[test]
    fn grid_gradient_is_derivative() {
        let (nx, ny) = (9, 6);
        let z: Vec<f64> = (0..nx * ny)
            .map(|k| ((k % nx) as f64 * 0.9).sin() * ((k / nx) as f64 * 0.6).cos())
            .collect();
        let g = Grid2::new(0.0, 0.3, nx, -1.0, 0.4, ny, z.clone());
        assert!((g.eval(0.9, -0.2).0 - z[2 * nx + 3]).abs() < 1e-14);
        for a in 0..41 {
            for b in 0..29 {
                let x = -0.5 + 0.0871 * a as f64;
                let y = -1.7 + 0.1013 * b as f64;
                let (_, [gx, gy]) = g.eval(x, y);
                let fx = fd(|x| g.eval(x, y).0, x, 1e-6);
                let fy = fd(|y| g.eval(x, y).0, y, 1e-6);
                assert!(
                    (gx - fx).abs() < 1e-5 && (gy - fy).abs() < 1e-5,
                    "({x}, {y})"
                );
            }
        }
    }

    #[test]
    fn left_weight_is_c1() {
        let (w0, d0) = left_weight(-1.27, 1.27);
        let (w1, d1) = left_weight(1.27, 1.27);
        assert_eq!((w0, d0, w1, d1), (0.0, 0.0, 1.0, 0.0));
        assert!((left_weight(0.0, 1.27).0 - 0.5).abs() < 1e-15);
        let y = 0.4;
        let g = fd(|y| left_weight(y, 1.27).0, y, 1e-6);
        assert!((left_weight(y, 1.27).1 - g).abs() < 1e-8);
    }
}
