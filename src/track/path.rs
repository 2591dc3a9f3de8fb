//! The belt path: the taut closed path of the track around its wheels' pin circles.
//!
//! 2-D geometry in the track's X–Z plane of the vehicle model frame (x rearward, from the
//! sprocket towards the idler; z up), SI units; points are `Vector2<f64>` holding (x, z).
//! [`super::wrap`] places the shoes on it.
//!
//! Each wheel is represented by its *pin circle*, the circle the pin centres follow around
//! it. The circles come in loop order (sprocket, support rolls towards the idler, idler,
//! road wheels back towards the sprocket) and the belt runs over the top in +x, round the
//! rear of the idler and back under the road wheels: clockwise when drawn with x to the
//! right and z up, every wheel on the right-hand side of the direction of travel.
//!
//! *Spans.* For consecutive circles a → b (centres `c`, radii `r`, distance `D`,
//! `u = (c_b − c_a)/D`, `ℓ = (−u_z, u_x)` its left normal) the free span is the external
//! common tangent on the left of a → b, outside the loop. Its outward unit normal `n`
//! satisfies `n·(c_b − c_a) = r_a − r_b`, so with `k = (r_a − r_b)/D`
//!
//! ```text
//! n = k·u + √(1 − k²)·ℓ,   tangent points c_a + r_a·n and c_b + r_b·n,   length √(D² − (r_a − r_b)²).
//! ```
//!
//! *Arcs.* Circle b carries the belt clockwise from the normal of its incoming span to the
//! normal of its outgoing span; the wrap angles of a convex loop sum to 2π (checked).
//!
//! *Skipped circles.* Circle i between its neighbours h and j touches the taut belt only if
//! it reaches beyond the span h → j: `margin = n_hj·(c_i − c_h) + r_i − r_h ≥ 0` (a negative
//! margin is a negative wrap angle). Circles with margin < −1e-12 m are removed, the most
//! negative first, until every remaining one touches; a circle within ±1e-12 m of the span
//! (equal road wheels in a line) stays, with a zero-length arc. Each removed circle is then
//! checked to lie inside the final path through the support function of the path, which
//! catches circles given out of loop order.
//!
//! Arc length `s` runs in the direction of travel from `s = 0` at the point where the path
//! leaves the sprocket (circle 0) towards the next touched circle: the start of the upper run.

use std::f64::consts::TAU;

use nalgebra::Vector2;

use super::wrap::WrapError;

/// Circles reaching less than this beyond their neighbours' span are treated as touching it
/// with a zero-length arc; further inside, they are skipped \[m\].
const TOUCH_TOL_M: f64 = 1e-12;
/// Allowed deviation of the total turning of the loop from 2π (round-off) \[rad\].
const TURNING_TOL_RAD: f64 = 1e-9;
/// How far a skipped circle may reach outside the path (round-off) \[m\].
const INSIDE_TOL_M: f64 = 1e-9;

/// A wheel the track wraps, as the circle the pin centres follow around it (the wheel's
/// radius plus the distance from the shoe's wheel-contact face to the pin line; for the
/// sprocket its pitch radius).
#[derive(Debug, Clone, PartialEq)]
pub struct PinCircle {
    pub name: String,
    pub centre_m: Vector2<f64>,
    pub radius_m: f64,
}

/// One piece of the belt path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SegmentKind {
    /// A free span along the common tangent from leaving circle `from` to reaching circle `to`.
    Line {
        from: usize,
        to: usize,
        start_m: Vector2<f64>,
        end_m: Vector2<f64>,
    },
    /// The contact arc on circle `circle`: the points `centre + radius·(cos θ, sin θ)` for θ
    /// from `start_angle_rad` down to `start_angle_rad − sweep_rad` (clockwise; sweep ≥ 0).
    Arc {
        circle: usize,
        centre_m: Vector2<f64>,
        radius_m: f64,
        start_angle_rad: f64,
        sweep_rad: f64,
    },
}

/// A segment of the path with its arc-length range `[s_start_m, s_end_m]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    pub kind: SegmentKind,
    pub s_start_m: f64,
    pub s_end_m: f64,
}

impl Segment {
    /// The circle whose arc this is, or None for a free span.
    pub fn circle(&self) -> Option<usize> {
        match self.kind {
            SegmentKind::Arc { circle, .. } => Some(circle),
            SegmentKind::Line { .. } => None,
        }
    }

    fn local(&self, s_m: f64) -> f64 {
        (s_m - self.s_start_m).clamp(0.0, self.s_end_m - self.s_start_m)
    }

    /// The point at arc position `s_m` (clamped to this segment).
    pub fn point_at(&self, s_m: f64) -> Vector2<f64> {
        let sigma = self.local(s_m);
        match self.kind {
            SegmentKind::Line { start_m, end_m, .. } => {
                start_m + (end_m - start_m).normalize() * sigma
            }
            SegmentKind::Arc {
                centre_m,
                radius_m,
                start_angle_rad,
                ..
            } => {
                let theta = start_angle_rad - sigma / radius_m;
                centre_m + Vector2::new(theta.cos(), theta.sin()) * radius_m
            }
        }
    }

    /// The unit tangent (direction of travel) at arc position `s_m` (clamped to this segment).
    pub fn tangent_at(&self, s_m: f64) -> Vector2<f64> {
        match self.kind {
            SegmentKind::Line { start_m, end_m, .. } => (end_m - start_m).normalize(),
            SegmentKind::Arc {
                radius_m,
                start_angle_rad,
                ..
            } => {
                let theta = start_angle_rad - self.local(s_m) / radius_m;
                Vector2::new(theta.sin(), -theta.cos())
            }
        }
    }

    /// Arc position and distance of the point of this segment nearest to `p`.
    fn nearest(&self, p: Vector2<f64>) -> (f64, f64) {
        let at = |s: f64| (s, (self.point_at(s) - p).norm());
        match self.kind {
            SegmentKind::Line { start_m, end_m, .. } => {
                let dir = (end_m - start_m).normalize();
                at(self.s_start_m + self.local(self.s_start_m + (p - start_m).dot(&dir)))
            }
            SegmentKind::Arc {
                centre_m,
                radius_m,
                start_angle_rad,
                sweep_rad,
                ..
            } => {
                let w = p - centre_m;
                let sigma = (start_angle_rad - w.y.atan2(w.x)).rem_euclid(TAU);
                if sigma <= sweep_rad {
                    (
                        self.s_start_m + sigma * radius_m,
                        (w.norm() - radius_m).abs(),
                    )
                } else {
                    let (start, end) = (at(self.s_start_m), at(self.s_end_m));
                    if end.1 < start.1 { end } else { start }
                }
            }
        }
    }
}

/// The path point nearest to a given point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathPoint {
    /// Arc position of the nearest point \[m\], in `[0, total length]`.
    pub s_m: f64,
    /// Distance from the given point \[m\].
    pub distance_m: f64,
    /// Index into [`BeltPath::segments`] of the segment holding it.
    pub segment: usize,
}

/// The taut closed belt path around the pin circles: alternately a span and an arc, starting
/// with the span from the sprocket (circle 0) and ending with the sprocket's arc.
#[derive(Debug, Clone, PartialEq)]
pub struct BeltPath {
    segments: Vec<Segment>,
    skipped: Vec<usize>,
    length_m: f64,
}

impl BeltPath {
    /// The taut belt around `circles` in loop order (at least 2; circle 0 starts the path).
    pub fn new(circles: &[PinCircle]) -> Result<Self, WrapError> {
        validate_circles(circles, 2)?;
        let active = touching(circles);
        if active.first() != Some(&0) {
            return Err(WrapError::NotTouched {
                name: circles[0].name.clone(),
                role: "sprocket",
            });
        }
        let m = active.len();
        let at = |k: usize| &circles[active[k % m]];
        let normals: Vec<Vector2<f64>> = (0..m).map(|k| outer_normal(at(k), at(k + 1))).collect();
        let mut segments = Vec::with_capacity(2 * m);
        let mut s = 0.0;
        let mut turning = 0.0;
        for k in 0..m {
            let (a, b, n) = (at(k), at(k + 1), normals[k]);
            let length = ((b.centre_m - a.centre_m).norm_squared()
                - (a.radius_m - b.radius_m).powi(2))
            .sqrt();
            let (from, to) = (active[k], active[(k + 1) % m]);
            let kind = SegmentKind::Line {
                from,
                to,
                start_m: a.centre_m + n * a.radius_m,
                end_m: b.centre_m + n * b.radius_m,
            };
            segments.push(Segment {
                kind,
                s_start_m: s,
                s_end_m: s + length,
            });
            s += length;
            let reach = if m > 2 {
                margin(a, b, at(k + 2))
            } else {
                f64::INFINITY
            };
            let sweep = wrap_angle(n, normals[(k + 1) % m], reach);
            turning += sweep;
            let kind = SegmentKind::Arc {
                circle: to,
                centre_m: b.centre_m,
                radius_m: b.radius_m,
                start_angle_rad: n.y.atan2(n.x),
                sweep_rad: sweep,
            };
            segments.push(Segment {
                kind,
                s_start_m: s,
                s_end_m: s + sweep * b.radius_m,
            });
            s += sweep * b.radius_m;
        }
        if (turning - TAU).abs() > TURNING_TOL_RAD {
            return Err(WrapError::NotConvexLoop {
                turning_rad: turning,
            });
        }
        let skipped: Vec<usize> = (0..circles.len()).filter(|i| !active.contains(i)).collect();
        let path = BeltPath {
            segments,
            skipped,
            length_m: s,
        };
        if let Some(&i) = path
            .skipped
            .iter()
            .find(|&&i| path.reach_outside(&circles[i]) > INSIDE_TOL_M)
        {
            return Err(WrapError::OutsideLoop {
                name: circles[i].name.clone(),
            });
        }
        Ok(path)
    }

    /// Length of the closed path \[m\].
    pub fn total_length_m(&self) -> f64 {
        self.length_m
    }

    /// The segments in path order, their s-ranges tiling `[0, total length]`.
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    /// Indices of the circles the taut belt does not touch.
    pub fn skipped(&self) -> &[usize] {
        &self.skipped
    }

    /// Index of the segment holding arc position `s_m` (taken modulo the length).
    pub fn segment_index_at(&self, s_m: f64) -> usize {
        let s = s_m.rem_euclid(self.length_m);
        self.segments
            .partition_point(|seg| seg.s_end_m <= s)
            .min(self.segments.len() - 1)
    }

    /// The path point at arc position `s_m` (taken modulo the length).
    pub fn point_at(&self, s_m: f64) -> Vector2<f64> {
        let s = s_m.rem_euclid(self.length_m);
        self.segments[self.segment_index_at(s)].point_at(s)
    }

    /// The unit tangent (direction of travel) at arc position `s_m` (taken modulo the length).
    pub fn tangent_at(&self, s_m: f64) -> Vector2<f64> {
        let s = s_m.rem_euclid(self.length_m);
        self.segments[self.segment_index_at(s)].tangent_at(s)
    }

    /// The path point nearest to `p` (the first segment in path order on a tie).
    pub fn nearest(&self, p: Vector2<f64>) -> PathPoint {
        let mut best = PathPoint {
            s_m: 0.0,
            distance_m: f64::INFINITY,
            segment: 0,
        };
        for (segment, seg) in self.segments.iter().enumerate() {
            let (s_m, distance_m) = seg.nearest(p);
            if distance_m < best.distance_m {
                best = PathPoint {
                    s_m,
                    distance_m,
                    segment,
                };
            }
        }
        best
    }

    /// Index into the segments of the arc on `circle`, None if the belt skips it.
    pub(super) fn arc_index(&self, circle: usize) -> Option<usize> {
        self.segments
            .iter()
            .position(|seg| seg.circle() == Some(circle))
    }

    /// How far `c` reaches outside the path: the maximum over directions of its support
    /// minus the path's, the path's support in each direction being that of the arc facing it.
    fn reach_outside(&self, c: &PinCircle) -> f64 {
        let mut worst = f64::NEG_INFINITY;
        for seg in &self.segments {
            if let SegmentKind::Arc {
                centre_m,
                radius_m,
                start_angle_rad,
                sweep_rad,
                ..
            } = seg.kind
            {
                let w = c.centre_m - centre_m;
                let support = |theta: f64| Vector2::new(theta.cos(), theta.sin()).dot(&w);
                let mut best = support(start_angle_rad).max(support(start_angle_rad - sweep_rad));
                if (start_angle_rad - w.y.atan2(w.x)).rem_euclid(TAU) <= sweep_rad {
                    best = best.max(w.norm());
                }
                worst = worst.max(best + c.radius_m - radius_m);
            }
        }
        worst
    }
}

/// Outward unit normal of the span from circle `a` to circle `b` (see the module doc).
fn outer_normal(a: &PinCircle, b: &PinCircle) -> Vector2<f64> {
    let d = b.centre_m - a.centre_m;
    let dist = d.norm();
    let u = d / dist;
    let k = (a.radius_m - b.radius_m) / dist;
    u * k + Vector2::new(-u.y, u.x) * (1.0 - k * k).sqrt()
}

/// How far circle `i` reaches beyond the span from `h` to `j` \[m\].
fn margin(h: &PinCircle, i: &PinCircle, j: &PinCircle) -> f64 {
    outer_normal(h, j).dot(&(i.centre_m - h.centre_m)) + i.radius_m - h.radius_m
}

/// Clockwise angle from `n_in` to `n_out` in [0, 2π), the circle reaching `reach` beyond its
/// neighbours' span: near zero reach, a round-off negative angle is a zero wrap.
fn wrap_angle(n_in: Vector2<f64>, n_out: Vector2<f64>, reach: f64) -> f64 {
    let principal = (n_out.x * n_in.y - n_out.y * n_in.x).atan2(n_in.dot(&n_out));
    if reach <= TOUCH_TOL_M {
        principal.max(0.0)
    } else if principal <= 0.0 {
        principal + TAU
    } else {
        principal
    }
}

/// Indices of the circles the taut belt touches, in order (removing the most deeply
/// enclosed circle first, as long as more than two remain).
fn touching(circles: &[PinCircle]) -> Vec<usize> {
    let mut active: Vec<usize> = (0..circles.len()).collect();
    while active.len() > 2 {
        let m = active.len();
        let reach = |k: usize| {
            let [h, i, j] = [k + m - 1, k, k + 1].map(|q| &circles[active[q % m]]);
            margin(h, i, j)
        };
        let deepest = (0..m)
            .map(|k| (k, reach(k)))
            .filter(|&(_, r)| r < -TOUCH_TOL_M)
            .min_by(|a, b| a.1.total_cmp(&b.1));
        match deepest {
            Some((k, _)) => {
                active.remove(k);
            }
            None => break,
        }
    }
    active
}

/// Checks the circles: at least `needed`, finite, positive radii, no two overlapping.
pub(super) fn validate_circles(circles: &[PinCircle], needed: usize) -> Result<(), WrapError> {
    if circles.len() < needed {
        return Err(WrapError::TooFewCircles {
            count: circles.len(),
            needed,
        });
    }
    for c in circles {
        let (x_m, z_m) = (c.centre_m.x, c.centre_m.y);
        if !(x_m.is_finite() && z_m.is_finite()) {
            return Err(WrapError::BadCentre {
                name: c.name.clone(),
                x_m,
                z_m,
            });
        }
        if c.radius_m <= 0.0 || !c.radius_m.is_finite() {
            return Err(WrapError::BadRadius {
                name: c.name.clone(),
                radius_m: c.radius_m,
            });
        }
    }
    for (i, a) in circles.iter().enumerate() {
        for b in &circles[i + 1..] {
            let (distance_m, radii_m) = ((b.centre_m - a.centre_m).norm(), a.radius_m + b.radius_m);
            if distance_m < radii_m {
                let (a, b) = (a.name.clone(), b.name.clone());
                return Err(WrapError::Overlap {
                    a,
                    b,
                    distance_m,
                    radii_m,
                });
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn circle(x: f64, z: f64, radius_m: f64) -> PinCircle {
        PinCircle {
            name: format!("({x}, {z})"),
            centre_m: Vector2::new(x, z),
            radius_m,
        }
    }

    #[test]
    fn outer_normal_gives_the_external_tangent_on_the_left() {
        let (a, b) = (circle(0.0, 0.0, 0.27), circle(2.69, 0.089, 0.208));
        let n = outer_normal(&a, &b);
        let span = (b.centre_m + n * b.radius_m) - (a.centre_m + n * a.radius_m);
        // Unit, perpendicular to the span, pointing up (outside) for a span heading +x;
        // round-off on quantities of order 1: 1e-15.
        assert!((n.norm() - 1.0).abs() < 1e-15);
        assert!(n.dot(&span).abs() < 1e-15);
        assert!(n.y > 0.99 && span.x > 0.0);
    }

    #[test]
    fn enclosed_circles_are_removed_and_tangential_ones_kept() {
        let circles = [
            circle(0.0, 0.0, 0.3),
            circle(1.0, 0.0, 0.3),   // exactly on the span: touches, zero wrap
            circle(2.0, -0.05, 0.2), // 0.05 m inside the span from 1 to 3
            circle(3.0, 0.0, 0.3),
        ];
        assert_eq!(touching(&circles), vec![0, 1, 3]);
        let path = BeltPath::new(&circles).unwrap();
        assert_eq!(path.skipped(), [2]);
        let arc = path.segments()[path.arc_index(1).unwrap()];
        assert_eq!(arc.s_start_m, arc.s_end_m);
    }

    #[test]
    fn unequal_pair_wraps_more_than_half_round_the_larger() {
        let circles = [circle(0.0, 0.0, 0.2), circle(1.0, 0.0, 0.4)];
        let path = BeltPath::new(&circles).unwrap();
        let beta = 0.2f64.asin();
        let sweeps: Vec<f64> = path
            .segments()
            .iter()
            .filter_map(|s| match s.kind {
                SegmentKind::Arc { sweep_rad, .. } => Some(sweep_rad),
                SegmentKind::Line { .. } => None,
            })
            .collect();
        // π ± 2β on the larger and smaller circle (round-off, 1e-14 rad).
        assert!((sweeps[0] - (std::f64::consts::PI + 2.0 * beta)).abs() < 1e-14);
        assert!((sweeps[1] - (std::f64::consts::PI - 2.0 * beta)).abs() < 1e-14);
    }
}
