//! The ground's elastic–plastic stiction on its own: a 15 kg block (a shoe's mass) on four
//! sample points on a level plane, pushed sideways by a constant load, integrated by
//! generalized-α at 1e-3 s (the large step whose Newton iteration the lagged cap `μ·N₀`
//! is for, `engine::contact::stick`). Coulomb's law is the theory: below `μs·N` the block
//! sticks, held by the four springs alone (`F/(4k)`); once sliding it accelerates at
//! `(F − μd·N)/m`.

use trackdyn::engine::contact::dispatch::{ContactModel, Ground, PairLaw, ShoeContact};
use trackdyn::engine::contact::friction::FrictionLaw;
use trackdyn::engine::contact::ground::Level;
use trackdyn::engine::contact::guide::GuideLaw;
use trackdyn::engine::contact::law::NormalLaw;
use trackdyn::engine::contact::stick::{Anchor, StickLaw};
use trackdyn::engine::force::ConstantLoad;
use trackdyn::engine::integrator::{GeneralizedAlpha, NewtonOptions};
use trackdyn::engine::{Body, BodyId, BodyState, Integrator, Mechanism, State, Workspace};
use trackdyn::engine::{Quat, Vec3};

const MASS_KG: f64 = 15.0;
const G: f64 = 9.81;
const MU_S: f64 = 0.8;
const MU_D: f64 = 0.7;
/// The tank's ground law per point (`models/atv_default_tank.ron`).
const STICK: StickLaw = StickLaw {
    stiffness_n_per_m: 1.0e7,
    damping_ns_per_m: 2.0e4,
};
/// The sample points' height below the centre of mass [m]: the load acts at their height,
/// so it tips nothing and the four share the weight evenly.
const FOOT_M: f64 = 0.03;

/// The block pushed along +x by `load_n`, its load on from t = 0.
fn block(load_n: f64) -> Mechanism {
    let body = Body {
        name: "block".into(),
        mass_kg: MASS_KG,
        inertia_kg_m2: Vec3::new(0.45, 0.03, 0.45),
    };
    let mut mech = Mechanism::new(vec![body], Vec3::new(0.0, 0.0, -G));
    mech.loads.push(ConstantLoad {
        name: "push".into(),
        body: BodyId(0),
        point_body_m: Vec3::new(0.0, 0.0, -FOOT_M),
        force_world_n: Vec3::new(load_n, 0.0, 0.0),
        torque_world_nm: Vec3::zeros(),
    });
    let ground_points_m: Vec<Vec3> = [(-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)]
        .iter()
        .map(|&(x, y)| Vec3::new(0.06 * x, 0.25 * y, -FOOT_M))
        .collect();
    let wheel_law = PairLaw {
        normal: NormalLaw {
            stiffness: 1e7,
            exponent: 1.5,
            damping_ns_per_m: 1e3,
            damping_ramp_m: 1e-4,
        },
        friction: FrictionLaw {
            static_coefficient: MU_S,
            dynamic_coefficient: MU_D,
            stiction_velocity_mps: 0.2,
            transition_velocity_mps: 0.4,
        },
    };
    mech.contact = Some(ContactModel {
        shoes: vec![ShoeContact {
            body: BodyId(0),
            wheel_face_m: [Vec3::new(-0.07, 0.0, 0.03), Vec3::new(0.07, 0.0, 0.03)],
            pin_m: Vec3::new(0.07, 0.0, 0.0),
            pin_radius_m: 0.01,
            width_m: 0.5,
            horn: None,
            ground_reach_m: ground_points_m.iter().map(|p| p.norm()).fold(0.0, f64::max),
            ground_points_m,
        }],
        wheels: Vec::new(),
        colliders: Vec::new(),
        owners: Vec::new(),
        road_wheel: wheel_law,
        sprocket: wheel_law,
        idler: wheel_law,
        support_roll: wheel_law,
        ground: Some(Ground {
            surface: std::sync::Arc::new(Level { height_m: 0.0 }),
            law: PairLaw {
                // The tank's shoe–ground normal law and friction.
                normal: NormalLaw {
                    stiffness: 5.0e7,
                    exponent: 1.5,
                    damping_ns_per_m: 2.0e3,
                    damping_ramp_m: 1.0e-4,
                },
                ..wheel_law
            },
            stick: Some(STICK),
        }),
        guide: GuideLaw {
            clearance_m: 0.0,
            stiffness_n_per_m: 0.0,
            damping_ns_per_m: 0.0,
        },
        prediction_m: 0.01,
        pair_period_s: 1e-3,
    });
    mech
}

/// The block at rest on its points, each sunk to carry a quarter of the weight
/// (`5e7·δ^1.5 = m·g/4`), and each stretched from its anchor by `stretch_m` along x.
fn resting(mech: &Mechanism, stretch_m: f64) -> State {
    let depth = (MASS_KG * G / 4.0 / 5.0e7).powf(1.0 / 1.5);
    let mut state = State::new(
        0.0,
        vec![BodyState::at_rest(
            Vec3::new(stretch_m, 0.0, FOOT_M - depth),
            Quat::identity(),
        )],
    );
    let points = &mech.contact.as_ref().unwrap().shoes[0].ground_points_m;
    state.contact.anchors = points
        .iter()
        .map(|p| {
            Some(Anchor {
                point_m: Vec3::new(p.x, p.y, -0.5 * depth),
                sliding: false,
                normal_n: MASS_KG * G / 4.0,
            })
        })
        .collect();
    state
}

/// Runs the block under `load_n` for `t_s` at 1e-3 s from its anchors stretched by
/// `stretch_m`; returns the state at `t_mid_s` and at the end, and the Newton iterations
/// per step.
fn push(load_n: f64, stretch_m: f64, t_mid_s: f64, t_s: f64) -> (State, State, f64) {
    let mech = block(load_n);
    let mut ws = Workspace::new(&mech);
    let mut state = resting(&mech, stretch_m);
    let mut ga = GeneralizedAlpha::new(1e-3, 0.8, NewtonOptions::default());
    let mut mid = None;
    while state.t_s < t_s - 0.5e-3 {
        ga.step(&mech, &mut state, &mut ws).expect("converges");
        if mid.is_none() && state.t_s >= t_mid_s - 0.5e-3 {
            mid = Some(state.clone());
        }
    }
    (mid.unwrap(), state, ga.stats().newton_iterations_mean)
}

/// Below `μs·N` — at half of it, and at 0.95 of it, above `μd·N` — the block sticks. Started
/// with its springs carrying the load (`F/(4k)`, the load's step response would overshoot
/// the limit at 0.95), after 0.4 s it stands still (< 1e-6 m/s) at that deflection (within
/// 1e-6 of it: nothing creeps).
#[test]
fn a_block_below_the_static_limit_sticks() {
    let weight = MASS_KG * G;
    for fraction in [0.5, 0.95] {
        let load = fraction * MU_S * weight;
        let (_, end, iterations) = push(load, load / (4.0 * STICK.stiffness_n_per_m), 0.3, 0.4);
        let b = &end.bodies[0];
        let expect = load / (4.0 * STICK.stiffness_n_per_m);
        assert!(
            b.velocity_mps.norm() < 1e-6,
            "{fraction}: {}",
            b.velocity_mps
        );
        assert!(
            (b.position_m.x - expect).abs() < 1e-6 * expect,
            "{fraction}: x {:.4e} m, F/(4k) {expect:.4e} m",
            b.position_m.x
        );
        assert!(
            iterations <= 3.0,
            "{fraction}: {iterations} iterations a step"
        );
    }
}

/// Above `μs·N` the block slides: between 0.1 and 0.4 s its acceleration is
/// `(F − μd·m·g)/m` within 1e-6 (the cap is μd·N₀ of each step's start, and the normal
/// force stays the weight's share).
#[test]
fn a_block_above_the_static_limit_slides_at_the_dynamic_limit() {
    let weight = MASS_KG * G;
    let load = 1.2 * MU_S * weight;
    let (mid, end, _) = push(load, 0.0, 0.1, 0.4);
    let (v0, v1) = (mid.bodies[0].velocity_mps.x, end.bodies[0].velocity_mps.x);
    let accel = (v1 - v0) / (end.t_s - mid.t_s);
    let expect = (load - MU_D * weight) / MASS_KG;
    assert!(
        (accel - expect).abs() < 1e-6 * expect,
        "{accel:.5} m/s² against {expect:.5}"
    );
    assert!(end.bodies[0].velocity_mps.y.abs() < 1e-9);
}

/// The line search's premise: along a Newton correction the residual's directional
/// derivative `g(α) = Δᵀ r(v̇ + αΔ)` rises monotonically (the lagged cap makes the ground's
/// forces the gradient of a convex function; the normal law is monotone in the depth and
/// its rate), so its one root is the search's target. Checked at every step of the block's
/// breakaway under `1.2·μs·N` (its points sticking, reaching their caps and sliding), on
/// 41 points of α ∈ [0, 2]: `g(0) < 0`, never falling by more than 1e-9 of `|g(0)|`.
#[test]
fn the_residual_rises_along_newton_corrections_through_breakaway() {
    let mech = block(1.2 * MU_S * MASS_KG * G);
    let mut ws = Workspace::new(&mech);
    let mut state = resting(&mech, 0.0);
    let mut ga = GeneralizedAlpha::new(1e-3, 0.8, NewtonOptions::default());
    let alphas: Vec<f64> = (0..=40).map(|i| 0.05 * i as f64).collect();
    let (mut sliding_seen, mut directions) = (false, 0);
    for step in 0..30 {
        ga.step(&mech, &mut state, &mut ws).expect("converges");
        let g = ga
            .directional_derivatives(&mech, &state, &mut ws, &alphas)
            .expect("factors");
        if g[0] == 0.0 {
            continue; // already converged: no direction
        }
        assert!(g[0] < 0.0, "step {step}: g(0) = {:.3e}", g[0]);
        directions += 1;
        for (i, w) in g.windows(2).enumerate() {
            assert!(
                w[1] >= w[0] - 1e-9 * g[0].abs(),
                "step {step}: g falls from α = {:.2} to {:.2}: {:.6e} → {:.6e}",
                alphas[i],
                alphas[i + 1],
                w[0],
                w[1]
            );
        }
        sliding_seen |= state.contact.anchors.iter().flatten().any(|a| a.sliding);
    }
    assert!(sliding_seen, "the block never slid");
    assert!(
        directions >= 20,
        "only {directions} of 30 steps had a direction"
    );
}
