//! A road's spatial PSD summary (what `trackdyn road` prints): the Welch PSD of each track
//! profile, RMS heights, octave-band PSDs and the ISO 8608 class estimate.
//!
//! Method: both track centre lines are sampled over the road's body (no lead-in, lead-out
//! or tapers) at its own spacing; Welch with segments of 1/8 of that length (in whole
//! samples; ≥ 15 averages), 50 % overlap, periodic Hann window, each segment detrended by
//! its least-squares line (a grade or long drift must not leak into the lowest bins). The
//! fit band is the ISO classification range 0.011–2.83 cycles/m clipped to what the data
//! resolve: above 4 bins of the Welch resolution (4/segment), and within a synthesized
//! road's band (else below half the sampling Nyquist). The class is read from Gd(n0) of the
//! fit with w = 2 fixed, on the mean PSD of the two tracks; a fit with w free is reported
//! beside it.

use super::Road;
use super::iso8608::{CLASSIFICATION_BAND_CPM, Class, ClassFit, N0_CPM, fit_class, gd};
use crate::output::plot::{Figure, Marker, SPECTRUM_DECADES, Series};
use crate::signal::{Detrend, SignalError, WelchOptions, detrend, welch};
use serde::Serialize;

/// Welch settings used.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WelchSettings {
    pub segment_m: f64,
    pub overlap: f64,
    pub window: &'static str,
    pub detrend: &'static str,
    pub averages: usize,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrackStats {
    /// RMS height of the body profile about its least-squares line [m].
    pub left: f64,
    pub right: f64,
}

/// One-sided spatial PSDs [m³] of both tracks at `n_cpm` [cycles/m].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Psd {
    pub n_cpm: Vec<f64>,
    pub left: Vec<f64>,
    pub right: Vec<f64>,
}

/// The PSDs averaged over one ISO octave band [centre/√2, centre·√2).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Octave {
    pub centre_cpm: f64,
    pub left_m3: f64,
    pub right_m3: f64,
    /// The synthesized road's target Gd averaged over the same bins.
    pub target_m3: Option<f64>,
}

/// The target law of a synthesized road.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Target {
    pub gd_n0_m3: f64,
    pub waviness: f64,
    pub class: Class,
    pub band_cpm: (f64, f64),
}

/// What `trackdyn road --format json` prints (README, "trackdyn road").
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RoadSummary {
    pub name: String,
    pub kind: &'static str,
    /// Length of the road's definition, lead-in included [m].
    pub length_m: f64,
    /// The stretch analysed [m].
    pub analysed_from_m: f64,
    pub analysed_to_m: f64,
    pub spacing_m: f64,
    pub rms_m: TrackStats,
    /// Gd(n0) [m³] of the w = 2 fit (the class is read from it); `None` for a road without
    /// roughness (flat) or too short to fit.
    pub gd_n0_m3: Option<f64>,
    /// Fitted exponent w and its Gd(n0) (w free).
    pub waviness: Option<f64>,
    pub gd_n0_free_w_m3: Option<f64>,
    pub class: Option<Class>,
    /// The band the fit used [cycles/m].
    pub fit_band_cpm: (f64, f64),
    pub target: Option<Target>,
    pub welch: WelchSettings,
    pub octaves: Vec<Octave>,
    pub psd: Psd,
}

/// Mean of `v` over the bins with `lo ≤ n < hi`.
fn band_mean(n: &[f64], v: &[f64], lo: f64, hi: f64) -> Option<f64> {
    let (s, k) = n
        .iter()
        .zip(v)
        .filter(|(n, _)| **n >= lo && **n < hi)
        .fold((0.0, 0), |(s, k), (_, v)| (s + v, k + 1));
    (k > 0).then(|| s / k as f64)
}

fn rms_detrended(z: &[f64]) -> f64 {
    let mut v = z.to_vec();
    detrend(&mut v, Detrend::Linear);
    (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt()
}

/// The PSD summary of `road`.
pub fn summarize(road: &Road) -> Result<RoadSummary, SignalError> {
    let dx = road.spacing_m();
    let (a, b) = road.body_m();
    let p = road.profile(a, b, dx);
    let n = p.x_m.len();
    // 1/8 of the body, but at least 20 m (half the body if shorter), so the class fit
    // of a short road still has octaves to work with.
    let seg = (n / 8)
        .max((n / 2).min((20.0 / dx) as usize))
        .max(16)
        .min(n);
    let opts = WelchOptions {
        segment_len: seg,
        overlap: seg / 2,
        detrend: Detrend::Linear,
        ..WelchOptions::new(seg)
    };
    let fs = 1.0 / dx;
    let left = welch(&p.z_left_m, fs, &opts)?;
    let right = welch(&p.z_right_m, fs, &opts)?;
    let segment_m = seg as f64 * dx;
    let target = road.iso_target();
    let (mut lo, mut hi) = CLASSIFICATION_BAND_CPM;
    lo = lo.max(4.0 / segment_m);
    match target {
        Some(t) => {
            lo = lo.max(t.band_cpm.0);
            hi = hi.min(t.band_cpm.1);
        }
        None => hi = hi.min(0.25 * fs),
    }
    let nf = &left.freq_hz;
    let mean: Vec<f64> = left
        .density
        .iter()
        .zip(&right.density)
        .map(|(l, r)| 0.5 * (l + r))
        .collect();
    // A class means something for random roughness only (not for a sine).
    let fit: Option<ClassFit> = match road.kind() {
        "iso8608" | "profile" => fit_class(nf, &mean, (lo, hi)),
        _ => None,
    };
    let target_psd: Option<Vec<f64>> =
        target.map(|t| nf.iter().map(|&n| gd(n, t.gd_n0_m3, t.waviness)).collect());
    let mut octaves = Vec::new();
    for m in -7..=4 {
        let c = 2f64.powi(m);
        let (l, h) = (c / 2f64.sqrt(), c * 2f64.sqrt());
        if l < 1.0 / segment_m || h > 0.5 * fs {
            continue;
        }
        if let (Some(lm), Some(rm)) = (
            band_mean(nf, &left.density, l, h),
            band_mean(nf, &right.density, l, h),
        ) {
            octaves.push(Octave {
                centre_cpm: c,
                left_m3: lm,
                right_m3: rm,
                target_m3: target
                    .filter(|t| l >= t.band_cpm.0 && h <= t.band_cpm.1)
                    .and_then(|_| band_mean(nf, target_psd.as_ref()?, l, h)),
            });
        }
    }
    let (e0, e1) = road.extent_m();
    let averages = if n >= seg {
        (n - seg) / (seg - seg / 2) + 1
    } else {
        0
    };
    Ok(RoadSummary {
        name: road.name().to_string(),
        kind: road.kind(),
        length_m: e1 - e0,
        analysed_from_m: a,
        analysed_to_m: p.x_m[n - 1],
        spacing_m: dx,
        rms_m: TrackStats {
            left: rms_detrended(&p.z_left_m),
            right: rms_detrended(&p.z_right_m),
        },
        gd_n0_m3: fit.as_ref().map(|f| f.gd_n0_m3),
        waviness: fit.as_ref().map(|f| f.waviness),
        gd_n0_free_w_m3: fit.as_ref().map(|f| f.gd_n0_free_w_m3),
        class: fit.as_ref().map(|f| f.class),
        fit_band_cpm: (lo, hi),
        target: target.map(|t| Target {
            gd_n0_m3: t.gd_n0_m3,
            waviness: t.waviness,
            class: Class::of_gd_n0(t.gd_n0_m3),
            band_cpm: t.band_cpm,
        }),
        welch: WelchSettings {
            segment_m,
            overlap: 0.5,
            window: "hann",
            detrend: "linear",
            averages,
        },
        octaves,
        psd: Psd {
            n_cpm: left.freq_hz,
            left: left.density,
            right: right.density,
        },
    })
}

/// The log-log PSD figure of a summary: both tracks, and the ISO 8608 class boundary
/// lines Gd(n) = bound·(n/n0)^−2 around the estimated class (else the target's): the
/// boundaries of the class and of its two neighbours. x from the first Welch bin to the
/// synthesized band's top (else Nyquist).
pub fn psd_figure(s: &RoadSummary) -> Figure {
    let n = &s.psd.n_cpm;
    let lo = n.get(1).copied().unwrap_or(0.01);
    let hi = s
        .target
        .as_ref()
        .map_or(n.last().copied().unwrap_or(1.0), |t| t.band_cpm.1);
    let mut series = vec![
        Series {
            label: "left track".into(),
            x: n.clone(),
            y: s.psd.left.clone(),
            points: false,
        },
        Series {
            label: "right track".into(),
            x: n.clone(),
            y: s.psd.right.clone(),
            points: false,
        },
    ];
    if let Some(c) = s.class.or(s.target.as_ref().map(|t| t.class)) {
        let k = c.index();
        // Boundary j lies between class j and j + 1 (A/B is 0).
        for j in k.saturating_sub(2)..(k + 2).min(Class::ALL.len() - 1) {
            let (upper, next) = (Class::ALL[j], Class::ALL[j + 1]);
            let bound = upper.bounds_m3().1;
            let xs: Vec<f64> = (0..=40)
                .map(|i| lo * (hi / lo).powf(i as f64 / 40.0))
                .collect();
            series.push(Series {
                label: format!("ISO 8608 {}/{} boundary", upper.letter(), next.letter()),
                y: xs.iter().map(|&x| gd(x, bound, 2.0)).collect(),
                x: xs,
                points: false,
            });
        }
    }
    let class = s.class.map_or("no class".to_string(), |c| {
        format!(
            "class {} (Gd(n0) = {:.3e} m³)",
            c.letter(),
            s.gd_n0_m3.unwrap_or(f64::NAN)
        )
    });
    Figure {
        title: format!("{}: road PSD, {class}", s.name),
        x_label: "spatial frequency n [cycles/m]".into(),
        y_label: "displacement PSD Gd [m³]".into(),
        log_x: true,
        log_y: true,
        series,
        markers: vec![Marker {
            x: N0_CPM,
            label: "n0".into(),
        }],
        x_range: (lo > 0.0 && hi > lo).then_some((lo, hi)),
        // Within the synthesized band; below it the Welch bins hold leakage only.
        y_decades: Some(SPECTRUM_DECADES),
    }
}
