//! `trackdyn road` and `trackdyn check` on road files: the JSON shape, the class of the
//! ride road, `--export` and its round trip through a `Profile` road, exit codes and
//! error messages.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use trackdyn::road::Road;

fn trackdyn(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_trackdyn"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap()
}

fn scratch_dir() -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("cli_road");
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn scratch(name: &str, text: &str) -> PathBuf {
    let p = scratch_dir().join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The JSON on stdout (nothing else) has the documented fields, and the class-E ride road
/// is reported as class E with the target alongside.
#[test]
fn road_json_reports_class_e() {
    let out = trackdyn(&["road", "roads/iso8608_e.ron", "--format", "json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("stdout is JSON only");
    assert_eq!(v["name"], "iso8608_e");
    assert_eq!(v["kind"], "iso8608");
    assert_eq!(v["class"], "E");
    assert_eq!(v["target"]["class"], "E");
    assert!((v["length_m"].as_f64().unwrap() - 317.5).abs() < 1e-9);
    for key in [
        "gd_n0_m3",
        "waviness",
        "gd_n0_free_w_m3",
        "fit_band_cpm",
        "welch",
        "octaves",
    ] {
        assert!(v.get(key).is_some(), "road JSON lacks `{key}`");
    }
    let w = v["waviness"].as_f64().unwrap();
    assert!((w - 2.0).abs() < 0.2, "fitted waviness {w}");
    for side in ["left", "right"] {
        let rms = v["rms_m"][side].as_f64().unwrap();
        assert!(rms > 0.01 && rms < 0.2, "{side} rms {rms}");
    }
    let psd = &v["psd"];
    let n = psd["n_cpm"].as_array().unwrap().len();
    assert!(n > 100);
    assert_eq!(psd["left"].as_array().unwrap().len(), n);
    assert_eq!(psd["right"].as_array().unwrap().len(), n);
}

/// The table for people names the class.
#[test]
fn road_table_names_the_class() {
    let out = trackdyn(&["road", "roads/iso8608_d_short.ron"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("ISO 8608 class D"), "{text}");
}

/// `--export` writes the documented header and one row per grid node; a `Profile` road
/// reading that file has the same heights (exact on the nodes, the same interpolant
/// between: 1e-12 m).
#[test]
fn export_round_trips_through_a_profile_road() {
    let csv = scratch_dir().join("d_short.csv");
    let out = trackdyn(&[
        "road",
        "roads/iso8608_d_short.ron",
        "--export",
        csv.to_str().unwrap(),
        "--format",
        "json",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("x_m,z_left_m,z_right_m"));
    assert_eq!(lines.count(), 2001, "0–40 m every 0.02 m");
    let road_file = scratch(
        "d_short_profile.ron",
        "Road(name: \"d_short_profile\", kind: Profile(csv: \"d_short.csv\"))",
    );
    let original = Road::load(Path::new("roads/iso8608_d_short.ron")).unwrap();
    let back = Road::load(&road_file).unwrap();
    for k in 0..=2000 {
        let x = k as f64 * 0.02;
        for y in [-1.27, 1.27] {
            assert_eq!(original.height(x, y), back.height(x, y), "node x = {x}");
        }
    }
    for k in 0..3000 {
        let x = 0.007 + k as f64 * 0.0131;
        for y in [-1.27, 0.3, 1.27] {
            assert!((original.height(x, y) - back.height(x, y)).abs() < 1e-12);
        }
    }
    let out = trackdyn(&["road", road_file.to_str().unwrap(), "--format", "json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["kind"], "profile");
}

/// A syntax error: exit 2, `file:line:col` on stderr, nothing on stdout.
#[test]
fn bad_road_file_exits_2_with_position() {
    let p = scratch(
        "bad_syntax.ron",
        "Road(\n    name: \"x\",\n    kind: Sine(amplitude_m: 0.04 wavelength_m: 1.0),\n)\n",
    );
    let out = trackdyn(&["road", p.to_str().unwrap(), "--format", "json"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    let e = stderr(&out);
    assert!(e.contains("bad_syntax.ron:3:"), "{e}");
    let out = trackdyn(&["check", p.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
}

/// Physical nonsense names the field path; a broken CSV names the CSV file and line.
#[test]
fn nonsense_names_the_field_or_the_csv_line() {
    let p = scratch(
        "bad_iso.ron",
        "Road(name: \"x\", kind: Iso8608(class: E, band_cpm: (0.5, 0.1), length_m: 100.0, \
         spacing_m: 0.2, seed: 1))",
    );
    let out = trackdyn(&["check", p.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let e = stderr(&out);
    assert!(
        e.contains("kind.Iso8608.band_cpm: n_min must be below n_max"),
        "{e}"
    );
    let p = scratch(
        "bad_spacing.ron",
        "Road(name: \"x\", kind: Iso8608(class: E, band_cpm: (0.01, 10.0), length_m: 100.0, \
         spacing_m: 0.2, seed: 1))",
    );
    let e = stderr(&trackdyn(&["check", p.to_str().unwrap()]));
    assert!(
        e.contains("kind.Iso8608.spacing_m: must be at most 1/(2·n_max)"),
        "{e}"
    );
    let p = scratch(
        "bad_sine.ron",
        "Road(name: \"x\", kind: Sine(amplitude_m: -0.1, wavelength_m: 0.0, start_m: 0.0, length_m: 5.0))",
    );
    let e = stderr(&trackdyn(&["check", p.to_str().unwrap()]));
    assert!(
        e.contains("kind.Sine.amplitude_m") && e.contains("kind.Sine.wavelength_m"),
        "{e}"
    );
    scratch("zigzag.csv", "x,z\n0,0\n1,0.1\n0.5,0.2\n");
    let p = scratch(
        "zigzag.ron",
        "Road(name: \"z\", kind: Profile(csv: \"zigzag.csv\"))",
    );
    let out = trackdyn(&["check", p.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let e = stderr(&out);
    assert!(
        e.contains("zigzag.csv:4:1: x must increase strictly"),
        "{e}"
    );
}

/// `check` recognizes every road file.
#[test]
fn check_accepts_the_road_files() {
    for name in ["flat", "sine_meshing", "iso8608_e", "iso8608_d_short"] {
        let out = trackdyn(&["check", &format!("roads/{name}.ron")]);
        assert!(out.status.success(), "{name}: {}", stderr(&out));
        assert!(stderr(&out).contains(&format!("ok (road `{name}`")));
    }
}

/// `--plot` writes an SVG with both tracks and the class boundaries in its legend.
#[test]
fn plot_writes_an_svg() {
    let svg = scratch_dir().join("e.svg");
    let _ = std::fs::remove_file(&svg);
    let out = trackdyn(&[
        "road",
        "roads/iso8608_e.ron",
        "--plot",
        svg.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<svg") || text.contains("<svg"));
    for label in ["left track", "right track", "D/E boundary", "E/F boundary"] {
        assert!(text.contains(label), "plot lacks `{label}`");
    }
}
