//! Elastic–plastic stiction of a point on the ground: while it sticks, a tangential spring
//! and damper to the ground point where it touched down (its anchor); when that force
//! would pass the static limit `μs·N` the point slides at `μd·N` and the anchor is dragged
//! so the spring carries `μd·N` (Cundall & Strack 1979's tangential spring, the history
//! term of Chrono's SMC contact).
//!
//! Why not the regularized law of [`super::friction`] on the ground: it has no sticking
//! state, so under the drive's traction and the rocking of the shoes the lower run creeps.
//! Measured on the half tank at 1.478 m/s (meshing_flat): the run crept forward at
//! 0.046 m/s with `v_s` = 0.2 m/s and 0.023 m/s with 0.1 m/s, the hull 3 % faster than its
//! chain; a `v_s` small enough to hide that makes the damper too stiff for the step. An
//! anchored point does not creep at all below the limit.
//!
//! Anchors are contact state, like the near pairs: they move with each evaluation of a
//! running simulation ([`Anchoring::Evolve`]). The linearization releases them
//! ([`Anchoring::Released`]): every point counts as anchored where it is, so the ground
//! adds its damper but no tangential stiffness — the linear model of the velocity-
//! regularized friction the study's ATV model had. Frozen anchors would add springs of an
//! assumed rate to the lower run, whose modes then mix with the upper run's (measured at
//! 15 kN: torsion h7 near 80 Hz lost its label at 5e5, 1e7 and 3e7 N/m per point).

use super::friction::FrictionLaw;
use crate::engine::Vec3;
use serde::{Deserialize, Serialize};

/// What the anchors do at an evaluation.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, Serialize)]
pub enum Anchoring {
    /// Follow the state: set on touch-down, dragged when sliding, cleared on lift-off.
    #[default]
    Evolve,
    /// Untouched, and every point in contact taken as anchored where it is: the damper
    /// acts, the spring does not.
    Released,
}

/// Where a ground point stuck, whether it slides over the next step, and the normal force
/// its friction is capped by over that step.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
pub struct Anchor {
    /// The anchor on the ground [m, world].
    pub point_m: Vec3,
    /// The regime over the next step, decided at the last step boundary: a sticking point's
    /// spring and damper are capped at `μs·N₀`, a sliding one's at `μd·N₀` (the return
    /// mapping of plasticity: elastic trial, then the cap). The cap (not `μd·N` along the
    /// trial force whatever its size) keeps the force continuous where the trial force
    /// passes through zero within a step — measured on smoke_short's ride, Newton otherwise
    /// cycled between ±μd·N on lightly loaded shoes.
    pub sliding: bool,
    /// `N₀`: the point's normal force at the step boundary the anchor was synced at [N].
    /// Inside the step the cap stays `μ·N₀` whatever the normal force does, so the
    /// tangential force is the projection of an affine trial onto a fixed disc: the
    /// gradient of a convex (Huber-type) function of the point's motion, with an exact,
    /// symmetric tangent. A cap on the current `N` couples the disc to the depth and the
    /// approach rate and is neither (with the lagged cap and the integrator's line search,
    /// `ride_iso_e` at 2.5e-4 s takes 2.71 Newton iterations a step instead of 3.22). The
    /// lag is one step, like the regime's.
    pub normal_n: f64,
}

impl Anchor {
    /// The friction cap `μ·N₀` over the step [N]: `μd` while sliding, `μs` while sticking.
    pub fn cap_n(&self, friction: &FrictionLaw) -> f64 {
        let mu = if self.sliding {
            friction.dynamic_coefficient
        } else {
            friction.static_coefficient
        };
        mu * self.normal_n.max(0.0)
    }
}

/// The tangential spring and damper of a sticking point.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct StickLaw {
    /// Tangential stiffness per sample point [N/m].
    pub stiffness_n_per_m: f64,
    /// Tangential damping per sample point [N·s/m].
    pub damping_ns_per_m: f64,
}

/// `v` without its component along the unit `normal`.
fn tangential(v: &Vec3, normal: &Vec3) -> Vec3 {
    v - normal * v.dot(normal)
}

/// The return mapping: `trial` [N] if it lies within the disc of radius `cap_n`, else its
/// projection onto the disc's edge.
pub fn return_map(trial: Vec3, cap_n: f64) -> Vec3 {
    let size = trial.norm();
    if size > cap_n {
        trial * (cap_n / size)
    } else {
        trial
    }
}

impl StickLaw {
    /// The anchor and regime for the next step of a point now at `foot` (on the surface,
    /// normal `normal`), slipping at `slip_mps`, under the normal force `normal_n` (which
    /// becomes the anchor's `N₀`):
    /// - sticking, it goes on sticking while the spring and damper stay within `μs·N`;
    /// - sliding, it goes on sliding while they exceed `μd·N`, and sticks again below;
    /// - once sliding, the anchor is dragged along the stretch so the spring carries
    ///   `μd·N` (Cundall–Strack), the rest of the stretch given up.
    pub fn drag(
        &self,
        friction: &FrictionLaw,
        normal_n: f64,
        anchor: &Anchor,
        foot: &Vec3,
        normal: &Vec3,
        slip_mps: &Vec3,
    ) -> Anchor {
        let n = normal_n.max(0.0);
        let d = tangential(&(foot - anchor.point_m), normal);
        let trial = (self.stiffness_n_per_m * d + self.damping_ns_per_m * slip_mps).norm();
        let sliding = if anchor.sliding {
            trial > friction.dynamic_coefficient * n
        } else {
            trial > friction.static_coefficient * n
        };
        let spring = self.stiffness_n_per_m * d.norm();
        let limit = friction.dynamic_coefficient * n;
        let point_m = if sliding && spring > limit {
            foot - d * (limit / spring)
        } else {
            anchor.point_m
        };
        Anchor {
            point_m,
            sliding,
            normal_n: n,
        }
    }

    /// The trial force [N] of the spring and damper on a point at `foot` anchored at
    /// `anchor`, slipping at `slip_mps` (tangential): `−k·P(foot − anchor) − c·slip`, to be
    /// capped by [`return_map`].
    pub fn trial_n(&self, anchor: &Vec3, foot: &Vec3, normal: &Vec3, slip_mps: &Vec3) -> Vec3 {
        -self.stiffness_n_per_m * tangential(&(foot - anchor), normal)
            - self.damping_ns_per_m * slip_mps
    }

    /// Elastic energy of the spring at the stretch from `anchor` to `foot` [J].
    pub fn energy_j(&self, anchor: &Vec3, foot: &Vec3, normal: &Vec3) -> f64 {
        0.5 * self.stiffness_n_per_m * tangential(&(foot - anchor), normal).norm_squared()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FRICTION: FrictionLaw = FrictionLaw {
        static_coefficient: 0.8,
        dynamic_coefficient: 0.7,
        stiction_velocity_mps: 0.2,
        transition_velocity_mps: 0.4,
    };
    const LAW: StickLaw = StickLaw {
        stiffness_n_per_m: 5.0e5,
        damping_ns_per_m: 400.0,
    };

    /// Within the limit the point is a spring-damper to its anchor (to 1e-9 N, the rounding
    /// of a 5e5 N/m spring on coordinates near 1 m) and the anchor stays, sticking, with the
    /// boundary's normal force as its `N₀`; the normal component of a stretch does not count.
    #[test]
    fn sticks_as_a_spring_damper_within_the_limit() {
        let (a, n) = (Vec3::new(1.0, 2.0, 0.0), Vec3::z());
        let foot = a + Vec3::new(4e-4, -3e-4, 0.0);
        let slip = Vec3::new(0.01, 0.0, 0.0);
        let stuck = Anchor {
            point_m: a,
            sliding: false,
            normal_n: 1000.0,
        };
        let trial = LAW.trial_n(&a, &(foot + n * 1e-3), &n, &slip);
        let f = return_map(trial, stuck.cap_n(&FRICTION));
        let expect = -5.0e5 * Vec3::new(4e-4, -3e-4, 0.0) - 400.0 * slip;
        assert!((f - expect).norm() < 1e-9, "{f}");
        assert_eq!(LAW.drag(&FRICTION, 1000.0, &stuck, &foot, &n, &slip), stuck);
    }

    /// Past μs·N at a boundary the point slides: the anchor is dragged until the spring
    /// carries μd·N, and the sliding point carries μd·N₀ (tolerance 1e-9 N), the spring
    /// and damper themselves below it; it sticks again once they fall below μd·N at a
    /// boundary. Inside a step the cap is μ·N₀ whatever the normal force.
    #[test]
    fn slides_at_the_dynamic_limit_and_drags_the_anchor() {
        let (a, n, normal) = (Vec3::zeros(), Vec3::z(), 1000.0);
        let foot = Vec3::new(0.01, 0.0, 0.0); // 5000 N of spring, limit 800 N
        let still = Vec3::zeros();
        let stuck = Anchor {
            point_m: a,
            sliding: false,
            normal_n: normal,
        };
        // A sticking point's trial past μs·N₀ inside the step is held at μs·N₀.
        let f = return_map(LAW.trial_n(&a, &foot, &n, &still), stuck.cap_n(&FRICTION));
        assert!((f - Vec3::new(-800.0, 0.0, 0.0)).norm() < 1e-9, "{f}");
        let dragged = LAW.drag(&FRICTION, normal, &stuck, &foot, &n, &still);
        assert!(dragged.sliding && dragged.normal_n == normal);
        let spring = LAW.stiffness_n_per_m * (foot - dragged.point_m).norm();
        assert!((spring - 700.0).abs() < 1e-9, "{spring}");
        assert!(dragged.point_m.x > 0.0 && dragged.point_m.y == 0.0);
        let f = return_map(
            LAW.trial_n(
                &dragged.point_m,
                &(foot + Vec3::new(1e-3, 0.0, 0.0)),
                &n,
                &still,
            ),
            dragged.cap_n(&FRICTION),
        );
        assert!((f - Vec3::new(-700.0, 0.0, 0.0)).norm() < 1e-9, "{f}");
        let back = LAW.drag(
            &FRICTION,
            normal,
            &dragged,
            &(foot - Vec3::new(1e-4, 0.0, 0.0)),
            &n,
            &still,
        );
        assert!(!back.sliding, "{back:?}");
        // Still sliding but below the cap (the trial force passing through zero inside a
        // step): the spring and damper themselves, continuous.
        let near = dragged.point_m + Vec3::new(1e-4, 0.0, 0.0);
        let f = return_map(
            LAW.trial_n(&dragged.point_m, &near, &n, &still),
            dragged.cap_n(&FRICTION),
        );
        assert!((f - Vec3::new(-50.0, 0.0, 0.0)).norm() < 1e-9, "{f}");
    }

    /// The return mapping is the gradient of the convex Huber function
    /// `φ(t) = |t|²/2` within the cap `c`, `c|t| − c²/2` beyond: its tangent, against
    /// central differences (h = 1e-3 N, tolerance 1e-8; rounding there is 2e-10), is the identity within the disc
    /// and `(c/|t|)(I − t̂t̂ᵀ)` beyond — symmetric, with eigenvalues in [0, 1] — and the
    /// mapping is monotone, `(F(a) − F(b))·(a − b) ≥ 0`, on 400 pairs across the edge.
    #[test]
    fn the_return_mapping_is_a_convex_gradient() {
        let cap = 800.0;
        let tangent = |t: Vec3| {
            let size = t.norm();
            if size <= cap {
                crate::engine::Mat3::identity()
            } else {
                let u = t / size;
                (crate::engine::Mat3::identity() - u * u.transpose()) * (cap / size)
            }
        };
        for t in [
            Vec3::new(300.0, -200.0, 0.0),
            Vec3::new(900.0, 400.0, 0.0),
            Vec3::new(-5000.0, 20.0, 0.0),
        ] {
            let h = 1e-3;
            let mut fd = crate::engine::Mat3::zeros();
            for k in 0..3 {
                let mut e = Vec3::zeros();
                e[k] = h;
                fd.set_column(
                    k,
                    &((return_map(t + e, cap) - return_map(t - e, cap)) / (2.0 * h)),
                );
            }
            let exact = tangent(t);
            assert!((fd - exact).abs().max() < 1e-8, "{t}: {fd} vs {exact}");
            assert!((exact - exact.transpose()).abs().max() == 0.0);
            let eig = exact.symmetric_eigenvalues();
            assert!(
                eig.iter().all(|&l| (-1e-12..=1.0 + 1e-12).contains(&l)),
                "{eig}"
            );
        }
        for i in 0..20 {
            for j in 0..20 {
                let a = Vec3::new(100.0 * i as f64 - 1000.0, 37.0 * j as f64, 0.0);
                let b = Vec3::new(-60.0 * j as f64 + 500.0, 80.0 * i as f64 - 900.0, 0.0);
                let m = (return_map(a, cap) - return_map(b, cap)).dot(&(a - b));
                assert!(m >= -1e-9, "{a} {b}: {m}");
            }
        }
    }
}
