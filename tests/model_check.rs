//! `trackdyn check` on vehicle model files: physical nonsense is refused with the field's
//! path and the rule broken, RON errors with file:line:col, exit code 2.

use std::path::{Path, PathBuf};
use std::process::Command;

fn default_model() -> String {
    std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("models/atv_default_tank.ron"),
    )
    .unwrap()
}

fn check(name: &str, text: &str) -> (Option<i32>, String) {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("model_check");
    std::fs::create_dir_all(&dir).unwrap();
    let p: PathBuf = dir.join(name);
    std::fs::write(&p, text).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_trackdyn"))
        .arg("check")
        .arg(&p)
        .output()
        .unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn the_shipped_models_pass() {
    for m in ["atv_default_tank.ron", "atv_modified_tank.ron"] {
        let text =
            std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("models").join(m))
                .unwrap();
        let (code, err) = check(m, &text);
        assert_eq!(code, Some(0), "{m}: {err}");
    }
}

#[test]
fn negative_mass_is_refused() {
    let text = default_model().replacen("mass_kg: 35.0", "mass_kg: -35.0", 1);
    let (code, err) = check("negative_mass.ron", &text);
    assert_eq!(code, Some(2));
    assert!(
        err.contains("road_wheel.wheel.mass_kg: must be a positive number, got -35"),
        "{err}"
    );
}

#[test]
fn a_road_wheel_overlapping_the_idler_is_refused() {
    let text = default_model().replace(
        "(wheel_m: (x: 3.761, z: -0.396)",
        "(wheel_m: (x: 4.300, z: -0.200)",
    );
    let (code, err) = check("overlap.ron", &text);
    assert_eq!(code, Some(2));
    assert!(err.contains("stations[0]: overlaps idler"), "{err}");
}

#[test]
fn a_shoe_count_that_cannot_close_the_loop_is_refused() {
    let text = default_model().replace("shoes: Auto,", "shoes: Count(60),");
    let (code, err) = check("sixty_shoes.ron", &text);
    assert_eq!(code, Some(2));
    assert!(
        err.contains("track.shoes") && err.contains("60 shoes cannot close the loop"),
        "{err}"
    );
}

#[test]
fn ron_errors_give_file_line_and_column() {
    let text = default_model().replacen("mass_kg: 20800.0,", "mass_kg: 20800.0,,", 1);
    let (code, err) = check("syntax.ron", &text);
    assert_eq!(code, Some(2));
    let line = default_model()
        .lines()
        .position(|l| l.contains("mass_kg: 20800.0,"))
        .unwrap()
        + 1;
    assert!(err.contains(&format!("syntax.ron:{line}:")), "{err}");
}

/// The width choices of issue 10: a horn wider than a dual wheel's gap, a gap wider than
/// the wheel, a station count out of range, and a spring tensioner without a rate.
#[test]
fn width_and_tensioner_choices_are_checked() {
    let cases = [
        (
            "guide_horn: (width_m: 0.090",
            "guide_horn: (width_m: 0.120",
            "track.pad.guide_horn.width_m: must fit the gap of road_wheel.wheel.rims",
        ),
        (
            "rims: Dual(gap_m: 0.090)",
            "rims: Dual(gap_m: 0.400)",
            "rims.Dual.gap_m: must lie between 0 and the width",
        ),
        (
            "stations_per_rim: 2",
            "stations_per_rim: 5",
            "contact.stations_per_rim: must be 1 to 4, got 5",
        ),
        (
            "stiffness_n_per_m: 2.75e5",
            "stiffness_n_per_m: 0.0",
            "idler.tensioner.stiffness_n_per_m: must be a positive number",
        ),
    ];
    for (i, (from, to, message)) in cases.iter().enumerate() {
        let text = default_model().replacen(from, to, 1);
        assert_ne!(text, default_model(), "case {i}: `{from}` is in the model");
        let (code, err) = check(&format!("width_{i}.ron"), &text);
        assert_eq!(code, Some(2), "case {i}: {err}");
        assert!(err.contains(message), "case {i}: {err}");
    }
}
