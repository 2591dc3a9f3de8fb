//! Left/right mirror symmetry of a state (the full vehicle parked or rolling straight on a
//! road that is the same under both tracks): the state matrix then splits into its
//! symmetric and antisymmetric halves, whose eigenvalues are the whole matrix's at about
//! a quarter of the QR work (two problems of half the size).
//!
//! **The mirror.** Reflecting the world in its x–z plane, `S = diag(1, −1, 1)`, maps a
//! body at `(p, R, v, ω_w)` to one at `(S p, S R S, S v, −S ω_w)` (angular velocity is a
//! pseudovector). In the linearization's coordinates per body (`(δp, δφ, δv, δω)`: world
//! translation, world rotation vector, world velocity, body angular velocity; see
//! [`super::linearize`]) that is the body pairing `j ↔ m(j)` with the fixed signs
//! `σ = (+ − +, − + −, + − +, − + −)`: `(P x)_{m(j),k} = σ_k x_{j,k}`. A body on the
//! plane (the hull) is its own partner.
//!
//! **The split.** If the state is its own mirror and `A` commutes with `P`, the vectors
//! `(e_{j,k} ± σ_k e_{m(j),k})/√2` (or `e_{j,k}` itself on the plane, by the sign of
//! `σ_k`) span `P`'s `+1` and `−1` spaces, `A` has no entries between them, and
//! `A_± = Q_±ᵀ A Q_±` have the eigenvalues of `A` between them. Both conditions are
//! measured, not assumed: the state's mirror within [`STATE_TOLERANCE`], `PAPᵀ` within
//! [`MATRIX_TOLERANCE`] of `A`; anything else is solved whole.

use crate::engine::{Mechanism, Quat, State, Vec3};
use faer::Mat;

/// A body's mirror partner must sit at its mirrored pose and velocity to this, in metres,
/// radians, m/s and rad/s.
pub const STATE_TOLERANCE: f64 = 1e-9;

/// `|PAPᵀ − A|` per entry against the largest `|A|`: the central differences' own
/// rounding is ~1e-10 of the stiffest terms (see `linearize::DifferenceSteps`).
pub const MATRIX_TOLERANCE: f64 = 1e-8;

/// `q` and `r` are one rotation to [`STATE_TOLERANCE`] (componentwise, either sign: an
/// angle from `acos` would resolve no finer than 1.5e-8 rad).
fn same_rotation(q: &Quat, r: &Quat) -> bool {
    let (a, b) = (q.quaternion().coords, r.quaternion().coords);
    (a - b).amax().min((a + b).amax()) <= STATE_TOLERANCE
}

/// Signs of the 12 coordinates of a body under the mirror.
const SIGNS: [f64; 12] = [
    1.0, -1.0, 1.0, -1.0, 1.0, -1.0, 1.0, -1.0, 1.0, -1.0, 1.0, -1.0,
];

/// The mirror of a state: each body's partner.
#[derive(Debug, Clone, PartialEq)]
pub struct Mirror {
    partner: Vec<usize>,
}

/// One basis vector of a mirror half: up to two coordinates with their weights.
type Basis = Vec<[(usize, f64); 2]>;

impl Mirror {
    /// The mirror pairing of `state`'s bodies, if `state` is its own mirror (each body's
    /// partner of the same mass and inertia at the mirrored pose and velocity).
    pub fn of(mech: &Mechanism, state: &State) -> Option<Self> {
        let s = |v: &Vec3| Vec3::new(v.x, -v.y, v.z);
        let reflect = |b: &crate::engine::BodyState| {
            let w = b.angular_velocity_world();
            let q = b.orientation.quaternion();
            // S R S for R = rotation(q): the rotation axis is a pseudovector.
            let axis = Vec3::new(-q.i, q.j, -q.k);
            (
                s(&b.position_m),
                Quat::new_unchecked(nalgebra::Quaternion::new(q.w, axis.x, axis.y, axis.z)),
                s(&b.velocity_mps),
                -s(&w),
            )
        };
        let n = state.bodies.len();
        let partner: Option<Vec<usize>> = (0..n)
            .map(|i| {
                let (p, q, v, w) = reflect(&state.bodies[i]);
                (0..n).find(|&j| {
                    let b = &state.bodies[j];
                    let (bi, bj) = (&mech.bodies[i], &mech.bodies[j]);
                    bi.mass_kg == bj.mass_kg
                        && bi.inertia_kg_m2 == bj.inertia_kg_m2
                        && (b.position_m - p).amax() <= STATE_TOLERANCE
                        && same_rotation(&b.orientation, &q)
                        && (b.velocity_mps - v).amax() <= STATE_TOLERANCE
                        && (b.angular_velocity_world() - w).amax() <= STATE_TOLERANCE
                })
            })
            .collect();
        let partner = partner?;
        // A pairing, not a many-to-one match.
        (0..n)
            .all(|i| partner[partner[i]] == i)
            .then_some(Self { partner })
    }

    /// Whether every body is its own partner (nothing to split).
    fn trivial(&self) -> bool {
        self.partner.iter().enumerate().all(|(i, &m)| i == m)
    }

    /// `(PAPᵀ)_rc`: entry `(r, c)` of `a` seen in the mirror.
    fn mirrored(&self, a: &Mat<f64>, r: usize, c: usize) -> f64 {
        let image = |r: usize| 12 * self.partner[r / 12] + r % 12;
        SIGNS[r % 12] * SIGNS[c % 12] * a[(image(r), image(c))]
    }

    /// `PAPᵀ`: `a` seen in the mirror (`a` of the state layout, 12 coordinates a body).
    pub fn image(&self, a: &Mat<f64>) -> Mat<f64> {
        Mat::from_fn(a.nrows(), a.ncols(), |r, c| self.mirrored(a, r, c))
    }

    /// `(A₊, A₋)`, the state matrix on the mirror's symmetric and antisymmetric spaces,
    /// if `a` commutes with the mirror to [`MATRIX_TOLERANCE`]: the eigenvalues of
    /// `(A + PAPᵀ)/2`, which differ from `a`'s by what the differences' rounding leaves
    /// unsymmetric (`tests/modal_numerics.rs`).
    pub fn split(&self, a: &Mat<f64>) -> Option<(Mat<f64>, Mat<f64>)> {
        let n = a.nrows();
        if self.trivial() || n != 12 * self.partner.len() || a.ncols() != n {
            return None;
        }
        let max = (0..n)
            .flat_map(|c| (0..n).map(move |r| (r, c)))
            .fold(0.0_f64, |m, (r, c)| m.max(a[(r, c)].abs()));
        let commutes = (0..n).all(|c| {
            (0..n).all(|r| (self.mirrored(a, r, c) - a[(r, c)]).abs() <= MATRIX_TOLERANCE * max)
        });
        if !commutes {
            return None;
        }
        let (plus, minus) = self.bases(n);
        let project = |basis: &Basis| {
            Mat::from_fn(basis.len(), basis.len(), |i, j| {
                let mut sum = 0.0;
                for &(r, wr) in &basis[i] {
                    for &(c, wc) in &basis[j] {
                        sum += wr * wc * a[(r, c)];
                    }
                }
                sum
            })
        };
        Some((project(&plus), project(&minus)))
    }

    /// Orthonormal bases of the `+1` and `−1` spaces, in coordinate order (a pair's lower
    /// body first). A coordinate on the plane has one entry, weight 1 (the other entry's
    /// weight is 0).
    fn bases(&self, n: usize) -> (Basis, Basis) {
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let (mut plus, mut minus) = (Vec::new(), Vec::new());
        for r in 0..n {
            let (j, k) = (r / 12, r % 12);
            let m = self.partner[j];
            if m == j {
                let v = [(r, 1.0), (r, 0.0)];
                if SIGNS[k] > 0.0 {
                    plus.push(v)
                } else {
                    minus.push(v)
                }
            } else if j < m {
                let image = 12 * m + k;
                plus.push([(r, h), (image, SIGNS[k] * h)]);
                minus.push([(r, h), (image, -SIGNS[k] * h)]);
            }
        }
        (plus, minus)
    }
}
