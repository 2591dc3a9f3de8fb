//! The `trackdyn` binary: JSON contract, determinism, exit codes and error messages.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn trackdyn(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_trackdyn"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap()
}

fn scratch(name: &str, text: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("cli");
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Same input, byte-identical JSON on stdout.
#[test]
fn modal_json_is_deterministic() {
    let a = trackdyn(&["modal", "scenarios/chain_span1.ron", "--format", "json"]);
    let b = trackdyn(&["modal", "scenarios/chain_span1.ron", "--format", "json"]);
    assert!(a.status.success(), "{}", String::from_utf8_lossy(&a.stderr));
    assert!(a.stdout == b.stdout, "two runs printed different JSON");
}

/// The `modal` JSON shape of docs/src/reference/outputs.md.
#[test]
fn modal_json_has_the_documented_shape() {
    let out = trackdyn(&["modal", "scenarios/chain_span2.ron", "--format", "json"]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("stdout is JSON only");
    assert_eq!(v["scenario"], "chain_span2");
    let inst = &v["instants"][0];
    assert_eq!(inst["n_states"], 13 * 12);
    // Beyond docs/src/reference/outputs.md: every vector came from the inverse iteration, none from the fallback.
    assert_eq!(inst["dense_eigenvectors"], false);
    assert_eq!(inst["ground"], "none", "a rig has no ground");
    let mode = &inst["modes"][1];
    for key in [
        "index",
        "freq_hz",
        "damped_freq_hz",
        "damping_ratio",
        "eig_re",
        "eig_im",
        "class",
        "span",
        "harmonic",
        "unstable",
        "string_ratio",
    ] {
        assert!(mode.get(key).is_some(), "mode lacks `{key}`");
    }
    assert_eq!(mode["class"], "vertical_bending");
    assert_eq!(mode["unstable"], false);
    // A vertical-bending mode's ratio to the string at its span's tension: the discrete
    // chain sits within a few per cent above it.
    let ratio = mode["string_ratio"].as_f64().unwrap();
    assert!((1.0..1.05).contains(&ratio), "string_ratio {ratio}");
    let span = &inst["spans"][0];
    for key in ["index", "from", "to", "shoes", "length_m", "tension_n"] {
        assert!(span.get(key).is_some(), "span lacks `{key}`");
    }
    assert!((span["tension_n"].as_f64().unwrap() - 11850.0).abs() < 1e-6 * 11850.0);
}

#[test]
fn analytic_json_has_the_documented_shape() {
    let out = trackdyn(&[
        "analytic",
        "scenarios/chain_span1.ron",
        "--format",
        "json",
        "--tension-n",
        "7939.91",
    ]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in [
        "spans",
        "torsion_shaft_hz",
        "beam_hz",
        "discrete_lateral_hz",
    ] {
        assert!(v.get(key).is_some(), "analytic lacks `{key}`");
    }
    let s = &v["spans"][0];
    assert_eq!(s["tension_n"], 7939.91);
    assert_eq!(s["discrete_vertical_hz"].as_array().unwrap().len(), 17);
}

#[test]
fn syntax_errors_name_file_line_and_column() {
    let p = scratch(
        "syntax.ron",
        "Scenario(\n    name: \"x\",\n    rig: StraightChain(shoes: 18,, ),\n)\n",
    );
    let out = trackdyn(&["check", p.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains(&format!("{}:3:", p.display())), "{err}");
}

#[test]
fn unknown_fields_are_refused_with_their_position() {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/chain_span1.ron"),
    )
    .unwrap();
    let p = scratch("unknown.ron", &text.replace("tension_n:", "tension_kn:"));
    let out = trackdyn(&["check", p.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("tension_kn") && err.contains(&format!("{}:", p.display())),
        "{err}"
    );
}

#[test]
fn physical_nonsense_names_the_field_and_rule() {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/chain_span1.ron"),
    )
    .unwrap();
    let p = scratch(
        "nonsense.ron",
        &text
            .replace("mass_kg: 15.0", "mass_kg: -15.0")
            .replace("shoes: 18", "shoes: 2"),
    );
    let out = trackdyn(&["modal", p.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("rig.StraightChain.shoe.mass_kg: must be a positive number, got -15"),
        "{err}"
    );
    assert!(
        err.contains("rig.StraightChain.shoes: must be at least 3"),
        "{err}"
    );
    assert!(out.stdout.is_empty());
}

#[test]
fn missing_files_and_bad_flags_exit_2() {
    assert_eq!(
        trackdyn(&["modal", "scenarios/nope.ron"]).status.code(),
        Some(2)
    );
    assert_eq!(
        trackdyn(&["modal", "scenarios/chain_span1.ron", "--format", "xml"])
            .status
            .code(),
        Some(2)
    );
    assert_eq!(
        trackdyn(&["modal", "scenarios/chain_span1.ron", "--at", "-1"])
            .status
            .code(),
        Some(2)
    );
    // A target tension needs a vehicle whose tensioner is set by its force.
    let out = trackdyn(&[
        "settle",
        "scenarios/chain_span1.ron",
        "--target-tension-n",
        "100",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--target-tension-n"));
}

/// `value` (an object) has every one of `keys`.
fn has_keys(value: &serde_json::Value, keys: &[&str], what: &str) {
    for key in keys {
        assert!(value.get(key).is_some(), "{what} lacks `{key}`");
    }
}

/// The `settle` JSON shape of docs/src/reference/outputs.md, on the default tank.
#[test]
fn settle_json_has_the_documented_shape() {
    let out = trackdyn(&[
        "settle",
        "scenarios/atv_default_constant_15kN.ron",
        "--format",
        "json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("stdout is JSON only");
    has_keys(
        &v,
        &[
            "scenario",
            "t_settle",
            "residual",
            "total_weight_n",
            "ground_force_n",
            "hull",
            "wheels",
            "spans",
            "tensioner_force_n",
        ],
        "settle",
    );
    has_keys(&v["hull"], &["z_m", "pitch_rad"], "hull");
    has_keys(
        &v["wheels"][0],
        &["name", "normal_force_n", "arm_angle_rad"],
        "wheel",
    );
    has_keys(
        &v["spans"][0],
        &[
            "index",
            "from",
            "to",
            "shoes",
            "length_m",
            "tension_n",
            "tension_min_n",
            "tension_max_n",
        ],
        "span",
    );
    assert_eq!(v["spans"][0]["from"], "sprocket");
    assert_eq!(v["tensioner_force_n"], 15000.0);
    has_keys(
        &v["idlers"][0],
        &[
            "side",
            "tensioner_kind",
            "tensioner_force_n",
            "travel_m",
            "upper_run_tension_n",
            "lower_run_tension_n",
        ],
        "idler",
    );
    assert_eq!(v["idlers"][0]["tensioner_kind"], "constant_force");
    has_keys(
        &v["lower_run"],
        &["links", "tension_mean_n", "tension_min_n", "tension_max_n"],
        "lower_run",
    );
    assert_eq!(v["loop_tensions"].as_array().unwrap().len(), 73);
}

/// `analytic` on a model file needs a tension; with one it reports the model's spans.
#[test]
fn analytic_on_a_model_file() {
    assert_eq!(
        trackdyn(&["analytic", "models/atv_default_tank.ron"])
            .status
            .code(),
        Some(2)
    );
    let out = trackdyn(&[
        "analytic",
        "models/atv_default_tank.ron",
        "--tension-n",
        "11850",
        "--format",
        "json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let spans = v["spans"].as_array().unwrap();
    assert_eq!(spans.len(), 2, "sprocket → support roll → idler");
    assert_eq!(spans[0]["tension_n"], 11850.0);
    assert_eq!(spans[0]["shoes"], 18);
}

/// `psd` and `ride-report` refuse what they cannot read with exit code 2 and a message that
/// names the file: a missing log, a file that is not MCAP.
#[test]
fn log_analysis_refuses_unreadable_logs() {
    for args in [
        vec![
            "psd",
            "no_such.mcap",
            "--topic",
            "/vehicle/hull",
            "--field",
            "acceleration.z",
        ],
        vec!["ride-report", "Cargo.toml"],
    ] {
        let out = trackdyn(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(args[1]), "{err}");
    }
}

/// A settle that stops far from equilibrium says so and exits 1 (it used to print
/// "settled" with a residual of 1.15 × the weight and exit 0); the JSON still comes out,
/// with `converged: false`.
#[test]
fn unconverged_settle_exits_1() {
    let out = trackdyn(&["settle", "tests/data/short_settle.ron", "--format", "json"]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("did not converge"), "{stderr}");
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("stdout is JSON only");
    assert_eq!(v["converged"], serde_json::Value::Bool(false));
    assert!(v["residual"].as_f64().unwrap() > 1e-3);
}

/// `trackdyn bench --quick --format json`: one row per timed work with its wall time,
/// steps, steps/s and real-time factor (the values are the machine's, not checked), and
/// for the implicit ride its Newton work per step.
#[test]
fn bench_json_lists_the_timed_work() {
    // Rides of 0.2 s: the rows' shape, not the machine's speed, is what this checks.
    let out = trackdyn(&["bench", "--quick", "--ride-s", "0.2", "--format", "json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("stdout is JSON only");
    let rows = v.as_array().expect("an array of rows");
    assert_eq!(
        rows.len(),
        6,
        "settle, linearize, eigen, explicit and implicit ride, the implicit one on two threads"
    );
    for r in rows {
        for key in [
            "work",
            "scenario",
            "wall_s",
            "steps",
            "steps_per_s",
            "real_time_factor",
            "repeats",
        ] {
            assert!(r.get(key).is_some(), "row lacks `{key}`: {r}");
        }
        assert!(r["wall_s"].as_f64().unwrap() > 0.0);
    }
    // The implicit rides carry their Newton work per step, the others none; two threads
    // take the same Newton path as one.
    let newton: Vec<bool> = rows.iter().map(|r| r["newton"].is_object()).collect();
    assert_eq!(newton, [false, false, false, false, true, true]);
    assert_eq!(rows[4]["newton"], rows[5]["newton"]);
    let n = &rows[4]["newton"];
    assert!(n["iterations"].as_f64().unwrap() >= 1.0, "{n}");
    assert!(n["evaluations"].as_f64().unwrap() >= n["iterations"].as_f64().unwrap());
}

/// A reader that closes the pipe early (`trackdyn modal … | head`) ends the command
/// quietly: exit 0, no panic message.
#[test]
fn a_closed_pipe_ends_quietly() {
    use std::io::Read;
    let mut child = Command::new(env!("CARGO_BIN_EXE_trackdyn"))
        .args(["modal", "scenarios/chain_span1.ron", "--format", "json"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = [0u8; 16];
    child.stdout.take().unwrap().read_exact(&mut first).unwrap();
    // stdout is dropped (closed) here, before the JSON's end.
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{err}");
    assert!(
        !err.contains("panicked") && !err.contains("Broken pipe"),
        "{err}"
    );
}

/// `run` of a scenario that cannot be run is bad input (exit 2) named by its file.
#[test]
fn run_without_output_names_the_file() {
    let out = trackdyn(&["run", "scenarios/chain_span1.ron", "--quiet"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("scenarios/chain_span1.ron: output:"), "{err}");
}

/// `inspect --format json`: the log's channels with counts and time ranges.
#[test]
fn inspect_json_lists_the_channels() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("cli_inspect");
    let run = trackdyn(&[
        "run",
        "tests/data/run_modal.ron",
        "--quiet",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let log = dir.join("run_modal.mcap");
    let out = trackdyn(&["inspect", log.to_str().unwrap(), "--format", "json"]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("stdout is JSON only");
    assert_eq!(v["finished"], true);
    for topic in ["/tf", "/scene", "/run", "/log"] {
        let t = &v["topics"][topic];
        assert!(t["count"].as_u64().unwrap() > 0, "{topic}: {t}");
        assert!(t["last_ns"].as_u64() >= t["first_ns"].as_u64(), "{topic}");
    }
}

/// `modal` at two instants follows the chain modes from one to the next (`tracks`): the
/// straight chain standing at its equilibrium keeps every mode, so each of harmonics 1–5
/// of every family is tracked with MAC 1 (to 1e-6; measured ≤ 6e-10) at the same frequency
/// (1e-6: the central differences' noise, measured ≤ 7e-8).
#[test]
fn modal_tracks_modes_through_instants() {
    let out = trackdyn(&[
        "modal",
        "scenarios/chain_span1.ron",
        "--at",
        "0",
        "0.01",
        "--format",
        "json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("stdout is JSON only");
    let tracks = v["tracks"].as_array().expect("tracks");
    assert_eq!(tracks.len(), 15, "3 families × 5 harmonics");
    for t in tracks {
        let (a, b) = (&t["points"][0], &t["points"][1]);
        let mac = b["mac_to_previous"].as_f64().unwrap();
        assert!((mac - 1.0).abs() < 1e-6, "{}: MAC {mac}", t["track_id"]);
        let (fa, fb) = (
            a["freq_hz"].as_f64().unwrap(),
            b["freq_hz"].as_f64().unwrap(),
        );
        assert!((fb / fa - 1.0).abs() < 1e-6, "{}", t["track_id"]);
    }
}

/// The small errors a new user met: `--jobs 0` accepted silently, a sweep of a file with
/// no sweep printing its start line first, a value from `--set` blamed on the file, Rust
/// type names in messages, and "Completed: completed" on stderr.
#[test]
fn small_errors_say_what_and_where_once() {
    let err = |o: &Output| String::from_utf8_lossy(&o.stderr).into_owned();
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("cli-small-errors");
    let _ = std::fs::remove_dir_all(&out);
    let out_s = out.to_str().unwrap();

    let o = trackdyn(&[
        "sweep",
        "tests/data/sweep_chain.ron",
        "--jobs",
        "0",
        "--out",
        out_s,
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", err(&o));
    assert!(
        err(&o).contains("--jobs: must be at least 1, got 0"),
        "{}",
        err(&o)
    );

    let o = trackdyn(&["sweep", "scenarios/smoke_short.ron", "--out", out_s]);
    assert_eq!(o.status.code(), Some(2), "{}", err(&o));
    assert!(
        err(&o).starts_with(
            "error: scenarios/smoke_short.ron: sweep: `trackdyn sweep` needs a sweep section"
        ),
        "nothing before the error: {}",
        err(&o)
    );
    assert!(!out.exists(), "nothing written");

    let run = |set: &str| {
        trackdyn(&[
            "run",
            "scenarios/smoke_short.ron",
            "--quiet",
            "--out",
            out_s,
            "--set",
            set,
        ])
    };
    let o = run(r#"step={"Implicit":{"dt_s":1e-300}}"#);
    assert_eq!(o.status.code(), Some(2), "{}", err(&o));
    assert!(
        err(&o).contains("step.Implicit.dt_s (set by --set step): 1e-300 s"),
        "{}",
        err(&o)
    );
    let o = run(r#"duration_s="x""#);
    assert!(
        err(&o).contains("expected a number (set by --set duration_s)"),
        "{}",
        err(&o)
    );
    let o = run("output=3");
    assert!(!err(&o).contains("OutputSection"), "{}", err(&o));

    let o = trackdyn(&["run", "scenarios/smoke_settle.ron", "--out", out_s]);
    assert!(o.status.success(), "{}", err(&o));
    assert!(
        err(&o).contains("\ncompleted 2.500 s of simulated time — "),
        "{}",
        err(&o)
    );
    assert!(!err(&o).contains("Completed"), "{}", err(&o));
}

/// The modal table lists the classified families by default and counts the rest; rigid
/// rows (numerically zero eigenvalues) show no damping ratio; `--all` lists every mode.
#[test]
fn the_modal_table_lists_the_families_and_counts_the_rest() {
    let table = |extra: &[&str]| {
        let mut args = vec!["modal", "scenarios/chain_span1.ron"];
        args.extend_from_slice(extra);
        let o = trackdyn(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8(o.stdout).unwrap()
    };
    let (short, all) = (table(&[]), table(&["--all"]));
    let rows = |t: &str, class: &str| t.lines().filter(|l| l.contains(class)).count();
    assert!(rows(&short, "vertical bending") > 0);
    assert_eq!(
        rows(&short, "vertical bending"),
        rows(&all, "vertical bending")
    );
    assert_eq!(rows(&short, "  other  "), 0, "{short}");
    assert!(short.contains("not listed: ") && short.contains("`--all` lists every mode"));
    assert!(all.lines().count() > short.lines().count());
    for l in all.lines().filter(|l| l.contains("rigid body")) {
        let zeta = l.split_whitespace().nth(3).unwrap();
        assert_eq!(zeta, "-", "a rigid row shows no damping ratio: {l}");
    }
}
