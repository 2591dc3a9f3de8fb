//! MCAP logs of `trackdyn run` (issue acceptance): what the mcap crate reads back equals
//! what was written (channels, schema names, counts per channel, strictly increasing log
//! times); the last `/tf` sample reproduces the engine state to 1e-9 m and 1e-9 rad; an
//! interrupted and a diverged run still leave a finished, readable log and a summary that
//! says how and where it ended.

use foxglove::Decode;
use foxglove::messages::FrameTransforms;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::AtomicBool;
use trackdyn::engine::Quat;
use trackdyn::scenario::Scenario;
use trackdyn::scenario::runner::{Status, run};

fn out_dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("mcap_log")
        .join(name);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Per topic: its schema name and the log times of its messages.
type Topics = BTreeMap<String, (String, Vec<u64>)>;

/// The topics, the summary section and the raw bytes of a log.
fn read_back(path: &Path) -> (Topics, mcap::Summary, Vec<u8>) {
    let bytes = std::fs::read(path).unwrap();
    let summary = mcap::Summary::read(&bytes)
        .unwrap()
        .expect("the log has a summary section");
    let mut topics = Topics::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.expect("every message decodes");
        let schema = m
            .channel
            .schema
            .as_ref()
            .map_or(String::new(), |s| s.name.clone());
        topics
            .entry(m.channel.topic.clone())
            .or_insert((schema, Vec::new()))
            .1
            .push(m.log_time);
    }
    (topics, summary, bytes)
}

#[test]
fn smoke_log_round_trips_and_tf_matches_the_state() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/smoke_settle.ron");
    let mut scenario = Scenario::load(&path).unwrap();
    scenario.settle.duration_s = 0.3;
    scenario.duration_s = 0.2;
    let dir = out_dir("smoke");
    let (summary, last) = run(&scenario, &dir, &AtomicBool::new(false)).unwrap();
    assert_eq!(summary.status, Status::Completed, "{}", summary.message);
    let (topics, mcap_summary, bytes) = read_back(&summary.mcap);

    let expected = [
        ("/tf", "foxglove.FrameTransforms"),
        ("/scene", "foxglove.SceneUpdate"),
        ("/road", "foxglove.SceneUpdate"),
        ("/log", "foxglove.Log"),
        ("/vehicle/hull", "trackdyn.Hull"),
        ("/drive", "trackdyn.Drive"),
        ("/track/spans", "trackdyn.TrackSpans"),
        ("/wheels", "trackdyn.Wheels"),
        ("/run", "trackdyn.Run"),
    ];
    assert_eq!(topics.keys().cloned().collect::<Vec<_>>(), {
        let mut t: Vec<String> = expected.iter().map(|e| e.0.to_string()).collect();
        t.sort();
        t
    });
    let stats = mcap_summary.stats.as_ref().expect("statistics");
    for (topic, schema) in expected {
        let (name, times) = &topics[topic];
        assert_eq!(name, schema, "{topic}");
        let channel = mcap_summary
            .channels
            .values()
            .find(|c| c.topic == topic)
            .unwrap();
        assert_eq!(
            stats.channel_message_counts[&channel.id] as usize,
            times.len(),
            "{topic}: summary count"
        );
        if !matches!(topic, "/scene" | "/road" | "/log") {
            assert!(
                times.windows(2).all(|w| w[1] > w[0]),
                "{topic}: log times must increase strictly"
            );
            // 0.5 s at 100 Hz, plus the closing sample.
            assert!(
                (50..=52).contains(&times.len()),
                "{topic}: {} samples",
                times.len()
            );
        }
    }
    // The last /tf reproduces the engine's last state.
    let last = last.expect("a completed run ends finite");
    let tf = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(Result::unwrap)
        .filter(|m| m.channel.topic == "/tf")
        .last()
        .unwrap();
    assert_eq!(tf.log_time, (last.t_s * 1e9).round() as u64);
    let tf = FrameTransforms::decode(&tf.data[..]).unwrap();
    let p = Scenario::load(&path).unwrap().prepare().unwrap();
    assert_eq!(tf.transforms.len(), p.mechanism.n_bodies());
    let (mut dp, mut dr) = (0.0_f64, 0.0_f64);
    for (t, (body, s)) in tf
        .transforms
        .iter()
        .zip(p.mechanism.bodies.iter().zip(&last.bodies))
    {
        assert_eq!(t.child_frame_id, body.name);
        let tr = t.translation.as_ref().unwrap();
        dp = dp.max((nalgebra::Vector3::new(tr.x, tr.y, tr.z) - s.position_m).norm());
        let r = t.rotation.as_ref().unwrap();
        let q = Quat::from_quaternion(nalgebra::Quaternion::new(r.w, r.x, r.y, r.z));
        dr = dr.max(q.angle_to(&s.orientation));
    }
    assert!(dp < 1e-9 && dr < 1e-9, "pose error {dp:e} m, {dr:e} rad");
    let json: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("smoke_settle.summary.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(json["status"], "completed");
    eprintln!(
        "{} bytes for {:.2} s simulated ({:.0} B/s), writer {:.1} % of the wall time",
        summary.log.file_bytes,
        summary.t_end,
        summary.log.bytes_per_simulated_s,
        100.0 * summary.log.writer_wall_s / summary.wall_s
    );
}

/// SIGINT to a running `trackdyn run`: the log is finished (summary and footer), the
/// summary JSON says `interrupted`, and the exit code is 1.
#[test]
fn sigint_leaves_a_finished_log() {
    let dir = out_dir("interrupt");
    let mcap = dir.join("interrupt_long.mcap");
    let _ = std::fs::remove_file(&mcap);
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/interrupt_long.ron");
    let mut child = Command::new(env!("CARGO_BIN_EXE_trackdyn"))
        .args([
            "run",
            scenario.to_str().unwrap(),
            "--quiet",
            "--out",
            dir.to_str().unwrap(),
        ])
        .spawn()
        .unwrap();
    // Wait until the run is under way (its first chunk is on disk under the log's partial
    // name), then interrupt.
    let partial = trackdyn::output::atomic::partial_path(&mcap);
    let t0 = std::time::Instant::now();
    while std::fs::metadata(&partial).map(|m| m.len()).unwrap_or(0) < 2 << 20 {
        assert!(t0.elapsed().as_secs() < 120, "the run never got going");
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let exit = child.wait().unwrap();
    assert_eq!(exit.code(), Some(1));
    let (topics, _, _) = read_back(&mcap);
    assert!(
        topics["/tf"].1.len() > 10,
        "samples before the interrupt are kept"
    );
    let json: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("interrupt_long.summary.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(json["status"], "interrupted");
    assert!(
        json["message"]
            .as_str()
            .unwrap()
            .contains("interrupted at t ="),
        "{}",
        json["message"]
    );
}

/// A run that diverges ends `diverged`, naming the time and a body, with its log finished.
#[test]
fn divergence_is_reported_and_the_log_finished() {
    let scenario =
        Scenario::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/diverge.ron"))
            .unwrap();
    let dir = out_dir("diverge");
    let (summary, last) = run(&scenario, &dir, &AtomicBool::new(false)).unwrap();
    assert_eq!(summary.status, Status::Diverged, "{}", summary.message);
    assert!(
        summary.message.contains("diverged at t =") && summary.message.contains("body `"),
        "{}",
        summary.message
    );
    assert!(last.is_none(), "no finite last state");
    let (topics, _, bytes) = read_back(&summary.mcap);
    assert!(!topics["/tf"].1.is_empty());
    // The stop reason is the last /log message.
    let log = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(Result::unwrap)
        .filter(|m| m.channel.topic == "/log")
        .last()
        .unwrap();
    let log = foxglove::messages::Log::decode(&log.data[..]).unwrap();
    assert!(log.message.contains("diverged"), "{}", log.message);
}

/// One sign per name: the settle report's hull pitch is the logged `/vehicle/hull.pitch_rad`
/// at the settle's end (both ISO 8855, nose down positive; they had opposite signs), and
/// the parked tank's logged sprocket spin about its axle is the hull-relative one (≈ 0).
#[test]
fn settle_report_and_log_name_the_same_pitch() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/smoke_settle.ron");
    let mut scenario = Scenario::load(&path).unwrap();
    scenario.duration_s = 0.05;
    let dir = out_dir("pitch");
    let (summary, _) = run(&scenario, &dir, &AtomicBool::new(false)).unwrap();
    let settle = summary.settle.as_ref().unwrap();
    let pitch = settle.hull.pitch_rad;
    // The settled tank sits nose down by ≈ 0.24° (measured +4.19e-3 rad; the report said
    // −4.19e-3 before).
    assert!(pitch > 1e-3, "pitch {pitch}");
    let log = trackdyn::output::log_read::Log::open(&summary.mcap).unwrap();
    let hull = log.series("/vehicle/hull", "pitch_rad").unwrap();
    // The first sample after the settle: the log holds the relaxation up to its end, then
    // the state Newton's iteration put at rest, one output period on (measured 9e-10 rad
    // from the report; the relaxation's last sample is 3e-3 rad short of it).
    let k = hull
        .t_s
        .iter()
        .position(|&t| t > settle.t_settle + 1e-9)
        .expect("samples after the settle");
    assert!(
        (hull.values[k] - pitch).abs() < 1e-7,
        "logged {} vs report {pitch}",
        hull.values[k]
    );
    let spin = log.series("/drive", "sprockets.0.omega_radps").unwrap();
    assert!(
        spin.values[k].abs() < 1e-2,
        "parked sprocket spins at {} rad/s",
        spin.values[k]
    );
}

/// The `/drive` torque logged while the settle's relaxation holds the sprockets is the
/// hold's pin torque in the mechanism that relaxation integrates (issue 28: it read 0,
/// the free sprocket's, because the logger was handed the scenario's mechanism). Each
/// logged sample equals, bit for bit, the torque an observer of the same settle reads
/// from the mechanism the settle passes it, and the hold carries load (a free sprocket's
/// pin carries none about its axle).
#[test]
fn the_drive_torque_logged_in_a_held_relaxation_is_the_holds() {
    use trackdyn::scenario::settle::settle_observed;
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/smoke_short.ron");
    let mut scenario = Scenario::load(&path).unwrap();
    // A free sprocket, as in the study's tanks: only the relaxation holds it.
    let trackdyn::scenario::Rig::Vehicle(rig) = &mut scenario.rig else {
        unreachable!()
    };
    rig.sprocket = trackdyn::scenario::SprocketHold::Free;
    scenario.settle.duration_s = 0.3;
    scenario.settle.dynamics_s = 0.05;
    scenario.duration_s = 0.02;
    scenario.modal.instants_s = vec![];
    let dir = out_dir("held_drive");
    let (summary, _) = run(&scenario, &dir, &AtomicBool::new(false)).unwrap();
    assert_eq!(summary.status, Status::Completed, "{}", summary.message);
    let log = trackdyn::output::log_read::Log::open(&summary.mcap).unwrap();
    let torque = log.series("/drive", "sprockets.0.torque_nm").unwrap();

    let p = scenario.prepare().unwrap();
    let joint = p.vehicle.as_ref().unwrap().sides[0].sprocket_joint;
    let mut hold = Vec::new();
    let (_, report) = settle_observed(&scenario.name, &p, &scenario.settle, &mut |step| {
        let s = step.state;
        let free = p.mechanism.bushings[joint].response(s).torque_nm.z;
        assert!(
            free.abs() < 1e-9,
            "the free sprocket's pin carries {free} N·m"
        );
        hold.push((s.t_s, step.mech.bushings[joint].response(s).torque_nm.z));
        Ok(())
    })
    .unwrap();
    // The relaxation ends where the free dynamics begin, `dynamics_s` before the settle's end.
    let relaxed_s = report.t_settle - scenario.settle.dynamics_s;
    let mut compared = 0;
    for (&t, &logged) in torque.t_s.iter().zip(&torque.values) {
        if t > relaxed_s - 1e-9 {
            break;
        }
        let &(_, held) = hold
            .iter()
            .find(|(ts, _)| (ts - t).abs() < 1e-9) // log times are whole nanoseconds
            .unwrap_or_else(|| panic!("no settle step at the logged t = {t}"));
        assert_eq!(
            logged.to_bits(),
            held.to_bits(),
            "t = {t}: {logged} vs {held}"
        );
        compared += 1;
    }
    assert!(compared >= 10, "{compared} relaxation samples");
    let last = torque.values[compared - 1];
    assert!(last.abs() > 10.0, "the hold carries {last} N·m");
}

/// A sample is one evaluation of `f` at the sampled state (issue 28): generalized-α's
/// workspace after a step holds its accelerations beside the forces of Newton's last
/// iterate, and the log read both as one sample (the contact energy was 6 J off in 140 J
/// on `smoke_short`'s ride, a wheel load 0.8 % off in the settle's first step). The last
/// step of a parked implicit run is sampled; its `/vehicle/hull` acceleration and `/run`
/// contact energy equal, bit for bit, `f` evaluated at the run's last state.
#[test]
fn a_sample_is_one_evaluation_at_the_sampled_state() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/smoke_settle.ron");
    let mut scenario = Scenario::load(&path).unwrap();
    scenario.settle.duration_s = 0.2;
    // 20 steps of 5e-4 s; signals at 1 kHz sample the last one.
    scenario.duration_s = 0.01;
    scenario.modal.instants_s = vec![];
    scenario.output.as_mut().unwrap().signal_rate_hz = Some(1000.0);
    let dir = out_dir("one_evaluation");
    let (summary, last) = run(&scenario, &dir, &AtomicBool::new(false)).unwrap();
    assert_eq!(summary.status, Status::Completed, "{}", summary.message);
    let last = last.unwrap();
    let p = scenario.prepare().unwrap();
    let mut ws = trackdyn::engine::Workspace::new(&p.mechanism);
    trackdyn::engine::evaluate(&p.mechanism, &last, &mut ws);
    let hull = p.vehicle.as_ref().unwrap().hull;

    let log = trackdyn::output::log_read::Log::open(&summary.mcap).unwrap();
    let at_last = |topic: &str, field: &str| {
        let s = log.series(topic, field).unwrap();
        let k = s.t_s.len() - 1;
        assert!(
            (s.t_s[k] - last.t_s).abs() < 1e-9,
            "{topic} ends at {}",
            s.t_s[k]
        );
        s.values[k]
    };
    assert_eq!(
        at_last("/vehicle/hull", "acceleration.z").to_bits(),
        ws.linear_acc[hull.0].z.to_bits()
    );
    assert_eq!(
        at_last("/run", "energy.contact_j").to_bits(),
        ws.contact_totals.energy_j.to_bits()
    );
}
