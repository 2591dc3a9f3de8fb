//! Coherence of the two track profiles of an isotropic road surface (Kamash & Robson 1978):
//! with the track distance B and ν = w/2,
//! γ(n) = 2^{1−ν}/Γ(ν) · (2πnB)^ν K_ν(2πnB); for w = 2, (2πnB)·K₁(2πnB).
//!
//! K_ν is evaluated from its integral K_ν(x) = ∫₀^∞ exp(−x cosh t) cosh(νt) dt by the
//! trapezoidal rule, which converges exponentially for this analytic, doubly decaying
//! integrand (error ~ exp(−π²/h) at step h): one code path for every waviness, tested
//! against tabulated K₁ and the closed form K_{1/2}(x) = √(π/2x) e^{−x}.

use std::f64::consts::PI;

/// Modified Bessel function of the second kind K_ν(x), x > 0 (relative error ~1e-14).
pub fn bessel_k(nu: f64, x: f64) -> f64 {
    assert!(x > 0.0, "K_ν(x) needs x > 0, got {x}");
    const H: f64 = 0.05;
    // The integrand at t = 0 is e^{−x}; scale it out so large x does not underflow early.
    let mut sum = 0.5;
    let mut k = 1;
    loop {
        let t = k as f64 * H;
        let term = (-x * (t.cosh() - 1.0)).exp() * (nu * t).cosh();
        sum += term;
        if term < 1e-18 * sum || t > 700.0 {
            break;
        }
        k += 1;
    }
    sum * H * (-x).exp()
}

/// Γ(x) for x > 0 by the Lanczos approximation (g = 7, 9 terms; relative error ~1e-15).
pub fn gamma(x: f64) -> f64 {
    const G: f64 = 7.0;
    const P: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection: Γ(x)Γ(1−x) = π / sin(πx).
        return PI / ((PI * x).sin() * gamma(1.0 - x));
    }
    let x = x - 1.0;
    let mut a = P[0];
    for (i, p) in P.iter().enumerate().skip(1) {
        a += p / (x + i as f64);
    }
    let t = x + G + 0.5;
    (2.0 * PI).sqrt() * t.powf(x + 0.5) * (-t).exp() * a
}

/// Coherence γ(n) (not squared) of two parallel lines a distance `b_m` apart on an isotropic
/// surface whose line PSD falls as n^−w; 1 at n = 0, falling to 0.
pub fn isotropic(n_cpm: f64, b_m: f64, waviness: f64) -> f64 {
    let x = 2.0 * PI * n_cpm.abs() * b_m;
    if x == 0.0 {
        return 1.0;
    }
    let nu = 0.5 * waviness;
    let g = if nu == 1.0 {
        x * bessel_k(1.0, x)
    } else {
        2f64.powf(1.0 - nu) / gamma(nu) * x.powf(nu) * bessel_k(nu, x)
    };
    g.clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// K₁ at tabulated points (7 significant digits, as given in the brief from the
    /// standard tables; the tolerance is one unit of the last digit, since 9.853844 is
    /// K₁(0.1) = 9.8538448 truncated).
    #[test]
    fn k1_matches_tables() {
        for (x, k1, tol) in [
            (0.1, 9.853844, 1e-6),
            (1.0, 0.6019072, 1e-7),
            (2.0, 0.1398659, 1e-7),
            (5.0, 0.004044613, 1e-9),
        ] {
            let k = bessel_k(1.0, x);
            assert!((k - k1).abs() < tol, "K1({x}) = {k}, table {k1}");
        }
    }

    /// K_{1/2}(x) = √(π/2x)·e^{−x} exactly, so the ν = 1/2 (w = 1) coherence is e^{−x}
    /// (1e-12 relative).
    #[test]
    fn half_order_closed_form() {
        for x in [0.01, 0.3, 1.0, 4.0, 20.0] {
            let exact = (PI / (2.0 * x)).sqrt() * (-x).exp();
            assert!((bessel_k(0.5, x) / exact - 1.0).abs() < 1e-12, "x = {x}");
            let n = x / (2.0 * PI * 2.54);
            assert!((isotropic(n, 2.54, 1.0) - (-x).exp()).abs() < 1e-12);
        }
    }

    /// Γ at known values (1e-13 relative).
    #[test]
    fn gamma_known_values() {
        for (x, g) in [
            (0.5, PI.sqrt()),
            (1.0, 1.0),
            (1.5, PI.sqrt() / 2.0),
            (5.0, 24.0),
            (0.25, 3.625_609_908_221_908),
        ] {
            assert!((gamma(x) / g - 1.0).abs() < 1e-13, "Γ({x}) = {}", gamma(x));
        }
    }

    /// γ → 1 as n → 0 for any waviness, and falls monotonically (w = 2 and 3).
    #[test]
    fn coherence_limits() {
        for w in [1.5, 2.0, 3.0] {
            assert!((isotropic(1e-7, 2.54, w) - 1.0).abs() < 1e-4);
            let mut last = 1.0;
            for k in 1..60 {
                let g = isotropic(0.01 * k as f64, 2.54, w);
                assert!(g <= last + 1e-12 && g >= 0.0);
                last = g;
            }
        }
    }
}
