//! Pinned–pinned Euler–Bernoulli beam under axial tension (section 2.5.1 of the study).
//!
//! A beam of length `L`, bending rigidity `EJ`, linear density `μ` and tension `T` obeys
//! `μ·ẅ + EJ·w'''' − T·w'' = 0`. With both ends pinned (`w = w'' = 0`) the modes are
//! `w_i = sin(β_i·x)`, `β_i = iπ/L`, and
//!
//! ```text
//! ω_i² = β_i⁴·EJ/μ + β_i²·T/μ.
//! ```
//!
//! With `T = 0` this is the study's `f_i = π·i²/(2L²)·sqrt(EJ/μ)`; with `EJ = 0` it is the
//! taut string of [`super::string`].
//!
//! A chain of rigid links of pitch `l` joined by rotational springs `k_t` bends like a
//! beam at wavelengths much longer than `l`: the joint moment `M = k_t·Δφ` with the
//! curvature `κ = Δφ/l` gives `M = (k_t·l)·κ`, so `EJ = k_t·l`
//! ([`chain_bending_stiffness_n_m2`]).

use std::f64::consts::PI;

/// The first `harmonics` natural frequencies (Hz, ascending) of a pinned–pinned beam under
/// axial tension: `ω_i² = (iπ/L)⁴·EJ/μ + (iπ/L)²·T/μ`.
///
/// `ej_n_m2` is the bending rigidity, `density_kg_per_m` the mass per length and
/// `tension_n` the axial tension (zero for the bare beam).
pub fn beam_hz(
    length_m: f64,
    ej_n_m2: f64,
    density_kg_per_m: f64,
    tension_n: f64,
    harmonics: usize,
) -> Vec<f64> {
    (1..=harmonics)
        .map(|i| {
            let beta_per_m = i as f64 * PI / length_m;
            let beta2 = beta_per_m * beta_per_m;
            let omega2 = (beta2 * beta2 * ej_n_m2 + beta2 * tension_n) / density_kg_per_m;
            omega2.sqrt() / (2.0 * PI)
        })
        .collect()
}

/// Continuum bending rigidity (N·m²) of a chain of rigid links of pitch `pitch_m` joined by
/// rotational springs `k_rot_nm_per_rad`: `EJ = k_t·l`, the long-wavelength limit.
pub fn chain_bending_stiffness_n_m2(k_rot_nm_per_rad: f64, pitch_m: f64) -> f64 {
    k_rot_nm_per_rad * pitch_m
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analytic::string_hz;

    /// EJ = 0: the beam is the taut string (to 1e-12 relative).
    #[test]
    fn tension_only_beam_is_the_string() {
        let beam = beam_hz(2.69, 0.0, 100.87, 7939.91, 8);
        let string = string_hz(2.69, 7939.91, 100.87, 8);
        for (i, (b, s)) in beam.iter().zip(&string).enumerate() {
            assert!(
                (b / s - 1.0).abs() < 1e-12,
                "harmonic {}: beam {b}, string {s}",
                i + 1
            );
        }
    }

    /// T = 0: f_i = π·i²/(2L²)·sqrt(EJ/μ) (to 1e-12 relative).
    #[test]
    fn bare_beam_grows_with_the_square_of_the_harmonic() {
        let (length_m, ej, mu) = (4.61, 1.856e5, 465.0 / 4.61);
        let f = beam_hz(length_m, ej, mu, 0.0, 6);
        for (i, f_hz) in f.iter().enumerate() {
            let n = (i + 1) as f64;
            let expected = PI * n * n / (2.0 * length_m * length_m) * (ej / mu).sqrt();
            assert!(
                (f_hz / expected - 1.0).abs() < 1e-12,
                "f_{} = {f_hz}, expected {expected}",
                i + 1
            );
        }
    }

    /// Tension and bending add in ω²: ω² = ω²_beam + ω²_string (to 1e-12 relative).
    #[test]
    fn tension_and_bending_add_in_omega_squared() {
        let (length_m, ej, mu, t) = (3.0, 2.0e4, 100.0, 1.0e4);
        let both = beam_hz(length_m, ej, mu, t, 5);
        let beam = beam_hz(length_m, ej, mu, 0.0, 5);
        let string = string_hz(length_m, t, mu, 5);
        for i in 0..5 {
            let expected = (beam[i] * beam[i] + string[i] * string[i]).sqrt();
            assert!(
                (both[i] / expected - 1.0).abs() < 1e-12,
                "harmonic {}",
                i + 1
            );
        }
    }

    #[test]
    fn chain_rigidity_is_spring_times_pitch() {
        let ej = chain_bending_stiffness_n_m2(171_887.338_539_246_96, 0.1524);
        assert!((ej - 26_195.63).abs() < 0.01, "EJ = {ej}");
    }
}
