//! The modal analysis' two shortcuts against the plain methods they replace, on the half
//! tank settled at 15 kN and then set moving (1 m/s forward, every body turning at
//! 5 rad/s, so the spinning bodies' kinematic rows and the sliding contacts are in `A`):
//! - the coloured central differences give the body-by-body state matrix bit for bit;
//! - the band's eigenvectors by inverse iteration agree with faer's dense ones: MAC ≥
//!   1 − 1e-6 for every mode above the rigid-body band (0.01 Hz) (six orders inside what the
//!   classification's shares and the tracking's 0.8 break could notice), the eigenvalues
//!   to 1e-9 of max|λ|. Measured worst MAC: 1 − 7e-10 parked, 1 − 3.6e-8 moving (a real,
//!   overdamped eigenvalue at −10.2 1/s);
//! - the band's vectors, solved cluster by cluster in parallel, are the same bits on one
//!   thread and on two.

use nalgebra::Complex;
use std::f64::consts::TAU;
use std::path::Path;
use trackdyn::engine::Vec3;
use trackdyn::modal::{
    ClassifyOptions, DifferenceSteps, eigen, state_matrix, state_matrix_by_body,
};
use trackdyn::scenario::Scenario;

fn moving_tank() -> (trackdyn::scenario::study::Prepared, trackdyn::engine::State) {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/atv_default_constant_15kN.ron");
    let scenario = Scenario::load(&path).unwrap();
    let p = scenario.prepare().unwrap();
    let (mut state, _) = trackdyn::scenario::settle::settle("test", &p, &scenario.settle).unwrap();
    for b in &mut state.bodies {
        b.velocity_mps = Vec3::new(1.0, 0.0, 0.0);
        b.angular_velocity_radps = Vec3::new(0.0, 5.0, 0.0);
    }
    (p, state)
}

fn mac(u: &[Complex<f64>], v: &[Complex<f64>]) -> f64 {
    let dot: Complex<f64> = u.iter().zip(v).map(|(a, b)| a.conj() * b).sum();
    let norm = |x: &[Complex<f64>]| x.iter().map(|c| c.norm_sqr()).sum::<f64>();
    dot.norm_sqr() / (norm(u) * norm(v))
}

#[test]
fn modal_shortcuts_match_the_plain_methods() {
    let (p, state) = moving_tank();
    let steps = DifferenceSteps::default();
    let a = state_matrix(&p.mechanism, &state, &steps);
    let reference = state_matrix_by_body(&p.mechanism, &state, &steps);
    let n = a.nrows();
    let differing = (0..n)
        .flat_map(|j| (0..n).map(move |i| (i, j)))
        .filter(|&(i, j)| a[(i, j)].to_bits() != reference[(i, j)].to_bits())
        .count();
    assert_eq!(differing, 0, "entries of the coloured A that differ");
    drop(reference);

    let in_pool = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                eigen::solve(a.clone(), Some(250.0 * TAU), || {
                    panic!("the inverse iteration missed its residual")
                })
                .unwrap()
            })
    };
    let (band, two) = (in_pool(1), in_pool(2));
    let bits = |s: &eigen::EigenSolution| -> Vec<u64> {
        s.vectors
            .iter()
            .flatten()
            .chain(&s.values)
            .flat_map(|c| [c.re.to_bits(), c.im.to_bits()])
            .collect()
    };
    assert!(bits(&band) == bits(&two), "one thread and two differ");
    assert!(!band.dense_vectors, "the inverse iteration was refused");
    assert!(band.values.len() > 150);
    let dense = a.eigen().unwrap();
    let dense_values: Vec<Complex<f64>> = dense.S().column_vector().iter().copied().collect();
    let mut worst = (1.0_f64, Complex::new(0.0, 0.0));
    for (l, v) in band.values.iter().zip(&band.vectors) {
        if l.norm() < TAU * ClassifyOptions::default().rigid_below_hz {
            // Rigid-body motions, labelled by frequency alone: a cluster about zero (Jordan
            // blocks split by the differences) whose vectors are not unique.
            continue;
        }
        let j = (0..dense_values.len())
            .min_by(|&x, &y| {
                (dense_values[x] - l)
                    .norm()
                    .total_cmp(&(dense_values[y] - l).norm())
            })
            .unwrap();
        assert!(
            (dense_values[j] - l).norm() <= 1e-9 * band.scale,
            "eigenvalue {l}"
        );
        let u: Vec<Complex<f64>> = dense.U().col(j).iter().copied().collect();
        let m = mac(&u, v);
        if m < worst.0 {
            worst = (m, *l);
        }
    }
    println!("worst MAC 1 − {:.2e} at {}", 1.0 - worst.0, worst.1);
    assert!(
        worst.0 >= 1.0 - 1e-6,
        "mode at {}: MAC {}",
        worst.1,
        worst.0
    );
}
