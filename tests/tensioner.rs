//! The tensioner kinds against theory and the reference study.
//!
//! - A sagging span held by a spring tensioner follows Irvine's first symmetric mode
//!   (`analytic::irvine`) within 2 % (the tolerance).
//! - The ATV-way settle (spring tensioner preloaded at the idler's design position, a
//!   static solve, 20 s of dynamics with the sprocket free) keeps the idler in balance (1 %) and carries span-1
//!   tensions within 2.5 % of what ATV reported at 15 and 60 kN (Table 2.8): the model's
//!   spring rate was fitted to the four tensions, with +0.3 / −1.7 % at these two.
//! - A design length holds the idler where the wrap put it, to the force over the lock
//!   stiffness; a target tension is met to `target::RELATIVE_TOLERANCE`.

use std::path::Path;
use trackdyn::analytic::irvine;
use trackdyn::engine::{Workspace, statics};
use trackdyn::modal::{self, ModeClass};
use trackdyn::model::vehicle::TensionerKind;
use trackdyn::scenario::settle::settle;
use trackdyn::scenario::{Rig, STANDARD_GRAVITY_MPS2, Scenario, target};

fn scenario(name: &str) -> Scenario {
    Scenario::load(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("scenarios")
            .join(name),
    )
    .unwrap()
}

/// A 40-shoe chain preloaded to 30 kN under gravity, its last shoe on a spring of `rate`
/// [N/m], at its sagged static equilibrium: the vertical harmonic-1 frequency over the
/// string's at the settled tension `H` (the sag shortens the span, so the spring pulls
/// harder than its preload), and `λ²` at `H`.
fn sagging_span(rate: f64) -> (f64, f64) {
    let Rig::StraightChain(mut spec) = scenario("chain_span1.ron").rig else {
        panic!("a chain rig")
    };
    spec.shoes = 40;
    spec.tension_n = 30_000.0;
    spec.end_spring_n_per_m = Some(rate);
    let chain = spec.build(trackdyn::engine::Vec3::new(
        0.0,
        0.0,
        -STANDARD_GRAVITY_MPS2,
    ));
    let mut state = chain.equilibrium.clone();
    let mut ws = Workspace::new(&chain.mechanism);
    let weight = spec.shoes as f64 * spec.shoe.mass_kg * STANDARD_GRAVITY_MPS2;
    let solve = statics::solve(&chain.mechanism, &mut state, &mut ws, 1e-9 * weight, 200);
    assert!(solve.converged, "{solve:?}");
    let opts = modal::ModalOptions {
        max_freq_hz: Some(30.0),
        ..Default::default()
    };
    let result = modal::analyze(&chain.mechanism, &state, &chain.layout, &opts).unwrap();
    let h1 = result
        .modes
        .iter()
        .find(|m| m.class == ModeClass::VerticalBending && m.harmonic == Some(1))
        .expect("the first vertical harmonic is classified");
    // H: the spring's force, horizontal at the end shoe's outer pin.
    let h = chain.mechanism.tensioners[0].stroke_and_force(&state).1;
    // Irvine's span: the string model's length, the links and the first shoe's axial hold
    // in series with the spring.
    let length = spec.string_length_m();
    let axial = 1.0
        / (1.0 / rate
            + (spec.shoes - 1) as f64 / spec.link.stiffness_n_per_m.x
            + 1.0 / spec.anchor.stiffness_n_per_m);
    let w = spec.shoe.mass_kg * STANDARD_GRAVITY_MPS2 / spec.shoe.pitch_m;
    let mu = spec.shoe.mass_kg / spec.shoe.pitch_m;
    let string_hz = trackdyn::analytic::string_hz(length, h, mu, 1)[0];
    (
        h1.freq_hz / string_hz,
        irvine::lambda_squared(length, w, h, axial),
    )
}

#[test]
fn sagging_span_on_a_spring_follows_irvine() {
    // A spring of 1 N/m holds nothing: λ² ≈ 0, the string's frequency with the chain's own
    // discreteness and end shoes, which the ratios below divide out.
    let (free, free_l2) = sagging_span(1.0);
    assert!(free_l2 < 1e-5);
    for rate in [7.6e5, 3.7e6, 2e7] {
        let (ratio, l2) = sagging_span(rate);
        let expected = irvine::first_symmetric_ratio(l2);
        let got = ratio / free;
        eprintln!("rate {rate:.2e} N/m: λ² = {l2:.2}, f1/f1(free) {got:.4}, Irvine {expected:.4}");
        assert!(
            (got / expected - 1.0).abs() < 0.02,
            "rate {rate}: λ² {l2}, ratio {got} against Irvine's {expected}"
        );
    }
}

#[test]
fn atv_way_settle_matches_the_study_tensions() {
    for (name, atv_n) in [
        ("atv_default_static_15kN.ron", 11_850.0),
        ("atv_default_static_60kN.ron", 33_242.0),
    ] {
        let s = scenario(name);
        let p = s.prepare().unwrap();
        let (_, r) = settle(&s.name, &p, &s.settle).unwrap();
        let idler = &r.idlers[0];
        let span1 = r.spans[0].span.tension_n;
        eprintln!(
            "{name}: span 1 {span1:.1} N (ATV {atv_n} N), tensioner {:.1} N, travel {:.2} mm, residual {:.2e}",
            idler.tensioner_force_n,
            1e3 * idler.travel_m,
            r.residual
        );
        assert!(r.converged, "residual {}", r.residual);
        assert_eq!(idler.tensioner_kind, "spring");
        assert!(idler.relative_error < 0.01, "{idler:?}");
        assert!(
            (span1 / atv_n - 1.0).abs() < 0.025,
            "{span1} against {atv_n}"
        );
    }
}

#[test]
fn design_length_holds_the_idler_and_target_tension_is_met() {
    let mut s = scenario("atv_default_constant_15kN.ron");
    let Rig::Vehicle(rig) = &mut s.rig else {
        panic!("a vehicle")
    };
    rig.tensioner = Some(TensionerKind::DesignLength { stroke_m: None });
    let lock = rig.model().1.joints.stiffness_n_per_m;
    let p = s.prepare().unwrap();
    let (_, r) = settle(&s.name, &p, &s.settle).unwrap();
    let idler = &r.idlers[0];
    assert_eq!(idler.tensioner_kind, "design_length");
    let moved = (idler.travel_m - idler.wrap_travel_m).abs();
    assert!(
        moved <= 1.01 * idler.tensioner_force_n / lock,
        "moved {moved} m under {} N",
        idler.tensioner_force_n
    );

    let mut s = scenario("atv_default_constant_15kN.ron");
    if let Rig::Vehicle(rig) = &mut s.rig {
        rig.target_tension_n = Some(11_850.0);
    }
    let resolved = target::resolve(&s).unwrap();
    let p = resolved.prepare().unwrap();
    let (_, r) = settle(&resolved.name, &p, &resolved.settle).unwrap();
    let m = r.target_tension.expect("the match is reported");
    let span1 = r.spans[0].span.tension_n;
    eprintln!("target: {m:?}, span 1 {span1:.2} N");
    assert_eq!(
        span1, m.tension_n,
        "the final settle repeats the last trial"
    );
    assert!((span1 / 11_850.0 - 1.0).abs() <= target::RELATIVE_TOLERANCE);
}
