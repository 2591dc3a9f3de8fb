//! The ATV tank's statics and static modes (docs/src/reference/study.md), end to end: wrap, settle
//! under gravity and the tensioner force with the sprocket held, linearize at the settled
//! state, classify the upper run's modes.
//!
//! Statics invariants: the ground carries the weight (0.5 %; after the static Newton
//! iteration to the bound its residual sets); the settled residual is small (largest net
//! force on a body below 1e-3 of the weight, 1e-6 after Newton); the tension is uniform
//! along each free span (±3 % of its mean); the idler is in balance along its slide
//! between the tensioner and the pulls of the two runs leaving it (1 %).
//! Modes: every required (family, span, harmonic) is found by the classification alone,
//! and the vertical bending harmonics 1–10 (span 1) and 1–6 (span 2) lie within 5 % of
//! the discrete vertical model at the simulated span tension (harmonic 1 the farthest on
//! span 1, −4.8 %: how the wheels hold the span's ends matters most to it); lateral
//! bending h2–h10 within 11 % of the discrete lateral model, which has no support roll
//! (measured −10.3 to +1.4 %, the even harmonics h4 and h6 lowest); torsion harmonics
//! 1–10 within 3 % of the loop on its contacts' roll springs.

use std::path::Path;
use trackdyn::modal::{Mode, ModeClass};
use trackdyn::output::AnalyticReport;
use trackdyn::scenario::Scenario;
use trackdyn::scenario::study::{ModalStudy, modal_study};

fn study(name: &str) -> ModalStudy {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(name);
    modal_study(&Scenario::load(&path).unwrap(), &[]).unwrap()
}

/// The discrete vertical model's frequencies of `span` in an instant's analytic models.
fn discrete_vertical_hz(models: &AnalyticReport, span: usize) -> &[f64] {
    &models
        .spans
        .iter()
        .find(|x| x.index == span)
        .unwrap()
        .discrete_vertical_hz
}

fn find(modes: &[Mode], class: ModeClass, span: Option<usize>, harmonic: usize) -> &Mode {
    let found: Vec<&Mode> = modes
        .iter()
        .filter(|m| m.class == class && m.span == span && m.harmonic == Some(harmonic))
        .collect();
    assert_eq!(
        found.len(),
        1,
        "{class:?} span {span:?} harmonic {harmonic}: {} modes carry the label",
        found.len()
    );
    found[0]
}

#[test]
fn default_tank_at_15_kn() {
    let s = study("atv_default_constant_15kN.ron");
    let settle = s.settle.as_ref().unwrap();
    eprintln!(
        "weight {:.1} N, ground {:.1} N, residual {:.2e}",
        settle.total_weight_n, settle.ground_force_n, settle.residual
    );
    assert!(
        (settle.ground_force_n / settle.total_weight_n - 1.0).abs() < 0.005,
        "ground force {} vs weight {}",
        settle.ground_force_n,
        settle.total_weight_n
    );
    assert!(
        settle.residual < 1e-3,
        "residual {} on {}",
        settle.residual,
        settle.residual_body
    );
    // Newton's static iteration after the relaxation reaches its 1e-6 of the weight, and
    // the ground then carries the weight to what that allows: the bodies' net forces add
    // up to the ground's and gravity's (the internal ones cancel in pairs), so
    // |ground − weight| ≤ n·max|F| for the n bodies.
    let newton = settle.newton.expect("the settle runs Newton by default");
    assert!(newton.converged, "{newton:?}");
    assert!(settle.residual <= 1e-6, "residual {}", settle.residual);
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/atv_default_constant_15kN.ron");
    let bodies = Scenario::load(&path)
        .unwrap()
        .prepare()
        .unwrap()
        .mechanism
        .n_bodies();
    assert!(
        (settle.ground_force_n - settle.total_weight_n).abs()
            <= bodies as f64 * settle.residual_force_n,
        "ground {} N, weight {} N, {bodies} bodies at most {} N off",
        settle.ground_force_n,
        settle.total_weight_n,
        settle.residual_force_n
    );
    assert_eq!(settle.spans.len(), 2);
    for sp in &settle.spans {
        let t = sp.span.tension_n;
        eprintln!(
            "span {}: {} shoes, {:.1} N ({:.1} … {:.1})",
            sp.span.index, sp.span.shoes, t, sp.tension_min_n, sp.tension_max_n
        );
        assert!(t > 1000.0, "the span must be tensioned");
        assert!(
            sp.tension_min_n > 0.97 * t && sp.tension_max_n < 1.03 * t,
            "span {} tensions {}–{} about {t}",
            sp.span.index,
            sp.tension_min_n,
            sp.tension_max_n
        );
    }
    let idler = &settle.idlers[0];
    eprintln!(
        "idler: tensioner {:.1} N, track pull {:.1} N",
        idler.tensioner_force_n, idler.track_pull_n
    );
    assert!(
        idler.relative_error < 0.01,
        "idler balance off by {:.3} %",
        100.0 * idler.relative_error
    );

    let inst = &s.report.instants[0];
    let a = &s.analytic[0];
    let modes = &inst.modes;
    for (span, harmonics, within) in [(1usize, 10usize, 1..=10usize), (2, 8, 1..=6)] {
        let model = discrete_vertical_hz(a, span);
        for h in 1..=harmonics {
            let f = find(modes, ModeClass::VerticalBending, Some(span), h).freq_hz;
            let err = f / model[h - 1] - 1.0;
            eprintln!(
                "vertical span {span} h{h}: {f:.3} Hz, discrete {:.3} Hz, {:+.2} %",
                model[h - 1],
                100.0 * err
            );
            if within.contains(&h) {
                assert!(
                    err.abs() < 0.05,
                    "span {span} h{h}: {f} Hz vs {} Hz",
                    model[h - 1]
                );
            }
        }
    }
    for h in 2..=10 {
        let f = find(modes, ModeClass::LateralBending, None, h).freq_hz;
        let model = a.discrete_lateral_hz[h - 1];
        let err = f / model - 1.0;
        eprintln!(
            "lateral h{h}: {f:.3} Hz, discrete {model:.3} Hz, {:+.2} %",
            100.0 * err
        );
        assert!(err.abs() < 0.11, "lateral h{h}: {f} Hz vs {model} Hz");
    }
    // The run's torsion against the loop on its contacts' roll springs (the wheels and
    // the ground hold the shoes they touch; `torsion_on_wheels_hz`): within 3 % for
    // h1–h10 (measured +0.03 … +2.4 %; the held run chain alone is 46 % off at h1, where
    // the support roll holds the run's middle).
    for h in 1..=10 {
        let f = find(modes, ModeClass::Torsion, None, h).freq_hz;
        let model = a.torsion_on_wheels_hz[h - 1].expect("the loop has the harmonic");
        let err = f / model - 1.0;
        eprintln!(
            "torsion h{h}: {f:.3} Hz, loop on wheels {model:.3} Hz, {:+.2} %",
            100.0 * err
        );
        assert!(err.abs() < 0.03, "torsion h{h}: {f} Hz vs {model} Hz");
    }
}

/// At the span tension ATV reports for its 15 kN case (11 850 N, Table 2.8), solved for
/// by `target_tension_n`, span 1's vertical harmonics 2–5 lie within 3 % of the discrete
/// vertical model at that tension (issue 10's equal-tension comparison). Span 2's are
/// printed, not bounded: its 12-pitch length shifts by up to ±l/2 with where its end
/// shoes sit on the roll and idler (the polygon), which the model's integer shoe count
/// does not see, and at this roll position that puts h2–h5 2.7–4.7 % high.
#[test]
fn at_the_study_span_tension_span_1_follows_the_discrete_model() {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/atv_default_constant_15kN.ron");
    let mut s = Scenario::load(&path).unwrap();
    if let trackdyn::scenario::Rig::Vehicle(rig) = &mut s.rig {
        rig.target_tension_n = Some(11_850.0);
    }
    let s = modal_study(&s, &[]).unwrap();
    let inst = &s.report.instants[0];
    let span1 = inst.spans[0].tension_n;
    assert!((span1 / 11_850.0 - 1.0).abs() < 1e-3, "span 1 at {span1} N");
    for span in [1usize, 2] {
        let model = discrete_vertical_hz(&s.analytic[0], span);
        for h in 2..=5 {
            let f = find(&inst.modes, ModeClass::VerticalBending, Some(span), h).freq_hz;
            let err = f / model[h - 1] - 1.0;
            eprintln!(
                "span {span} at {:.1} N, h{h}: {f:.3} Hz, discrete {:.3} Hz, {:+.2} %",
                inst.spans[span - 1].tension_n,
                model[h - 1],
                100.0 * err
            );
            if span == 1 {
                assert!(
                    err.abs() < 0.03,
                    "span 1 h{h}: {f} Hz vs {} Hz",
                    model[h - 1]
                );
            }
        }
    }
}

/// The span tensions and the vertical bending frequencies rise with the tensioner force
/// (docs/src/reference/study.md). Lateral bending rises too, as the tension's geometric
/// stiffness in the discrete lateral model says: its h2 from 15 to 60 kN within 3 % of the
/// model's rise at the run's tensions (5.572 → 6.630 Hz, ×1.190; measured ×1.175, −1.2 %).
/// Torsion is the links' roll stiffness against the shoes' roll inertia, which the tension
/// does not enter: h1 within 1 % (the loop on its contacts' roll springs moves +0.8 %,
/// measured −0.2 %).
#[test]
fn default_tank_tensioner_sweep() {
    let runs: Vec<ModalStudy> = ["15", "30", "45", "60"]
        .iter()
        .map(|f| study(&format!("atv_default_constant_{f}kN.ron")))
        .collect();
    let pick =
        |s: &ModalStudy, class, span, h| find(&s.report.instants[0].modes, class, span, h).freq_hz;
    for w in runs.windows(2) {
        for k in 0..2 {
            let (t0, t1) = (
                w[0].report.instants[0].spans[k].tension_n,
                w[1].report.instants[0].spans[k].tension_n,
            );
            assert!(t1 > t0, "span {} tension {t0} → {t1} N", k + 1);
            for h in 1..=3 {
                let (f0, f1) = (
                    pick(&w[0], ModeClass::VerticalBending, Some(k + 1), h),
                    pick(&w[1], ModeClass::VerticalBending, Some(k + 1), h),
                );
                assert!(f1 > f0, "span {} h{h}: {f0} → {f1} Hz", k + 1);
            }
        }
    }
    let (first, last) = (&runs[0], &runs[3]);
    let lateral = |s: &ModalStudy| s.analytic[0].discrete_lateral_hz[1];
    let model_rise = lateral(last) / lateral(first);
    for (class, h, expected, tolerance) in [
        (ModeClass::LateralBending, 2, model_rise, 0.03),
        (ModeClass::Torsion, 1, 1.0, 0.01),
    ] {
        let (f0, f1) = (pick(first, class, None, h), pick(last, class, None, h));
        let rise = f1 / f0;
        eprintln!(
            "{class:?} h{h}: {f0:.3} Hz at 15 kN, {f1:.3} Hz at 60 kN (×{rise:.4} against ×{expected:.4})"
        );
        assert!(
            (rise / expected - 1.0).abs() < tolerance,
            "{class:?} h{h} moved from {f0} to {f1} Hz: ×{rise} against ×{expected}"
        );
    }
    for (f, r) in ["15", "30", "45", "60"].iter().zip(&runs) {
        let t: Vec<String> = r.report.instants[0]
            .spans
            .iter()
            .map(|s| format!("{:.1}", s.tension_n))
            .collect();
        eprintln!("{f} kN: span tensions {} N", t.join(" / "));
    }
}

/// The modified tank's three spans (sprocket → roll 1 → roll 2 → idler) are classified
/// the same way, and their vertical h1–h4 lie within 7 % of the discrete vertical model at
/// each span's tension (measured +1.5 to +6.3 %: all above it, as the default tank's short
/// span 2 is, where the end shoes' seats on the rolls shorten the span).
#[test]
fn modified_tank_three_spans() {
    let s = study("atv_modified_constant_15kN.ron");
    let inst = &s.report.instants[0];
    assert_eq!(inst.spans.len(), 3);
    for span in 1..=3 {
        let model = discrete_vertical_hz(&s.analytic[0], span);
        for h in 1..=4 {
            let f = find(&inst.modes, ModeClass::VerticalBending, Some(span), h).freq_hz;
            let err = f / model[h - 1] - 1.0;
            eprintln!(
                "modified span {span} h{h}: {f:.3} Hz, discrete {:.3} Hz, {:+.2} %",
                model[h - 1],
                100.0 * err
            );
            assert!(
                err.abs() < 0.07,
                "modified span {span} h{h}: {f} Hz vs {}",
                model[h - 1]
            );
        }
    }
    let idler = &s.settle.as_ref().unwrap().idlers[0];
    assert!(idler.relative_error < 0.01);
}

/// The full vehicle's classification finds the half vehicle's families: each track's
/// upper run has the half tank's modes, the two coupled only through the hull (its
/// symmetry-plane joint in the half tank). The twins of the two tracks share their weight
/// between the runs, which a share test against the whole vehicle used to miss (of the
/// required labels below it found three). Within 1 % (measured worst: −0.56 %, span 1's
/// first harmonic, whose ends the wheels hold).
#[test]
fn full_vehicle_finds_the_half_vehicles_families() {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/atv_default_constant_15kN.ron");
    let half = Scenario::load(&path).unwrap();
    let mut full = half.clone();
    if let trackdyn::scenario::Rig::Vehicle(rig) = &mut full.rig {
        rig.half_vehicle = false;
    }
    let (half, full) = (
        modal_study(&half, &[]).unwrap(),
        modal_study(&full, &[]).unwrap(),
    );
    let (h, f) = (
        &half.report.instants[0].modes,
        &full.report.instants[0].modes,
    );
    let required = [
        (ModeClass::VerticalBending, Some(1), 1..=7),
        (ModeClass::VerticalBending, Some(2), 1..=5),
        (ModeClass::LateralBending, None, 2..=6),
        (ModeClass::Torsion, None, 1..=4),
    ];
    for (class, span, harmonics) in required {
        for n in harmonics {
            let (a, b) = (find(h, class, span, n), find(f, class, span, n));
            let d = b.freq_hz / a.freq_hz - 1.0;
            assert!(
                d.abs() <= 0.01,
                "{class:?} span {span:?} h{n}: full {:.4} Hz, half {:.4} Hz ({:+.2} %)",
                b.freq_hz,
                a.freq_hz,
                100.0 * d
            );
        }
    }
}
