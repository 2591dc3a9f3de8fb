//! Energy balance of a released chain (chain_span1 rig).
//!
//! Invariant: with damping off, `kinetic + elastic + dead-load potential` is conserved;
//! semi-implicit Euler keeps it to an oscillating error of order `(ω·dt)²` of the
//! excited modes, far below 0.1 % of the released deformation energy at the default step.
//! With damping on, the mechanical energy falls monotonically and the work the dampers
//! dissipated closes the balance. Tolerances are relative to the deformation energy the
//! chain is released with (the absolute energy level depends on the origin).

use std::path::Path;
use trackdyn::engine::energy::{Energy, Ledger};
use trackdyn::engine::{Integrator, Quat, SemiImplicitEuler, State, Vec3, Workspace};
use trackdyn::model::chain::StraightChainSpec;
use trackdyn::scenario::{Rig, Scenario};

fn chain_spec() -> StraightChainSpec {
    let s = Scenario::load(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/chain_span1.ron"
    )))
    .unwrap();
    let Rig::StraightChain(spec) = s.rig else {
        panic!("a chain rig")
    };
    spec
}

/// The equilibrium chain bent into a half sine of amplitude `amp_m` (vertical): shoes are
/// laid pin to pin along the curve, each link keeping its equilibrium stretch, so only
/// the soft bending directions are loaded.
fn bent(spec: &StraightChainSpec, eq: &State, amp_m: f64) -> State {
    let n = spec.shoes;
    let (l, gap) = (spec.shoe.pitch_m, spec.loaded_pitch_m() - spec.shoe.pitch_m);
    let span = spec.held_length_m();
    let slope = |i: usize| {
        let x = i as f64 * spec.loaded_pitch_m();
        (amp_m * std::f64::consts::PI / span * (std::f64::consts::PI * x / span).cos()).atan()
    };
    let mut state = eq.clone();
    let dir = |a: f64| Vec3::new(a.cos(), 0.0, a.sin());
    let mut centre = eq.bodies[0].position_m;
    for i in 0..n {
        if i > 0 {
            centre += dir(slope(i - 1)) * (0.5 * l + gap) + dir(slope(i)) * (0.5 * l);
        }
        let b = &mut state.bodies[i];
        b.position_m = centre;
        // Rotation about +y by −α tilts the shoe's x axis up by α.
        b.orientation = Quat::from_axis_angle(&Vec3::y_axis(), -slope(i));
    }
    state
}

/// Integrates 10 s at the default step; returns the energy sampled every millisecond.
fn release(undamped: bool) -> (f64, Vec<Energy>) {
    let mut spec = chain_spec();
    if undamped {
        spec.link.damping_ns_per_m = trackdyn::model::track::LinkAxes {
            x: 0.0,
            y: 0.0,
            z: 0.0,
        };
        spec.link.rot_damping_nms_per_rad = spec.link.damping_ns_per_m;
    }
    let built = spec.build(Vec3::zeros());
    let mech = &built.mechanism;
    let e_eq = Energy::at(mech, &built.equilibrium, &Ledger::default()).mechanical_j();
    let mut state = bent(&spec, &built.equilibrium, 0.05);
    let dt = trackdyn::engine::default_step(mech, &built.equilibrium).dt_s;
    let mut integ = SemiImplicitEuler::new(dt);
    let mut ws = Workspace::new(mech);
    let mut ledger = Ledger::default();
    let per_sample = (1e-3 / dt).round() as usize;
    let sample = |integ: &SemiImplicitEuler, state: &State, ledger: &Ledger, ws: &mut Workspace| {
        Energy::at(mech, &integ.synchronized(mech, state, ws), ledger)
    };
    let mut samples = vec![sample(&integ, &state, &ledger, &mut ws)];
    let released = samples[0].mechanical_j() - e_eq;
    for _ in 0..(10.0 / 1e-3) as usize {
        for _ in 0..per_sample {
            let p = integ.step(mech, &mut state, &mut ws).unwrap();
            ledger.record(p, dt);
        }
        samples.push(sample(&integ, &state, &ledger, &mut ws));
    }
    eprintln!("dt = {dt:e} s, released deformation energy {released:.4} J");
    (released, samples)
}

#[test]
fn undamped_chain_conserves_energy_over_10_s() {
    let (released, e) = release(true);
    assert!(
        released > 10.0,
        "the chain must be released with real deformation energy, got {released} J"
    );
    let e0 = e[0].total_j();
    let worst = e
        .iter()
        .map(|s| (s.total_j() - e0).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "worst energy error {:.3e} J = {:.3e} of the released energy",
        worst,
        worst / released
    );
    assert!(
        worst <= 1e-3 * released,
        "energy drifted by {worst} J of {released} J"
    );
    assert!(
        e.iter().any(|s| s.kinetic_j > 0.5 * released),
        "the chain must actually swing"
    );
}

#[test]
fn damped_chain_dissipates_monotonically_and_balances() {
    let (released, e) = release(false);
    let e0 = e[0].mechanical_j();
    for w in e.windows(2) {
        assert!(
            w[1].mechanical_j() <= w[0].mechanical_j() + 1e-9 * released,
            "mechanical energy rose from {} to {} J",
            w[0].mechanical_j(),
            w[1].mechanical_j()
        );
    }
    let worst = e
        .iter()
        .map(|s| (s.total_j() - e0).abs())
        .fold(0.0, f64::max);
    let dissipated = e.last().unwrap().dissipated_j;
    eprintln!(
        "dissipated {dissipated:.4} J of {released:.4} J; worst balance error {:.3e} of released",
        worst / released
    );
    // The half-sine mostly excites the first vertical bending mode, whose damping ratio is
    // ~1e-5 (the pin damper is 0.01 N·m·s/rad): the dampers take out a few percent in 10 s,
    // four orders of magnitude above the balance tolerance.
    assert!(
        dissipated > 0.02 * released,
        "the dampers must take out a real share, got {dissipated} J"
    );
    assert!(
        worst <= 1e-3 * released,
        "balance off by {worst} J of {released} J"
    );
}
