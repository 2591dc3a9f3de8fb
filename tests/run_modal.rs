//! One time loop serves `run` and `modal --at`: a parked half tank (settled 2 s, then
//! 0.2 s on) linearized at t = 0.2 s by `run` (its summary's modal instant) and by the
//! modal study gives the same modes — every eigenvalue equal to 1e-9 relative (the two
//! reach the instant with the same integrator and steps; only the clock's origin differs).

use std::path::Path;
use std::sync::atomic::AtomicBool;
use trackdyn::scenario::Scenario;
use trackdyn::scenario::runner::run;
use trackdyn::scenario::study::modal_study;

#[test]
fn run_and_modal_at_give_the_same_modes() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/run_modal.ron");
    let scenario = Scenario::load(&path).unwrap();
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("run_modal");
    let (summary, _) = run(&scenario, &out, &AtomicBool::new(false)).unwrap();
    let from_run = &summary.modal[0];
    let study = modal_study(&scenario, &[0.2]).unwrap();
    let from_modal = &study.report.instants[0];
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
