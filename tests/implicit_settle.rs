//! The implicit settle against the explicit baseline on the study's default tank at
//! 15 kN (`atv_default_constant_15kN`): the same static state — span tensions within
//! 0.05 % — and every classified upper-run mode within 0.5 % (the acceptance)
//! of the explicit scheme's (semi-implicit Euler at its stability step, 2e-5 s).
//! Measured, both settles ending with the static Newton iteration: tensions 8243.34 /
//! 8358.77 N explicit, 8243.35 / 8358.78 N implicit (+1e-6); modes within 0.0001 %
//! (relaxation alone: 8244.68 / 8359.26 against 8245.11 / 8359.41 N, modes within
//! 0.0044 %).

use std::collections::HashMap;
use std::path::Path;
use trackdyn::engine::integrator::StepSection;
use trackdyn::scenario::Scenario;
use trackdyn::scenario::study::modal_study;

#[test]
fn implicit_settle_gives_the_explicit_statics_and_modes() {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/atv_default_constant_15kN.ron");
    let implicit = Scenario::load(&path).unwrap();
    assert!(matches!(implicit.step, StepSection::Implicit { .. }));
    let mut explicit = implicit.clone();
    explicit.step = StepSection::Explicit { dt_s: None };
    let [a, b] = [&explicit, &implicit].map(|s| modal_study(s, &[]).unwrap());
    let (sa, sb) = (&a.report.instants[0], &b.report.instants[0]);
    for (x, y) in sa.spans.iter().zip(&sb.spans) {
        eprintln!(
            "span {}: {:.2} / {:.2} N",
            x.index, x.tension_n, y.tension_n
        );
        let d = (y.tension_n - x.tension_n).abs() / x.tension_n;
        assert!(
            d < 5e-4,
            "span {}: {} vs {} N",
            x.index,
            x.tension_n,
            y.tension_n
        );
    }
    let classified = |modes: &[trackdyn::modal::Mode]| {
        modes
            .iter()
            .filter(|m| m.span.is_some() || m.harmonic.is_some())
            .map(|m| ((format!("{:?}", m.class), m.span, m.harmonic), m.freq_hz))
            .collect::<HashMap<_, _>>()
    };
    let (ma, mb) = (classified(&sa.modes), classified(&sb.modes));
    assert!(ma.len() > 50, "{} classified modes", ma.len());
    let worst = ma
        .iter()
        .filter_map(|(k, fa)| mb.get(k).map(|fb| (fb - fa).abs() / fa))
        .fold(0.0, f64::max);
    eprintln!("modes within {:.4} %", 100.0 * worst);
    for (key, fa) in &ma {
        let fb = mb
            .get(key)
            .unwrap_or_else(|| panic!("{key:?} not found implicitly"));
        assert!((fb - fa).abs() < 5e-3 * fa, "{key:?}: {fa} vs {fb} Hz");
    }
}
