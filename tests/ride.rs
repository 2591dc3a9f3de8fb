//! Rides (issue 5): the short CI ride of `scenarios/smoke_short.ron` (2 s settle, 0 → 2 m/s
//! over 1 s, 4 s on a short class-D road) run through the library, then its log analysed
//! by the ride report. The long studies (40 s on class E, meshing on a flat road) are in
//! `tests/ride_studies.rs`, behind `--ignored`.

use crate::common;

use crate::svg_text::assert_no_overlap;
use std::path::Path;
use std::sync::atomic::AtomicBool;
use trackdyn::engine::integrator::{StepSection, generalized_alpha};
use trackdyn::output::log_read::Log;
use trackdyn::output::ride_report::{RideReport, ride_report, write_plots};
use trackdyn::scenario::runner::{Status, run};
use trackdyn::scenario::{Rig, Scenario};
use trackdyn::signal;

/// The drive's work from `from` to the log's end and the drift of the energy balance
/// over it: kinetic + elastic + gravity + loads + contact springs + dissipated − work.
fn ledger(log: &Log, from: f64) -> (f64, f64) {
    let term = |name: &str| {
        log.series("/run", &format!("energy.{name}"))
            .unwrap()
            .from(from)
            .values
    };
    let stored = [
        "kinetic_j",
        "elastic_j",
        "gravity_j",
        "load_j",
        "contact_j",
        "dissipated_j",
    ]
    .map(term);
    let work = term("external_work_j");
    let balance = |i: usize| stored.iter().map(|s| s[i]).sum::<f64>() - work[i];
    let last = work.len() - 1;
    (work[last] - work[0], balance(last) - balance(0))
}

#[test]
fn smoke_ride_tracks_its_speed_and_reports() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/smoke_short.ron");
    let scenario = Scenario::load(&path).unwrap();
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("ride");
    let (summary, _) = run(&scenario, &dir, &AtomicBool::new(false)).unwrap();
    assert_eq!(summary.status, Status::Completed, "{}", summary.message);
    let ride = summary
        .ride
        .as_ref()
        .expect("a drive scenario reports its ride");
    assert!(
        ride.accel_z_rms_weighted_wk.is_some(),
        "Wk needs ≥ 250 Hz: 500 Hz here"
    );

    let log = Log::open(&summary.mcap).unwrap();
    // After the ramp (ride time ≥ 1 s, log time ≥ 3 s): the controller holds the speed it
    // measures, sprocket spin × 0.26633 m, within the steady error of its P-dominated law
    // (the integral gain is small: measured −1.9 %, bound 3 %); the hull runs 3 % faster
    // than its chain (measured +0.7 % of target: the lower run creeps on the ground, see
    // engine/contact/stick.rs), bound 3 %.
    let omega = log
        .series("/drive", "sprockets.0.omega_radps")
        .unwrap()
        .from(3.0);
    let hull = log.series("/drive", "speed_mps").unwrap().from(3.0);
    let target = 2.0;
    let measured = signal::mean(&omega.values).unwrap() * 0.26633;
    let hull_mean = signal::mean(&hull.values).unwrap();
    eprintln!("controller {measured:.4} m/s, hull {hull_mean:.4} m/s (target {target} m/s)");
    assert!(
        (measured / target - 1.0).abs() < 0.03,
        "controller speed {measured}"
    );
    assert!(
        (hull_mean / target - 1.0).abs() < 0.03,
        "hull speed {hull_mean}"
    );

    // Energy over the ride: the drive's work equals the change of kinetic, elastic
    // (bushings, torsion bars, tensioner), gravity and contact-spring energy plus what the
    // dampers, friction and the sliding or lifted ground anchors dissipated. Measured on
    // generalized-α at its default 5e-4 s +59.6 J of 42 562 J of drive work (0.14 %;
    // on the explicit step +29.4 J of 42 603 J, and +0.33 % while the stick springs' power
    // was integrated instead of their energy taken back exactly); bound 0.5 %, the
    // issue's acceptance for a ride's ledger.
    let (drive_work, drift) = ledger(&log, 2.0 + 0.5 * summary.dt);
    assert!(drive_work > 3.0e4, "drive work {drive_work} J");
    eprintln!("ledger: {drift:+.1} J of {drive_work:.1} J");
    assert!(
        drift.abs() < 5e-3 * drive_work,
        "energy drift {drift} J of {drive_work} J"
    );

    let r = ride_report(&log, 10.0, 0.9).unwrap();
    assert_eq!(r.scenario, "smoke_short");
    assert!(
        (r.from_s - 3.0).abs() < 0.01,
        "analysis starts after the ramp: {}",
        r.from_s
    );
    // Parseval on a 3 s record in 1.5 s Hann segments: ∫PSD within 5 % of the time-domain
    // RMS (measured +2.3 %; −0.6 % on the explicit step).
    eprintln!(
        "RMS {:.4} m/s², ∫PSD {:.4} m/s²",
        r.accel_z_rms, r.accel_z_rms_psd
    );
    assert!(
        (r.accel_z_rms_psd / r.accel_z_rms - 1.0).abs() < 0.05,
        "RMS {} vs ∫PSD {}",
        r.accel_z_rms,
        r.accel_z_rms_psd
    );
    assert!(r.accel_z_weighted_wk.is_some() && !r.psd_peaks.is_empty());
    let road = r
        .road_psd_time
        .as_ref()
        .expect("the road profile is in the log");
    assert!(road.value.iter().any(|&v| v > 0.0));
    assert!(r.frf.as_ref().is_some_and(|h| !h.freq_hz.is_empty()));
    // The settled state (ride time 0) names the hull's pitch and bounce; the instant on the
    // road (4 s) has its lines too, whose labels follow that instant's contacts (there the
    // bounce's hull share can sit near the classification's 0.3: 1.63 Hz came out "other"
    // once the settle's Newton path changed with the tensioner's analytic blocks).
    for motion in ["pitch", "bounce"] {
        assert!(
            r.modal
                .iter()
                .any(|m| m.label == motion && m.t.abs() < 1e-9),
            "no {motion} in {:?}",
            r.modal
        );
    }
    assert!(
        r.modal.iter().any(|m| (m.t - 4.0).abs() < 1e-9),
        "{:?}",
        r.modal
    );
    modal_lines_follow_the_runs_tracks(&summary, &r);
    // The figures: no two text boxes intersect.
    let plots = Path::new(env!("CARGO_TARGET_TMPDIR")).join("ride/plots");
    for svg in write_plots(&r, &plots).unwrap() {
        assert_no_overlap(&svg);
    }
    ride_report_table_prints_percent(&summary.mcap, &r);
    // The log keeps to its signal rate through the ride (its first seconds were once
    // logged at every step after the settle's long steps).
    let acc = log
        .series("/vehicle/hull", "acceleration.z")
        .unwrap()
        .from(r.from_s);
    assert_eq!(acc.uniform(), acc, "the ride's samples are evenly spaced");
    assert!((acc.rate_hz() - 500.0).abs() < 1e-6, "{} Hz", acc.rate_hz());
}

/// The report's span lines are the tracks `modal` follows (the run summary's
/// `modal_tracks`, computed in memory from the modes' shapes, which the log does not
/// carry): every point of a harmonic-1 or -2 vertical track at an instant is a line with
/// that mode and frequency; and every span's first two harmonics at every instant are
/// either a line or an absence with its reason.
fn modal_lines_follow_the_runs_tracks(
    summary: &trackdyn::scenario::runner::RunSummary,
    r: &RideReport,
) {
    for track in &summary.modal_tracks {
        if track.class != trackdyn::modal::ModeClass::VerticalBending
            || track.harmonic.is_none_or(|h| h > 2)
        {
            continue;
        }
        for (inst, point) in summary.modal.iter().zip(&track.points) {
            let Some(p) = point else { continue };
            let line = r
                .modal
                .iter()
                .find(|l| l.track_id.as_deref() == Some(&track.track_id) && l.t == inst.t)
                .unwrap_or_else(|| panic!("no line of {} at {} s", track.track_id, inst.t));
            assert_eq!((line.mode_index, line.freq_hz), (p.mode_index, p.freq_hz));
        }
    }
    for inst in &summary.modal {
        for span in &inst.spans {
            for h in 1..=2 {
                let label = format!("span {} h{h}", span.index);
                let lines = r.modal.iter().filter(|l| l.label == label && l.t == inst.t);
                let missing: Vec<_> = r
                    .modal_missing
                    .iter()
                    .filter(|m| m.label == label && m.t == inst.t)
                    .collect();
                assert_eq!(
                    lines.count() + missing.len(),
                    1,
                    "{label} at {} s: one line or one absence",
                    inst.t
                );
                assert!(missing.iter().all(|m| m.reason.contains("classified")));
            }
        }
    }
}

/// `ride-report`'s table prints the damping ratio in per cent (the JSON's
/// `damping_ratio` stays a fraction) and the FRF's unit.
fn ride_report_table_prints_percent(log: &Path, r: &RideReport) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_trackdyn"))
        .args(["ride-report", log.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("zeta [%]") && text.contains("|H| there [(m/s²)/m]"),
        "{text}"
    );
    let first = &r.modal[0];
    let row = text
        .lines()
        .find(|l| l.contains(&first.label) && l.contains(&format!("{:.3}", first.freq_hz)))
        .unwrap_or_else(|| panic!("no row of {} in {text}", first.label));
    assert!(
        row.contains(&format!("{:.3}", 100.0 * first.damping_ratio)),
        "{row}: ratio {}",
        first.damping_ratio
    );
}

/// The same ride at twice the default step (generalized-α at 1e-3 s), its first 2 s (the
/// ramp and 1 s at speed): the energy ledger closes as at the default step, within 0.5 % of
/// the drive work (measured −17.1 J of 35 978 J, 0.048 %). Over the whole 4 s it is +0.21 / +0.14 / +0.06 %
/// at 1e-3 / 5e-4 / 2.5e-4 s (before the lagged friction cap): the scheme's own error,
/// falling with the step.
#[test]
fn implicit_ride_closes_its_energy_ledger() {
    let mut scenario = common::implicit_smoke(2.0, Vec::new());
    if let StepSection::Implicit { dt_s, .. } = &mut scenario.step {
        *dt_s = 2.0 * generalized_alpha::default_dt_s();
    }
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("ride_implicit");
    let (summary, _) = run(&scenario, &dir, &AtomicBool::new(false)).unwrap();
    assert_eq!(summary.status, Status::Completed, "{}", summary.message);
    let log = Log::open(&summary.mcap).unwrap();
    let (drive_work, drift) = ledger(&log, 2.0 + 0.5 * summary.dt);
    assert!(drive_work > 2.0e4, "drive work {drive_work} J");
    eprintln!("ledger: {drift:+.1} J of {drive_work:.1} J");
    assert!(
        drift.abs() < 5e-3 * drive_work,
        "energy drift {drift} J of {drive_work} J"
    );
}

/// The log of `scenario` run on `threads` threads, under the test's `tag`.
fn log_on(threads: usize, scenario: &Scenario, tag: &str) -> Vec<u8> {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("{tag}_threads_{threads}"));
    let (summary, _) = trackdyn::engine::parallel::with_threads(threads, || {
        run(scenario, &dir, &AtomicBool::new(false)).unwrap()
    })
    .unwrap();
    assert_eq!(summary.status, Status::Completed, "{}", summary.message);
    std::fs::read(&summary.mcap).unwrap()
}

fn assert_same_logs(one: &[u8], two: &[u8]) {
    assert!(one.len() > 10_000, "a log of {} bytes", one.len());
    assert!(
        one == two,
        "the logs differ ({} and {} bytes)",
        one.len(),
        two.len()
    );
}

/// One thread and two give the same log, byte for byte: the step's halves (the ground
/// beside the rest, `engine::parallel`) are fixed by the model and summed in a fixed
/// order, and the modal analysis at the ride's end runs its inverse iterations on the
/// pool's threads. 1 s of the implicit smoke ride and its modes at the end.
#[test]
fn one_and_two_threads_write_the_same_log() {
    let scenario = common::implicit_smoke(1.0, vec![1.0]);
    let (one, two) = (log_on(1, &scenario, "ride"), log_on(2, &scenario, "ride"));
    assert_same_logs(&one, &two);
}

/// The same for the full tank, whose step is split by track (`engine::partition`: the
/// forces, the Jacobian blocks, the factorization and the solves of each track beside
/// the other's): 0.3 s of settle and 0.2 s of the implicit smoke ride, both tracks.
#[test]
fn the_full_tank_writes_the_same_log_on_one_and_two_threads() {
    let mut scenario = common::implicit_smoke(0.2, Vec::new());
    let Rig::Vehicle(rig) = &mut scenario.rig else {
        panic!("the smoke ride is a vehicle's")
    };
    rig.half_vehicle = false;
    scenario.settle.duration_s = 0.3;
    let one = log_on(1, &scenario, "full_tank");
    let two = log_on(2, &scenario, "full_tank");
    assert_same_logs(&one, &two);
}

/// Newton's slip limit (`newton.slip_limit`, off by default) on the implicit smoke ride:
/// the ride completes, the limit shortens some corrections, and the hull keeps the speed
/// the controller holds it to without it (1 %).
#[test]
fn the_slip_limit_shortens_corrections_on_a_ride() {
    let ride = |limit: bool| {
        let mut scenario = common::implicit_smoke(1.0, Vec::new());
        let StepSection::Implicit { newton, .. } = &mut scenario.step else {
            panic!("an implicit ride")
        };
        newton.slip_limit = limit;
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("slip_limit_{limit}"));
        let (summary, _) = run(&scenario, &dir, &AtomicBool::new(false)).unwrap();
        assert_eq!(summary.status, Status::Completed, "{}", summary.message);
        let log = Log::open(&summary.mcap).unwrap();
        let speed = log
            .series("/drive", "speed_mps")
            .unwrap()
            .from(summary.t_end - 0.5);
        (
            summary.integrator.unwrap(),
            signal::mean(&speed.values).unwrap(),
        )
    };
    let ((on, speed_on), (off, speed_off)) = (ride(true), ride(false));
    assert_eq!(off.slip_limited, 0);
    assert!(on.slip_limited > 0, "{on:?}");
    assert!(
        (speed_on / speed_off - 1.0).abs() < 0.01,
        "{speed_on} against {speed_off} m/s"
    );
}
