//! Inputs that must be refused: every file in `tests/data/bad/` gives exit code 2 from
//! `trackdyn check`, names its file and the place (`line:col` or the field path) and says
//! the rule it breaks (the table below holds each file's expected text), without a panic.
//! And random mutations of every shipped model, road and scenario never make a loader
//! panic: each either loads or is refused with an error naming the mutated file.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestCaseError, TestRunner};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;
use trackdyn::input::InputError;

/// Where an error says the problem is.
#[derive(Debug, Clone, Copy)]
enum Place {
    /// `file.ron:LINE:COL:` (syntax, unknown fields, wrong types).
    LineCol,
    /// The field's path, followed by the rule (`hull.mass_kg: must be ...`).
    Field(&'static str),
}
use Place::{Field, LineCol};

/// File in `tests/data/bad/` → where its error points and the text it must contain (for
/// a field: the rule after `field: `).
#[rustfmt::skip]
const EXPECTED: &[(&str, Place, &str)] = &[
    // syntax
    ("model_syntax_missing_comma.ron", LineCol, "model_syntax_missing_comma.ron:8:9: Expected comma"),
    ("model_syntax_unit_in_number.ron", LineCol, "model_syntax_unit_in_number.ron:7:26: Expected comma"),
    ("road_syntax_unclosed.ron", LineCol, "road_syntax_unclosed.ron:7:1: Unexpected end of RON"),
    ("scenario_syntax_unterminated_string.ron", LineCol, "scenario_syntax_unterminated_string.ron:5:26: Expected end of string"),
    // wrong types
    ("model_type_teeth_text.ron", LineCol, "model_type_teeth_text.ron:21:16: Expected integer"),
    ("model_type_shoe_count_text.ron", LineCol, "model_type_shoe_count_text.ron:84:22: Expected integer"),
    ("road_type_seed_string.ron", LineCol, "road_type_seed_string.ron:6:25: Expected integer"),
    ("scenario_type_half_vehicle_number.ron", LineCol, "scenario_type_half_vehicle_number.ron:8:23: Expected boolean"),
    // unknown fields
    ("model_unknown_field_unit_suffix.ron", LineCol, "model_unknown_field_unit_suffix.ron:41:31: Unexpected field named `stiffness_n_per_mm`"),
    ("road_unknown_field.ron", LineCol, "road_unknown_field.ron:5:16: Unexpected field named `track_width`"),
    ("scenario_unknown_field.ron", LineCol, "scenario_unknown_field.ron:9:10: Unexpected field named `setle`"),
    // missing fields
    ("model_missing_field.ron", LineCol, "model_missing_field.ron:9:5: Unexpected missing field named `cg_m`"),
    ("road_missing_field.ron", LineCol, "road_missing_field.ron:5:80: Unexpected missing field named `length_m`"),
    ("scenario_missing_field.ron", LineCol, "scenario_missing_field.ron:5:63: Unexpected missing field named `ground_z_m`"),
    // out of range
    ("model_negative_hull_mass.ron", Field("hull.mass_kg"), "must be a positive number, got -20800"),
    ("model_stations_per_rim.ron", Field("contact.stations_per_rim"), "must be 1 to 4, got 6"),
    ("model_ground_samples.ron", Field("track.pad.ground_samples_along"), "must be 1 to 16, got 200"),
    ("model_friction_transition.ron", Field("contact.shoe_ground.friction.transition_velocity_mps"), "must exceed the stiction velocity 0.2 m/s, got 0.1"),
    ("model_inertia_triangle.ron", Field("hull.inertia_kg_m2.z"), "178000 kg·m² exceeds the sum of the other two principal moments, 85800"),
    ("road_waviness.ron", Field("kind.Iso8608.waviness"), "must be in (0, 6] (2 in ISO 8608), got 8"),
    ("road_grade.ron", Field("trend.grade"), "must be a grade in (−1, 1) m/m, got 1.5"),
    ("road_lead_in_km.ron", Field("kind.Iso8608.spacing_m"), "gives 100000005000 samples over 2000000100 m of lead-in and length (at most 20000000)"),
    ("scenario_rho_inf.ron", Field("step.Implicit.rho_inf"), "must be within [0, 1]"),
    ("scenario_drive_times.ron", Field("drive.target_mps[1]"), "times must increase, got 1 after 5"),
    ("scenario_negative_duration.ron", Field("duration_s"), "must be zero or positive, got -4"),
    // steps that are not numbers, negative, or too small for the clock to advance (they used to
    // skip the settle, run backwards, or hang)
    ("scenario_settle_step_nan.ron", Field("settle.step.Implicit.dt_s"), "must be a positive number, got NaN"),
    ("scenario_settle_step_negative.ron", Field("settle.step.Explicit.dt_s"), "must be a positive number, got -0.0001"),
    ("scenario_step_clock_stalls.ron", Field("step.Implicit.dt_s"), "1e-300 s is too small for the clock to advance: the run ends at 7 s, where a step must be at least 1.6e-9 s"),
    ("scenario_step_too_many.ron", Field("step.Explicit.dt_s"), "1e-8 s would take 2.0e9 steps to the run's end at 20 s (at most 1e9)"),
    // impossible geometry
    ("model_idler_inside_road_wheel.ron", Field("stations[0]"), "overlaps idler: centres 0.0000 m apart, radii add up to 0.5700 m"),
    ("model_shoe_count.ron", Field("track.shoes"), "the left track cannot be wrapped: 60 shoes cannot close the loop within the idler travel [-0.150, +0.150] m"),
    ("model_sprocket_pitch_radius.ron", Field("sprocket.pitch_radius_m"), "must fit the chain: pitch/(2 sin(π/teeth)) = 0.27047 m for 11 teeth and pitch 0.1524 m, got 0.3"),
    ("model_dual_gap.ron", Field("road_wheel.wheel.rims.Dual.gap_m"), "must lie between 0 and the width 0.355 m, got 0.4"),
    ("model_guide_horn_wide.ron", Field("track.pad.guide_horn.width_m"), "must fit the gap of idler.wheel.rims (0.09 m), got 0.12"),
    ("model_travel_off_centre.ron", Field("idler.travel_min_m"), "the travel must contain the nominal centre"),
    ("model_support_roll_far.ron", Field("track.shoe.pitch_m"), "the wheels span 5.186 × 735397.874 m: a track round them could take up to 9650959 shoes of pitch 0.1524 m, at most 1000"),
    // unit mistakes
    ("model_shoe_mass_grams.ron", Field("track.shoe.mass_kg"), "15000 kg in its pitch × pad width × the pad's faces (guide horn included) of 0.0071 m³ is 2106704 kg/m³, denser than any material"),
    ("model_wheel_mass_grams.ron", Field("road_wheel.wheel.mass_kg"), "35000 kg in a cylinder of its radius and width of 0.1142 m³ is 306471 kg/m³, denser than any material"),
    ("model_negative_pad_offset.ron", Field("track.pad.ground_face_offset_m"), "must be zero or positive, got -0.0885"),
    ("model_travel_mm.ron", Field("idler.travel_max_m"), "the travel [-150, 150] m must be shorter than the idler's distance to the sprocket, 4.610 m"),
    ("scenario_ground_mm.ron", Field("rig.Vehicle.ground_z_m"), "must lie within 0.25 m of the shoes' ground face at the design position, z = -0.8200 m"),
    // the refusals of issue 11 item 6: a zero-rate torsion bar or Spring tensioner, stick on a
    // wheel pair, a pair period of zero, a road of another track width, steps and drives the
    // pair finding cannot follow
    ("model_arm_spring_zero.ron", Field("road_wheel.spring.stiffness_nm_per_rad"), "must be a positive number: a torsion bar of zero rate cannot hold the wheel down"),
    ("model_tensioner_spring_zero.ron", Field("idler.tensioner.stiffness_n_per_m"), "must be a positive number, got 0"),
    ("model_stick_on_wheel_pair.ron", Field("contact.shoe_road_wheel.stick"), "only contact.shoe_ground uses stick"),
    ("model_pair_period_zero.ron", Field("contact.pair_period_s"), "must be a positive number, got 0"),
    ("scenario_road_width.ron", Field("rig.Vehicle.road"), "the road's track_width_m 2.6 m (tests/data/bad/../road_wide_2600.ron) must equal the vehicle's track spacing 2·|track_y_m| = 2.54 m"),
    ("scenario_step_parked.ron", Field("step.Implicit.dt_s"), "pairs are found every 1.000e-2 s, in which a shoe at up to 2.00 m/s (parked: 2 m/s) travels 20.00 mm, not less than the contact prediction distance 10.00 mm"),
    ("scenario_step_ride.ron", Field("step.Explicit.dt_s"), "pairs are found every 2.000e-3 s, in which a shoe at up to 9.50 m/s (2 × 1.5 × the drive's top target speed + 2 m/s) travels 19.00 mm"),
    ("scenario_drive_too_fast.ron", Field("model.contact.pair_period_s"), "pairs are found every 2.000e-4 s, in which a shoe at up to 92.00 m/s (2 × 1.5 × the drive's top target speed + 2 m/s) travels 18.40 mm"),
    // scenarios referring to bad or missing files; a sweep too large; a target tension with no
    // force to solve for
    ("scenario_bad_model.ron", Field("rig.Vehicle.model"), "tests/data/bad/model_syntax_missing_comma.ron:8:9: Expected comma"),
    ("scenario_missing_model.ron", Field("rig.Vehicle.model"), "tests/data/bad/no_such_model.ron: cannot read"),
    ("scenario_bad_road.ron", Field("rig.Vehicle.road"), "tests/data/bad/road_waviness.ron: kind.Iso8608.waviness: must be in (0, 6]"),
    ("road_profile_missing_csv.ron", Field("kind.Profile.csv"), "tests/data/bad/no_such_profile.csv: cannot read"),
    ("scenario_sweep_grid_huge.ron", Field("sweep.combine"), "a Grid of 100000 cases, at most 10000"),
    ("scenario_target_design_length.ron", Field("rig.Vehicle.target_tension_n"), "needs a tensioner set by its force (ConstantForce or Spring), not DesignLength"),
];

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn bad_dir() -> PathBuf {
    root().join("tests/data/bad")
}

/// The table and the directory list the same files.
#[test]
fn every_bad_file_has_its_expected_message() {
    let on_disk: BTreeSet<String> = std::fs::read_dir(bad_dir())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".ron"))
        .collect();
    let listed: BTreeSet<String> = EXPECTED.iter().map(|(f, ..)| f.to_string()).collect();
    assert_eq!(
        listed.len(),
        EXPECTED.len(),
        "a file is listed twice in EXPECTED"
    );
    let missing: Vec<_> = on_disk.difference(&listed).collect();
    let stale: Vec<_> = listed.difference(&on_disk).collect();
    assert!(
        missing.is_empty() && stale.is_empty(),
        "not in EXPECTED: {missing:?}; in EXPECTED, not on disk: {stale:?}"
    );
    assert!(on_disk.len() >= 30, "{} bad files", on_disk.len());
}

/// `LINE:COL:` right after a RON file's name: `name.ron:12:5:`.
fn has_line_col(err: &str) -> bool {
    err.split(".ron:").skip(1).any(|rest| {
        let mut parts = rest.splitn(3, ':');
        let digits = |p: Option<&str>| {
            p.is_some_and(|p| !p.is_empty() && p.bytes().all(|c| c.is_ascii_digit()))
        };
        digits(parts.next()) && digits(parts.next()) && parts.next().is_some()
    })
}

/// Each file is refused by `trackdyn check` with exit code 2, its name, the place and
/// the rule; no panic.
#[test]
fn bad_files_are_refused_with_file_place_and_rule() {
    let mut failures = Vec::new();
    for (file, place, expected) in EXPECTED {
        let rel = format!("tests/data/bad/{file}");
        let out = Command::new(env!("CARGO_BIN_EXE_trackdyn"))
            .args(["check", &rel])
            .current_dir(root())
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        let mut why = Vec::new();
        if out.status.code() != Some(2) {
            why.push(format!("exit code {:?}, not 2", out.status.code()));
        }
        if err.contains("panicked") {
            why.push("panicked".into());
        }
        if !err.contains(&rel) {
            why.push("does not name the file".into());
        }
        match place {
            LineCol if !has_line_col(&err) => why.push("no file:line:col".into()),
            LineCol if !err.contains(expected) => why.push(format!("lacks `{expected}`")),
            Field(f) if !err.contains(&format!("{f}: {expected}")) => {
                why.push(format!("lacks `{f}: {expected}`"))
            }
            _ => {}
        }
        if !why.is_empty() {
            failures.push(format!(
                "{file}: {}\n    stderr: {}",
                why.join("; "),
                err.trim()
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

// ---- random mutations of the shipped files -------------------------------------------

/// Mutations per file kind (models, roads, scenarios).
const CASES: u32 = 64;

/// One edit of a file's text. Positions are taken modulo the text's size, so a
/// mutation fits any file.
#[derive(Debug, Clone)]
enum Mutation {
    /// Delete `len` bytes from `at`.
    Delete { at: usize, len: usize },
    /// Write line `line` twice.
    DuplicateLine { line: usize },
    /// Replace the `which`-th number with `with`.
    ReplaceNumber { which: usize, with: String },
    /// Swap the `a`-th and `b`-th tokens (words, numbers, strings, punctuation).
    SwapTokens { a: usize, b: usize },
    /// Keep the first `at` bytes.
    Truncate { at: usize },
}

/// The largest char boundary at or before `i`.
fn floor_boundary(s: &str, i: usize) -> usize {
    let mut i = i.min(s.len());
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// Byte ranges of the tokens of RON text: quoted strings, words (identifiers and
/// numbers, with `.`, `+`, `-`), and single other non-space characters.
fn tokens(s: &str) -> Vec<(usize, usize)> {
    let word = |c: char| c.is_alphanumeric() || "_.+-".contains(c);
    let mut out = Vec::new();
    let mut it = s.char_indices().peekable();
    while let Some((i, c)) = it.next() {
        let mut end = i + c.len_utf8();
        if c == '"' {
            for (j, d) in it.by_ref() {
                end = j + d.len_utf8();
                if d == '"' {
                    break;
                }
            }
        } else if word(c) {
            while let Some(&(j, d)) = it.peek() {
                if !word(d) {
                    break;
                }
                end = j + d.len_utf8();
                it.next();
            }
        } else if c.is_whitespace() {
            continue;
        }
        out.push((i, end));
    }
    out
}

fn is_number(t: &str) -> bool {
    t.trim_start_matches(['-', '+'])
        .starts_with(|c: char| c.is_ascii_digit())
}

fn apply(text: &str, m: &Mutation) -> String {
    let n = text.len().max(1);
    match m {
        Mutation::Delete { at, len } => {
            let a = floor_boundary(text, at % n);
            let b = floor_boundary(text, a + len);
            format!("{}{}", &text[..a], &text[b..])
        }
        Mutation::DuplicateLine { line } => {
            let lines: Vec<&str> = text.split_inclusive('\n').collect();
            let k = line % lines.len().max(1);
            let mut out = String::new();
            for (i, l) in lines.iter().enumerate() {
                out.push_str(l);
                if i == k {
                    out.push_str(l);
                }
            }
            out
        }
        Mutation::ReplaceNumber { which, with } => {
            let numbers: Vec<(usize, usize)> = tokens(text)
                .into_iter()
                .filter(|&(a, b)| is_number(&text[a..b]))
                .collect();
            match numbers.get(which % numbers.len().max(1)) {
                Some(&(a, b)) => format!("{}{with}{}", &text[..a], &text[b..]),
                None => text.to_string(),
            }
        }
        Mutation::SwapTokens { a, b } => {
            let t = tokens(text);
            if t.len() < 2 {
                return text.to_string();
            }
            let (i, j) = (a % t.len(), b % t.len());
            let (lo, hi) = (t[i.min(j)], t[i.max(j)]);
            if lo == hi {
                return text.to_string();
            }
            format!(
                "{}{}{}{}{}",
                &text[..lo.0],
                &text[hi.0..hi.1],
                &text[lo.1..hi.0],
                &text[lo.0..lo.1],
                &text[hi.1..]
            )
        }
        Mutation::Truncate { at } => text[..floor_boundary(text, at % n)].to_string(),
    }
}

/// Numbers a careless or hostile edit might leave: signs, zero, extremes, non-numbers.
fn number_text() -> impl Strategy<Value = String> {
    prop_oneof![
        prop::sample::select(vec![
            "-1.0",
            "0",
            "0.0",
            "-0.0",
            "1e308",
            "-1e308",
            "1e-320",
            "NaN",
            "inf",
            "-inf",
            "18446744073709551615",
            "18446744073709551616",
            "99999999999",
            "1e9",
            "-7",
            "1.0.0",
            "0x1F",
            "1_000",
        ])
        .prop_map(String::from),
        any::<f64>().prop_map(|v| format!("{v:?}")),
        any::<i64>().prop_map(|v| v.to_string()),
        (-1e4f64..1e4).prop_map(|v| format!("{v}")),
    ]
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), 1usize..64).prop_map(|(at, len)| Mutation::Delete { at, len }),
        any::<usize>().prop_map(|line| Mutation::DuplicateLine { line }),
        (any::<usize>(), number_text())
            .prop_map(|(which, with)| Mutation::ReplaceNumber { which, with }),
        (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Mutation::SwapTokens { a, b }),
        any::<usize>().prop_map(|at| Mutation::Truncate { at }),
    ]
}

fn ron_files(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .collect();
    v.sort();
    v
}

/// A copy of the shipped `models/`, `roads/`, `scenarios/` and `scenarios/studies/` under
/// the test's temp folder `kind`, so mutated scenarios find their models and roads.
fn mirror(kind: &str) -> PathBuf {
    let to = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("bad_input")
        .join(kind);
    for dir in ["models", "roads", "scenarios", "scenarios/studies"] {
        std::fs::create_dir_all(to.join(dir)).unwrap();
        for entry in std::fs::read_dir(root().join(dir)).unwrap() {
            let p = entry.unwrap().path();
            if p.is_file() {
                std::fs::copy(&p, to.join(dir).join(p.file_name().unwrap())).unwrap();
            }
        }
    }
    to
}

fn config() -> Config {
    fn env<T: std::str::FromStr>(name: &str) -> Option<T> {
        std::env::var(name).ok().and_then(|s| s.parse().ok())
    }
    Config {
        // `BAD_INPUT_CASES`, `BAD_INPUT_SEED`: more cases or other mutations by hand.
        cases: env("BAD_INPUT_CASES").unwrap_or(CASES),
        // A fixed seed: the same mutations on every run (CI), another seed explores more.
        rng_seed: RngSeed::Fixed(env("BAD_INPUT_SEED").unwrap_or(8608)),
        failure_persistence: None,
        ..Config::default()
    }
}

/// Mutates one of `originals` (relative to the repository) into `mirror/<its folder>/
/// mutated.ron` and loads it with `load`: no panic, and an error names the file.
fn never_panics(kind: &str, originals: Vec<PathBuf>, load: fn(&Path) -> Result<(), InputError>) {
    let mirror = mirror(kind);
    let texts: Vec<(PathBuf, String)> = originals
        .iter()
        .map(|p| {
            let rel = p.strip_prefix(root()).unwrap();
            let target = mirror.join(rel.parent().unwrap()).join("mutated.ron");
            (target, std::fs::read_to_string(p).unwrap())
        })
        .collect();
    let strategy = (0..texts.len(), mutation());
    let mut runner = TestRunner::new(config());
    let result = runner.run(&strategy, |(k, m)| {
        let (target, text) = &texts[k];
        std::fs::write(target, apply(text, &m)).unwrap();
        if std::env::var_os("BAD_INPUT_TRACE").is_some() {
            eprintln!("{} {m:?}", originals[k].display());
        }
        let loaded = std::panic::catch_unwind(|| load(target));
        let name = target.display().to_string();
        match loaded {
            Err(_) => Err(TestCaseError::fail(format!(
                "{} with {m:?} panicked",
                originals[k].display()
            ))),
            Ok(Err(e)) if !e.to_string().contains(&name) => Err(TestCaseError::fail(format!(
                "{} with {m:?}: the error does not name {name}: {e}",
                originals[k].display()
            ))),
            Ok(Err(InputError::Syntax { line: 0, .. } | InputError::Syntax { col: 0, .. })) => {
                Err(TestCaseError::fail(format!(
                    "{} with {m:?}: a syntax error at line or column 0",
                    originals[k].display()
                )))
            }
            Ok(_) => Ok(()),
        }
    });
    if let Err(e) = result {
        panic!("{e}");
    }
}

#[test]
fn mutated_models_never_panic_the_loader() {
    never_panics("models", ron_files(&root().join("models")), |p| {
        trackdyn::model::vehicle::VehicleSpec::load(p).map(|_| ())
    });
}

#[test]
fn mutated_roads_never_panic_the_loader() {
    never_panics("roads", ron_files(&root().join("roads")), |p| {
        trackdyn::road::Road::load(p).map(|_| ())
    });
}

#[test]
fn mutated_scenarios_never_panic_the_loader() {
    let mut files = ron_files(&root().join("scenarios"));
    files.extend(ron_files(&root().join("scenarios/studies")));
    never_panics("scenarios", files, |p| {
        trackdyn::scenario::Scenario::load(p).map(|_| ())
    });
}

/// Endless and oversized input files are refused after at most 64 MiB read, with exit 2
/// and the file named: `check /dev/zero` used to take 8 GB in 30 s.
#[cfg(unix)]
#[test]
fn endless_and_oversized_inputs_are_refused() {
    let check = |path: &Path| {
        Command::new(env!("CARGO_BIN_EXE_trackdyn"))
            .args(["check", path.to_str().unwrap()])
            .output()
            .unwrap()
    };
    let o = check(Path::new("/dev/zero"));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("/dev/zero: larger than 64 MiB"), "{err}");
    // A scenario whose model is endless is refused the same way, through its field.
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("bad_input_endless");
    std::fs::create_dir_all(&dir).unwrap();
    let scenario = dir.join("endless_model.ron");
    std::fs::write(
        &scenario,
        r#"Scenario(name: "endless", rig: Vehicle(model: "/dev/zero", ground_z_m: -0.82))"#,
    )
    .unwrap();
    let o = check(&scenario);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("rig.Vehicle.model") && err.contains("larger than 64 MiB"),
        "{err}"
    );
}

/// An I/O error names its file and says its cause once (`error: {e:#}` used to print the
/// OS error twice).
#[test]
fn an_io_error_names_the_file_and_its_cause_once() {
    let o = Command::new(env!("CARGO_BIN_EXE_trackdyn"))
        .args(["check", "/nonexistent/model.ron"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("/nonexistent/model.ron: cannot read"), "{err}");
    assert_eq!(err.matches("(os error 2)").count(), 1, "{err}");
}

/// Random mutations of a road profile CSV never make its reader panic: it reads, or it is
/// refused with an error naming the file.
#[test]
fn mutated_profile_csvs_never_panic_the_reader() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("bad_input/csv");
    std::fs::create_dir_all(&dir).unwrap();
    let target = dir.join("mutated.csv");
    let name = target.display().to_string();
    let mut text = String::from("x_m,z_left_m,z_right_m\n");
    for i in 0..60 {
        let x = 0.05 * f64::from(i);
        text += &format!("{x},{},{}\n", 1e-3 * x.sin(), -2e-3 * x.cos());
    }
    let mut runner = TestRunner::new(config());
    let result = runner.run(&mutation(), |m| {
        std::fs::write(&target, apply(&text, &m)).unwrap();
        match std::panic::catch_unwind(|| trackdyn::road::profile::read_csv(&target)) {
            Err(_) => Err(TestCaseError::fail(format!("{m:?} panicked"))),
            Ok(Err(e)) if !e.to_string().contains(&name) => Err(TestCaseError::fail(format!(
                "{m:?}: the error does not name {name}: {e}"
            ))),
            Ok(_) => Ok(()),
        }
    });
    if let Err(e) = result {
        panic!("{e}");
    }
}
