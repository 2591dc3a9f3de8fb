//! `trackdyn::signal` against references: scipy.signal 1.17 numbers in
//! `tests/data/signal_golden.json` (made by `tests/data/make_signal_golden.py`), Parseval,
//! and the ISO 2631-1 Annex A table values.
//!
//! The scipy comparisons use one criterion, stated once: the largest absolute difference
//! over all bins (and segments) divided by the largest absolute reference value,
//! `max|ours − scipy| / max|scipy| ≤ 1e-9`. Relative-to-the-peak keeps tiny bins (where
//! rounding dominates) from failing a correct result, while 1e-9 is still 10⁵ times
//! tighter than any convention slip (a window, scaling or doubling error is ≥ 1e-3).

use serde::Deserialize;
use trackdyn::signal::iso2631::{gain, metrics, weight};
use trackdyn::signal::{
    Detrend, Scaling, Weighting, WelchOptions, Window, detrend, rms, spectrogram, welch,
};

const REL_TOL: f64 = 1e-9;

#[derive(Deserialize)]
struct Golden {
    fs_hz: f64,
    x: Vec<f64>,
    noise: Vec<f64>,
    welch: Vec<WelchCase>,
    spectrogram: SpectrogramCase,
    detrend: DetrendCase,
}

#[derive(Deserialize)]
struct WelchCase {
    name: String,
    input: String,
    segment_len: usize,
    overlap: usize,
    window: String,
    detrend: String,
    scaling: String,
    freq_hz: Vec<f64>,
    density: Vec<f64>,
}

#[derive(Deserialize)]
struct SpectrogramCase {
    segment_len: usize,
    overlap: usize,
    freq_hz: Vec<f64>,
    times_s: Vec<f64>,
    density: Vec<Vec<f64>>,
}

#[derive(Deserialize)]
struct DetrendCase {
    constant: Vec<f64>,
    linear: Vec<f64>,
}

fn golden() -> Golden {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/signal_golden.json");
    serde_json::from_str(&std::fs::read_to_string(path).expect("golden file")).expect("json")
}

/// max|a − b| / max|b|, after checking the lengths agree.
fn rel_err(ours: &[f64], reference: &[f64], what: &str) -> f64 {
    assert_eq!(ours.len(), reference.len(), "{what}: length");
    let scale = reference.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let diff = ours
        .iter()
        .zip(reference)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    diff / scale
}

fn input<'a>(g: &'a Golden, name: &str) -> &'a [f64] {
    match name {
        "x" => &g.x,
        "x_first_100" => &g.x[..100],
        "x_first_1000" => &g.x[..1000],
        "noise" => &g.noise,
        other => panic!("unknown input {other}"),
    }
}

fn options(c: &WelchCase) -> WelchOptions {
    WelchOptions {
        segment_len: c.segment_len,
        overlap: c.overlap,
        window: match c.window.as_str() {
            "hann" => Window::Hann,
            "boxcar" => Window::Boxcar,
            w => panic!("window {w}"),
        },
        detrend: match c.detrend.as_str() {
            "none" => Detrend::None,
            "constant" => Detrend::Constant,
            "linear" => Detrend::Linear,
            d => panic!("detrend {d}"),
        },
        scaling: match c.scaling.as_str() {
            "density" => Scaling::Density,
            "spectrum" => Scaling::Spectrum,
            s => panic!("scaling {s}"),
        },
    }
}

/// Every Welch case of the golden file (windows hann/boxcar, detrend none/constant/
/// linear, density/spectrum, odd and even segments, overlaps 0/50/75/90 %, a record
/// shorter than the segment): frequencies and densities within `REL_TOL` of scipy.
#[test]
fn welch_matches_scipy() {
    let g = golden();
    let mut worst = 0.0f64;
    for c in &g.welch {
        let s = welch(input(&g, &c.input), g.fs_hz, &options(c)).unwrap();
        let ef = rel_err(&s.freq_hz, &c.freq_hz, &c.name);
        let ep = rel_err(&s.density, &c.density, &c.name);
        eprintln!("welch {:<38} freq {ef:.1e} density {ep:.1e}", c.name);
        assert!(ef <= REL_TOL && ep <= REL_TOL, "{}: {ef:e} {ep:e}", c.name);
        worst = worst.max(ep);
    }
    eprintln!("welch worst density error {worst:.1e}");
}

/// scipy.signal.spectrogram (hann, 128/64, constant, density, mode psd): segment-centre
/// times, frequencies and the whole density matrix within `REL_TOL`.
#[test]
fn spectrogram_matches_scipy() {
    let g = golden();
    let c = &g.spectrogram;
    let opts = WelchOptions {
        overlap: c.overlap,
        ..WelchOptions::new(c.segment_len)
    };
    let s = spectrogram(&g.x, g.fs_hz, &opts).unwrap();
    let et = rel_err(&s.times_s, &c.times_s, "times");
    let ef = rel_err(&s.freq_hz, &c.freq_hz, "freq");
    assert_eq!(s.density.len(), c.density.len(), "segments");
    let ours: Vec<f64> = s.density.concat();
    let ep = rel_err(&ours, &c.density.concat(), "density");
    eprintln!("spectrogram times {et:.1e} freq {ef:.1e} density {ep:.1e}");
    assert!(et <= REL_TOL && ef <= REL_TOL && ep <= REL_TOL);
}

/// scipy.signal.detrend constant and linear on 1000 samples within `REL_TOL`.
#[test]
fn detrend_matches_scipy() {
    let g = golden();
    for (kind, reference) in [
        (Detrend::Constant, &g.detrend.constant),
        (Detrend::Linear, &g.detrend.linear),
    ] {
        let mut x = g.x[..1000].to_vec();
        detrend(&mut x, kind);
        let e = rel_err(&x, reference, "detrend");
        eprintln!("detrend {kind:?} {e:.1e}");
        assert!(e <= REL_TOL, "{kind:?}: {e:e}");
    }
}

/// Parseval: the RMS from ∫PSD (trapezoid over the one-sided Welch density of the seeded
/// white noise, hann 256/128, constant detrend) equals the time-domain RMS within 1 %.
/// Measured gap 0.31 %: the per-segment mean removal costs about 1/256 of the power, the
/// half-weighted DC and Nyquist bins a little more, the rest is estimator scatter.
#[test]
fn parseval_for_the_random_signal() {
    let g = golden();
    let s = welch(&g.noise, g.fs_hz, &WelchOptions::new(256)).unwrap();
    let time_rms = rms(&g.noise).unwrap();
    let rel = (s.rms() / time_rms - 1.0).abs();
    eprintln!(
        "parseval: spectrum rms {} time rms {time_rms} ({rel:.2e})",
        s.rms()
    );
    assert!(rel < 0.01, "{rel}");
}

/// |W(f)| against the ISO 2631-1:1997 table values (×1000),
/// within 1 % (the table is rounded to 3 digits, i.e. ≤ 0.4 % at 132).
#[test]
fn weighting_gains_match_the_standard_table() {
    let table: [(Weighting, &[(f64, f64)]); 3] = [
        (
            Weighting::Wk,
            &[
                (0.5, 418.0),
                (1.0, 482.0),
                (2.0, 531.0),
                (4.0, 967.0),
                (8.0, 1036.0),
                (16.0, 769.0),
                (31.5, 405.0),
                (80.0, 132.0),
            ],
        ),
        (
            Weighting::Wd,
            &[
                (0.5, 853.0),
                (1.0, 1011.0),
                (2.0, 890.0),
                (4.0, 512.0),
                (8.0, 253.0),
            ],
        ),
        (
            Weighting::Wf,
            &[(0.1, 695.0), (0.16, 1006.0), (0.25, 854.0), (0.5, 224.0)],
        ),
    ];
    let mut worst = 0.0f64;
    for (w, rows) in table {
        for &(f, expected) in rows {
            let got = 1000.0 * gain(w, f);
            let rel = (got / expected - 1.0).abs();
            eprintln!("{w:?} {f:>5} Hz: {got:8.2} vs {expected} ({rel:.1e})");
            assert!(rel < 0.01, "{w:?} at {f} Hz: {got} vs {expected}");
            worst = worst.max(rel);
        }
    }
    eprintln!("table worst {worst:.1e}");
}

/// The time-domain filter against the analog gain: a unit sine at fs = 1000 Hz, after a
/// settling time of ≥ 15 time constants of the slowest pole pair, over a whole number of
/// periods, has output RMS / input RMS = gain(f) within 0.5 %.
#[test]
fn weighting_filter_reproduces_the_analog_gain_on_sines() {
    let fs = 1000.0;
    // (weighting, frequency, settle s, measure s): Wf's poles near 0.1 Hz need ~40 s.
    let cases = [
        (Weighting::Wk, 1.0, 10.0, 10.0),
        (Weighting::Wk, 5.0, 10.0, 10.0),
        (Weighting::Wk, 16.0, 10.0, 10.0),
        (Weighting::Wd, 1.0, 10.0, 10.0),
        (Weighting::Wd, 5.0, 10.0, 10.0),
        (Weighting::Wf, 0.25, 40.0, 40.0),
    ];
    for (w, f, settle_s, measure_s) in cases {
        let n = ((settle_s + measure_s) * fs) as usize;
        let x: Vec<f64> = (0..n)
            .map(|i| (2.0 * std::f64::consts::PI * f * i as f64 / fs).sin())
            .collect();
        let y = weight(&x, fs, w).unwrap();
        let start = (settle_s * fs) as usize;
        let ratio = rms(&y[start..]).unwrap() / rms(&x[start..]).unwrap();
        let rel = (ratio / gain(w, f) - 1.0).abs();
        eprintln!(
            "{w:?} sine {f} Hz: ratio {ratio:.6} gain {:.6} ({rel:.1e})",
            gain(w, f)
        );
        assert!(rel < 0.005, "{w:?} {f} Hz: {ratio} vs {}", gain(w, f));
        // Metrics of the steady weighted sine: crest factor √2 within 0.5 %; and where the
        // 1 s MTVV window holds whole periods (f = 1, 5, 16 Hz), MTVV = rms within 0.5 %.
        let m = metrics(&y[start..], fs).unwrap();
        assert!((m.crest_factor / 2f64.sqrt() - 1.0).abs() < 0.005);
        if f >= 1.0 {
            assert!((m.mtvv / m.rms - 1.0).abs() < 0.005, "{}", m.mtvv / m.rms);
        }
    }
}
