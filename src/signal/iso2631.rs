//! ISO 2631-1:1997 frequency weightings (Annex A) and the evaluation metrics of its
//! clauses 6.1–6.3.
//!
//! Each weighting is a cascade of second-order sections, H = H_h·H_l·H_t·H_s with
//! s = j2πf: band-limiting high- and low-pass (Q = 1/√2), the acceleration–velocity
//! transition, and (Wk, Wf) the upward step, which carries the factor (ω5/ω6)² so the
//! step is unity at low frequency. [`gain`] evaluates the analog |H|; [`weight`] filters
//! a record with the digital equivalent of the same sections.

use super::{SignalError, check_rate, check_samples};
use realfft::num_complex::Complex64;
use std::f64::consts::{FRAC_1_SQRT_2, PI};

/// The weighting curves implemented.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Weighting {
    /// Vertical (z) seat acceleration, health/comfort/perception.
    Wk,
    /// Horizontal (x, y) seat acceleration.
    Wd,
    /// Motion sickness (vertical, 0.1–0.5 Hz).
    Wf,
}

/// The Annex A parameters. `f3 = None` is f3 = ∞ (no numerator term in H_t); `step =
/// None` means no upward step (H_s = 1).
struct Params {
    f1_hz: f64,
    f2_hz: f64,
    f3_hz: Option<f64>,
    f4_hz: f64,
    q4: f64,
    /// (f5, Q5, f6, Q6)
    step: Option<(f64, f64, f64, f64)>,
}

fn params(w: Weighting) -> Params {
    match w {
        Weighting::Wk => Params {
            f1_hz: 0.4,
            f2_hz: 100.0,
            f3_hz: Some(12.5),
            f4_hz: 12.5,
            q4: 0.63,
            step: Some((2.37, 0.91, 3.35, 0.91)),
        },
        Weighting::Wd => Params {
            f1_hz: 0.4,
            f2_hz: 100.0,
            f3_hz: Some(2.0),
            f4_hz: 2.0,
            q4: 0.63,
            step: None,
        },
        Weighting::Wf => Params {
            f1_hz: 0.08,
            f2_hz: 0.63,
            f3_hz: None,
            f4_hz: 0.25,
            q4: 0.86,
            step: Some((0.0625, 0.80, 0.10, 0.80)),
        },
    }
}

/// One analog section (b2 s² + b1 s + b0)/(a2 s² + a1 s + a0) and the frequency its
/// digital version is pre-warped at (the natural frequency of its poles).
struct Section {
    b: [f64; 3],
    a: [f64; 3],
    warp_hz: f64,
}

fn omega(f_hz: f64) -> f64 {
    2.0 * PI * f_hz
}

fn sections(w: Weighting) -> Vec<Section> {
    let p = params(w);
    let (w1, w2, w4) = (omega(p.f1_hz), omega(p.f2_hz), omega(p.f4_hz));
    let q = FRAC_1_SQRT_2;
    let mut s = vec![
        // H_h = s²/(s² + ω1 s/Q1 + ω1²)
        Section {
            b: [1.0, 0.0, 0.0],
            a: [1.0, w1 / q, w1 * w1],
            warp_hz: p.f1_hz,
        },
        // H_l = ω2²/(s² + ω2 s/Q2 + ω2²)
        Section {
            b: [0.0, 0.0, w2 * w2],
            a: [1.0, w2 / q, w2 * w2],
            warp_hz: p.f2_hz,
        },
        // H_t = (1 + s/ω3)/(1 + s/(Q4 ω4) + s²/ω4²)
        Section {
            b: [0.0, p.f3_hz.map_or(0.0, |f3| 1.0 / omega(f3)), 1.0],
            a: [1.0 / (w4 * w4), 1.0 / (p.q4 * w4), 1.0],
            warp_hz: p.f4_hz,
        },
    ];
    if let Some((f5, q5, f6, q6)) = p.step {
        let (w5, w6) = (omega(f5), omega(f6));
        // H_s = (ω5/ω6)²·(1 + s/(Q5 ω5) + s²/ω5²)/(1 + s/(Q6 ω6) + s²/ω6²)
        let g = (w5 / w6).powi(2);
        s.push(Section {
            b: [g / (w5 * w5), g / (q5 * w5), g],
            a: [1.0 / (w6 * w6), 1.0 / (q6 * w6), 1.0],
            warp_hz: f6,
        });
    }
    s
}

/// |H(j2πf)| of weighting `w` at `f_hz` (the analog curve of Annex A).
pub fn gain(w: Weighting, f_hz: f64) -> f64 {
    let s = Complex64::new(0.0, omega(f_hz));
    let poly = |c: &[f64; 3]| s * s * c[0] + s * c[1] + c[2];
    sections(w)
        .iter()
        .map(|sec| poly(&sec.b) / poly(&sec.a))
        .product::<Complex64>()
        .norm()
}

/// The lowest sampling rate [`weight`] accepts for `w`: 2.5·f2, so the band-limiting
/// low-pass corner f2 lies at most at 0.4·fs (0.8 of Nyquist), where the pre-warped
/// bilinear image of its section is still a proper second-order low-pass. Accuracy well
/// below f2 needs a higher rate (see [`weight`]).
pub fn min_rate_hz(w: Weighting) -> f64 {
    2.5 * params(w).f2_hz
}

/// A digital biquad y = (b0 + b1 z⁻¹ + b2 z⁻²)/(1 + a1 z⁻¹ + a2 z⁻²) x.
struct Biquad {
    b: [f64; 3],
    a: [f64; 2],
}

/// Bilinear transform s = K(1 − z⁻¹)/(1 + z⁻¹) with K = ω_c/tan(ω_c/(2 fs)), so the
/// digital response equals the analog one exactly at the pre-warp frequency ω_c.
fn bilinear(sec: &Section, fs_hz: f64) -> Biquad {
    let wc = omega(sec.warp_hz);
    let k = wc / (wc / (2.0 * fs_hz)).tan();
    let map = |c: &[f64; 3]| {
        let (c2, c1, c0) = (c[0] * k * k, c[1] * k, c[2]);
        [c2 + c1 + c0, 2.0 * (c0 - c2), c2 - c1 + c0]
    };
    let (b, a) = (map(&sec.b), map(&sec.a));
    Biquad {
        b: [b[0] / a[0], b[1] / a[0], b[2] / a[0]],
        a: [a[1] / a[0], a[2] / a[0]],
    }
}

/// Filters `x` (acceleration, m/s²) sampled at `fs_hz` with weighting `w`, causally
/// (as the standard's analog filters act) from rest: expect a start-up transient of a few
/// periods of f1 (≈ 5 s for Wk/Wd, ≈ 30 s for Wf) before the output is stationary.
///
/// Each section becomes a biquad by the bilinear transform pre-warped at its pole
/// frequency. Requires fs ≥ [`min_rate_hz`] (2.5·f2: 250 Hz for Wk/Wd, 1.575 Hz for Wf);
/// the gain then matches [`gain`] to ≪ 1 % up to about fs/50 and stays close to about
/// f2 — resample to ≥ 1 kHz for Wk/Wd when the band up to 80 Hz matters.
pub fn weight(x: &[f64], fs_hz: f64, w: Weighting) -> Result<Vec<f64>, SignalError> {
    check_samples(x)?;
    check_rate(fs_hz)?;
    let min_hz = min_rate_hz(w);
    if fs_hz < min_hz {
        return Err(SignalError::RateTooLow {
            weighting: w,
            fs_hz,
            min_hz,
        });
    }
    let mut y = x.to_vec();
    for sec in sections(w) {
        let q = bilinear(&sec, fs_hz);
        // Transposed direct form II: two state values, good rounding behaviour.
        let (mut z1, mut z2) = (0.0, 0.0);
        for v in y.iter_mut() {
            let input = *v;
            let out = q.b[0] * input + z1;
            z1 = q.b[1] * input - q.a[0] * out + z2;
            z2 = q.b[2] * input - q.a[1] * out;
            *v = out;
        }
    }
    Ok(y)
}

/// The evaluation numbers of a weighted record (ISO 2631-1 clause 6).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Metrics {
    /// Weighted RMS a_w, m/s².
    pub rms: f64,
    /// max|a_w| / a_w; the basic method applies while it is ≤ 9. NaN for an all-zero
    /// record.
    pub crest_factor: f64,
    /// Maximum transient vibration value: the largest 1 s running RMS (linear
    /// integration, a rectangular 1 s window slid sample by sample), m/s². A record
    /// shorter than 1 s is one window: MTVV = a_w.
    pub mtvv: f64,
    /// Vibration dose value (∫a_w⁴ dt)^¼, m/s^1.75, the integral by the rectangle rule.
    pub vdv: f64,
}

/// [`Metrics`] of an already weighted record `weighted` (m/s²) sampled at `fs_hz`.
pub fn metrics(weighted: &[f64], fs_hz: f64) -> Result<Metrics, SignalError> {
    check_samples(weighted)?;
    check_rate(fs_hz)?;
    let n = weighted.len();
    // Prefix sums of a² give every window's mean square in O(1).
    let mut prefix = Vec::with_capacity(n + 1);
    prefix.push(0.0);
    let (mut acc, mut fourth, mut peak) = (0.0, 0.0, 0.0f64);
    for &a in weighted {
        acc += a * a;
        fourth += a.powi(4);
        peak = peak.max(a.abs());
        prefix.push(acc);
    }
    let rms = (acc / n as f64).sqrt();
    let win = ((fs_hz).round() as usize).clamp(1, n);
    let mtvv = (0..=n - win)
        .map(|i| (prefix[i + win] - prefix[i]) / win as f64)
        .fold(0.0f64, f64::max)
        .sqrt();
    Ok(Metrics {
        rms,
        crest_factor: if rms > 0.0 { peak / rms } else { f64::NAN },
        mtvv,
        vdv: (fourth / fs_hz).powf(0.25),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn metrics_of_a_constant_record() {
        // |a| = 2 for 3 s at 10 Hz: rms = mtvv = 2, crest 1, VDV = (16·3)^¼, exact to 1e-12.
        let x: Vec<f64> = (0..30)
            .map(|i| if i % 2 == 0 { 2.0 } else { -2.0 })
            .collect();
        let m = metrics(&x, 10.0).unwrap();
        assert!((m.rms - 2.0).abs() < 1e-12);
        assert!((m.mtvv - 2.0).abs() < 1e-12);
        assert!((m.crest_factor - 1.0).abs() < 1e-12);
        assert!((m.vdv - 48f64.powf(0.25)).abs() < 1e-12);
    }

    #[test]
    fn mtvv_sees_a_short_burst() {
        // 10 s of zeros at 100 Hz with one 1 s burst of |a| = 3: MTVV = 3, rms = 3/√10.
        let mut x = vec![0.0; 1000];
        x[400..500].iter_mut().for_each(|v| *v = 3.0);
        let m = metrics(&x, 100.0).unwrap();
        assert!((m.mtvv - 3.0).abs() < 1e-12);
        assert!((m.rms - 3.0 / 10f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn low_rate_is_refused() {
        assert!(matches!(
            weight(&[0.0; 10], 200.0, Weighting::Wk),
            Err(SignalError::RateTooLow { .. })
        ));
        assert!(weight(&[0.0; 10], 2.0, Weighting::Wf).is_ok());
    }

    #[test]
    fn step_factor_makes_wk_flat_between_the_corners() {
        // Without (ω5/ω6)² Wk would be ≈ 2 near 1 Hz; the standard's value is 0.482.
        assert!((gain(Weighting::Wk, 1.0) - 0.482).abs() < 0.005);
    }
}
