//! Engine benchmarks on the straight-chain rig (chain_span1: 18 shoes, 19 bushings):
//! one integration step, one evaluation of f(t, x), the state matrix and its
//! eigen-solution. `cargo bench --bench engine`.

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
    faer::set_global_parallelism(faer::Par::Seq);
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

criterion_group!(benches, engine);
criterion_main!(benches);
