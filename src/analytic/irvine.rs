//! The sagging span with axially restrained ends: Irvine & Caughey's linear theory of the
//! suspended cable (Proc. R. Soc. Lond. A 341, 1974; H. M. Irvine, *Cable Structures*,
//! MIT Press 1981, §4.2).
//!
//! A shallow span of length `L`, weight `w` per length and horizontal tension `H` sags as a
//! parabola. In its antisymmetric in-plane modes the cable's length does not change and
//! they are the string's. A symmetric mode lengthens the cable, which the ends resist: the
//! extra tension it raises stiffens the mode. One parameter measures that,
//!
//! ```text
//! λ² = (wL/H)² · L·k / H,      1/k = 1/k_ends + L/(EA)
//! ```
//!
//! with `k` the axial stiffness holding the span's length (the end restraint in series with
//! the cable's own), and the symmetric natural frequencies `ω̄ = ωL/sqrt(H/μ)` solve
//!
//! ```text
//! tan(ω̄/2) = ω̄/2 − (4/λ²)·(ω̄/2)³.
//! ```
//!
//! `λ² → 0` (a free end, a constant-force tensioner) gives the string's `ω̄ = π`; `λ² →
//! ∞` the inextensible cable's `ω̄ = 2.86π`; the two cross over at `λ² = 4π²`.

/// `λ²` of a span: `weight_n_per_m` its weight per length, `tension_n` the horizontal
/// tension, `axial_stiffness_n_per_m` what holds its length (ends and cable in series).
pub fn lambda_squared(
    length_m: f64,
    weight_n_per_m: f64,
    tension_n: f64,
    axial_stiffness_n_per_m: f64,
) -> f64 {
    (weight_n_per_m * length_m / tension_n).powi(2) * length_m * axial_stiffness_n_per_m / tension_n
}

/// The first symmetric in-plane mode's frequency over the string's, `ω̄/π`, at `λ²`.
pub fn first_symmetric_ratio(lambda_squared: f64) -> f64 {
    // g(x) = tan x − x + (4/λ²)·x³ rises monotonically on (π/2, 3π/2), from −∞ to +∞.
    let g = |x: f64| x.tan() - x + 4.0 / lambda_squared * x.powi(3);
    let half_pi = std::f64::consts::FRAC_PI_2;
    let (mut lo, mut hi) = (half_pi * (1.0 + 1e-12), 3.0 * half_pi * (1.0 - 1e-12));
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if g(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (lo + hi) / std::f64::consts::PI
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Irvine's limits and crossover (Cable Structures, Fig. 4.4): ω̄ → π as λ² → 0,
    /// ω̄ = 2π at λ² = 4π², ω̄ → 2.8606π (tan x = x at x = 4.4934) as λ² → ∞.
    #[test]
    fn limits_and_crossover() {
        assert!((first_symmetric_ratio(1e-9) - 1.0).abs() < 1e-6);
        let cross = first_symmetric_ratio(4.0 * std::f64::consts::PI.powi(2));
        assert!((cross - 2.0).abs() < 1e-9, "{cross}");
        let inextensible = first_symmetric_ratio(1e12);
        assert!((inextensible - 2.0 * 4.493_409_457_909 / std::f64::consts::PI).abs() < 1e-6);
    }
}
