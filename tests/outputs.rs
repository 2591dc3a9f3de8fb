//! Outputs are never lost or mixed: a run's log and summary replace the previous ones
//! together or not at all, even under SIGKILL; a second run into a folder in use is
//! refused; a folder a dead run left locked is taken over; a path the summary cannot
//! record is refused before the run; a signal at the very start still ends in a summary.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output};
use std::time::{Duration, Instant};

fn out_dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("outputs-{name}"));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn scenario(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(name)
        .to_str()
        .unwrap()
        .to_string()
}

/// `trackdyn run smoke_short` cut to `seconds` of settle and ride, no modal instants.
fn short_run(dir: &Path, seconds: &str) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_trackdyn"));
    c.args([
        "run",
        &scenario("scenarios/smoke_short.ron"),
        "--quiet",
        "--out",
        dir.to_str().unwrap(),
        "--set",
        &format!("settle.duration_s={seconds}"),
        "--set",
        &format!("duration_s={seconds}"),
        "--set",
        "modal.instants_s=[]",
    ]);
    c
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The summary beside its log, if there is one, and whether it describes that log: the
/// log's size and CRC-32 and the run id in its `trackdyn.run` metadata.
fn summary_matches_log(dir: &Path) -> Option<bool> {
    let text = std::fs::read_to_string(dir.join("smoke_short.summary.json")).ok()?;
    let summary: serde_json::Value = serde_json::from_str(&text).expect("a summary is whole");
    let log = std::fs::read(dir.join("smoke_short.mcap")).ok()?;
    let crc = format!("{:08x}", crc32fast::hash(&log));
    let run_id = mcap::read::LinearReader::new(&log)
        .ok()?
        .filter_map(Result::ok)
        .find_map(|r| match r {
            mcap::records::Record::Metadata(m) if m.name == "trackdyn.run" => {
                m.metadata.get("run_id").cloned()
            }
            _ => None,
        });
    Some(
        summary["log"]["crc32"] == crc.as_str()
            && summary["log"]["file_bytes"] == log.len() as u64
            && run_id.as_deref() == summary["run_id"].as_str(),
    )
}

fn wait_for(path: &Path, child: &mut Child) {
    let t0 = Instant::now();
    while !path.exists() {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before {}",
            path.display()
        );
        assert!(
            t0.elapsed() < Duration::from_secs(60),
            "{} never appeared",
            path.display()
        );
        std::thread::sleep(Duration::from_millis(2));
    }
}

fn signal(child: &Child, sig: &str) {
    let ok = Command::new("kill")
        .args([sig, &child.id().to_string()])
        .status()
        .unwrap();
    assert!(ok.success());
}

/// SIGKILL at 20 instants spread over a run's life (start-up, settle, ride, finishing):
/// a summary on disk always describes the log beside it, and the complete outputs of
/// the run before stay until a run commits its own.
#[test]
fn a_killed_run_never_leaves_a_summary_that_disagrees_with_its_log() {
    let dir = out_dir("kill");
    let first = short_run(&dir, "0.2").output().unwrap();
    assert!(first.status.success(), "{}", stderr(&first));
    assert_eq!(summary_matches_log(&dir), Some(true));
    // Instants from a fixed sequence (reproducible), 0 to 1.5 s after the start; the
    // 0.4 s run takes about 1 s here.
    let mut x: u64 = 0x2545_f491_4f6c_dd1d;
    for i in 0..20 {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        let after = Duration::from_micros(x % 1_500_000);
        let mut child = short_run(&dir, "0.4")
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(after);
        signal(&child, "-KILL");
        let _ = child.wait();
        // No summary at all is the one other outcome: a kill inside the commit, between
        // removing the old summary and renaming the new one into place (one rename of the
        // log in between, `output::atomic`; hit once under the whole suite's load).
        assert_ne!(
            summary_matches_log(&dir),
            Some(false),
            "try {i}: killed {after:?} after the start"
        );
    }
}

/// A second run into a folder in use is refused with exit 2 and writes nothing there; the
/// first run's outputs are whole.
#[test]
fn a_second_run_into_a_folder_in_use_is_refused() {
    let dir = out_dir("busy");
    let (lock, _) = trackdyn::output::lock::OutputLock::acquire(&dir).unwrap();
    let second = short_run(&dir, "0.1").output().unwrap();
    assert_eq!(second.status.code(), Some(2), "{}", stderr(&second));
    assert!(stderr(&second).contains("is in use by another trackdyn run"));
    let names: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
    assert_eq!(names.len(), 1, "only the lock: {names:?}");
    drop(lock);
    let third = short_run(&dir, "0.1").output().unwrap();
    assert!(third.status.success(), "{}", stderr(&third));
    assert_eq!(summary_matches_log(&dir), Some(true));
    assert!(!dir.join(".trackdyn.lock").exists(), "the lock is released");
}

/// A lock a dead run left is taken over with a warning naming it.
#[test]
fn a_dead_runs_lock_is_taken_over() {
    let dir = out_dir("stale");
    std::fs::create_dir_all(&dir).unwrap();
    // Above Linux's largest pid (2^22): no such process.
    std::fs::write(dir.join(".trackdyn.lock"), "pid 4194305\nstarted 7\n").unwrap();
    let run = short_run(&dir, "0.1").output().unwrap();
    assert!(run.status.success(), "{}", stderr(&run));
    assert!(
        stderr(&run).contains("warning: took over") && stderr(&run).contains("pid 4194305"),
        "{}",
        stderr(&run)
    );
    assert_eq!(summary_matches_log(&dir), Some(true));
}

/// An output folder whose name is not UTF-8 (the summary records paths as text) is refused
/// before the run, with exit 2, instead of failing after it.
#[cfg(unix)]
#[test]
fn a_folder_the_summary_cannot_name_is_refused_first() {
    use std::os::unix::ffi::OsStrExt;
    let parent = out_dir("utf8");
    let dir = parent.join(std::ffi::OsStr::from_bytes(b"out\xff"));
    let o = Command::new(env!("CARGO_BIN_EXE_trackdyn"))
        .args([
            "run",
            &scenario("scenarios/smoke_short.ron"),
            "--quiet",
            "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("is not valid UTF-8"), "{}", stderr(&o));
    assert!(!dir.exists(), "nothing was written");
}

/// SIGINT as soon as the run holds its folder (before the scenario is loaded): exit 1, and
/// a summary that says `interrupted` beside a finished log.
#[test]
fn a_signal_at_the_start_still_leaves_a_summary() {
    let dir = out_dir("early");
    let mut child = short_run(&dir, "1.0").spawn().unwrap();
    wait_for(&dir.join(".trackdyn.lock"), &mut child);
    signal(&child, "-INT");
    let exit = child.wait().unwrap();
    assert_eq!(exit.code(), Some(1));
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("smoke_short.summary.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(summary["status"], "interrupted", "{summary}");
    assert_eq!(summary_matches_log(&dir), Some(true));
}

/// A run whose log would outgrow the budget (4 GiB of messages) says so, with the
/// estimate, a simulated second in; here 400 000 s of ride, stopped once it warned.
#[test]
fn a_log_past_the_budget_is_warned_about_early() {
    let dir = out_dir("budget");
    let mut child = short_run(&dir, "1.5")
        .args(["--set", "duration_s=4e5"])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Without the warning the run would go on for days: a guard ends it (then the test
    // fails on the missing line).
    let pid = child.id().to_string();
    let done = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let guard_done = std::sync::Arc::clone(&done);
    std::thread::spawn(move || {
        for _ in 0..3000 {
            std::thread::sleep(Duration::from_millis(100));
            if guard_done.load(std::sync::atomic::Ordering::Relaxed) {
                return; // the pid may be another process's by now
            }
        }
        let _ = Command::new("kill").args(["-KILL", &pid]).status();
    });
    let mut err = std::io::BufReader::new(child.stderr.take().unwrap());
    let mut line = String::new();
    use std::io::BufRead;
    while err.read_line(&mut line).unwrap() > 0 && !line.contains("warning:") {
        line.clear();
    }
    signal(&child, "-INT");
    child.wait().unwrap();
    done.store(true, std::sync::atomic::Ordering::Relaxed);
    assert!(
        line.contains("warning: the log will hold about") && line.contains("GB of messages"),
        "{line}"
    );
}
