//! `trackdyn sweep` and `sweep-merge`: determinism whatever the thread count, shards that
//! merge into the unsharded table, mode tracking through the study's tension sweep, and
//! the plots' structure.

use crate::svg_text::assert_no_overlap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn trackdyn(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_trackdyn"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap()
}

/// A fresh scratch folder.
fn dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("sweep")
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn sweep(scenario: &str, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["sweep", scenario, "--quiet", "--out", out.to_str().unwrap()];
    args.extend_from_slice(extra);
    let o = trackdyn(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    o
}

fn files(d: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

fn svg_texts(path: &Path) -> Vec<String> {
    let svg = std::fs::read_to_string(path).unwrap();
    svg.split("<text")
        .skip(1)
        .filter_map(|t| t.split_once('>').map(|(_, rest)| rest))
        .map(|rest| rest.split('<').next().unwrap_or("").trim().to_string())
        .collect()
}

const CHAIN: &str = "tests/data/sweep_chain.ron";

/// One case per thread or all on one: the same bytes in every file but the timings.
#[test]
fn jobs_do_not_change_a_byte() {
    let (one, two) = (dir("jobs1"), dir("jobs2"));
    sweep(CHAIN, &one, &["--jobs", "1"]);
    sweep(CHAIN, &two, &["--jobs", "2"]);
    let names = files(&one);
    assert_eq!(names, files(&two));
    // 5 cases × (mcap, summary, signatures, case, timings) + table, csv, md + 3 plots.
    assert_eq!(names.len(), 5 * 5 + 3 + 3, "{names:?}");
    for n in names.iter().filter(|n| !n.ends_with(".timings.json")) {
        let (a, b) = (
            std::fs::read(one.join(n)).unwrap(),
            std::fs::read(two.join(n)).unwrap(),
        );
        assert!(a == b, "{n} differs between --jobs 1 and --jobs 2");
    }
}

/// Three shards, merged, give the unsharded table byte for byte; a merge that misses a
/// shard is refused (exit 2) with the missing cases named.
#[test]
fn three_shards_merge_into_the_unsharded_table() {
    let whole = dir("whole");
    sweep(CHAIN, &whole, &["--jobs", "1"]);
    let shards: Vec<PathBuf> = (0..3).map(|k| dir(&format!("shard{k}"))).collect();
    for (k, d) in shards.iter().enumerate() {
        sweep(CHAIN, d, &["--jobs", "1", "--shard", &format!("{k}/3")]);
        assert!(
            !d.join("sweep.csv").exists(),
            "a shard writes no table of its own"
        );
    }
    assert_eq!(
        files(&shards[0])
            .iter()
            .filter(|n| n.ends_with(".case.json"))
            .count(),
        2
    );
    let merged = dir("merged");
    let mut args = vec!["sweep-merge"];
    args.extend(shards.iter().map(|d| d.to_str().unwrap()));
    args.extend(["--out", merged.to_str().unwrap()]);
    let o = trackdyn(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for n in [
        "sweep.csv",
        "sweep.md",
        "sweep.json",
        "modes_vertical_s1.svg",
    ] {
        let (a, b) = (
            std::fs::read(whole.join(n)).unwrap(),
            std::fs::read(merged.join(n)).unwrap(),
        );
        assert!(a == b, "{n}: merged shards differ from the unsharded sweep");
    }
    let o = trackdyn(&[
        "sweep-merge",
        shards[0].to_str().unwrap(),
        shards[2].to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("2 of 5 cases missing: tension_n-9000, tension_n-20000"),
        "{err}"
    );
}

/// The study's static tension sweep, 15–90 kN: span 1's vertical harmonics 1–5 are
/// followed through every case with MAC ≥ 0.9 (the acceptance), and each tracked
/// frequency scales with the square root of span 1's tension within 2 %, as the string
/// model f_n = (n/2L)·√(T/m') says at fixed length and mass (the span's length changes by
/// the idler's travel, well under 1 %). The study's 20 s of free dynamics after the static
/// settle are cut to 2 s here to keep the suite short (4× less wall time); the check holds
/// either way (at 2 s the worst ratio is 0.9 % off).
#[test]
fn tension_sweep_follows_span1_harmonics() {
    let out = dir("tension");
    sweep(
        "scenarios/studies/static_tension_sweep5.ron",
        &out,
        &["--jobs", "2", "--set", "settle.dynamics_s=2"],
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("sweep.json")).unwrap()).unwrap();
    let cases = v["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 5);
    let tension = |c: &serde_json::Value| c["span_tensions_n"][0].as_f64().unwrap();
    for h in 1..=5 {
        let id = format!("vertical_s1_h{h}");
        let freq = |c: &serde_json::Value| {
            let m = c["modes"]
                .as_array()
                .unwrap()
                .iter()
                .find(|m| m["track_id"] == id.as_str());
            m.unwrap_or_else(|| panic!("{id} lost in {}", c["name"]))
                .clone()
        };
        let first = freq(&cases[0]);
        for c in &cases[1..] {
            let m = freq(c);
            let mac = m["mac_to_previous"].as_f64().unwrap();
            assert!(mac >= 0.9, "{id} in {}: MAC {mac}", c["name"]);
            assert_eq!(m["broken"], false);
            let ratio = m["freq_hz"].as_f64().unwrap() / first["freq_hz"].as_f64().unwrap();
            let string = (tension(c) / tension(&cases[0])).sqrt();
            assert!(
                (ratio / string - 1.0).abs() < 0.02,
                "{id} in {}: frequency ratio {ratio:.4}, string model {string:.4}",
                c["name"]
            );
        }
    }
    let md = std::fs::read_to_string(out.join("sweep.md")).unwrap();
    assert!(md.contains("| 90kN | 90000 | completed |"), "{md}");
}

/// Every plot kind: its title, axis labels with units, one legend entry per series (a
/// tracked mode, a ride metric, a case).
#[test]
fn plots_have_axes_with_units_and_one_series_each() {
    let chain = dir("plots_chain");
    let printed = sweep(CHAIN, &chain, &["--jobs", "2"]);
    terminal_table_fits(&printed, &chain);
    let t = svg_texts(&chain.join("modes_vertical_s1.svg"));
    assert!(
        t.contains(&"Span 1, vertical bending: frequency against chain tension".into()),
        "{t:?}"
    );
    assert!(t.contains(&"frequency [Hz]".into()) && t.contains(&"chain tension [kN]".into()));
    let legend: Vec<&String> = t.iter().filter(|s| s.starts_with("harmonic ")).collect();
    assert_eq!(legend.len(), 5, "{t:?}");
    for family in ["modes_lateral_bending.svg", "modes_torsion.svg"] {
        let t = svg_texts(&chain.join(family));
        assert_eq!(
            t.iter().filter(|s| s.starts_with("harmonic ")).count(),
            5,
            "{family}: {t:?}"
        );
    }

    let ride = dir("plots_ride");
    sweep("tests/data/sweep_ride.ron", &ride, &["--jobs", "2"]);
    let t = svg_texts(&ride.join("ride_rms.svg"));
    for label in [
        "acceleration RMS [m/s²]",
        "arm damper [N·m·s/rad]",
        "RMS",
        "Wk-weighted RMS (ISO 2631-1)",
    ] {
        assert!(
            t.contains(&label.to_string()),
            "ride_rms.svg lacks `{label}`: {t:?}"
        );
    }
    let t = svg_texts(&ride.join("ride_psd.svg"));
    for label in [
        "frequency [Hz]",
        "PSD [(m/s²)²/Hz]",
        "damper_8e4",
        "damper_10e4",
    ] {
        assert!(
            t.contains(&label.to_string()),
            "ride_psd.svg lacks `{label}`: {t:?}"
        );
    }
    // No two text boxes intersect in any figure; the case points carry dots (5 cases ×
    // 5 harmonics, and one in each legend row).
    for d in [&chain, &ride] {
        for svg in files(d).iter().filter(|n| n.ends_with(".svg")) {
            assert_no_overlap(&d.join(svg));
        }
    }
    let s1 = std::fs::read_to_string(chain.join("modes_vertical_s1.svg")).unwrap();
    assert_eq!(s1.matches("<circle").count(), 5 * 5 + 5);
    let csv = std::fs::read_to_string(ride.join("sweep.csv")).unwrap();
    assert!(
        csv.lines()
            .next()
            .unwrap()
            .ends_with("accel_z_rms,accel_z_rms_weighted_wk,mean_speed_mps")
    );
    assert_eq!(csv.lines().count(), 3);
}

/// The table on stdout fits 150 columns and names the columns it leaves to the files;
/// `--wide` prints sweep.md itself.
fn terminal_table_fits(printed: &Output, out: &Path) {
    let text = String::from_utf8_lossy(&printed.stdout);
    let widest = text.lines().map(|l| l.chars().count()).max().unwrap_or(0);
    assert!(widest <= 150, "a line of {widest} characters:\n{text}");
    assert!(
        text.contains("more mode columns") && text.contains("--wide"),
        "{text}"
    );
    let wide = trackdyn(&["sweep-merge", out.to_str().unwrap(), "--wide"]);
    assert!(
        wide.status.success(),
        "{}",
        String::from_utf8_lossy(&wide.stderr)
    );
    let md = std::fs::read_to_string(out.join("sweep.md")).unwrap();
    assert_eq!(String::from_utf8_lossy(&wide.stdout), md);
}

/// The straight chain's pins bent free by 0, 12 and 24° (linearized at the straight
/// state, so the free bend's torque is an unbalanced load there): the outputs change by
/// less than 0.1 %, and the note weighs the pin torque k·θ₀ (1.7189 N·m/rad × 24°) against
/// the tension's moment over a link T·p (11 850 N × 0.1524 m), from the input's numbers.
/// A tension sweep does change them, and says by how much.
#[test]
fn a_parameter_without_effect_is_weighed_against_the_tension() {
    let text = std::fs::read_to_string(CHAIN).unwrap();
    let head = text.split("    sweep: (").next().unwrap();
    let scenario = format!(
        "{head}    sweep: (parameters: [(path: \"rig.StraightChain.link.unload_angle_deg\", \
         values: [0.0, 12.0, 24.0])], names: [\"0deg\", \"12deg\", \"24deg\"], max_harmonic: 2),\n)\n"
    );
    let file = Path::new(env!("CARGO_TARGET_TMPDIR")).join("sweep/unload_chain.ron");
    std::fs::create_dir_all(file.parent().unwrap()).unwrap();
    std::fs::write(&file, scenario).unwrap();
    let out = dir("unload_chain");
    let printed = sweep(file.to_str().unwrap(), &out, &["--jobs", "2"]);
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("sweep.json")).unwrap()).unwrap();
    let e = &v["effects"][0];
    assert_eq!(e["parameter"], "rig.StraightChain.link.unload_angle_deg");
    let change = e["largest_change"].as_f64().unwrap();
    eprintln!(
        "unload angle: largest change {change:.3e} in {}",
        e["largest_in"]
    );
    assert_eq!(e["no_effect"], true, "{e}");
    let c = &e["cause"];
    assert_eq!(c["case"], "24deg");
    let torque = 1.718873385 * 24f64.to_radians();
    let moment = 11850.0 * 0.1524;
    let close = |v: &serde_json::Value, want: f64| (v.as_f64().unwrap() / want - 1.0).abs() < 1e-6;
    assert!(close(&c["value"], torque), "{c}");
    assert!(close(&c["against_value"], moment), "{c}");
    assert!(close(&c["ratio"], torque / moment), "{c}");
    let note = "has no effect beyond 0.1 %";
    assert!(String::from_utf8_lossy(&printed.stdout).contains(note));
    assert!(
        std::fs::read_to_string(out.join("sweep.md"))
            .unwrap()
            .contains(note)
    );

    let tension = dir("tension_effect");
    sweep(CHAIN, &tension, &["--jobs", "2"]);
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(tension.join("sweep.json")).unwrap())
            .unwrap();
    let e = &v["effects"][0];
    // 6 → 20 kN: a string's frequency goes with √T, by √(20/6) − 1 = 83 % at least.
    assert_eq!(e["no_effect"], false);
    assert!(e["largest_change"].as_f64().unwrap() > 0.5, "{e}");
    assert!(e.get("cause").is_none(), "{e}");
}

/// A bad override path in a sweep is refused before anything runs.
#[test]
fn bad_sweep_paths_are_refused_before_running() {
    let out = dir("bad");
    let o = trackdyn(&[
        "sweep",
        CHAIN,
        "--out",
        out.to_str().unwrap(),
        "--set",
        "rig.StraightChain.tension=1",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("sweep_chain.ron") && err.contains("`tension` is not a field"),
        "{err}"
    );
    assert!(!out.exists(), "nothing was written");
}

/// Every study scenario, and every one of its cases, passes `trackdyn check`.
#[test]
fn every_study_case_checks() {
    let studies = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/studies");
    let mut n = 0;
    for f in files(&studies).iter().filter(|f| f.ends_with(".ron")) {
        let o = trackdyn(&["check", studies.join(f).to_str().unwrap()]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            o.status.success() && err.contains("sweep cases too"),
            "{f}: {err}"
        );
        n += 1;
    }
    assert!(n >= 9, "{n} study scenarios");
}

/// A folder mixing one run's case files with another's log (a rerun killed half-way, files
/// copied over) is refused by `sweep-merge`, naming the case; the files of one run merge.
#[test]
fn a_stale_mix_of_case_files_is_refused() {
    let d = dir("stale_mix");
    sweep(CHAIN, &d, &["--jobs", "1"]);
    let (a, b) = (
        d.join("tension_n-9000.mcap"),
        d.join("tension_n-15000.mcap"),
    );
    std::fs::copy(&b, &a).unwrap();
    let o = trackdyn(&["sweep-merge", d.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("case `tension_n-9000`'s files are not from one run"),
        "{err}"
    );
}

/// A sweep with cases missing (interrupted, or one shard alone) tabulates what it has,
/// lists the rest as `missing` in its table and says `incomplete`.
#[test]
fn an_incomplete_sweep_marks_its_missing_cases() {
    let d = dir("incomplete");
    sweep(CHAIN, &d, &["--jobs", "1", "--shard", "0/3"]);
    let report = trackdyn::output::sweep_report::build(std::slice::from_ref(&d), false).unwrap();
    assert_eq!(report.status, "incomplete");
    assert_eq!(report.cases.len(), 2);
    let missing: Vec<&str> = report.missing.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(missing.len(), 3, "{missing:?}");
    let md = report.markdown();
    assert!(
        md.contains("**Incomplete**: 3 of 5 cases have no results"),
        "{md}"
    );
    for name in &missing {
        assert!(
            md.lines()
                .any(|l| l.starts_with(&format!("| {name} |")) && l.contains("| missing |")),
            "{name} not marked in\n{md}"
        );
        assert!(
            report
                .csv()
                .lines()
                .any(|l| l.starts_with(&format!("{name},")) && l.contains(",missing"))
        );
    }
}

/// `--jobs` past the cores is capped with a warning (a million used to crash a worker and
/// hang the sweep).
#[test]
fn jobs_past_the_cores_are_capped() {
    let d = dir("jobs_capped");
    let o = trackdyn(&[
        "sweep",
        CHAIN,
        "--quiet",
        "--out",
        d.to_str().unwrap(),
        "--jobs",
        "1000000",
        "--shard",
        "0/5",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("warning: --jobs 1000000 capped at the"),
        "{err}"
    );
}
