//! Taut string: the simplest model of one free span of the track chain.
//!
//! A string of length `L`, tension `T` and linear density `μ`, fixed at both ends, obeys
//! `μ·ẅ = T·w''`. Its modes are `w_i = sin(iπx/L)` with
//!
//! ```text
//! ω_i = (iπ/L)·sqrt(T/μ)      f_i = i/(2L)·sqrt(T/μ),   i = 1, 2, …
//! ```
//!
//! The reference study applies it to each upper-run span (section 2.3.1, Tables 2.7
//! and 2.8; docs/src/physics/formulation.md).

/// The first `harmonics` natural frequencies (Hz) of a taut string fixed at both ends:
/// `f_i = i/(2L)·sqrt(T/μ)`, `i = 1..=harmonics`, ascending.
///
/// `length_m` is the span between the fixed ends, `tension_n` the axial tension and
/// `density_kg_per_m` the mass per unit length.
pub fn string_hz(
    length_m: f64,
    tension_n: f64,
    density_kg_per_m: f64,
    harmonics: usize,
) -> Vec<f64> {
    let fundamental_hz = (tension_n / density_kg_per_m).sqrt() / (2.0 * length_m);
    (1..=harmonics).map(|i| i as f64 * fundamental_hz).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// L = 1 m, T = 100 N, μ = 1 kg/m: wave speed 10 m/s, so f_i = 5·i Hz (to 1e-12 Hz).
    #[test]
    fn harmonics_are_integer_multiples_of_the_wave_speed_over_2l() {
        let f = string_hz(1.0, 100.0, 1.0, 4);
        assert_eq!(f.len(), 4);
        for (i, f_hz) in f.iter().enumerate() {
            let expected = 5.0 * (i + 1) as f64;
            assert!(
                (f_hz - expected).abs() < 1e-12,
                "f_{} = {f_hz}, expected {expected}",
                i + 1
            );
        }
    }

    /// Quadrupling the tension doubles every frequency (to 1e-12 relative).
    #[test]
    fn frequency_scales_with_the_square_root_of_tension() {
        let low = string_hz(2.69, 7939.91, 100.87, 5);
        let high = string_hz(2.69, 4.0 * 7939.91, 100.87, 5);
        for (l, h) in low.iter().zip(&high) {
            assert!((h / l - 2.0).abs() < 1e-12, "ratio {} != 2", h / l);
        }
    }

    #[test]
    fn zero_harmonics_is_empty() {
        assert!(string_hz(1.0, 1.0, 1.0, 0).is_empty());
    }
}
