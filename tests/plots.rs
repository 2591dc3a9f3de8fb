//! The SVG figures read at a glance: no two text boxes intersect (estimated from the
//! markup by `svg_text.rs`, independently of the layout code), log axes stay within
//! the band where the data has content. The ride-report figures here are drawn from a
//! synthetic report whose modal lines crowd as a ride's do (two instants of the same spans,
//! each harmonic a few tenths of a hertz apart); the figures of real runs are checked in
//! `ride.rs` and `sweep.rs`.

use crate::svg_text::{assert_no_overlap, boxes};
use std::path::{Path, PathBuf};
use trackdyn::output::ride_report::{Curve, ModalLine, RideReport, write_plots};

fn dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("plots")
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// Log-spaced frequencies from 0.1 to 100 Hz.
fn freqs() -> Vec<f64> {
    (0..=300)
        .map(|i| 0.1 * 10f64.powf(i as f64 / 100.0))
        .collect()
}

/// An ISO 8608 class-E road in time at `v` m/s (G_d(n) = 1024e-6·(n/0.1)^-2 m³ up to
/// n = 10 /m), with a numerical tail of 1e-21 above its band as a Welch PSD of a
/// band-limited profile has.
fn road(v: f64) -> Curve {
    let f = freqs();
    let value = f
        .iter()
        .map(|&f| {
            let n = f / v;
            if n <= 10.0 {
                1024e-6 * (n / 0.1).powi(-2) / v
            } else {
                1e-21
            }
        })
        .collect();
    Curve { freq_hz: f, value }
}

fn line(t: f64, label: &str, freq_hz: f64) -> ModalLine {
    ModalLine {
        t,
        label: label.into(),
        freq_hz,
        damping_ratio: 0.02,
        mode_index: 0,
        track_id: None,
        class: "vertical_bending".into(),
    }
}

fn crowded_report() -> RideReport {
    let f = freqs();
    let curve = |g: &dyn Fn(f64) -> f64| Curve {
        freq_hz: f.clone(),
        value: f.iter().map(|&x| g(x)).collect(),
    };
    // Each instant's lines sorted by frequency, the first instant's before the second's,
    // as a ride log lists them.
    let mut modal = Vec::new();
    for (t, shift) in [(0.0, 0.0), (4.0, 0.15)] {
        for (label, f) in [
            ("pitch", 1.21),
            ("bounce", 1.63),
            ("span 3 h1", 9.6),
            ("span 2 h1", 11.9),
            ("span 1 h1", 13.4),
            ("span 3 h2", 19.3),
            ("span 2 h2", 23.9),
            ("span 1 h2", 26.8),
        ] {
            modal.push(line(t, label, f + shift));
        }
    }
    RideReport {
        log: "synthetic.mcap".into(),
        scenario: "synthetic".into(),
        from_s: 3.0,
        to_s: 7.0,
        mean_speed_mps: 2.0,
        sample_rate_hz: 500.0,
        accel_z_rms: 0.3,
        accel_z_rms_psd: 0.3,
        accel_z_weighted_wk: None,
        psd_segment_s: 1.5,
        psd_peaks: Vec::new(),
        meshing_hz: Some(2.39),
        accel_z_psd: curve(&|x| 1e-3 / (1.0 + (x / 2.0).powi(4))),
        road_psd_time: Some(road(2.0)),
        frf: Some(curve(&|x| 4.0 * x / (1.0 + (x / 10.0).powi(2)))),
        modal,
        modal_missing: Vec::new(),
        damaged: None,
    }
}

/// Modal lines of two instants a few tenths of a hertz apart (hull bounce and pitch, two
/// harmonics of three spans each): every label readable.
#[test]
fn frf_labels_of_neighbouring_modes_do_not_overlap() {
    let d = dir("crowded");
    let written = write_plots(&crowded_report(), &d).unwrap();
    assert_eq!(written.len(), 3);
    for path in &written {
        assert_no_overlap(path);
    }
    // Every modal line is labelled.
    let svg = std::fs::read_to_string(d.join("frf.svg")).unwrap();
    let texts: Vec<String> = boxes(&svg).into_iter().map(|b| b.text).collect();
    for label in ["S1 h2", "S2 h2", "bounce", "pitch"] {
        assert!(
            texts.iter().any(|t| t.contains(label)),
            "no `{label}` in {texts:?}"
        );
    }
}

/// The road's PSD in time has content up to n_max·V = 20 Hz and a numerical tail of 1e-21
/// above it: the y axis stops within eight decades of the road's peak, not at the tail.
#[test]
fn the_road_psd_axis_stays_in_the_roads_band() {
    let d = dir("road");
    write_plots(&crowded_report(), &d).unwrap();
    let svg = std::fs::read_to_string(d.join("road_psd_time.svg")).unwrap();
    let peak = road(2.0).value.iter().cloned().fold(0.0, f64::max);
    let ticks: Vec<f64> = boxes(&svg)
        .iter()
        .filter_map(|b| b.text.parse::<f64>().ok())
        .filter(|v| *v > 0.0 && *v < 1e-2)
        .collect();
    let lowest = ticks.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(
        lowest >= peak * 1e-9,
        "a y tick at {lowest:e}, {:.1} decades below the road's peak {peak:e}",
        (peak / lowest).log10()
    );
}
