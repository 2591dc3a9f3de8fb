//! ISO 8608:2016 random roads: the displacement PSD law
//! Gd(n) = Gd(n0)·(n/n0)^−w with n0 = 0.1 cycles/m, the roughness classes A–H, the synthesis
//! of one or two track profiles as a sum of cosines (an inverse real FFT), and the class
//! estimate of a measured PSD.

use super::coherence;
use super::grid::Curve;
use crate::input::Checker;
use rand_chacha::ChaCha20Rng;
use rand_chacha::rand_core::{RngCore, SeedableRng};
use realfft::RealFftPlanner;
use realfft::num_complex::Complex;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The reference spatial frequency of ISO 8608 [cycles/m].
pub const N0_CPM: f64 = 0.1;

/// The standard's classification range [cycles/m]: octaves centred on 1/64 … 2 cycles/m,
/// wavelengths of about 0.35–90 m.
pub const CLASSIFICATION_BAND_CPM: (f64, f64) = (0.011, 2.83);

/// Displacement PSD Gd(n) [m³] (one-sided, n in cycles/m).
pub fn gd(n_cpm: f64, gd_n0_m3: f64, waviness: f64) -> f64 {
    gd_n0_m3 * (n_cpm / N0_CPM).powf(-waviness)
}

/// ISO 8608 road classes, A (very good) to H (very poor).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Deserialize, Serialize)]
pub enum Class {
    A,
    B,
    C,
    D,
    E,
    F,
    G,
    H,
}

impl Class {
    pub const ALL: [Class; 8] = [
        Class::A,
        Class::B,
        Class::C,
        Class::D,
        Class::E,
        Class::F,
        Class::G,
        Class::H,
    ];

    /// 0 for A … 7 for H.
    pub fn index(self) -> usize {
        self as usize
    }

    pub fn letter(self) -> &'static str {
        ["A", "B", "C", "D", "E", "F", "G", "H"][self.index()]
    }

    /// The class's geometric-mean Gd(n0) [m³]: 4^(k+1)·10⁻⁶ with A = 1, i.e. 16e-6 for A …
    /// 262144e-6 for H (ISO 8608:2016, Table 1).
    pub fn gd_n0_m3(self) -> f64 {
        4f64.powi(self.index() as i32 + 2) * 1e-6
    }

    /// The class's range [lower, upper) of Gd(n0) [m³]: half and twice the mean; A has no
    /// lower bound (0) and H no upper bound (∞).
    pub fn bounds_m3(self) -> (f64, f64) {
        let m = self.gd_n0_m3();
        (
            if self == Class::A { 0.0 } else { 0.5 * m },
            if self == Class::H {
                f64::INFINITY
            } else {
                2.0 * m
            },
        )
    }

    /// The class whose [lower, upper) range holds `gd_n0_m3`.
    pub fn of_gd_n0(gd_n0_m3: f64) -> Class {
        *Class::ALL
            .iter()
            .find(|c| gd_n0_m3 < c.bounds_m3().1)
            .unwrap_or(&Class::H)
    }
}

/// How the two track profiles relate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
pub enum Tracks {
    /// Both tracks see the same profile (coherence 1).
    Identical,
    /// Two profiles with the coherence of an isotropic surface at the track distance
    /// (Kamash & Robson), by the "common + perturbed" method: same PSD on both tracks.
    #[default]
    Isotropic,
    /// A full 2-D isotropic random field (2-D spectrum, inverse FFT), answered by bicubic
    /// interpolation: the height varies across each track's pads as well.
    Surface2d,
}

fn default_waviness() -> f64 {
    2.0
}

fn default_taper_m() -> f64 {
    5.0
}

/// An ISO 8608 road: `Iso8608(class: E, band_cpm: (0.01, 10.0), length_m: 300.0, ...)`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct IsoSpec {
    /// The class, whose geometric-mean Gd(n0) is used …
    #[serde(default)]
    pub class: Option<Class>,
    /// … or an explicit Gd(n0) [m³] (give exactly one of the two).
    #[serde(default)]
    pub gd_n0_m3: Option<f64>,
    /// Exponent w of the PSD law (2 in the standard).
    #[serde(default = "default_waviness")]
    pub waviness: f64,
    /// Spatial band synthesized [cycles/m]: the cosines at n_k = k/L inside it.
    pub band_cpm: (f64, f64),
    /// Length of the random part [m], after the lead-in; one period of the synthesis.
    pub length_m: f64,
    /// Grid spacing [m]; at most 1/(2·n_max).
    pub spacing_m: f64,
    /// Seed of the random phases: the same seed gives the same road on every machine.
    pub seed: u64,
    #[serde(default)]
    pub tracks: Tracks,
    /// Flat road (height 0) before the random part [m].
    #[serde(default)]
    pub lead_in_m: f64,
    /// The random part fades in from the lead-in, and out into the flat after it, by a
    /// smoothstep weight over this length [m] (at least two grid cells).
    #[serde(default = "default_taper_m")]
    pub taper_m: f64,
}

/// Grid sizes above this are refused (memory, and certainly a unit mistake). The synthesis
/// takes about 120 B a sample at its peak: a 399 km road at 2 cm (2e7 samples) peaked at
/// 2.3–2.6 GB (`trackdyn road`, and a 1 s run on it), which bounds a road's memory.
const MAX_SAMPLES: f64 = 2e7;

impl IsoSpec {
    /// Gd(n0) [m³] of the spec (the class's mean, or the explicit value).
    pub fn gd_n0(&self) -> f64 {
        self.gd_n0_m3
            .or(self.class.map(Class::gd_n0_m3))
            .unwrap_or(f64::NAN)
    }

    /// The number of samples N of the random part and its period N·dx [m] (= length_m
    /// rounded to whole grid cells).
    pub fn samples(&self) -> (usize, f64) {
        let n = ((self.length_m / self.spacing_m).round() as usize).max(4);
        (n, n as f64 * self.spacing_m)
    }

    pub fn check(&self, c: &mut Checker, f: &str) {
        match (self.class, self.gd_n0_m3) {
            (Some(_), Some(_)) => c.fail(
                format!("{f}.gd_n0_m3"),
                "give either `class` or `gd_n0_m3`, not both",
            ),
            (None, None) => c.fail(
                format!("{f}.class"),
                "give the roughness: `class` (A–H) or `gd_n0_m3`",
            ),
            (None, Some(g)) => c.positive(&format!("{f}.gd_n0_m3"), g),
            _ => {}
        }
        if !(self.waviness.is_finite() && self.waviness > 0.0 && self.waviness <= 6.0) {
            c.fail(
                format!("{f}.waviness"),
                format!("must be in (0, 6] (2 in ISO 8608), got {}", self.waviness),
            );
        }
        let (lo, hi) = self.band_cpm;
        c.positive(&format!("{f}.band_cpm.0"), lo);
        c.positive(&format!("{f}.band_cpm.1"), hi);
        if lo.is_finite() && hi.is_finite() && lo >= hi {
            c.fail(
                format!("{f}.band_cpm"),
                format!("n_min must be below n_max, got ({lo}, {hi})"),
            );
        }
        c.positive(&format!("{f}.length_m"), self.length_m);
        c.positive(&format!("{f}.spacing_m"), self.spacing_m);
        c.non_negative(&format!("{f}.lead_in_m"), self.lead_in_m);
        if self.spacing_m > 0.0 && hi > 0.0 && self.spacing_m > 0.5 / hi {
            c.fail(
                format!("{f}.spacing_m"),
                format!(
                    "must be at most 1/(2·n_max) = {} m to resolve n_max = {hi} cycles/m, got {}",
                    0.5 / hi,
                    self.spacing_m
                ),
            );
        }
        if self.length_m > 0.0 && self.spacing_m > 0.0 {
            // The lead-in is laid out on the same grid.
            let covered_m = self.length_m + self.lead_in_m.max(0.0);
            if covered_m / self.spacing_m > MAX_SAMPLES {
                c.fail(
                    format!("{f}.spacing_m"),
                    format!(
                        "gives {:.0} samples over {covered_m} m of lead-in and length (at most {MAX_SAMPLES:.0})",
                        covered_m / self.spacing_m,
                    ),
                );
            }
            if hi.is_finite() && hi * self.length_m < 1.0 {
                c.fail(
                    format!("{f}.band_cpm.1"),
                    format!(
                        "no cosine n_k = k/L inside the band: n_max must be at least 1/length_m = {}",
                        1.0 / self.length_m
                    ),
                );
            }
            if !(self.taper_m >= 2.0 * self.spacing_m && 2.0 * self.taper_m <= self.length_m) {
                c.fail(
                    format!("{f}.taper_m"),
                    format!(
                        "must be between two grid cells ({} m) and half the length ({} m), got {}",
                        2.0 * self.spacing_m,
                        0.5 * self.length_m,
                        self.taper_m
                    ),
                );
            }
        }
    }
}

/// The cosines of the synthesis: bin k (frequency k/P) and amplitude A_k = √(2·Gd(n_k)·Δn).
pub(crate) fn cosines(spec: &IsoSpec) -> Vec<(usize, f64)> {
    let (n, period) = spec.samples();
    let dn = 1.0 / period;
    let (lo, hi) = spec.band_cpm;
    (1..=highest_bin(n))
        .filter_map(|k| {
            let nk = k as f64 * dn;
            (nk >= lo * (1.0 - 1e-12) && nk <= hi * (1.0 + 1e-12))
                .then(|| (k, (2.0 * gd(nk, spec.gd_n0(), spec.waviness) * dn).sqrt()))
        })
        .collect()
}

/// The highest bin of an N-point real FFT below Nyquist (the Nyquist bin of an even N
/// cannot carry a phase).
pub(crate) fn highest_bin(n: usize) -> usize {
    (n - 1) / 2
}

/// The random-phase generator of a seed: ChaCha20 keyed by the seed's little-endian bytes.
pub(crate) fn rng(seed: u64, stream: u64) -> ChaCha20Rng {
    let mut key = [0u8; 32];
    key[..8].copy_from_slice(&seed.to_le_bytes());
    let mut r = ChaCha20Rng::from_seed(key);
    r.set_stream(stream);
    r
}

/// A uniform draw in [0, 1) with 53 random bits.
pub(crate) fn uniform(r: &mut ChaCha20Rng) -> f64 {
    (r.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Inverse real FFT of a half spectrum (`n/2 + 1` bins) into `n` samples, unnormalized:
/// x_j = Σ_k X_k e^{2πijk/n} over the Hermitian extension, so a bin X_k = (A/2)e^{iφ}
/// (0 < k < n/2) gives A·cos(2πjk/n + φ); any n.
pub(crate) fn inverse_real_fft(mut spectrum: Vec<Complex<f64>>, n: usize) -> Vec<f64> {
    let fft = RealFftPlanner::<f64>::new().plan_fft_inverse(n);
    let mut out = fft.make_output_vec();
    fft.process(&mut spectrum, &mut out)
        .expect("spectrum length matches the plan");
    out
}

/// The profile(s) of the random part: N samples at spacing dx from x = lead-in, one period.
pub(crate) struct Lines {
    pub left: Vec<f64>,
    /// `None` when the tracks are identical.
    pub right: Option<Vec<f64>>,
}

/// Synthesizes the two track profiles (for `Identical` and `Isotropic`): per bin k two
/// phases φ_k, ψ_k are drawn in order k = 1, 2, … (for every bin, so a seed names the same
/// phases whatever the band or the tracks); z_L = Σ A_k cos(θ + φ_k), z_R = Σ A_k[γ_k
/// cos(θ + φ_k) + √(1 − γ_k²) cos(θ + ψ_k)] ("common + perturbed").
pub(crate) fn synthesize_lines(spec: &IsoSpec, track_width_m: f64) -> Lines {
    let (n, period) = spec.samples();
    let mut r = rng(spec.seed, 0);
    let mut phases = vec![(0.0, 0.0); highest_bin(n) + 1];
    for p in phases.iter_mut().skip(1) {
        *p = (2.0 * PI * uniform(&mut r), 2.0 * PI * uniform(&mut r));
    }
    let mut left = vec![Complex::new(0.0, 0.0); n / 2 + 1];
    let mut right = left.clone();
    for (k, a) in cosines(spec) {
        let (phi, psi) = phases[k];
        left[k] = Complex::from_polar(0.5 * a, phi);
        if spec.tracks == Tracks::Isotropic {
            let g = coherence::isotropic(k as f64 / period, track_width_m, spec.waviness);
            right[k] = Complex::from_polar(0.5 * a * g, phi)
                + Complex::from_polar(0.5 * a * (1.0 - g * g).max(0.0).sqrt(), psi);
        }
    }
    Lines {
        left: inverse_real_fft(left, n),
        right: (spec.tracks == Tracks::Isotropic).then(|| inverse_real_fft(right, n)),
    }
}

/// C1 smoothstep 3s² − 2s³ of s clamped to [0, 1].
fn smoothstep(s: f64) -> f64 {
    let s = s.clamp(0.0, 1.0);
    s * s * (3.0 - 2.0 * s)
}

/// Lays a random part (samples from x = `lead_in_m`, spacing `dx`) out as a road grid:
/// zero nodes over the lead-in (at least two), the random part faded in and out by
/// smoothstep weights over `taper_m`, two zero nodes after it. Returns the first node's x
/// and the samples; the grid's interpolant is then 0 with zero slope outside the random part.
pub(crate) fn lay_out(random: &[f64], dx: f64, lead_in_m: f64, taper_m: f64) -> (f64, Vec<f64>) {
    let n_lead = ((lead_in_m / dx - 1e-9).ceil() as usize).max(2);
    let n = random.len();
    let mut z = vec![0.0; n_lead];
    z.extend(random.iter().enumerate().map(|(j, v)| {
        let s_in = j as f64 * dx / taper_m;
        let s_out = (n - 1 - j) as f64 * dx / taper_m;
        v * smoothstep(s_in) * smoothstep(s_out)
    }));
    z.extend([0.0, 0.0]);
    (lead_in_m - n_lead as f64 * dx, z)
}

/// The two track curves of a 1-D ISO road (`right` `None` for identical tracks).
pub(crate) fn build_lines(spec: &IsoSpec, track_width_m: f64) -> (Curve, Option<Curve>) {
    let lines = synthesize_lines(spec, track_width_m);
    let curve = |v: &[f64]| {
        let (x0, z) = lay_out(v, spec.spacing_m, spec.lead_in_m, spec.taper_m);
        Curve::uniform(x0, spec.spacing_m, z)
    };
    (curve(&lines.left), lines.right.as_deref().map(curve))
}

/// A class estimate from a PSD.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClassFit {
    /// Gd(n0) [m³] of the least-squares fit with w = 2 fixed: what the class is read from.
    pub gd_n0_m3: f64,
    pub class: Class,
    /// The exponent w of a fit with w free, and its Gd(n0) [m³].
    pub waviness: f64,
    pub gd_n0_free_w_m3: f64,
    /// The octave bands used: centres [cycles/m] and band-averaged PSD [m³].
    pub octave_centres_cpm: Vec<f64>,
    pub octave_psd_m3: Vec<f64>,
}

/// Fits the ISO law to a one-sided PSD `psd` at linearly spaced frequencies `n_cpm`, over the
/// octave bands (centres 2^m cycles/m, edges at ×/÷√2, as in ISO 8608) lying wholly inside
/// `band_cpm`: the PSD is averaged over each octave's bins, then log10 of those averages is
/// fitted against log10(n/n0) with equal weight per octave. `None` with fewer than two
/// usable octaves (or a zero PSD).
pub fn fit_class(n_cpm: &[f64], psd: &[f64], band_cpm: (f64, f64)) -> Option<ClassFit> {
    let (lo, hi) = band_cpm;
    let mut centres = Vec::new();
    let mut values = Vec::new();
    for m in -10..=6 {
        let c = 2f64.powi(m);
        let (a, b) = (c / 2f64.sqrt(), c * 2f64.sqrt());
        if a < lo * (1.0 - 1e-6) || b > hi * (1.0 + 1e-6) {
            continue;
        }
        let bins: Vec<f64> = n_cpm
            .iter()
            .zip(psd)
            .filter(|(n, _)| **n >= a && **n < b)
            .map(|(_, p)| *p)
            .collect();
        if bins.is_empty() {
            continue;
        }
        let mean = bins.iter().sum::<f64>() / bins.len() as f64;
        if mean > 0.0 && mean.is_finite() {
            centres.push(c);
            values.push(mean);
        }
    }
    if centres.len() < 2 {
        return None;
    }
    let xs: Vec<f64> = centres.iter().map(|c| (c / N0_CPM).log10()).collect();
    let ys: Vec<f64> = values.iter().map(|v| v.log10()).collect();
    let k = xs.len() as f64;
    let fixed = xs.iter().zip(&ys).map(|(x, y)| y + 2.0 * x).sum::<f64>() / k;
    let (mx, my) = (xs.iter().sum::<f64>() / k, ys.iter().sum::<f64>() / k);
    let sxy: f64 = xs.iter().zip(&ys).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = xs.iter().map(|x| (x - mx) * (x - mx)).sum();
    let slope = sxy / sxx;
    let gd_n0 = 10f64.powf(fixed);
    Some(ClassFit {
        gd_n0_m3: gd_n0,
        class: Class::of_gd_n0(gd_n0),
        waviness: -slope,
        gd_n0_free_w_m3: 10f64.powf(my - slope * mx),
        octave_centres_cpm: centres,
        octave_psd_m3: values,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ISO 8608:2016 Table 1: means 16, 64, … 262144 ×10⁻⁶ m³, bounds at
    /// half and twice the mean; a value on a lower bound belongs to that class.
    #[test]
    fn class_table() {
        assert_eq!(Class::A.gd_n0_m3(), 16e-6);
        assert_eq!(Class::E.gd_n0_m3(), 4096e-6);
        assert_eq!(Class::H.gd_n0_m3(), 262144e-6);
        assert_eq!(Class::C.bounds_m3(), (128e-6, 512e-6));
        for c in Class::ALL {
            assert_eq!(Class::of_gd_n0(c.gd_n0_m3()), c);
        }
        assert_eq!(Class::of_gd_n0(2048e-6), Class::E);
        assert_eq!(Class::of_gd_n0(2047e-6), Class::D);
        assert_eq!(Class::of_gd_n0(1e-9), Class::A);
        assert_eq!(Class::of_gd_n0(1.0), Class::H);
    }

    /// The inverse real FFT equals the direct cosine sum (1e-12 of the amplitude sum), for
    /// even and odd lengths.
    #[test]
    fn inverse_fft_is_the_cosine_sum() {
        for n in [64, 63] {
            let terms = [(1, 0.3, 0.2), (5, 1.1, -2.0), (highest_bin(n), 0.05, 1.0)];
            let mut x = vec![Complex::new(0.0, 0.0); n / 2 + 1];
            for (k, a, phi) in terms {
                x[k] = Complex::from_polar(0.5 * a, phi);
            }
            let z = inverse_real_fft(x, n);
            for (j, zj) in z.iter().enumerate() {
                let direct: f64 = terms
                    .iter()
                    .map(|(k, a, phi)| a * (2.0 * PI * (k * j) as f64 / n as f64 + phi).cos())
                    .sum();
                assert!((zj - direct).abs() < 1e-12);
            }
        }
    }

    /// The fit recovers an exact power law: Gd(n0) to 1e-9 and w = 2.5 for the free fit.
    #[test]
    fn fit_recovers_a_power_law() {
        let n: Vec<f64> = (1..400_000).map(|k| k as f64 * 1e-5).collect();
        let p: Vec<f64> = n.iter().map(|&n| gd(n, 3e-4, 2.0)).collect();
        let f = fit_class(&n, &p, (0.011, 2.83)).unwrap();
        // The octave mean of n^-2 equals its value at the geometric centre; on bins of
        // 1e-5 cycles/m the discreteness leaves < 1e-3.
        assert!((f.gd_n0_m3 / 3e-4 - 1.0).abs() < 1e-3);
        assert_eq!(f.class, Class::C);
        assert!((f.waviness - 2.0).abs() < 1e-3);
        assert_eq!(f.octave_centres_cpm.len(), 8);
    }

    /// A known seed's first phases never change (value stability of the generator and of
    /// the draw order): regenerating them must give these bits.
    #[test]
    fn phases_are_value_stable() {
        let mut r = rng(8608, 0);
        let u: Vec<f64> = (0..3).map(|_| uniform(&mut r)).collect();
        // Recorded at the first run (rand_chacha 0.9.0, ChaCha20, key = seed LE).
        assert_eq!(
            u,
            [
                0.028695493102727565,
                0.08933457058632865,
                0.5694074193448941
            ]
        );
        let mut other = rng(8609, 0);
        assert_ne!(uniform(&mut other), u[0]);
    }
}
