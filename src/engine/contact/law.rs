//! The compliant normal force of a contact point, in the style of the Adams `IMPACT`
//! function, and the Adams `STEP` cubic it (and the friction law) is built from.
//!
//! **Force.** For a penetration depth `δ` (> 0 in contact) and penetration rate `δ̇`
//! (> 0 approaching), the force pushing the two bodies apart is
//!
//! ```text
//! F(δ, δ̇) = max(0, k·δ^e + STEP(δ; 0, 0, d_max, 1)·c·δ̇)   for δ > 0,
//! F(δ, δ̇) = 0                                               for δ ≤ 0,
//! ```
//!
//! with stiffness `k` [N/m^e], exponent `e`, damping `c` [N·s/m] and damping ramp
//! `d_max` [m], the depth at which the full damping is reached (MSC Adams/Solver
//! reference, `IMPACT` function: `k`, `e`, `cmax`, `d`). The elastic part is the
//! potential force of `V(δ) = k·δ^(e+1)/(e+1)`; the damping part is dissipative.
//!
//! **Smoothness.** `STEP` starts with zero value and zero slope, so the damping part
//! grows from nothing as the contact closes: the force is continuous when a pair starts
//! touching at any closing speed, unlike the linear spring–dashpot `kδ + cδ̇`, which jumps
//! by `cδ̇` at `δ = 0`. For `e > 1` the elastic part is C1 at `δ = 0` too; for `e = 1` it has
//! the kink of a linear spring (slope `0` outside, `k` inside), which is standard and not
//! regularized here. The clamp at zero, which stops the damper from pulling the bodies
//! together when they separate fast, is a kink where the sum crosses zero.
//!
//! The Hunt–Crossley law (damping proportional to `δ^e·δ̇`) is not used.

use serde::{Deserialize, Serialize};

/// The Adams `STEP` function: `h0` for `x ≤ x0`, `h1` for `x ≥ x1`, and in between the
/// cubic `h0 + (h1 − h0)·s²·(3 − 2s)` with `s = (x − x0)/(x1 − x0)`, which has zero slope
/// at both ends, so the result is C1 in `x`.
///
/// Meant for `x0 < x1`; for `x1 ≤ x0` it degenerates to a jump from `h0` to `h1` just
/// past `x0` (never a division by zero).
pub fn step(x: f64, x0: f64, h0: f64, x1: f64, h1: f64) -> f64 {
    if x <= x0 {
        h0
    } else if x >= x1 {
        h1
    } else {
        let s = (x - x0) / (x1 - x0);
        h0 + (h1 - h0) * s * s * (3.0 - 2.0 * s)
    }
}

/// `d STEP/dx`: `(h1 − h0)·6s(1 − s)/(x1 − x0)` inside the ramp, zero outside.
pub fn step_slope(x: f64, x0: f64, h0: f64, x1: f64, h1: f64) -> f64 {
    if x <= x0 || x >= x1 {
        0.0
    } else {
        let s = (x - x0) / (x1 - x0);
        (h1 - h0) * 6.0 * s * (1.0 - s) / (x1 - x0)
    }
}

/// Parameters of the compliant normal force of one contact pair kind (see the module
/// docs for the formula). Meant for `k ≥ 0`, `e ≥ 1` (`e > 0` at least, or the stiffness
/// is infinite at first touch), `c ≥ 0`, `d_max ≥ 0`; a zero ramp applies the full damping
/// at first touch.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct NormalLaw {
    /// Stiffness `k` [N/m^exponent].
    pub stiffness: f64,
    /// Force exponent `e` [-]: 1 for a linear spring, 1.5 for Hertz point contact.
    pub exponent: f64,
    /// Full damping `c` [N·s/m], reached at the ramp depth.
    pub damping_ns_per_m: f64,
    /// Penetration `d_max` at which the full damping is reached [m].
    pub damping_ramp_m: f64,
}

impl NormalLaw {
    /// Normal force [N] (≥ 0, pushing the bodies apart) for penetration `depth_m`
    /// (> 0 in contact) and penetration rate `depth_rate_mps` (> 0 approaching).
    pub fn force_n(&self, depth_m: f64, depth_rate_mps: f64) -> f64 {
        if depth_m <= 0.0 {
            return 0.0;
        }
        let elastic = self.stiffness * power(depth_m, self.exponent);
        let ramp = step(depth_m, 0.0, 0.0, self.damping_ramp_m, 1.0);
        (elastic + ramp * self.damping_ns_per_m * depth_rate_mps).max(0.0)
    }

    /// [`force_n`](Self::force_n), its elastic part and [`energy_j`](Self::energy_j) at
    /// once, with one root for the Hertzian exponent (the same values as the three calls:
    /// a contact point needs all of them at every evaluation).
    pub fn force_elastic_energy(&self, depth_m: f64, depth_rate_mps: f64) -> (f64, f64, f64) {
        if depth_m <= 0.0 {
            return (0.0, 0.0, 0.0);
        }
        let (elastic, energy) = if self.exponent == 1.5 {
            let root = depth_m.sqrt();
            (
                self.stiffness * (depth_m * root),
                self.stiffness * (depth_m * depth_m * root) / 2.5,
            )
        } else {
            (
                self.stiffness * power(depth_m, self.exponent),
                self.energy_j(depth_m),
            )
        };
        let ramp = step(depth_m, 0.0, 0.0, self.damping_ramp_m, 1.0);
        let force = (elastic + ramp * self.damping_ns_per_m * depth_rate_mps).max(0.0);
        (force, elastic.max(0.0), energy)
    }

    /// Elastic potential energy stored at `depth_m` [J]: `∫₀^δ k·x^e dx = k·δ^(e+1)/(e+1)`,
    /// zero out of contact.
    pub fn energy_j(&self, depth_m: f64) -> f64 {
        if depth_m <= 0.0 {
            return 0.0;
        }
        self.stiffness * power(depth_m, self.exponent + 1.0) / (self.exponent + 1.0)
    }

    /// Contact stiffness `dF/dδ = k·e·δ^(e−1)` of the elastic part at `depth_m` [N/m],
    /// zero out of contact (for the stable time-step estimate). For `e = 1` it is `k` at any
    /// depth > 0; for `e > 1` it grows with depth, so evaluate it at the deepest expected
    /// penetration.
    pub fn stiffness_at(&self, depth_m: f64) -> f64 {
        if depth_m <= 0.0 {
            return 0.0;
        }
        self.stiffness * self.exponent * power(depth_m, self.exponent - 1.0)
    }

    /// `(∂F/∂δ, ∂F/∂δ̇)` of [`force_n`](Self::force_n) at `(depth_m, depth_rate_mps)`
    /// [N/m, N·s/m]: the elastic stiffness plus the damping ramp's slope times the damper's
    /// force, and the ramped damping; zero out of contact and where the clamp holds the
    /// force at zero.
    pub fn force_derivatives(&self, depth_m: f64, depth_rate_mps: f64) -> (f64, f64) {
        if self.force_n(depth_m, depth_rate_mps) <= 0.0 {
            return (0.0, 0.0);
        }
        let d_max = self.damping_ramp_m;
        let ramp = step(depth_m, 0.0, 0.0, d_max, 1.0);
        let ramp_slope = step_slope(depth_m, 0.0, 0.0, d_max, 1.0);
        let c = self.damping_ns_per_m;
        (
            self.stiffness_at(depth_m) + ramp_slope * c * depth_rate_mps,
            ramp * c,
        )
    }
}

/// `x^e` for `x > 0`, by square roots for the Hertzian half-integer exponents (the shipped
/// laws' 1.5, its energy's 2.5 and its stiffness's 0.5): `powf` was 3 % of a ride's time.
fn power(x: f64, e: f64) -> f64 {
    if e == 1.5 {
        x * x.sqrt()
    } else if e == 2.5 {
        x * x * x.sqrt()
    } else if e == 0.5 {
        x.sqrt()
    } else {
        x.powf(e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A shoe pad on a road wheel: linear, 2e8 N/m, 1e4 N·s/m over a 1 mm ramp.
    fn linear() -> NormalLaw {
        NormalLaw {
            stiffness: 2e8,
            exponent: 1.0,
            damping_ns_per_m: 1e4,
            damping_ramp_m: 1e-3,
        }
    }

    /// The linear law with the exponents of the tests: linear, Hertzian, and a general one.
    fn laws_by_exponent() -> impl Iterator<Item = NormalLaw> {
        [1.0, 1.5, 2.2].into_iter().map(|exponent| NormalLaw {
            exponent,
            ..linear()
        })
    }

    fn rel_err(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    /// Source: Adams STEP definition. Tolerance 1e-15 absolute (values of order 1).
    #[test]
    fn step_matches_the_adams_cubic() {
        assert_eq!(step(-1.0, 0.0, 2.0, 1.0, 5.0), 2.0);
        assert_eq!(step(0.0, 0.0, 2.0, 1.0, 5.0), 2.0);
        assert_eq!(step(1.0, 0.0, 2.0, 1.0, 5.0), 5.0);
        assert_eq!(step(7.0, 0.0, 2.0, 1.0, 5.0), 5.0);
        for &(s, shape) in &[(0.25, 0.15625), (0.5, 0.5), (0.75, 0.84375)] {
            let x = 1.0 + 2.0 * s; // x0 = 1, x1 = 3
            assert!((step(x, 1.0, 2.0, 3.0, 5.0) - (2.0 + 3.0 * shape)).abs() < 1e-15);
        }
        // Degenerate interval: a jump at x0, finite everywhere.
        assert_eq!(step(1.0, 1.0, 2.0, 1.0, 5.0), 2.0);
        assert_eq!(step(1.0 + 1e-15, 1.0, 2.0, 1.0, 5.0), 5.0);
    }

    /// STEP is C1: one-sided finite-difference slopes at both ends are zero (to O(h):
    /// 3·h·Δh/Δx² with h = 1e-7, tolerance 1e-6), and the midpoint slope is 1.5·Δh/Δx
    /// (tolerance 1e-6 relative, central difference error O(h²)).
    #[test]
    fn step_is_c1() {
        let f = |x| step(x, 1.0, 2.0, 3.0, 5.0);
        let h = 1e-7;
        for &x in &[1.0, 3.0] {
            assert!(((f(x + h) - f(x)) / h).abs() < 1e-6);
            assert!(((f(x) - f(x - h)) / h).abs() < 1e-6);
        }
        let mid = (f(2.0 + h) - f(2.0 - h)) / (2.0 * h);
        assert!(rel_err(mid, 1.5 * 3.0 / 2.0) < 1e-6);
    }

    /// With zero rate the force is exactly the elastic `k·δ^e` (tolerance 1e-15 relative,
    /// one rounding of `powf`; the Hertzian 1.5 by its square root), and zero out of
    /// contact; so are the energy `k·δ^(e+1)/(e+1)` and the stiffness `k·e·δ^(e−1)`.
    #[test]
    fn zero_rate_force_is_elastic() {
        for law in [
            linear(),
            NormalLaw {
                exponent: 2.2,
                ..linear()
            },
            NormalLaw {
                exponent: 1.5,
                ..linear()
            },
        ] {
            let (k, e) = (law.stiffness, law.exponent);
            for &d in &[1e-6_f64, 1e-4, 5e-4, 2e-3, 1e-2] {
                assert!(rel_err(law.force_n(d, 0.0), k * d.powf(e)) < 1e-15);
                assert!(rel_err(law.energy_j(d), k * d.powf(e + 1.0) / (e + 1.0)) < 1e-15);
                assert!(rel_err(law.stiffness_at(d), k * e * d.powf(e - 1.0)) < 1e-15);
            }
            assert_eq!(law.force_n(0.0, 0.0), 0.0);
            assert_eq!(law.force_n(-1e-3, 0.0), 0.0);
        }
    }

    /// The combined evaluation gives the separate calls' values, bit for bit, for the
    /// Hertzian exponent (its own roots) and others (`powf`), in and out of contact and
    /// where the clamp holds a fast-separating contact at zero.
    #[test]
    fn combined_evaluation_is_the_separate_calls() {
        for law in laws_by_exponent() {
            let exponent = law.exponent;
            for d in [-1e-4, 0.0, 1e-6, 3e-4, 1e-3, 4e-3] {
                for rate in [-50.0, -0.3, 0.0, 0.7] {
                    let expect = (law.force_n(d, rate), law.force_n(d, 0.0), law.energy_j(d));
                    assert_eq!(
                        law.force_elastic_energy(d, rate),
                        expect,
                        "e {exponent}, δ {d}, δ̇ {rate}"
                    );
                }
            }
        }
    }

    /// The damping share is `STEP(δ; 0, 0, d_max, 1)·c·δ̇`: 5/32 at d_max/4, 1/2 at d_max/2,
    /// 1 at and beyond d_max (closed form of the cubic; tolerance 1e-9 relative on the
    /// damping share, which is a difference of forces of order 1e5 N).
    #[test]
    fn damping_ramps_with_the_cubic_step() {
        let law = linear();
        let rate = 0.3;
        let full = law.damping_ns_per_m * rate;
        for &(fraction, share) in &[(0.25, 0.15625), (0.5, 0.5), (1.0, 1.0), (3.0, 1.0)] {
            let d = fraction * law.damping_ramp_m;
            let damping = law.force_n(d, rate) - law.force_n(d, 0.0);
            assert!(
                rel_err(damping, share * full) < 1e-9,
                "δ = {fraction}·d_max: damping {damping}, expected {}",
                share * full
            );
        }
        // Zero ramp: the full damping at first touch.
        let abrupt = NormalLaw {
            damping_ramp_m: 0.0,
            ..law
        };
        let d = 1e-9;
        assert!(rel_err(abrupt.force_n(d, rate) - abrupt.force_n(d, 0.0), full) < 1e-6);
    }

    /// The force is never negative: separating fast it is clamped to zero, not a pull;
    /// out of contact it is zero whatever the rate. Exact.
    #[test]
    fn force_never_pulls() {
        let law = linear();
        // Elastic 2e4 N at 0.1 mm, damping 1e4·0.028·(−100) = −2.8e4 N: clamped.
        assert_eq!(law.force_n(1e-4, -100.0), 0.0);
        assert_eq!(law.force_n(-1e-4, 100.0), 0.0);
        for i in -10..=40 {
            for j in -20..=20 {
                let f = law.force_n(i as f64 * 1e-4, j as f64 * 5.0);
                assert!(f >= 0.0, "negative force {f}");
            }
        }
    }

    /// `energy_j` is the integral of the elastic force actually returned by `force_n`
    /// (zero rate). Quadrature: composite Simpson, 1000 intervals, after the substitution
    /// `x = δ·u²` that makes the integrand `F(δu²)·2δu` smooth at 0 for `e ≥ 1`
    /// (a polynomial for e = 1, 1.5). Tolerance 1e-10 relative.
    #[test]
    fn energy_is_the_integral_of_the_elastic_force() {
        for law in laws_by_exponent() {
            for &depth in &[1e-4, 2e-3, 1.5e-2] {
                let integrand = |u: f64| law.force_n(depth * u * u, 0.0) * 2.0 * depth * u;
                let n = 1000;
                let h = 1.0 / n as f64;
                let inner: f64 = (1..n)
                    .map(|i| integrand(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 })
                    .sum();
                let simpson = h / 3.0 * (integrand(0.0) + inner + integrand(1.0));
                let energy = law.energy_j(depth);
                assert!(
                    rel_err(energy, simpson) < 1e-10,
                    "e = {}, δ = {depth}: {energy} vs {simpson}",
                    law.exponent
                );
            }
            assert_eq!(law.energy_j(-1e-3), 0.0);
        }
    }

    /// Hertz sphere (R = 0.05 m) on a flat, both steel (E = 210 GPa, ν = 0.3):
    /// `F = 4/3·E*·√R·δ^(3/2)` and contact stiffness `dF/dδ = 2·E*·√(Rδ)` with
    /// `1/E* = 2(1 − ν²)/E` (K. L. Johnson, Contact Mechanics, 1985, eqs. 4.22–4.23).
    /// Tolerance 1e-14 relative.
    #[test]
    fn hertz_exponent_matches_the_closed_form() {
        let (e_mod, nu, radius) = (210e9_f64, 0.3_f64, 0.05_f64);
        let e_star = e_mod / (2.0 * (1.0 - nu * nu));
        let law = NormalLaw {
            stiffness: 4.0 / 3.0 * e_star * radius.sqrt(),
            exponent: 1.5,
            damping_ns_per_m: 0.0,
            damping_ramp_m: 1e-4,
        };
        for &d in &[1e-7, 1e-6, 1e-5, 1e-4] {
            let hertz = 4.0 / 3.0 * e_star * radius.sqrt() * d * d.sqrt();
            assert!(rel_err(law.force_n(d, 0.0), hertz) < 1e-14);
            assert!(rel_err(law.stiffness_at(d), 2.0 * e_star * (radius * d).sqrt()) < 1e-14);
        }
    }

    /// `stiffness_at` is the derivative of the zero-rate force: central difference with
    /// h = 1e-4·δ, truncation ~ (e−1)(e−2)/6·(h/δ)² ≲ 1e-9; tolerance 1e-7 relative.
    #[test]
    fn stiffness_is_the_force_derivative() {
        for law in laws_by_exponent() {
            let exponent = law.exponent;
            for &d in &[1e-5, 3e-4, 2e-3] {
                let h = 1e-4 * d;
                let fd = (law.force_n(d + h, 0.0) - law.force_n(d - h, 0.0)) / (2.0 * h);
                assert!(
                    rel_err(law.stiffness_at(d), fd) < 1e-7,
                    "e = {exponent}, δ = {d}: {} vs {fd}",
                    law.stiffness_at(d)
                );
            }
            assert_eq!(law.stiffness_at(0.0), 0.0);
        }
    }

    /// `force_derivatives` against central differences of `force_n` (h = 1e-6·δ and
    /// 1e-6 m/s; tolerance 1e-6 relative), inside and beyond the damping ramp, and zero
    /// where the clamp holds the force at zero.
    #[test]
    fn force_derivatives_are_the_force_slopes() {
        let law = NormalLaw {
            exponent: 1.5,
            ..linear()
        };
        for &(d, rate) in &[(2e-4, 0.3), (7e-4, -0.2), (3e-3, 1.2)] {
            let (k, c) = law.force_derivatives(d, rate);
            let h = 1e-6 * d;
            let fd_k = (law.force_n(d + h, rate) - law.force_n(d - h, rate)) / (2.0 * h);
            let fd_c = (law.force_n(d, rate + 1e-6) - law.force_n(d, rate - 1e-6)) / 2e-6;
            assert!(rel_err(k, fd_k) < 1e-6, "δ = {d}: {k} vs {fd_k}");
            assert!(rel_err(c, fd_c) < 1e-6, "δ = {d}: {c} vs {fd_c}");
        }
        assert_eq!(law.force_derivatives(1e-4, -100.0), (0.0, 0.0));
        assert_eq!(law.force_derivatives(-1e-4, 1.0), (0.0, 0.0));
    }

    /// Model files: the law reads from RON by field name and refuses unknown fields.
    #[test]
    fn reads_from_ron_and_refuses_unknown_fields() {
        let text = "(stiffness: 2e8, exponent: 1.0, damping_ns_per_m: 1e4, damping_ramp_m: 1e-3)";
        assert_eq!(ron::from_str::<NormalLaw>(text).unwrap(), linear());
        let typo = "(stiffness: 2e8, exponent: 1.0, damping: 1e4, damping_ramp_m: 1e-3)";
        assert!(ron::from_str::<NormalLaw>(typo).is_err());
    }
}
