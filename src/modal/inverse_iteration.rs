//! Right eigenvectors of chosen eigenvalues by inverse iteration on the state matrix's
//! body blocks, so the modal analysis pays for the vectors of the band it reports only.
//!
//! Per body the 12 states are `(p, v)`: 6 pose and 6 velocity tangents ([`super::linearize`]).
//! The pose rows are kinematic and the body's own, `ṗ_j = P_j p_j + V_j v_j` (`V_j`
//! invertible: the identity and the body's rotation), so `(A − σI) x = b` reduces to the
//! pose unknowns alone:
//!
//! ```text
//! D_j = V_j⁻¹ (P_j − σ),   v_j = V_j⁻¹ b_p,j − D_j p_j
//! S(σ)_ij = A_vp,ij − (A_vv,ij − σ δ_ij) D_j,   S(σ) p = b_v − (A_vv − σ) V⁻¹ b_p
//! ```
//!
//! `S(σ)` has 6×6 complex blocks on the element graph (half tank: 87 bodies, 0.2 % of the
//! dense matrix) and is factored by block elimination in a minimum-degree order found once
//! for all shifts, without pivoting between blocks. Solves from a fixed start at `σ` =
//! the eigenvalue (one, two if the first misses) give the vector, the iterate of least
//! residual; it is accepted only if its residual `‖A x − λ x‖` is within
//! [`RESIDUAL_TOLERANCE`] of `max|λ|`, so an ill-conditioned pivot is caught, not
//! reported (the caller then solves densely).

use nalgebra::{Complex, SMatrix, SVector};

type C6 = SMatrix<Complex<f64>, 6, 6>;
type V6 = SVector<Complex<f64>, 6>;
type R6 = SMatrix<f64, 6, 6>;
/// A state vector, 12 complex states per body.
type Vector = Vec<Complex<f64>>;

/// Residual of an accepted vector, relative to `max|λ|` and the vector's norm (dense
/// eigen-solutions reach ~1e-13; two inverse iterations on an isolated eigenvalue reach
/// the same).
pub const RESIDUAL_TOLERANCE: f64 = 1e-7;

/// A residual this small after the first solve needs no second one.
const EARLY_RESIDUAL: f64 = 1e-11;

/// Eigenvalues closer than this fraction of `max|λ|` are one cluster: inverse iteration
/// cannot tell their vectors apart in two steps, so each later member is kept orthogonal
/// to the earlier ones (exactly repeated eigenvalues, near-identical left/right twins of
/// the full vehicle).
const CLUSTER_FRACTION: f64 = 1e-9;

/// One body's pose rows, `ṗ = P p + V v`, and the real parts of `D(σ) = V⁻¹P − σ V⁻¹`.
struct PoseRows {
    p: R6,
    v: R6,
    v_inv: R6,
    v_inv_p: R6,
}

/// The velocity rows of body `i` on body `j`, and the real parts of `S(σ)_ij`:
/// `S_ij = R0 + σ R1` (`R0 = A_vp − A_vv V_j⁻¹P_j`, `R1 = A_vv V_j⁻¹`), plus
/// `σ V_j⁻¹P_j − σ² V_j⁻¹` on the diagonal.
struct Coupling {
    j: usize,
    vp: R6,
    vv: R6,
    r0: R6,
    r1: R6,
}

/// The state matrix in body blocks, with the elimination order of its pose system.
pub struct BodyBlocks {
    n_bodies: usize,
    pose: Vec<PoseRows>,
    /// Per body row `i`, over the element graph.
    rows: Vec<Vec<Coupling>>,
    /// Elimination order and, per eliminated body, its later neighbours (fill included).
    order: Vec<usize>,
    later: Vec<Vec<usize>>,
    /// Slot of block `(i, j)` in the factor, `usize::MAX` where it stays zero.
    slot: Vec<usize>,
    n_slots: usize,
}

fn block(a: &faer::Mat<f64>, r0: usize, c0: usize) -> R6 {
    R6::from_fn(|r, c| a[(r0 + r, c0 + c)])
}

/// `r x` for a real block and a complex vector (half the work of a complex block).
fn real_times(r: &R6, x: &V6) -> V6 {
    let (re, im) = (r * x.map(|c| c.re), r * x.map(|c| c.im));
    V6::from_fn(|k, _| Complex::new(re[k], im[k]))
}

/// `σ r` as a complex block.
fn scaled(r: &R6, sigma: Complex<f64>) -> C6 {
    r.map(|x| sigma * x)
}

impl BodyBlocks {
    /// `None` if `a` is not a state matrix of that layout (pose rows coupled to other
    /// bodies, or a singular `V_j`).
    pub fn new(a: &faer::Mat<f64>) -> Option<Self> {
        let n = a.nrows();
        if n == 0 || !n.is_multiple_of(12) || a.ncols() != n {
            return None;
        }
        let nb = n / 12;
        let mut pose = Vec::with_capacity(nb);
        for j in 0..nb {
            for r in 12 * j..12 * j + 6 {
                for c in (0..n).filter(|c| c / 12 != j) {
                    if a[(r, c)] != 0.0 {
                        return None;
                    }
                }
            }
            let (p, v) = (block(a, 12 * j, 12 * j), block(a, 12 * j, 12 * j + 6));
            let v_inv = v.try_inverse()?;
            pose.push(PoseRows {
                p,
                v,
                v_inv,
                v_inv_p: v_inv * p,
            });
        }
        let rows: Vec<Vec<Coupling>> = (0..nb)
            .map(|i| {
                (0..nb)
                    .filter_map(|j| {
                        let vp = block(a, 12 * i + 6, 12 * j);
                        let vv = block(a, 12 * i + 6, 12 * j + 6);
                        let coupled = i == j || vp.iter().chain(vv.iter()).any(|&x| x != 0.0);
                        coupled.then(|| Coupling {
                            j,
                            r0: vp - vv * pose[j].v_inv_p,
                            r1: vv * pose[j].v_inv,
                            vp,
                            vv,
                        })
                    })
                    .collect()
            })
            .collect();
        let mut adj = vec![vec![false; nb]; nb];
        for (i, row) in rows.iter().enumerate() {
            for c in row {
                adj[i][c.j] = true;
                adj[c.j][i] = true;
            }
        }
        let (order, later) = minimum_degree(adj);
        let mut slot = vec![usize::MAX; nb * nb];
        let mut n_slots = 0;
        let mut add = |i: usize, j: usize| {
            if slot[i * nb + j] == usize::MAX {
                slot[i * nb + j] = n_slots;
                n_slots += 1;
            }
        };
        for (i, row) in rows.iter().enumerate() {
            row.iter().for_each(|c| add(i, c.j));
        }
        for &k in &order {
            add(k, k);
            for &i in &later[k] {
                add(i, k);
                add(k, i);
                for &j in &later[k] {
                    add(i, j);
                }
            }
        }
        Some(Self {
            n_bodies: nb,
            pose,
            rows,
            order,
            later,
            slot,
            n_slots,
        })
    }

    fn at(&self, i: usize, j: usize) -> usize {
        self.slot[i * self.n_bodies + j]
    }

    /// `D_j = V_j⁻¹ (P_j − σ)` per body.
    fn d_blocks(&self, sigma: Complex<f64>) -> Vec<C6> {
        self.pose
            .iter()
            .map(|b| b.v_inv_p.map(Complex::from) - scaled(&b.v_inv, sigma))
            .collect()
    }

    /// The factor of `S(σ)`: pivot inverses and the eliminated blocks, in `slot` order.
    fn factor(&self, sigma: Complex<f64>, d: &[C6]) -> Option<Vec<C6>> {
        let mut s = vec![C6::zeros(); self.n_slots];
        for (i, row) in self.rows.iter().enumerate() {
            for c in row {
                let mut block = c.r0.map(Complex::from) + scaled(&c.r1, sigma);
                if i == c.j {
                    block += d[i] * sigma;
                }
                s[self.at(i, c.j)] = block;
            }
        }
        for &k in &self.order {
            let kk = self.at(k, k);
            let pivot_inv = s[kk].try_inverse()?;
            s[kk] = pivot_inv;
            for &i in &self.later[k] {
                let ik = self.at(i, k);
                s[ik] *= pivot_inv; // L_ik = S_ik S_kk⁻¹
                let l = s[ik];
                for &j in &self.later[k] {
                    let update = l * s[self.at(k, j)];
                    s[self.at(i, j)] -= update;
                }
            }
        }
        Some(s)
    }

    /// Solves `S p = rhs` in place with the factor.
    fn solve(&self, s: &[C6], rhs: &mut [V6]) {
        for &k in &self.order {
            let bk = rhs[k];
            for &i in &self.later[k] {
                rhs[i] -= s[self.at(i, k)] * bk;
            }
        }
        for &k in self.order.iter().rev() {
            let mut acc = rhs[k];
            for &j in &self.later[k] {
                acc -= s[self.at(k, j)] * rhs[j];
            }
            rhs[k] = s[self.at(k, k)] * acc;
        }
    }

    /// `x ← (A − σI)⁻¹ b` for a full state vector `b` (12 per body).
    fn shifted_solve(&self, s: &[C6], d: &[C6], sigma: Complex<f64>, b: &mut [Complex<f64>]) {
        let nb = self.n_bodies;
        let part = |b: &[Complex<f64>], j: usize, o: usize| V6::from_fn(|r, _| b[12 * j + o + r]);
        let g: Vec<V6> = (0..nb)
            .map(|j| real_times(&self.pose[j].v_inv, &part(b, j, 0)))
            .collect();
        let mut rhs: Vec<V6> = (0..nb).map(|i| part(b, i, 6) + g[i] * sigma).collect();
        for (i, row) in self.rows.iter().enumerate() {
            for c in row {
                rhs[i] -= real_times(&c.vv, &g[c.j]);
            }
        }
        self.solve(s, &mut rhs);
        for j in 0..nb {
            let v = g[j] - d[j] * rhs[j];
            for r in 0..6 {
                b[12 * j + r] = rhs[j][r];
                b[12 * j + 6 + r] = v[r];
            }
        }
    }

    /// `‖A x − λ x‖` from the blocks.
    fn residual(&self, x: &[Complex<f64>], lambda: Complex<f64>) -> f64 {
        let part = |j: usize, o: usize| V6::from_fn(|r, _| x[12 * j + o + r]);
        let mut sum = 0.0;
        for (i, row) in self.rows.iter().enumerate() {
            let b = &self.pose[i];
            let pose_rate = real_times(&b.p, &part(i, 0)) + real_times(&b.v, &part(i, 6));
            sum += (pose_rate - part(i, 0) * lambda).norm_squared();
            let mut acc = -part(i, 6) * lambda;
            for c in row {
                acc += real_times(&c.vp, &part(c.j, 0)) + real_times(&c.vv, &part(c.j, 6));
            }
            sum += acc.norm_squared();
        }
        sum.sqrt()
    }

    /// Unit right eigenvectors of `values` (eigenvalues of the matrix this was built
    /// from), or `None` if one of them does not meet [`RESIDUAL_TOLERANCE`] of `scale`
    /// (`max|λ|`). Clusters are solved one task each, their members in order, the tasks
    /// in parallel: a vector depends on its eigenvalue and its cluster's earlier members
    /// only, so the result is bit-identical whatever the thread count.
    ///
    /// Eigenvalues with `|λ| ≤ rigid_modulus` are the rigid-body zeros, split by the
    /// linearization's differences into near-defective clusters (Jordan blocks) whose
    /// vectors are rightly near-parallel and not unique: they are never orthogonalized,
    /// and each gets its iterate of least residual, unchecked (on the moving half tank
    /// two of them, at 0.0004 Hz, stall at 1.5e-7 of `max|λ|`).
    pub fn vectors(
        &self,
        values: &[Complex<f64>],
        scale: f64,
        rigid_modulus: f64,
    ) -> Option<Vec<Vec<Complex<f64>>>> {
        use rayon::prelude::*;
        let related = |k: usize, m: usize| {
            values[m].norm() > rigid_modulus
                && (values[k] - values[m]).norm() <= CLUSTER_FRACTION * scale
        };
        // Union–find over the related pairs: a cluster is a connected set.
        let mut root: Vec<usize> = (0..values.len()).collect();
        fn find(root: &mut [usize], mut i: usize) -> usize {
            while root[i] != i {
                root[i] = root[root[i]];
                i = root[i];
            }
            i
        }
        for m in 0..values.len() {
            for k in (0..m).filter(|&k| related(k, m)) {
                let (a, b) = (find(&mut root, k), find(&mut root, m));
                root[a.max(b)] = a.min(b);
            }
        }
        let mut clusters: Vec<Vec<usize>> = Vec::new();
        let mut cluster_of = vec![usize::MAX; values.len()];
        for m in 0..values.len() {
            let r = find(&mut root, m);
            if cluster_of[r] == usize::MAX {
                cluster_of[r] = clusters.len();
                clusters.push(Vec::new());
            }
            clusters[cluster_of[r]].push(m);
        }
        let solved: Vec<Option<Vec<(usize, Vector)>>> = clusters
            .par_iter()
            .map(|members| {
                let mut done: Vec<(usize, Vector)> = Vec::with_capacity(members.len());
                for &m in members {
                    let earlier: Vec<&[Complex<f64>]> = done
                        .iter()
                        .filter(|(k, _)| related(*k, m))
                        .map(|(_, v)| v.as_slice())
                        .collect();
                    let x = self.vector(
                        values[m],
                        scale,
                        values[m].norm() <= rigid_modulus,
                        &earlier,
                    )?;
                    done.push((m, x));
                }
                Some(done)
            })
            .collect();
        let mut out = vec![Vec::new(); values.len()];
        for cluster in solved {
            for (m, x) in cluster? {
                out[m] = x;
            }
        }
        Some(out)
    }

    /// The vector of `lambda`, orthogonal to `earlier` (its cluster's members before it):
    /// the iterate of least residual, `None` if that misses [`RESIDUAL_TOLERANCE`]; of a
    /// `rigid` one, whatever its residual.
    fn vector(
        &self,
        lambda: Complex<f64>,
        scale: f64,
        rigid: bool,
        earlier: &[&[Complex<f64>]],
    ) -> Option<Vec<Complex<f64>>> {
        let d = self.d_blocks(lambda);
        let s = self.factor(lambda, &d)?;
        // A fixed start in the velocity states, another one per cluster member: no pose
        // content, nothing random.
        let c = earlier.len();
        let mut x: Vec<Complex<f64>> = (0..12 * self.n_bodies)
            .map(|i| {
                if i % 12 < 6 {
                    Complex::new(0.0, 0.0)
                } else {
                    Complex::new(
                        1.0 + 0.1 * ((i + 3 * c) % 7) as f64,
                        0.05 * ((i + c) % 5) as f64,
                    )
                }
            })
            .collect();
        // An isolated eigenvalue, σ = λ to rounding, is usually resolved by one solve;
        // each earlier cluster member taken out leaves less of the start to amplify.
        let mut best: Option<(f64, Vector)> = None;
        for iteration in 1..=2 + c {
            self.shifted_solve(&s, &d, lambda, &mut x);
            for v in earlier {
                orthogonalize(&mut x, v);
            }
            normalize(&mut x)?;
            // Done early only when as good as dense vectors.
            let residual = self.residual(&x, lambda);
            if iteration > c && residual <= EARLY_RESIDUAL * scale {
                return Some(x);
            }
            if (rigid || iteration > c) && best.as_ref().is_none_or(|(r, _)| residual < *r) {
                best = Some((residual, x.clone()));
            }
        }
        // The iterate of least residual: a further solve can make it worse (on the full
        // tank driven, a real mode at −327 1/s went from 2.8e-9 to 1.03e-7 of `max|λ|` and
        // stayed there, and its miss sent the whole instant to the dense vectors: 211 MB
        // instead of 121 MB).
        best.filter(|(r, _)| rigid || *r <= RESIDUAL_TOLERANCE * scale)
            .map(|(_, x)| x)
    }
}

fn orthogonalize(x: &mut [Complex<f64>], against: &[Complex<f64>]) {
    let dot: Complex<f64> = against
        .iter()
        .zip(x.iter())
        .map(|(a, b)| a.conj() * b)
        .sum();
    x.iter_mut().zip(against).for_each(|(xi, a)| *xi -= a * dot);
}

fn normalize(x: &mut [Complex<f64>]) -> Option<()> {
    let norm = x.iter().map(|v| v.norm_sqr()).sum::<f64>().sqrt();
    if !norm.is_finite() || norm == 0.0 {
        return None;
    }
    x.iter_mut().for_each(|v| *v /= norm);
    Some(())
}

/// A minimum-degree elimination order of the symmetric graph `adj` (ties to the lowest
/// index) and each body's neighbours later in it, the fill of the ones before included.
fn minimum_degree(mut adj: Vec<Vec<bool>>) -> (Vec<usize>, Vec<Vec<usize>>) {
    let nb = adj.len();
    let mut done = vec![false; nb];
    let mut order = Vec::with_capacity(nb);
    let mut later = vec![Vec::new(); nb];
    for _ in 0..nb {
        let degree = |i: usize| (0..nb).filter(|&j| j != i && !done[j] && adj[i][j]).count();
        let k = (0..nb)
            .filter(|&i| !done[i])
            .min_by_key(|&i| (degree(i), i))
            .expect("a body is left");
        let nbrs: Vec<usize> = (0..nb)
            .filter(|&j| j != k && !done[j] && adj[k][j])
            .collect();
        for &i in &nbrs {
            for &j in &nbrs {
                adj[i][j] = true;
            }
        }
        done[k] = true;
        order.push(k);
        later[k] = nbrs;
    }
    (order, later)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A chain of unit masses on springs (k = 1e4 · (1 + i/10), c = 2), in the state
    /// layout of the linearization: the vectors agree with the defining identity.
    #[test]
    fn chain_vectors_satisfy_the_eigen_equation() {
        let nb = 7;
        let n = 12 * nb;
        let mut a = faer::Mat::<f64>::zeros(n, n);
        for j in 0..nb {
            for r in 0..6 {
                a[(12 * j + r, 12 * j + 6 + r)] = 1.0;
            }
        }
        let k = |i: usize| 1e4 * (1.0 + i as f64 / 10.0);
        for i in 0..nb {
            for r in 0..6 {
                let row = 12 * i + 6 + r;
                let left = k(i);
                let right = if i + 1 < nb { k(i + 1) } else { 0.0 };
                a[(row, 12 * i + r)] = -(left + right);
                a[(row, 12 * i + 6 + r)] = -2.0;
                if i > 0 {
                    a[(row, 12 * (i - 1) + r)] = left;
                }
                if i + 1 < nb {
                    a[(row, 12 * (i + 1) + r)] = right;
                }
            }
        }
        let values = a.eigenvalues().unwrap();
        let scale = values.iter().fold(1.0_f64, |m, l| m.max(l.norm()));
        let blocks = BodyBlocks::new(&a).expect("the layout");
        // Six identical directions: every eigenvalue is sixfold, the cluster path.
        let vectors = blocks.vectors(&values, scale, 0.0).expect("vectors");
        for (l, x) in values.iter().zip(&vectors) {
            let r: f64 = (0..n)
                .map(|i| {
                    let ax: Complex<f64> = (0..n).map(|j| x[j] * a[(i, j)]).sum();
                    (ax - l * x[i]).norm_sqr()
                })
                .sum::<f64>()
                .sqrt();
            assert!(r <= 1e-10 * scale, "residual {r:e} at {l}");
        }
        // The members of a cluster span as many directions.
        for m in 0..values.len() {
            for k in (0..m).filter(|&k| (values[k] - values[m]).norm() <= CLUSTER_FRACTION * scale)
            {
                let dot: Complex<f64> = vectors[k]
                    .iter()
                    .zip(&vectors[m])
                    .map(|(a, b)| a.conj() * b)
                    .sum();
                assert!(
                    dot.norm() < 1e-6,
                    "cluster members {k}, {m} overlap {}",
                    dot.norm()
                );
            }
        }
    }

    #[test]
    fn pose_rows_coupled_to_other_bodies_are_refused() {
        let mut a = faer::Mat::<f64>::identity(24, 24);
        a[(0, 13)] = 1.0;
        assert!(BodyBlocks::new(&a).is_none());
    }
}
