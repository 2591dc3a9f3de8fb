//! The ride studies. The long ones, each minutes of wall time, run with
//! `cargo test --release --test suite ride_studies:: -- --ignored`.
//! - meshing_flat (12 s, in the default suite): on a flat road the largest PSD peak of the
//!   CG vertical acceleration above 5 Hz is the tooth meshing, 11·Ω/2π at the mean sprocket
//!   speed (docs/src/reference/study.md), within 2 %: the 6 s analysed in 5 s segments
//!   give 0.2 Hz bins, 2.1 % of 9.6 Hz, so the peak's bin lies within 1.04 % of it;
//! - ride_iso_e (half and full vehicle): 40 s on class E without divergence, the mean
//!   hull speed after the ramp and every 5 s mean within 2 % of 2.5 m/s, and a ride report
//!   with RMS, weighted RMS, PSD peaks, FRF and the modal frequencies at t = 0 and 40 s
//!   (the hull's pitch and bounce settled, its pitch driven).

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use trackdyn::output::log_read::Log;
use trackdyn::output::ride_report::{RideReport, ride_report};
use trackdyn::scenario::Scenario;
use trackdyn::scenario::runner::{Status, run};
use trackdyn::signal;

fn ride(name: &str) -> (PathBuf, RideReport) {
    ride_for(name, None)
}

/// The scenario `name` run (for `duration_s` instead of its own, if given) and its ride
/// report in 10 s segments at 90 % overlap (the study's, shortened to half a short record).
fn ride_for(name: &str, duration_s: Option<f64>) -> (PathBuf, RideReport) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("scenarios/{name}.ron"));
    let mut scenario = Scenario::load(&path).unwrap();
    if let Some(d) = duration_s {
        scenario.duration_s = d;
    }
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("ride_studies");
    let (summary, _) = run(&scenario, &dir, &AtomicBool::new(false)).unwrap();
    assert_eq!(summary.status, Status::Completed, "{}", summary.message);
    let log = Log::open(&summary.mcap).unwrap();
    let report = ride_report(&log, 10.0, 0.9).unwrap();
    (summary.mcap, report)
}

#[test]
fn meshing_flat_peaks_at_the_tooth_frequency() {
    let (_, r) = ride_for("meshing_flat", Some(12.0));
    let meshing = r.meshing_hz.unwrap();
    let peak = r.psd_peaks.iter().find(|p| p.freq_hz > 5.0).unwrap();
    assert!(
        (peak.freq_hz / meshing - 1.0).abs() < 0.02,
        "peak {} Hz, meshing {meshing} Hz",
        peak.freq_hz
    );
}

fn check_ride_iso_e(name: &str) {
    let (mcap, r) = ride(name);
    let log = Log::open(&mcap).unwrap();
    let speed = log.series("/drive", "speed_mps").unwrap().from(r.from_s);
    let mean = signal::mean(&speed.values).unwrap();
    assert!((mean / 2.5 - 1.0).abs() < 0.02, "mean hull speed {mean}");
    for (k, chunk) in speed
        .values
        .chunks_exact(5 * r.sample_rate_hz.round() as usize)
        .enumerate()
    {
        let m = signal::mean(chunk).unwrap();
        assert!((m / 2.5 - 1.0).abs() < 0.02, "5 s mean {k}: {m}");
    }
    assert!(r.accel_z_rms > 0.0 && r.accel_z_weighted_wk.is_some());
    assert!(r.psd_peaks.len() >= 3 && r.frf.as_ref().is_some_and(|h| h.freq_hz.len() > 10));
    // The settled state has both hull motions; the driven one at 40 s its pitch. Whether a
    // mode there is dominated by the hull's bounce depends on the instant's contacts: on
    // the full vehicle, from settles of 3.9, 4.0 and 4.1 s on two builds, one was at
    // 1.47–1.81 Hz on four of the six paths and none on the other two (their hull modes:
    // surge, yaw, pitch, sway, roll; the modes near 1.5 Hz overdamped, not the hull's);
    // the pitch was there on all six.
    for (t, motions) in [(0.0, &["pitch", "bounce"][..]), (40.0, &["pitch"][..])] {
        for motion in motions {
            assert!(
                r.modal
                    .iter()
                    .any(|m| m.label == *motion && (m.t - t).abs() < 1e-9),
                "no {motion} at t = {t} in {:?}",
                r.modal
            );
        }
    }
}

#[test]
#[ignore = "a 40 s ride: minutes of wall time"]
fn ride_iso_e_half_vehicle() {
    check_ride_iso_e("ride_iso_e");
}

#[test]
#[ignore = "a 40 s ride of the full vehicle: minutes of wall time"]
fn ride_iso_e_full_vehicle() {
    check_ride_iso_e("ride_iso_e_full");
}
