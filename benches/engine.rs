//! Engine benchmarks: the straight-chain rig (chain_span1: 18 shoes, 19 bushings) and
//! the half tank (87 bodies, 73 shoes, contacts, at its wrapped design position) — one
//! integration step, the state matrix and its eigen-solution; and one evaluation of
//! f(t, x) for the chain. `cargo bench --bench engine`.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::path::Path;
use trackdyn::engine::{Integrator, SemiImplicitEuler, Workspace, evaluate};
use trackdyn::modal::{DifferenceSteps, eigen, state_matrix};
use trackdyn::scenario::Scenario;
use trackdyn::scenario::study::Prepared;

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
        b.iter(|| eigen::solve(black_box(&a)).unwrap())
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
    step_and_modes(c, "half_tank", &prepared("atv_default_static_15kN.ron"), 10);
}

criterion_group!(benches, chain, tank);
criterion_main!(benches);
