//! Regularized Coulomb friction of a contact point, as in the Adams contact friction
//! model (MSC Adams/Solver reference, `CONTACT` statement: `mu_static`, `mu_dynamic`,
//! `stiction_transition_velocity`, `friction_transition_velocity`).
//!
//! **Coefficient.** With slip speed `v = |v_slip|`, static and dynamic coefficients
//! `μs`, `μd`, stiction velocity `v_s` and transition velocity `v_t` (`0 < v_s < v_t`):
//!
//! ```text
//! μ(v) = STEP(v; −v_s, −μs, v_s, μs) = μs·(3u − u³)/2,  u = v/v_s   for v < v_s,
//! μ(v) = STEP(v; v_s, μs, v_t, μd)                                    for v ≥ v_s,
//! ```
//!
//! rising from 0 at zero slip to `μs` at `v_s`, then falling to `μd` at `v_t` and staying
//! there. The first branch is Adams' STEP across `±v_s` on the signed slip, which passes
//! zero with the finite slope `1.5·μs/v_s`; both branches meet at `v_s` with zero slope,
//! so `μ` is C1 in `v`.
//!
//! **Force.** `F = −μ(v)·N·v_slip/v`. Below `v_s` this is the polynomial
//! `−N·μs·(3 − u²)/(2v_s)·v_slip`, evaluated as such: no division by the slip speed,
//! exactly zero at zero slip, and smooth (C∞) there, so linearization through a rolling
//! or sticking contact sees a finite tangential damping `1.5·μs·N/v_s`.
//!
//! **No static stiffness.** The regularized law is a steep viscous damper near zero slip,
//! not a spring: it has no sticking state, and a body under a steady tangential load
//! `F < μs·N` creeps at the slip speed where `μ(v)·N = F`, about `(2/3)·F/(μs·N)·v_s` for
//! small loads. This is intended (the Adams model behaves the same); choose `v_s` small
//! enough that the creep is negligible over a run, at the cost of a stiffer damper.

use super::law::{step, step_slope};
use crate::engine::{Mat3, Vec3};
use serde::{Deserialize, Serialize};

/// Parameters of the friction of one contact pair kind (see the module docs for the
/// law). Meant for `μs ≥ μd ≥ 0` and `0 < v_s < v_t`; `v_s = 0` degenerates to
/// discontinuous Coulomb friction (zero force only at exactly zero slip).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct FrictionLaw {
    /// Static coefficient `μs` [-], reached at the stiction velocity.
    pub static_coefficient: f64,
    /// Dynamic coefficient `μd` [-], reached at the transition velocity.
    pub dynamic_coefficient: f64,
    /// Stiction velocity `v_s` [m/s].
    pub stiction_velocity_mps: f64,
    /// Transition velocity `v_t` [m/s].
    pub transition_velocity_mps: f64,
}

impl FrictionLaw {
    /// Friction coefficient at slip speed `slip_speed_mps` (≥ 0; the law is even, so a
    /// negative value reads as its magnitude).
    pub fn coefficient(&self, slip_speed_mps: f64) -> f64 {
        let v = slip_speed_mps.abs();
        if v < self.stiction_velocity_mps {
            v * self.stiction_gain(v)
        } else {
            self.sliding_coefficient(v)
        }
    }

    /// Friction force [N] on body 2 opposing the tangential slip velocity `slip_mps`
    /// (body 2 relative to body 1, in the contact plane), for the normal force `normal_n`
    /// (a negative value counts as zero): `−μ(|v|)·N·v/|v|`, zero at zero slip.
    pub fn force_n(&self, normal_n: f64, slip_mps: &Vec3) -> Vec3 {
        let v = slip_mps.norm();
        let gain = if v < self.stiction_velocity_mps {
            self.stiction_gain(v)
        } else if v > 0.0 {
            self.sliding_coefficient(v) / v
        } else {
            return Vec3::zeros();
        };
        slip_mps * (-normal_n.max(0.0) * gain)
    }

    /// Derivatives of [`force_n`](Self::force_n) at `(normal_n, slip_mps)`:
    /// `(∂F/∂v_slip, ∂F/∂N)` [N·s/m, -]. With `F = −N·g(v)·v_slip`, `g = μ(v)/v`:
    /// `∂F/∂v_slip = −N·(g·I + g'(v)/v·v_slip·v_slipᵀ)`, `∂F/∂N = −g·v_slip` (zero for
    /// `N ≤ 0`, where the force is zero). Zero at exactly zero slip for `v_s = 0`
    /// (Coulomb's jump has no derivative).
    pub fn force_derivatives(&self, normal_n: f64, slip_mps: &Vec3) -> (Mat3, Vec3) {
        let v = slip_mps.norm();
        let v_s = self.stiction_velocity_mps;
        // (g, g'(v)/v) on the branch `force_n` takes.
        let (gain, slope_per_v) = if v < v_s {
            // g = μs·(3 − v²/v_s²)/(2v_s): g'/v = −μs/v_s³, finite at zero slip.
            (
                self.stiction_gain(v),
                -self.static_coefficient / (v_s * v_s * v_s),
            )
        } else if v > 0.0 {
            let mu = self.sliding_coefficient(v);
            (mu / v, (self.sliding_slope(v) / v - mu / (v * v)) / v)
        } else {
            return (Mat3::zeros(), Vec3::zeros());
        };
        let normal = normal_n.max(0.0);
        let d_slip =
            -normal * (Mat3::identity() * gain + slip_mps * slip_mps.transpose() * slope_per_v);
        let d_normal = if normal_n > 0.0 {
            -gain * slip_mps
        } else {
            Vec3::zeros()
        };
        (d_slip, d_normal)
    }

    /// `μ'(v)` on the sliding branch: the slope of `STEP(v; v_s, μs, v_t, μd)`.
    fn sliding_slope(&self, v: f64) -> f64 {
        step_slope(
            v,
            self.stiction_velocity_mps,
            self.static_coefficient,
            self.transition_velocity_mps,
            self.dynamic_coefficient,
        )
    }

    /// `μ(v)/v` on the stiction branch `v < v_s`: `μs·(3 − (v/v_s)²)/(2v_s)`, finite at 0.
    fn stiction_gain(&self, v: f64) -> f64 {
        let v_s = self.stiction_velocity_mps;
        let u = v / v_s;
        self.static_coefficient * (3.0 - u * u) / (2.0 * v_s)
    }

    /// `μ(v)` on the sliding branch `v ≥ v_s`.
    fn sliding_coefficient(&self, v: f64) -> f64 {
        step(
            v,
            self.stiction_velocity_mps,
            self.static_coefficient,
            self.transition_velocity_mps,
            self.dynamic_coefficient,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Steel shoe on a rubber-tyred wheel, roughly: μs 0.6, μd 0.4, 0.1 m/s, 0.3 m/s.
    fn law() -> FrictionLaw {
        FrictionLaw {
            static_coefficient: 0.6,
            dynamic_coefficient: 0.4,
            stiction_velocity_mps: 0.1,
            transition_velocity_mps: 0.3,
        }
    }

    /// μ(v_s) = μs and μ(v ≥ v_t) = μd exactly (the STEP end values); just below v_s the
    /// stiction branch is within 1e-12 of μs (its slope is zero there).
    #[test]
    fn coefficient_hits_the_breakpoint_values() {
        let f = law();
        assert_eq!(f.coefficient(0.0), 0.0);
        assert_eq!(f.coefficient(0.1), 0.6);
        assert!((f.coefficient(0.1 * (1.0 - 1e-9)) - 0.6).abs() < 1e-12);
        for &v in &[0.3, 0.31, 1.0, 30.0] {
            assert_eq!(f.coefficient(v), 0.4);
        }
        assert_eq!(f.coefficient(-0.5), 0.4);
    }

    /// The stiction branch is the Adams `STEP(v, −v_s, −μs, v_s, μs)` (tolerance 1e-15
    /// absolute: the STEP evaluation cancels near v = 0), and between v_s and v_t the
    /// coefficient is `STEP(v, v_s, μs, v_t, μd)` (exact, same expression).
    #[test]
    fn coefficient_is_the_adams_step_pair() {
        let f = law();
        for i in 0..=100 {
            let v = 0.1 * i as f64 / 100.0;
            let adams = step(v, -0.1, -0.6, 0.1, 0.6);
            assert!((f.coefficient(v) - adams).abs() < 1e-15, "v = {v}");
        }
        for i in 0..=100 {
            let v = 0.1 + 0.2 * i as f64 / 100.0;
            assert_eq!(f.coefficient(v), step(v, 0.1, 0.6, 0.3, 0.4));
        }
    }

    /// μ is non-decreasing on [0, v_s] (1001 samples, exact comparison).
    #[test]
    fn coefficient_is_monotone_below_stiction() {
        let f = law();
        let samples: Vec<f64> = (0..=1000)
            .map(|i| f.coefficient(0.1 * i as f64 / 1000.0))
            .collect();
        assert!(samples.windows(2).all(|w| w[1] >= w[0]));
    }

    /// Continuity and C1 at the breakpoints v_s and v_t: one-sided finite differences
    /// (h = 1e-8 m/s) on both sides are zero to O(h) (|slope| < 1e-5, against the branch
    /// slopes of order μs/v_s = 6), and the jump across a 2h interval is below 1e-12.
    /// At zero slip the slope is 1.5·μs/v_s = 9 (tolerance 1e-6 relative).
    #[test]
    fn coefficient_is_continuous_at_the_breakpoints() {
        let f = law();
        let h = 1e-8;
        for &v in &[0.1, 0.3] {
            let left = (f.coefficient(v) - f.coefficient(v - h)) / h;
            let right = (f.coefficient(v + h) - f.coefficient(v)) / h;
            assert!(
                left.abs() < 1e-5 && right.abs() < 1e-5,
                "v = {v}: {left}, {right}"
            );
            assert!((f.coefficient(v + h) - f.coefficient(v - h)).abs() < 1e-12);
        }
        let slope0 = f.coefficient(h) / h;
        assert!((slope0 - 9.0).abs() / 9.0 < 1e-6);
    }

    /// The force opposes the slip with magnitude μ(|v|)·N, on both branches (tolerance
    /// 1e-14 relative); a negative normal force gives no friction.
    #[test]
    fn force_opposes_slip_with_magnitude_mu_n() {
        let f = law();
        let normal = 2500.0;
        for &speed in &[1e-6, 0.05, 0.1, 0.2, 0.3, 2.0] {
            let dir = Vec3::new(0.6, 0.0, -0.8);
            let slip = dir * speed;
            let force = f.force_n(normal, &slip);
            let expected = -dir * (f.coefficient(speed) * normal);
            assert!(
                (force - expected).norm() < 1e-14 * expected.norm(),
                "|v| = {speed}: {force:?} vs {expected:?}"
            );
        }
        let sliding = f.force_n(normal, &Vec3::new(3.0, 4.0, 0.0));
        assert!((sliding - Vec3::new(-600.0, -800.0, 0.0)).norm() < 1e-12);
        assert_eq!(f.force_n(-10.0, &Vec3::new(0.2, 0.0, 0.0)), Vec3::zeros());
    }

    /// Exactly zero at zero slip, also with a zero stiction velocity (pure Coulomb).
    #[test]
    fn force_is_zero_at_zero_slip() {
        assert_eq!(law().force_n(1e4, &Vec3::zeros()), Vec3::zeros());
        let coulomb = FrictionLaw {
            stiction_velocity_mps: 0.0,
            ..law()
        };
        assert_eq!(coulomb.force_n(1e4, &Vec3::zeros()), Vec3::zeros());
    }

    /// The force is smooth through zero slip: its finite-difference Jacobian there is the
    /// viscous `−1.5·μs·N/v_s·I` (h = 1e-7 m/s, tolerance 1e-6 relative), so a sub-stiction
    /// load F creeps at ≈ F·v_s/(1.5·μs·N); and the force is continuous through |v| = v_s
    /// (jump < 1e-9 N for a 1e-12 m/s change at N = 2500 N).
    #[test]
    fn force_is_smooth_through_zero_and_continuous_at_stiction() {
        let f = law();
        let normal = 2500.0;
        let viscous = 1.5 * 0.6 * normal / 0.1;
        let h = 1e-7;
        for axis in [Vec3::x(), Vec3::y()] {
            let d = (f.force_n(normal, &(axis * h)) - f.force_n(normal, &(-axis * h))) / (2.0 * h);
            assert!((d + axis * viscous).norm() < 1e-6 * viscous, "{d:?}");
        }
        let load = 10.0;
        let creep = load * 0.1 / (1.5 * 0.6 * normal);
        let resisting = f.force_n(normal, &Vec3::new(creep, 0.0, 0.0)).norm();
        assert!((resisting - load).abs() / load < 1e-4);
        let dir = Vec3::new(0.0, 0.6, 0.8);
        let jump = (f.force_n(normal, &(dir * (0.1 + 1e-12)))
            - f.force_n(normal, &(dir * (0.1 - 1e-12))))
        .norm();
        assert!(jump < 1e-9, "jump {jump}");
    }

    /// `force_derivatives` against central differences of `force_n` in each slip
    /// component and in N (h = 1e-8 m/s, 1e-3 N; tolerance 1e-6 of the largest entry), on
    /// the stiction branch, the transition and beyond it.
    #[test]
    fn force_derivatives_are_the_force_slopes() {
        let f = law();
        let normal = 2500.0;
        let dir = Vec3::new(0.6, 0.0, -0.8);
        for &speed in &[0.0, 0.03, 0.099, 0.15, 0.25, 2.0] {
            let slip = dir * speed + Vec3::new(0.0, 0.2 * speed, 0.0);
            let (d_slip, d_normal) = f.force_derivatives(normal, &slip);
            let h = 1e-8;
            let mut fd = Mat3::zeros();
            for k in 0..3 {
                let mut e = Vec3::zeros();
                e[k] = h;
                fd.set_column(
                    k,
                    &((f.force_n(normal, &(slip + e)) - f.force_n(normal, &(slip - e)))
                        / (2.0 * h)),
                );
            }
            let scale = fd.abs().max();
            assert!(
                (d_slip - fd).abs().max() < 1e-6 * scale,
                "{speed}: {d_slip} vs {fd}"
            );
            let fd_n = (f.force_n(normal + 1e-3, &slip) - f.force_n(normal - 1e-3, &slip)) / 2e-3;
            assert!((d_normal - fd_n).norm() <= 1e-6 * fd_n.norm().max(1e-12));
        }
    }

    /// Model files: the law reads from RON by field name and refuses unknown fields.
    #[test]
    fn reads_from_ron_and_refuses_unknown_fields() {
        let text = "(static_coefficient: 0.6, dynamic_coefficient: 0.4, \
                    stiction_velocity_mps: 0.1, transition_velocity_mps: 0.3)";
        assert_eq!(ron::from_str::<FrictionLaw>(text).unwrap(), law());
        let typo = "(static_coefficient: 0.6, dynamic_coefficient: 0.4, \
                    stiction_velocity: 0.1, transition_velocity_mps: 0.3)";
        assert!(ron::from_str::<FrictionLaw>(typo).is_err());
    }
}
