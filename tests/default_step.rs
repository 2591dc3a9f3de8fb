//! The default step from the Gershgorin bound of the mass-normalized stiffness (with the
//! damped-oscillator limit `2(√(1+ζ²) − ζ)/ω` per DOF) must be stable, and not wastefully
//! small: a perturbed chain_span1 rig runs stable at the default step and diverges at
//! twice it, damped and undamped. (Measured limits: 3–4e-5 s damped, 7.5–8e-5 s undamped;
//! the defaults are 2.2e-5 and 6.6e-5 s.)

use std::path::Path;
use trackdyn::engine::{Integrator, SemiImplicitEuler, State, Vec3, Workspace, default_step};
use trackdyn::model::chain::StraightChain;
use trackdyn::model::track::LinkAxes;
use trackdyn::scenario::{Rig, Scenario};

fn rig(damped: bool) -> StraightChain {
    let s =
        Scenario::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/chain_span1.ron"))
            .unwrap();
    let Rig::StraightChain(mut spec) = s.rig else {
        panic!("a chain rig")
    };
    if !damped {
        spec.link.damping_ns_per_m = LinkAxes {
            x: 0.0,
            y: 0.0,
            z: 0.0,
        };
        spec.link.rot_damping_nms_per_rad = spec.link.damping_ns_per_m;
    }
    spec.build(Vec3::zeros())
}

/// Runs 0.5 s from a small deterministic perturbation of the equilibrium; false when the
/// state blows up (a shoe leaves by more than 1 m).
fn stays_bounded(rig: &StraightChain, dt: f64) -> bool {
    let mut st: State = rig.equilibrium.clone();
    for (i, b) in st.bodies.iter_mut().enumerate() {
        b.position_m.z += 1e-6 * ((i * 7919) % 13) as f64;
        b.angular_velocity_radps.y = 1e-3 * ((i * 31) % 7) as f64;
    }
    let mut integ = SemiImplicitEuler::new(dt);
    let mut ws = Workspace::new(&rig.mechanism);
    for _ in 0..(0.5 / dt) as usize {
        integ.step(&rig.mechanism, &mut st, &mut ws).unwrap();
        if !st.is_finite()
            || st
                .bodies
                .iter()
                .zip(&rig.equilibrium.bodies)
                .any(|(a, b)| (a.position_m - b.position_m).norm() > 1.0)
        {
            return false;
        }
    }
    true
}

#[test]
fn default_step_is_stable_and_within_a_factor_two_of_the_limit() {
    for damped in [true, false] {
        let r = rig(damped);
        let dt = default_step(&r.mechanism, &r.equilibrium).dt_s;
        assert!(
            stays_bounded(&r, dt),
            "damped = {damped}: unstable at the default step {dt:e} s"
        );
        assert!(
            !stays_bounded(&r, 2.0 * dt),
            "damped = {damped}: still stable at twice the default step {dt:e} s"
        );
    }
}
