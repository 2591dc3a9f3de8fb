//! Engine benchmarks: the straight-chain rig (chain_span1: 18 shoes, 19 bushings) and
//! the half tank (87 bodies, 73 shoes, contacts, at its wrapped design position) — one
//! evaluation of f(t, x), one explicit integration step, the state matrix and its
//! eigen-solution; the implicit engine's parts on the tank settled at 15 kN (half and
//! full vehicle): the settle itself, one generalized-α step, the Jacobian's element
//! blocks, the factorization of the iteration matrix and one solve; and a 2 s implicit
//! ride (`smoke_short`, class-D road, from its settled state); the evaluation and the ride on two
//! threads too. `cargo bench --bench
//! engine` (about 10 minutes; `cargo bench --bench engine -- ride_2s` for one).

#[path = "../tests/common/mod.rs"]
mod common;

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::path::Path;
use std::time::Instant;
use trackdyn::engine::integrator::sparse::SparseCholesky;
use trackdyn::engine::integrator::{GeneralizedAlpha, NewtonOptions};
use trackdyn::engine::jacobian::{self, JacobianScratch};
use trackdyn::engine::{Integrator, SemiImplicitEuler, Workspace, dynamics, evaluate};
use trackdyn::modal::{DifferenceSteps, eigen, state_matrix};
use trackdyn::scenario::Scenario;
use trackdyn::scenario::study::{Prepared, starting_state};
use trackdyn::sim::{Stepper, unobserved};

fn two_threads() -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap()
}

fn prepared(scenario: &str) -> Prepared {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(scenario);
    Scenario::load(&path).unwrap().prepare().unwrap()
}

/// Step, state matrix and eigen-solution of `p`, as `name/...`.
fn step_and_modes(c: &mut Criterion, name: &str, p: &Prepared, samples: usize) {
    let mut ws = Workspace::new(&p.mechanism);
    let mut state = p.initial.clone();
    let mut integ = SemiImplicitEuler::new(p.dt_s);
    c.bench_function(&format!("{name}/step"), |b| {
        b.iter(|| integ.step(&p.mechanism, &mut state, &mut ws).unwrap())
    });
    let a = state_matrix(&p.mechanism, &p.initial, &DifferenceSteps::default());
    let mut g = c.benchmark_group(name);
    g.sample_size(samples);
    g.bench_function(format!("state_matrix_{}", a.nrows()), |b| {
        b.iter(|| {
            state_matrix(
                &p.mechanism,
                black_box(&p.initial),
                &DifferenceSteps::default(),
            )
        })
    });
    g.bench_function(format!("eigen_{}", a.nrows()), |b| {
        b.iter(|| {
            eigen::solve(
                black_box(a.clone()),
                eigen::Band {
                    max_modulus: Some(250.0 * std::f64::consts::TAU),
                    rigid_modulus: 0.01 * std::f64::consts::TAU,
                },
                None,
                || unreachable!("the tank's matrix has the state layout"),
            )
            .unwrap()
        })
    });
    g.finish();
}

fn chain(c: &mut Criterion) {
    let p = prepared("chain_span1.ron");
    let mut ws = Workspace::new(&p.mechanism);
    c.bench_function("chain_span1/evaluate", |b| {
        b.iter(|| evaluate(&p.mechanism, black_box(&p.initial), &mut ws))
    });
    step_and_modes(c, "chain_span1", &p, 100);
}

fn tank(c: &mut Criterion) {
    let p = prepared("atv_default_constant_15kN.ron");
    let mut ws = Workspace::new(&p.mechanism);
    let mut state = p.initial.clone();
    dynamics::ensure_history(&p.mechanism, &mut state, &mut ws);
    c.bench_function("half_tank/evaluate", |b| {
        b.iter(|| evaluate(&p.mechanism, black_box(&state), &mut ws))
    });
    // The ground's forces beside the rest (`engine::parallel`), timed inside the pool.
    let pool = two_threads();
    c.bench_function("half_tank/evaluate_two_threads", |b| {
        b.iter_custom(|iters| {
            pool.install(|| {
                let start = Instant::now();
                for _ in 0..iters {
                    evaluate(&p.mechanism, black_box(&state), &mut ws);
                }
                start.elapsed()
            })
        })
    });
    step_and_modes(c, "half_tank", &p, 10);
}

/// The implicit engine's parts (5e-4 s) on the settled 15 kN tank, as `name/...`: the
/// half vehicle, or both tracks with `full`.
fn implicit_parts(c: &mut Criterion, name: &str, full: bool) {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/atv_default_constant_15kN.ron");
    let mut scenario = Scenario::load(&path).unwrap();
    if let trackdyn::scenario::Rig::Vehicle(rig) = &mut scenario.rig {
        rig.half_vehicle = !full;
    }
    let p = scenario.prepare().unwrap();
    let settle = || trackdyn::scenario::settle::settle("bench", &p, &scenario.settle).unwrap();
    let (mut state, _) = settle();
    let mech = &p.mechanism;
    let mut ws = Workspace::new(mech);
    dynamics::sync_history(mech, &mut state, &mut ws, 0.0);
    let mut g = c.benchmark_group(name);
    g.sample_size(10);
    g.bench_function("settle", |b| b.iter(settle));
    g.sample_size(20);
    let mut integ = GeneralizedAlpha::new(5e-4, 0.8, NewtonOptions::default());
    let mut s = state.clone();
    g.bench_function("step", |b| {
        b.iter(|| integ.step(mech, &mut s, &mut ws).unwrap())
    });
    let mut scratch = JacobianScratch::new(mech);
    let mut blocks = Vec::new();
    g.bench_function("jacobian_blocks", |b| {
        b.iter(|| jacobian::assemble(mech, black_box(&state), &mut scratch, &mut blocks))
    });
    let n = 6 * mech.n_bodies();
    let mut chol = SparseCholesky::default();
    g.bench_function("factor", |b| {
        b.iter(|| {
            chol.factor(&mech.bodies, black_box(&blocks), 2.5e-4, 6.4e-8)
                .unwrap()
        })
    });
    let mut rhs = vec![1.0; n];
    g.bench_function("solve", |b| {
        b.iter(|| chol.solve_in_place(black_box(&mut rhs)))
    });
    g.finish();
}

fn implicit(c: &mut Criterion) {
    implicit_parts(c, "half_tank_implicit", false);
    implicit_parts(c, "full_tank_implicit", true);
}

/// 2 s of `smoke_short`'s ride on the implicit engine (5e-4 s), from its settled state
/// (settled once, outside the timing): 4000 steps with the speed controller, pair
/// finding, stiction and the class-D road.
fn ride(c: &mut Criterion) {
    let scenario = common::implicit_smoke(2.0, Vec::new());
    let p = scenario.prepare().unwrap();
    let (settled, _) = starting_state(&scenario, &p).unwrap();
    let mut g = c.benchmark_group("smoke_short_implicit");
    g.sample_size(10);
    g.measurement_time(std::time::Duration::from_secs(60));
    let ride_2s = || {
        let mut state = settled.clone();
        let ride = scenario.ride(&p, &mut state).unwrap();
        let mut stepper = Stepper::new(p.integrator(), &ride.mechanism, state.t_s, 2.0);
        stepper.finish(&ride, &mut state, &mut unobserved).unwrap();
        state
    };
    g.bench_function("ride_2s", |b| b.iter(ride_2s));
    let pool = two_threads();
    g.bench_function("ride_2s_two_threads", |b| b.iter(|| pool.install(ride_2s)));
    g.finish();
}

criterion_group!(benches, chain, tank, implicit, ride);
criterion_main!(benches);
