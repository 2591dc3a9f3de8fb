//! Newton–Euler and force-element invariants on small mechanisms.

use trackdyn::engine::energy::{Energy, Ledger};
use trackdyn::engine::force::{Bushing, BushingLaw};
use trackdyn::engine::{
    Body, BodyId, BodyState, Integrator, Marker, Mechanism, Pose, Quat, SemiImplicitEuler, State,
    Vec3, Workspace,
};

fn angular_momentum_world(mech: &Mechanism, s: &State) -> Vec3 {
    mech.bodies
        .iter()
        .zip(&s.bodies)
        .map(|(b, x)| {
            x.position_m.cross(&(b.mass_kg * x.velocity_mps))
                + x.orientation * b.inertia_kg_m2.component_mul(&x.angular_velocity_radps)
        })
        .sum()
}

fn run(mech: &Mechanism, state: &mut State, dt: f64, t_end: f64, mut each: impl FnMut(&State)) {
    let mut integ = SemiImplicitEuler::new(dt);
    let mut ws = Workspace::new(mech);
    for _ in 0..(t_end / dt).round() as usize {
        integ.step(mech, state, &mut ws).unwrap();
        each(state);
    }
}

/// Drift of the world angular momentum `R I ω` of a torque-free asymmetric body spun
/// near its intermediate axis (it tumbles), over 5 s at step `dt`.
fn tumbling_drift(dt: f64) -> f64 {
    let mech = Mechanism::new(
        vec![Body {
            name: "b".into(),
            mass_kg: 2.0,
            inertia_kg_m2: Vec3::new(1.0, 2.0, 3.0),
        }],
        Vec3::zeros(),
    );
    let mut s = State::new(
        0.0,
        vec![BodyState::at_rest(Vec3::zeros(), Quat::identity())],
    );
    s.bodies[0].angular_velocity_radps = Vec3::new(0.1, 10.0, 0.2);
    let l0 = angular_momentum_world(&mech, &s);
    let mut worst = 0.0_f64;
    let mut tumbled = false;
    run(&mech, &mut s, dt, 5.0, |x| {
        worst = worst.max((angular_momentum_world(&mech, x) - l0).norm() / l0.norm());
        tumbled |= x.bodies[0].angular_velocity_radps.y < 0.0;
    });
    assert!(tumbled, "spin about the intermediate axis must be unstable");
    worst
}

/// Euler's equations with the gyroscopic term keep `R I ω` of a torque-free body; the
/// scheme is first order, so the drift halves with the step. Without (or with a wrong)
/// gyroscopic term the momentum of a tumbling body is off by O(1) at any step.
#[test]
fn torque_free_body_conserves_angular_momentum_to_first_order() {
    let (coarse, fine) = (tumbling_drift(2e-5), tumbling_drift(1e-5));
    assert!(
        fine < 1e-3,
        "angular momentum drifted by {fine:e} at dt = 1e-5 s"
    );
    let order = (coarse / fine).log2();
    assert!(
        (order - 1.0).abs() < 0.25,
        "drift {coarse:e} → {fine:e}: order {order}, expected 1"
    );
}

/// Internal forces have no resultant and no moment: for an anisotropic, preloaded,
/// damped bushing at a skewed state, ΣF = 0 and Σ(p × F + τ) = 0 to rounding. The
/// balancing torque `−d × F` on body 1 is what closes the moment when F ∦ d.
#[test]
fn bushing_wrenches_balance() {
    let body = |n: &str| Body {
        name: n.into(),
        mass_kg: 3.0,
        inertia_kg_m2: Vec3::new(0.1, 0.2, 0.3),
    };
    let mut mech = Mechanism::new(vec![body("a"), body("b")], Vec3::zeros());
    mech.bushings.push(Bushing {
        name: "link".into(),
        frame1: Marker::on(BodyId(0), Pose::translation(0.1, 0.0, 0.0)),
        frame2: Marker::on(BodyId(1), Pose::translation(-0.1, 0.02, 0.0)),
        law: BushingLaw {
            stiffness_n_per_m: Vec3::new(1e5, 3e5, 7e5),
            damping_ns_per_m: Vec3::new(10.0, 20.0, 30.0),
            rot_stiffness_nm_per_rad: Vec3::new(100.0, 200.0, 5.0),
            rot_damping_nms_per_rad: Vec3::new(0.1, 0.2, 0.05),
            unload_angle_rad: 0.2,
        },
    });
    let mut s = State::new(
        0.0,
        vec![
            BodyState::at_rest(
                Vec3::new(1.0, 2.0, -0.5),
                Quat::from_euler_angles(-0.3, 0.1, 0.7),
            ),
            BodyState::at_rest(
                Vec3::new(1.23, 2.01, -0.49),
                Quat::from_euler_angles(0.1, -0.2, 0.3),
            ),
        ],
    );
    s.bodies[0].velocity_mps = Vec3::new(0.3, -1.0, 0.5);
    s.bodies[1].angular_velocity_radps = Vec3::new(2.0, 1.0, -3.0);
    let mut ws = Workspace::new(&mech);
    trackdyn::engine::evaluate(&mech, &s, &mut ws);
    let w = &ws.bushings;
    let force: Vec3 = w.force_n.iter().sum();
    let moment: Vec3 = (0..2)
        .map(|i| s.bodies[i].position_m.cross(&w.force_n[i]) + w.torque_nm[i])
        .sum();
    let scale = w.force_n[0].norm() * 2.5;
    assert!(w.force_n[0].norm() > 1e3, "the bushing must be loaded");
    assert!(force.norm() < 1e-12 * scale, "resultant {force}");
    assert!(moment.norm() < 1e-12 * scale, "moment {moment}");
}

/// A compound pendulum on a revolute joint (a bushing with a free pin axis) swings with
/// the small-amplitude period `2π·sqrt((I + m d²)/(m g d))` and keeps its energy.
/// Tolerance 0.1 % on the period (amplitude 0.02 rad adds θ²/16 = 2.5e-5).
#[test]
fn compound_pendulum_period_and_energy() {
    let (m, i_pin, d, g) = (5.0, 0.04, 0.3, 9.81);
    let mut mech = Mechanism::new(
        vec![Body {
            name: "p".into(),
            mass_kg: m,
            inertia_kg_m2: Vec3::new(0.05, i_pin, 0.05),
        }],
        Vec3::new(0.0, 0.0, -g),
    );
    // Joint frames with z along world y (the pin), at the pivot above the centre of mass.
    let pin = Quat::from_axis_angle(&Vec3::x_axis(), std::f64::consts::FRAC_PI_2);
    mech.bushings.push(Bushing {
        name: "revolute".into(),
        frame1: Marker::ground(Pose::from_parts(Vec3::zeros().into(), pin)),
        frame2: Marker::on(
            BodyId(0),
            Pose::from_parts(Vec3::new(0.0, 0.0, d).into(), pin),
        ),
        law: BushingLaw {
            stiffness_n_per_m: Vec3::repeat(1e8),
            damping_ns_per_m: Vec3::zeros(),
            rot_stiffness_nm_per_rad: Vec3::new(1e6, 1e6, 0.0),
            rot_damping_nms_per_rad: Vec3::zeros(),
            unload_angle_rad: 0.0,
        },
    });
    let theta0: f64 = 0.02;
    let q = Quat::from_axis_angle(&Vec3::y_axis(), theta0);
    let mut s = State::new(
        0.0,
        vec![BodyState::at_rest(-(q * Vec3::new(0.0, 0.0, d)), q)],
    );
    let dt = trackdyn::engine::default_step(&mech, &s).dt_s;
    let integ = SemiImplicitEuler::new(dt);
    let mut ws = Workspace::new(&mech);
    let energy = |x: &State, ws: &mut Workspace| {
        Energy::at(&mech, &integ.synchronized(&mech, x, ws), &Ledger::default()).mechanical_j()
    };
    let e0 = energy(&s, &mut ws);
    let swing = m * g * d * (1.0 - theta0.cos());
    let (mut crossings, mut last_angle, mut last_t, mut worst) = (Vec::new(), theta0, 0.0, 0.0_f64);
    let mut count = 0;
    run(&mech, &mut s, dt, 5.0, |x| {
        let angle = x.bodies[0].orientation.scaled_axis().y;
        if last_angle > 0.0 && angle <= 0.0 {
            // Linear interpolation of the downward zero crossing.
            crossings.push(last_t + dt * last_angle / (last_angle - angle));
        }
        (last_angle, last_t) = (angle, x.t_s);
        count += 1;
        if count % 100 == 0 {
            let mut w = Workspace::new(&mech);
            worst = worst.max((energy(x, &mut w) - e0).abs());
        }
    });
    let periods: Vec<f64> = crossings.windows(2).map(|w| w[1] - w[0]).collect();
    let period = periods.iter().sum::<f64>() / periods.len() as f64;
    let theory = std::f64::consts::TAU * ((i_pin + m * d * d) / (m * g * d)).sqrt();
    assert!(periods.len() >= 3);
    assert!(
        (period / theory - 1.0).abs() < 1e-3,
        "period {period} s vs {theory} s"
    );
    assert!(
        worst < 1e-3 * swing,
        "energy error {worst:e} J of a {swing:e} J swing"
    );
}
