//! One time loop serves `run` and `modal --at`: linearized at the same instant by `run`
//! (its summary's modal instant) and by the modal study, a parked half tank and a driven
//! one give the same modes — every eigenvalue equal to 1e-9 relative (the two reach the
//! instant with the same integrator, steps and clock; measured: equal to the last bit).

use crate::common;

use std::path::Path;
use std::sync::atomic::AtomicBool;
use trackdyn::scenario::Scenario;
use trackdyn::scenario::runner::run;
use trackdyn::scenario::study::modal_study;

/// The modes `run` and the modal study find at the scenario's one modal instant agree.
fn same_modes_from_run_and_modal(scenario: &Scenario, dir: &str) {
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join(dir);
    let (summary, _) = run(scenario, &out, &AtomicBool::new(false)).unwrap();
    let from_run = &summary.modal[0];
    let study = modal_study(scenario, &scenario.modal.instants_s).unwrap();
    let from_modal = &study.report.instants[0];
    assert_eq!(from_run.t, from_modal.t);
    assert_eq!(from_run.modes.len(), from_modal.modes.len());
    assert!(from_run.modes.len() > 50);
    for (a, b) in from_run.modes.iter().zip(&from_modal.modes) {
        for (x, y) in [(a.eig_re, b.eig_re), (a.eig_im, b.eig_im)] {
            assert!(
                (x - y).abs() <= 1e-9 * a.freq_hz.max(1.0),
                "mode {}: {} vs {}",
                a.index,
                x,
                y
            );
        }
        assert_eq!(a.class, b.class, "mode {}", a.index);
    }
}

#[test]
fn run_and_modal_at_give_the_same_modes() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/run_modal.ron");
    same_modes_from_run_and_modal(&Scenario::load(&path).unwrap(), "run_modal");
}

/// On a ride, where the controllers' time and the contacts make any difference of the
/// clock's rounding grow into another trajectory (with the clock reset to 0 after the
/// settle, `modal` and `run` of `smoke_short` at 4 s shared not one of their lowest six
/// modes). The smoke ride on the implicit engine, 0.3 s of it, linearized at its end.
#[test]
fn run_and_modal_at_give_the_same_modes_on_a_ride() {
    let scenario = common::implicit_smoke(0.3, vec![0.3]);
    same_modes_from_run_and_modal(&scenario, "run_modal_ride");
}
