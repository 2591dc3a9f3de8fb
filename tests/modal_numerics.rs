//! The modal analysis' two shortcuts against the plain methods they replace, on the half
//! tank settled at 15 kN and then set moving (1 m/s forward, every body turning at
//! 5 rad/s, so the spinning bodies' kinematic rows and the sliding contacts are in `A`):
//! - the coloured central differences give the body-by-body state matrix bit for bit;
//! - the band's eigenvectors by inverse iteration agree with faer's dense ones: MAC ≥
//!   1 − 1e-6 for every mode above the rigid-body band (0.01 Hz) (six orders inside what the
//!   classification's shares and the tracking's 0.8 break could notice), the eigenvalues
//!   to 1e-9 of max|λ|. Measured worst MAC: 1 − 7e-10 parked, 1 − 3.1e-7 moving (a real,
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

    let band = eigen::Band {
        max_modulus: Some(250.0 * TAU),
        rigid_modulus: TAU * ClassifyOptions::default().rigid_below_hz,
    };
    let in_pool = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                eigen::solve(a.clone(), band, None, || {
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

/// The full tank parked is its own mirror (left and right tracks), and its state matrix
/// splits into symmetric and antisymmetric halves:
/// - `A` commutes with the mirror to the central differences' rounding (measured
///   max|PAPᵀ − A| = 1.7e-10 of max|A|, the split's bound 1e-8);
/// - the halves' eigenvalues in the 250 Hz band are `A`'s, each paired with its own, to
///   1e-5 of |λ| (measured 2.1e-6). That is the dense solver's own scatter on this matrix
///   (max|A| = 1.6e9, 1e6 times the band's largest |λ|): the eigenvalues of `PAPᵀ`, `A` relabelled,
///   differ from `A`'s by 3.4e-6.
///
/// The half tank, and the full tank with one shoe nudged 1 µm, are not mirrors and are
/// solved whole.
#[test]
fn mirror_halves_have_the_whole_eigenvalues() {
    use trackdyn::modal::mirror::Mirror;
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/atv_default_constant_15kN.ron");
    let mut scenario = Scenario::load(&path).unwrap();
    let half = scenario.prepare().unwrap();
    assert!(Mirror::of(&half.mechanism, &half.initial).is_none());
    if let trackdyn::scenario::Rig::Vehicle(rig) = &mut scenario.rig {
        rig.half_vehicle = false;
    }
    let p = scenario.prepare().unwrap();
    let (state, _) = trackdyn::scenario::settle::settle("test", &p, &scenario.settle).unwrap();
    let mech = &p.mechanism;
    let mut nudged = state.clone();
    nudged.bodies[mech.n_bodies() - 1].position_m.x += 1e-6;
    assert!(Mirror::of(mech, &nudged).is_none(), "a nudged shoe");
    let mirror = Mirror::of(mech, &state).expect("the parked full tank is its own mirror");

    let a = state_matrix(mech, &state, &DifferenceSteps::default());
    let image = mirror.image(&a);
    let max = |m: &faer::Mat<f64>| {
        (0..m.ncols())
            .flat_map(|c| (0..m.nrows()).map(move |r| (r, c)))
            .fold(0.0_f64, |x, (r, c)| x.max(m[(r, c)].abs()))
    };
    let asymmetry = max(&(&image - &a)) / max(&a);
    let (plus, minus) = mirror.split(&a).expect("A commutes with the mirror");
    assert_eq!(plus.nrows() + minus.nrows(), a.nrows());
    let mut halves = plus.eigenvalues().unwrap();
    halves.extend(minus.eigenvalues().unwrap());
    let rigid = TAU * ClassifyOptions::default().rigid_below_hz;
    let whole = a.eigenvalues().unwrap();
    // Each of `values` paired with its nearest unused whole eigenvalue: the worst
    // difference in the 250 Hz band, relative to |λ|.
    let worst_against_whole = |values: &[Complex<f64>]| {
        assert_eq!(values.len(), whole.len());
        let mut used = vec![false; whole.len()];
        let mut worst = 0.0_f64;
        for &l in values {
            let j = (0..whole.len())
                .filter(|&j| !used[j])
                .min_by(|&x, &y| (whole[x] - l).norm().total_cmp(&(whole[y] - l).norm()))
                .unwrap();
            used[j] = true;
            if l.norm() >= rigid && l.norm() <= TAU * 250.0 {
                worst = worst.max((whole[j] - l).norm() / l.norm());
            }
        }
        worst
    };
    let split = worst_against_whole(&halves);
    let relabelled = worst_against_whole(&image.eigenvalues().unwrap());
    println!(
        "max|PAPᵀ − A| {asymmetry:.1e} of max|A|; in the band, the halves' eigenvalues \
         {split:.1e} of |λ| from A's, PAPᵀ's {relabelled:.1e}"
    );
    assert!(asymmetry <= trackdyn::modal::mirror::MATRIX_TOLERANCE);
    assert!(split <= 1e-5, "{split:.2e} of |λ|");
}
