//! Engine benchmarks: the straight-chain rig (chain_span1: 18 shoes, 19 bushings) and
//! the half tank — one integration step, one evaluation of f(t, x), the state matrix and
//! its eigen-solution. `cargo bench --bench engine`.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::path::Path;
use trackdyn::engine::{Integrator, SemiImplicitEuler, Workspace, evaluate};
use trackdyn::modal::{DifferenceSteps, eigen, state_matrix};
use trackdyn::scenario::Scenario;

fn chain() -> trackdyn::scenario::study::Prepared {
    Scenario::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/chain_span1.ron"))
        .unwrap()
        .prepare()
        .unwrap()
}

fn engine(c: &mut Criterion) {
    let p = chain();
    let mut ws = Workspace::new(&p.mechanism);
    c.bench_function("chain_span1/evaluate", |b| {
        b.iter(|| evaluate(&p.mechanism, black_box(&p.initial), &mut ws))
    });
    let mut state = p.initial.clone();
    let mut integ = SemiImplicitEuler { dt_s: p.dt_s };
    c.bench_function("chain_span1/step", |b| {
        b.iter(|| integ.step(&p.mechanism, &mut state, &mut ws))
    });
    c.bench_function("chain_span1/state_matrix", |b| {
        b.iter(|| {
            state_matrix(
                &p.mechanism,
                black_box(&p.initial),
                &DifferenceSteps::default(),
            )
        })
    });
    let a = state_matrix(&p.mechanism, &p.initial, &DifferenceSteps::default());
    c.bench_function("chain_span1/eigen_216", |b| {
        b.iter(|| eigen::solve(black_box(&a)).unwrap())
    });
}

/// The half tank of the study (87 bodies, 73 shoes, contacts) at its wrapped design
/// position: one step (pairs found every 10th), the 1044-state matrix, its eigen-solution.
fn tank(c: &mut Criterion) {
    let p = Scenario::load(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/atv_default_static_15kN.ron"),
    )
    .unwrap()
    .prepare()
    .unwrap();
    let mut ws = Workspace::new(&p.mechanism);
    let mut state = p.initial.clone();
    let mut integ = SemiImplicitEuler { dt_s: p.dt_s };
    c.bench_function("half_tank/step", |b| {
        b.iter(|| integ.step(&p.mechanism, &mut state, &mut ws))
    });
    let mut g = c.benchmark_group("half_tank_modal");
    g.sample_size(10);
    g.bench_function("state_matrix_1044", |b| {
        b.iter(|| {
            state_matrix(
                &p.mechanism,
                black_box(&p.initial),
                &DifferenceSteps::default(),
            )
        })
    });
    let a = state_matrix(&p.mechanism, &p.initial, &DifferenceSteps::default());
    g.bench_function("eigen_1044", |b| {
        b.iter(|| eigen::solve(black_box(&a)).unwrap())
    });
    g.finish();
}

criterion_group!(benches, engine, tank);
criterion_main!(benches);
