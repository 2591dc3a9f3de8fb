//! Checkpoints (issue 28): a run restored from a checkpoint takes the steps the
//! uninterrupted run takes, bit for bit — N + N steps equal N steps, a checkpoint
//! through JSON, a restore into fresh objects and N steps — for the explicit and the
//! implicit scheme, parked, riding with the speed controller, and across the change
//! from one to the other; and `trackdyn run --checkpoint-every` killed with SIGKILL and
//! resumed gives the uninterrupted run's summary physics and log messages.

use crate::common;
use std::path::{Path, PathBuf};
use std::process::Command;
use trackdyn::engine::integrator::{IntegratorMemory, StepSection};
use trackdyn::engine::{State, Workspace};
use trackdyn::output::log_stream::{Item, scan};
use trackdyn::scenario::ride::Ride;
use trackdyn::scenario::settle::settle;
use trackdyn::scenario::study::Prepared;
use trackdyn::sim::{Clock, Free, Phase, Stepper};

/// The bits of everything a state holds.
fn bits(s: &State) -> (Vec<u64>, String) {
    let x = s.to_flat().iter().map(|v| v.to_bits()).collect();
    let rest = serde_json::to_string(&(&s.contact, &s.control, s.t_s.to_bits())).unwrap();
    (x, rest)
}

/// Steps `n`, checkpoints through JSON (the state, the integrator's memory, the clock),
/// steps `n` more; then restores the checkpoint into a fresh integrator, stepper and
/// state and steps `n`: both must end in the same bits. The ride starts at step
/// `ride_at` (counted from the start) when given: parked before, the sprocket hold
/// released and the drives on after.
fn resumes_bit_for_bit(
    p: &Prepared,
    settled: &State,
    ride: Option<&Ride>,
    ride_at: usize,
    n: usize,
) {
    let parked = Free {
        name: "run",
        mechanism: &p.mechanism,
    };
    let phase = |k: usize| -> &dyn Phase {
        match ride.filter(|_| k >= ride_at) {
            Some(r) => r,
            None => &parked,
        }
    };
    let step = |k: usize, stepper: &mut Stepper, state: &mut State| {
        if k == ride_at {
            ride.unwrap().start_control(state);
        }
        stepper.step(phase(k), state).unwrap();
    };
    let mut stepper = Stepper::new(p.integrator(), &p.mechanism, settled.t_s, f64::INFINITY);
    let mut state = settled.clone();
    for k in 0..n {
        step(k, &mut stepper, &mut state);
    }
    let mechanism_now = phase(n).mechanism();
    let snapshot = serde_json::to_string(&(
        stepper
            .integ
            .synchronized(mechanism_now, &state, &mut Workspace::new(mechanism_now)),
        stepper.integ.memory(&state),
        stepper.clock,
    ))
    .unwrap();
    for k in n..2 * n {
        step(k, &mut stepper, &mut state);
    }

    let (mut restored, memory, clock): (State, IntegratorMemory, Clock) =
        serde_json::from_str(&snapshot).unwrap();
    let mut fresh = p.integrator();
    fresh.restore(mechanism_now, &mut restored, memory).unwrap();
    let mut resumed = Stepper::resumed(fresh, &p.mechanism, clock, u64::MAX);
    for k in n..2 * n {
        step(k, &mut resumed, &mut restored);
    }
    assert_eq!(bits(&state), bits(&restored));
    assert_eq!(stepper.integ.stats(), resumed.integ.stats());
}

/// `smoke_short` on `step`, settled briefly (0.3 s of relaxation and the static Newton
/// iteration): the prepared scenario, its settled state and its ride from there.
fn settled(step: StepSection) -> (Prepared, State, Ride) {
    let mut scenario = common::implicit_smoke(1.0, vec![]);
    scenario.step = step;
    scenario.settle.duration_s = 0.3;
    scenario.settle.step = None;
    let p = scenario.prepare().unwrap();
    let (mut state, _) = settle(&scenario.name, &p, &scenario.settle).unwrap();
    let mut riding = state.clone();
    let ride = scenario.ride(&p, &mut riding).unwrap();
    state.control = Default::default();
    (p, state, ride)
}

#[test]
fn the_implicit_scheme_resumes_bit_for_bit_parked_riding_and_across_the_start() {
    let (p, state, ride) = settled(common::implicit_smoke(1.0, vec![]).step);
    resumes_bit_for_bit(&p, &state, None, usize::MAX, 100);
    resumes_bit_for_bit(&p, &state, Some(&ride), 0, 200);
    // Parked at the checkpoint, riding from 50 steps after it.
    resumes_bit_for_bit(&p, &state, Some(&ride), 150, 100);
}

#[test]
fn the_explicit_scheme_resumes_bit_for_bit_parked_riding_and_across_the_start() {
    let (p, state, ride) = settled(StepSection::Explicit { dt_s: None });
    resumes_bit_for_bit(&p, &state, None, usize::MAX, 300);
    resumes_bit_for_bit(&p, &state, Some(&ride), 0, 300);
    resumes_bit_for_bit(&p, &state, Some(&ride), 450, 300);
}

fn trackdyn(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_trackdyn"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap()
}

/// Every message of the log at `path`: topic, log time, payload.
fn messages(path: &Path) -> Vec<(String, u64, Vec<u8>)> {
    let mut out = Vec::new();
    let scanned = scan(path, |item| {
        if let Item::Message {
            channel,
            log_time,
            data,
        } = item
        {
            out.push((channel.topic.clone(), log_time, data.to_vec()));
        }
        std::ops::ControlFlow::Continue(())
    })
    .unwrap();
    assert!(scanned.damage().is_none(), "{path:?}: {:?}", scanned.end);
    out
}

/// A summary without what depends on the wall clock or the log's chunking.
fn physics(path: &Path) -> serde_json::Value {
    let mut v: serde_json::Value = serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap();
    let o = v.as_object_mut().unwrap();
    for key in ["wall_s", "real_time_factor", "timings", "mcap"] {
        o.remove(key);
    }
    let log = o["log"].as_object_mut().unwrap();
    for key in [
        "file_bytes",
        "crc32",
        "writer_wall_s",
        "bytes_per_simulated_s",
    ] {
        log.remove(key);
    }
    v
}

/// `run --checkpoint-every 0.5` of a short ride, killed (SIGKILL) after its second
/// checkpoint and resumed: the uninterrupted run's summary (every field but wall times
/// and the log file's size and checksum) and its log's messages, payloads and times,
/// with the modal instant before the checkpoint and the one after. A checkpoint given
/// other inputs is refused first (exit 2, naming what differs) and changes nothing.
#[test]
fn a_run_killed_mid_ride_resumes_to_the_uninterrupted_run() {
    let root = Path::new(env!("CARGO_TARGET_TMPDIR")).join("checkpoint_cli");
    let _ = std::fs::remove_dir_all(&root);
    let (full, killed) = (root.join("full"), root.join("killed"));
    let scenario = [
        "run",
        "scenarios/smoke_short.ron",
        "--quiet",
        "--set",
        "duration_s=1.5",
        "--set",
        "modal.instants_s=[0.0, 1.0]",
    ];
    let with = |extra: &[&str]| -> Vec<String> {
        scenario
            .iter()
            .chain(extra)
            .map(|s| s.to_string())
            .collect()
    };
    let out = trackdyn(
        &with(&["--out", full.to_str().unwrap()])
            .iter()
            .map(String::as_str)
            .collect::<Vec<_>>(),
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );

    let checkpoint = killed.join("smoke_short.checkpoint");
    let mut child = Command::new(env!("CARGO_BIN_EXE_trackdyn"))
        .args(with(&[
            "--out",
            killed.to_str().unwrap(),
            "--checkpoint-every",
            "0.5",
        ]))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .spawn()
        .unwrap();
    // Until the checkpoint half a second into the ride (the second; the first is at its
    // start), then SIGKILL.
    loop {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before it was killed"
        );
        let at = std::fs::read(&checkpoint).ok().and_then(|b| {
            let v: serde_json::Value = serde_json::from_slice(&b).ok()?;
            Some(v["state"]["t_s"].as_f64()? - v["clock"]["t0_s"].as_f64()?)
        });
        if at.is_some_and(|t| t > 0.25) {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(!killed.join("smoke_short.summary.json").exists());

    let resume = |extra: &[&str]| {
        let mut args = with(&[
            "--out",
            killed.to_str().unwrap(),
            "--resume",
            checkpoint.to_str().unwrap(),
        ]);
        args.extend(extra.iter().map(|s| s.to_string()));
        trackdyn(&args.iter().map(String::as_str).collect::<Vec<_>>())
    };
    let refused = resume(&["--set", "duration_s=2.0"]);
    let err = String::from_utf8_lossy(&refused.stderr);
    assert_eq!(refused.status.code(), Some(2), "{err}");
    assert!(err.contains("scenario content (hash)"), "{err}");

    let out = resume(&[]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        physics(&full.join("smoke_short.summary.json")),
        physics(&killed.join("smoke_short.summary.json"))
    );
    let (a, b): (Vec<_>, Vec<_>) = (
        messages(&full.join("smoke_short.mcap")),
        messages(&killed.join("smoke_short.mcap")),
    );
    assert_eq!(a.len(), b.len());
    assert!(a == b, "the logs' messages differ");
    assert!(
        !checkpoint.exists(),
        "a completed run removes its checkpoint"
    );
    let leftovers: Vec<PathBuf> = std::fs::read_dir(&killed)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            p.to_string_lossy().contains("resumed-from")
                || p.to_string_lossy().ends_with(".partial")
        })
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}
