//! The assembled element blocks against a central difference of the whole `f`: the
//! generalized forces `M·f(x)` of the half tank at its wrapped design state (bushings,
//! joints, tensioner, 34 shoe–wheel pairs with teeth and guides, the ground points),
//! moved along a pseudo-random direction of every body's pose tangent (world translation,
//! body rotation; step 1e-8) or velocity (1e-6). Agreement per degree of freedom within
//! 1e-4 of what its own elements contribute there (the sum of their terms' magnitudes),
//! so that a soft element's error is not hidden under the stiffest bushing's (measured
//! 5.1e-5 for poses, 1.6e-9 for velocities; the velocity blocks leave out only the
//! gyroscopic term). Pairs on their kink at zero depth are left out (below): with them the
//! idler's slide row differed by 2.6e3 of its scale, which the old normalization by the
//! largest rate in the tank hid.

use std::path::Path;
use trackdyn::engine::contact::dispatch::{ContactElement, ContactModel};
use trackdyn::engine::force::{Block12, ForceElement, Wrenches};
use trackdyn::engine::jacobian::{self, BlockEntry, JacobianScratch};
use trackdyn::engine::{BodyId, State, Vec3, Workspace, dynamics, evaluate, rotation};
use trackdyn::scenario::Scenario;
use trackdyn::scenario::study::Prepared;

fn generalized(p: &Prepared, s: &State, ws: &mut Workspace) -> Vec<f64> {
    evaluate(&p.mechanism, s, ws);
    let mut q = Vec::new();
    for (i, b) in p.mechanism.bodies.iter().enumerate() {
        q.extend((ws.linear_acc[i] * b.mass_kg).iter());
        q.extend(ws.angular_acc[i].component_mul(&b.inertia_kg_m2).iter());
    }
    q
}

/// A deterministic direction with components in [−1, 1].
fn direction(n: usize, seed: u64) -> Vec<f64> {
    let mut x = seed;
    (0..n)
        .map(|_| {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((x >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        })
        .collect()
}

/// The 15 kN half tank at its wrapped design state, with its contact history found.
fn wrapped_tank() -> (Prepared, State) {
    wrapped(true)
}

/// The 15 kN tank, half or both tracks, at its wrapped design state, with its contact
/// history found.
fn wrapped(half: bool) -> (Prepared, State) {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/atv_default_constant_15kN.ron");
    let mut scenario = Scenario::load(&path).unwrap();
    if let trackdyn::scenario::Rig::Vehicle(rig) = &mut scenario.rig {
        rig.half_vehicle = half;
    }
    let p = scenario.prepare().unwrap();
    let mut state = p.initial.clone();
    dynamics::sync_history(
        &p.mechanism,
        &mut state,
        &mut Workspace::new(&p.mechanism),
        0.0,
    );
    (p, state)
}

/// Central differences of one contact element's own force (`jacobian::element_blocks` on
/// `apply_element`) at `state`.
fn contact_differences(
    model: &ContactModel,
    state: &State,
    element: ContactElement,
    bodies: [Option<BodyId>; 2],
    scratch: &mut Wrenches,
) -> Vec<BlockEntry> {
    let mut fd = Vec::new();
    jacobian::element_blocks(
        bodies,
        &mut state.clone(),
        scratch,
        &mut |st, w| model.apply_element(st, element, w),
        true,
        &mut fd,
    );
    fd
}

#[test]
fn blocks_match_a_difference_of_f_on_the_tank() {
    use trackdyn::engine::contact::pair_blocks::pair_points;
    let (p, mut x0) = wrapped_tank();
    let mech = &p.mechanism;
    // Pairs with a point within 1 µm of touching leave the history: the differences would
    // straddle the law's kink at zero depth there (four idler pairs touch at exactly 0
    // depth at the wrapped state), and see half its stiffness.
    let model = mech.contact.as_ref().unwrap();
    let before = x0.contact.pairs.len();
    let probe = x0.clone();
    x0.contact.pairs.retain(|&pair| {
        pair_points(model, &probe, pair).is_none_or(|(rims, teeth)| {
            rims.iter()
                .flatten()
                .map(|(cp, _)| cp)
                .chain(teeth.iter().flatten())
                .all(|cp| cp.depth_m.abs() >= 1e-6)
        })
    });
    eprintln!("{} of {before} pairs kept", x0.contact.pairs.len());
    let mut ws = Workspace::new(mech);
    let mut blocks = Vec::new();
    jacobian::assemble(mech, &x0, &mut JacobianScratch::new(mech), &mut blocks);
    let n = mech.n_bodies();
    for (kind, seed) in [("pose", 1), ("velocity", 2)] {
        let e = direction(6 * n, seed);
        let moved = |eps: f64| {
            let mut s = x0.clone();
            for (i, b) in s.bodies.iter_mut().enumerate() {
                let lin = Vec3::new(e[6 * i], e[6 * i + 1], e[6 * i + 2]) * eps;
                let ang = Vec3::new(e[6 * i + 3], e[6 * i + 4], e[6 * i + 5]) * eps;
                if kind == "pose" {
                    b.position_m += lin;
                    b.orientation *= rotation::exp(&ang);
                } else {
                    b.velocity_mps += lin;
                    b.angular_velocity_radps += ang;
                }
            }
            s
        };
        let eps = if kind == "pose" { 1e-8 } else { 1e-6 };
        let qp = generalized(&p, &moved(eps), &mut ws);
        let qm = generalized(&p, &moved(-eps), &mut ws);
        let fd: Vec<f64> = qp
            .iter()
            .zip(&qm)
            .map(|(a, b)| (a - b) / (2.0 * eps))
            .collect();
        // Each row's scale is what its own elements contribute (the sum of their terms'
        // magnitudes), so a soft element's error is not hidden under the stiffest
        // bushing's force elsewhere.
        let mut jv = vec![0.0; 6 * n];
        let mut row_scale = vec![0.0; 6 * n];
        for b in &blocks {
            let m = if kind == "pose" {
                b.stiffness
            } else {
                b.damping
            };
            for r in 0..6 {
                for c in 0..6 {
                    let term = m[(r, c)] * e[6 * b.col + c];
                    jv[6 * b.row + r] -= term;
                    row_scale[6 * b.row + r] += term.abs();
                }
            }
        }
        let floor = 1e-9 * row_scale.iter().copied().fold(0.0, f64::max);
        let mut worst = (0.0, 0);
        for i in 0..6 * n {
            let d = (jv[i] - fd[i]).abs() / row_scale[i].max(floor);
            if d > worst.0 {
                worst = (d, i);
            }
        }
        eprintln!("{kind}: worst {:.2e} of its row's scale", worst.0);
        let i = worst.1;
        assert!(
            worst.0 < 1e-4,
            "{kind}: {:.3e} of its row's scale {:.3e} at {} ({i}): blocks {:.4e}, f {:.4e}",
            worst.0,
            row_scale[i],
            mech.bodies[i / 6].name,
            jv[i],
            fd[i]
        );
    }
}

/// The integrator's block Cholesky of the tank's iteration matrix `M + c·C + k·K`
/// (symmetrized; γ′ and β′ of a 2.5e-4 s step at ρ∞ = 0.8) solves as faer's sparse Cholesky of
/// the same matrix, on the real pattern: the chain, 34 shoe–wheel pairs, the hull arrow
/// and their fill. Agreement within 1e-10 relative (measured 7e-16).
#[test]
fn block_cholesky_solves_the_tank_as_faer_does() {
    use faer::linalg::solvers::Solve;
    use faer::sparse::{SparseColMat, Triplet};
    use trackdyn::engine::integrator::sparse::SparseCholesky;
    let (p, x0) = wrapped_tank();
    let mech = &p.mechanism;
    let mut blocks = Vec::new();
    jacobian::assemble(mech, &x0, &mut JacobianScratch::new(mech), &mut blocks);
    let (c, k) = (1.273e-4, 1.607e-8);
    let mut triplets = Vec::new();
    for (i, b) in mech.bodies.iter().enumerate() {
        for (a, m) in b.mass_diagonal().into_iter().enumerate() {
            triplets.push(Triplet::new(6 * i + a, 6 * i + a, m));
        }
    }
    for e in &blocks {
        let s = c * e.damping + k * e.stiffness;
        for (r, q) in (0..6).flat_map(|r| (0..6).map(move |q| (r, q))) {
            triplets.push(Triplet::new(6 * e.row + r, 6 * e.col + q, 0.5 * s[(r, q)]));
            triplets.push(Triplet::new(6 * e.col + q, 6 * e.row + r, 0.5 * s[(r, q)]));
        }
    }
    let n = 6 * mech.n_bodies();
    let faer_llt = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &triplets)
        .unwrap()
        .sp_cholesky(faer::Side::Lower)
        .unwrap();
    let rhs: Vec<f64> = direction(n, 7);
    let mut expect = rhs.clone();
    faer_llt.solve_in_place(faer::MatMut::from_column_major_slice_mut(&mut expect, n, 1));

    let mut blocked = SparseCholesky::default();
    blocked.factor(&mech.bodies, &blocks, c, k).unwrap();
    let mut x = rhs;
    blocked.solve_in_place(&mut x);
    let norm = |v: &[f64]| v.iter().map(|a| a * a).sum::<f64>().sqrt();
    let diff: Vec<f64> = x.iter().zip(&expect).map(|(a, b)| a - b).collect();
    let err = norm(&diff) / norm(&expect);
    assert!(err < 1e-10, "{err:.2e}");
}

/// The full tank's iteration matrix factored in the order split by track (the left
/// track's bodies, the right track's, the hull; `integrator::block_cholesky`), its blocks
/// in the step's two halves (`jacobian::SplitBlocks`), solves as the unsplit factor of all
/// its blocks in one list, within 1e-10 relative (measured 2e-17), with at most 3 % more
/// blocks in `L` (measured 402 against 401 below the diagonal).
#[test]
fn the_full_tank_factored_by_track_solves_as_in_one_order() {
    use trackdyn::engine::integrator::sparse::SparseCholesky;
    use trackdyn::engine::jacobian::SplitBlocks;
    let (p, x0) = wrapped(false);
    let mech = &p.mechanism;
    assert!(mech.partition.splits(), "both tracks marked");
    let mut split = SplitBlocks::new(mech);
    split.assemble(mech, &x0, false);
    let [first, second] = split.halves();
    assert!(!first.is_empty() && !second.is_empty());
    let (c, k) = (1.273e-4, 1.607e-8);
    let mut by_track = SparseCholesky::default();
    by_track
        .factor_halves(&mech.bodies, &mech.partition, split.halves(), c, k)
        .unwrap();
    let mut whole = SparseCholesky::default();
    whole
        .factor(&mech.bodies, &[first, second].concat(), c, k)
        .unwrap();
    let rhs = direction(6 * mech.n_bodies(), 11);
    let (mut x, mut expect) = (rhs.clone(), rhs);
    by_track.solve_in_place(&mut x);
    whole.solve_in_place(&mut expect);
    let norm = |v: &[f64]| v.iter().map(|a| a * a).sum::<f64>().sqrt();
    let diff: Vec<f64> = x.iter().zip(&expect).map(|(a, b)| a - b).collect();
    let err = norm(&diff) / norm(&expect);
    let (split_fill, whole_fill) = (
        by_track.factor_blocks_below().unwrap(),
        whole.factor_blocks_below().unwrap(),
    );
    eprintln!(
        "L blocks below the diagonal: by track {split_fill}, in one order {whole_fill}; error {err:.1e}"
    );
    assert!(err < 1e-10, "{err:.2e}");
    assert!(
        split_fill * 100 <= whole_fill * 103,
        "{split_fill} against {whole_fill}"
    );
}

/// The analytic blocks of the ground points against central differences of each point's
/// own force (`jacobian::element_blocks` on `apply_element`), on the tank at its design
/// state: released anchors (the settle), sticking anchors stretched by 20 µm, and
/// anchors stretched by 1 mm and sliding. Agreement within 1e-3 of each block's largest entry (the
/// analytic blocks leave out the 0.25 mm shift of the contact point with the depth).
#[test]
fn ground_point_blocks_match_their_differences() {
    use trackdyn::engine::contact::ground_blocks::ground_point_blocks;
    use trackdyn::engine::contact::stick::{Anchor, Anchoring};
    let (p, mut base) = wrapped_tank();
    let mech = &p.mechanism;
    let model = mech.contact.as_ref().unwrap();
    // Some motion, so the dampers and the sliding directions matter.
    for (i, b) in base.bodies.iter_mut().enumerate() {
        b.velocity_mps = Vec3::new(0.01 * (i % 3) as f64, -0.004, 0.002 * (i % 5) as f64);
        b.angular_velocity_radps = Vec3::new(0.0, 0.05 * (i % 2) as f64, 0.01);
    }
    let mut checked = 0;
    for case in ["released", "sticking", "sliding"] {
        let mut state = base.clone();
        match case {
            "released" => state.contact.anchoring = Anchoring::Released,
            _ => {
                // A sliding point's force μN·t̂ turns over a stretch of |trial|/k_s: at
                // 1 mm the differences' truncation (h/L)² is 1e-8; at 20 µm it was 3e-3.
                let stretch = if case == "sliding" { 1e-3 } else { 2e-5 };
                for a in state.contact.anchors.iter_mut().flatten() {
                    *a = Anchor {
                        point_m: a.point_m + Vec3::new(stretch, -0.5 * stretch, 0.0),
                        sliding: case == "sliding",
                        normal_n: a.normal_n,
                    };
                }
            }
        }
        let mut scratch = Wrenches::zeros(mech.n_bodies());
        for (element, bodies) in model.elements(&state) {
            let ContactElement::GroundPoint {
                index,
                body,
                local_m,
            } = element
            else {
                continue;
            };
            let (k, c) = ground_point_blocks(model, &state, index, body, &local_m)
                .unwrap()
                .unwrap_or_default();
            let fd = contact_differences(model, &state, element, bodies, &mut scratch);
            let e = &fd[0];
            for (name, a, b) in [("K", &k, &e.stiffness), ("C", &c, &e.damping)] {
                let scale = b.abs().max().max(a.abs().max());
                if scale == 0.0 {
                    continue;
                }
                let err = (a - b).abs().max();
                assert!(
                    err <= 1e-3 * scale,
                    "{case}, point {index}, {name}: {err:.3e} of {scale:.3e}\nanalytic {a}\ndifferences {b}"
                );
                checked += 1;
            }
        }
    }
    assert!(checked > 200, "{checked} blocks compared");
}

/// The tank at its wrapped design state with every body moving (distinct linear and
/// angular velocities) and, with `turn`, every body turned off its design attitude.
fn moving_tank(turn: bool) -> (Prepared, State) {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/atv_default_constant_15kN.ron");
    let p = Scenario::load(&path).unwrap().prepare().unwrap();
    let mut state = p.initial.clone();
    for (i, b) in state.bodies.iter_mut().enumerate() {
        b.velocity_mps = Vec3::new(0.3 * (i % 3) as f64, -0.1, 0.05 * (i % 5) as f64);
        b.angular_velocity_radps = Vec3::new(0.2, 2.0 * (i % 4) as f64 - 3.0, 0.1);
        if turn {
            b.orientation *= rotation::exp(&Vec3::new(0.1, -0.2 * (i % 3) as f64, 0.15));
        }
    }
    (p, state)
}

/// Each bushing's analytic blocks (`force::bushing_blocks`: damping `GᵀCG` from its rate
/// map; material, damper and geometric stiffness) against central differences of its own
/// `apply` in every coordinate, on the wrapped tank with every body moving (so the
/// dampers' rates and the frames' turning matter), as modelled and with a strong
/// rotational damper: within 1e-6 of the largest entry of each 3×3 part (translation,
/// rotation; parts below 1e-8 of the block's largest entry count as that). Both sides are
/// exact up to the differences' truncation, (h/L)² ≈ 1e-10, and their rounding,
/// ≈ 1e-16·|Q|/h.
#[test]
fn bushing_blocks_match_their_differences() {
    let (p, state) = moving_tank(false);
    let mech = &p.mechanism;
    let mut scratch = trackdyn::engine::force::Wrenches::zeros(mech.n_bodies());
    let mut checked = 0;
    // Each bushing as modelled, and with a strong rotational damper (the tank's links damp
    // their pin rotation by only 0.01 N·m·s/rad, too little for ∂J/∂δ·ω to show).
    let damped = mech.bushings.iter().map(|b| {
        let mut b = b.clone();
        b.law.rot_damping_nms_per_rad = Vec3::new(500.0, 800.0, 300.0);
        b
    });
    for bushing in mech.bushings.iter().cloned().chain(damped) {
        let bushing = &bushing;
        let (mut analytic, mut fd) = (Vec::new(), Vec::new());
        let mut s = state.clone();
        jacobian::bushing_blocks(bushing, &s, &mut analytic);
        jacobian::element_blocks(
            bushing.bodies(),
            &mut s,
            &mut scratch,
            &mut |st, w| {
                bushing.apply(st, w);
            },
            false,
            &mut fd,
        );
        assert_eq!(analytic.len(), fd.len());
        for (a, b) in analytic.iter().zip(&fd) {
            for (name, x, y) in [
                ("K", &a.stiffness, &b.stiffness),
                ("C", &a.damping, &b.damping),
            ] {
                let whole = x.abs().max().max(y.abs().max());
                // Per 3×3 part (translation, rotation), so that small rotational terms count.
                for (r, c) in [(0, 0), (0, 3), (3, 0), (3, 3)] {
                    let (xs, ys) = (x.fixed_view::<3, 3>(r, c), y.fixed_view::<3, 3>(r, c));
                    let scale = xs.abs().max().max(ys.abs().max()).max(1e-8 * whole);
                    let err = (xs - ys).abs().max();
                    assert!(
                        err <= 1e-6 * scale,
                        "{} ({}, {}) {name}[{r}, {c}]: {err:.3e} of {scale:.3e}",
                        bushing.name,
                        a.row,
                        a.col
                    );
                }
                checked += 1;
            }
        }
    }
    assert!(checked > 500, "{checked} blocks compared");
}

/// An element's analytic `(K, C)` against central differences of its own `apply` in every
/// coordinate of its bodies, per 3×3 part within 1e-6 of the part's largest entry plus
/// 1e-8 of the element's largest (the differences' rounding, ≈ 1e-16·|Q|/h, is 1e-9 of
/// it: a drive's wheel block is zero, its differences 4.5e-6 of 4.2e3). Returns the number
/// of parts compared.
fn check_element_blocks(
    name: &str,
    element: &dyn ForceElement,
    (k, c): (Block12, Block12),
    state: &State,
    scratch: &mut Wrenches,
) -> usize {
    let mut fd = Vec::new();
    let mut s = state.clone();
    jacobian::element_blocks(
        element.bodies(),
        &mut s,
        scratch,
        &mut |st, w| {
            element.apply(st, w);
        },
        false,
        &mut fd,
    );
    let sides: Vec<usize> = element
        .bodies()
        .iter()
        .enumerate()
        .filter_map(|(side, b)| b.map(|_| side))
        .collect();
    let mut entries = fd.iter();
    let mut compared = 0;
    let largest = |m: &Block12| m.abs().max();
    for &r in &sides {
        for &q in &sides {
            let e = entries.next().expect("one entry per body pair");
            for (kind, analytic, fd) in [("K", &k, &e.stiffness), ("C", &c, &e.damping)] {
                let a = analytic.fixed_view::<6, 6>(6 * r, 6 * q);
                let whole = largest(analytic);
                for (i, j) in [(0, 0), (0, 3), (3, 0), (3, 3)] {
                    let (x, y) = (a.fixed_view::<3, 3>(i, j), fd.fixed_view::<3, 3>(i, j));
                    let scale = x.abs().max().max(y.abs().max());
                    let err = (x - y).abs().max();
                    assert!(
                        err <= 1e-6 * scale + 1e-8 * whole,
                        "{name} ({r}, {q}) {kind}[{i}, {j}]: {err:.3e} of {scale:.3e}\n{x}\n{y}"
                    );
                    compared += 1;
                }
            }
        }
    }
    compared
}

/// The tensioner's, the dead loads' and the drive's analytic blocks (their `blocks`)
/// against differences of their own loads, on the wrapped tank with every body moving
/// and turned off its design attitude (so the slide axis, the arms and the carrier's
/// frame all turn): the tank's constant-force tensioner, the same with a spring
/// (3e5 N/m) and a damper (2e4 N·s/m), and with its idler marker off the idler's centre;
/// a load with a force, a torque and an arm; a drive torque between the hull and a wheel.
#[test]
fn tensioner_load_and_drive_blocks_match_their_differences() {
    use trackdyn::engine::force::{ConstantLoad, DriveTorque};
    let (p, mut state) = moving_tank(true);
    let mech = &p.mechanism;
    state.control.drive_torque_nm = vec![-4200.0];
    let mut scratch = Wrenches::zeros(mech.n_bodies());
    let mut compared = 0;
    assert!(!mech.tensioners.is_empty());
    for t in &mech.tensioners {
        let mut sprung = t.clone();
        sprung.stiffness_n_per_m = 3e5;
        sprung.damping_ns_per_m = 2e4;
        let mut offset = sprung.clone();
        offset.frame2.pose.translation.vector += Vec3::new(0.05, -0.03, 0.02);
        for (name, e) in [("tensioner", t), ("sprung", &sprung), ("offset", &offset)] {
            compared += check_element_blocks(name, e, e.blocks(&state), &state, &mut scratch);
        }
    }
    let hull = mech.body_id("hull").expect("a hull");
    let wheel = BodyId(hull.0 + 1);
    let load = ConstantLoad {
        name: "load".into(),
        body: wheel,
        point_body_m: Vec3::new(0.2, -0.1, 0.3),
        force_world_n: Vec3::new(300.0, -150.0, -2000.0),
        torque_world_nm: Vec3::new(40.0, 700.0, -90.0),
    };
    compared += check_element_blocks("load", &load, load.blocks(&state), &state, &mut scratch);
    let drive = DriveTorque {
        name: "drive".into(),
        carrier: hull,
        wheel,
        axis_body: Vec3::new(0.0, 1.0, 0.0),
        input: 0,
    };
    compared += check_element_blocks("drive", &drive, drive.blocks(&state), &state, &mut scratch);
    assert!(compared >= 3 * 32 + 8 + 32, "{compared} parts compared");
}

/// The neglected terms of the pair blocks (the contact point sliding over the surfaces:
/// moment arms, order N per unit translation; the rim normal turning with the face)
/// measured at most 3.5e-3 of a block's largest entry; the differences' own error is
/// below 1e-6 of it.
const PAIR_TOL: f64 = 5e-3;

/// The analytic blocks of every shoe–wheel pair (`contact::pair_blocks`) against central
/// differences of the pair's own force (`jacobian::element_blocks` on `apply_element`)
/// on the wrapped 15 kN tank: each pair as wrapped, with its shoe pressed onto the rim
/// 0.3 mm deep (≈ 10 kN) and 0.05 mm deep (inside the damping ramp and the guide's
/// engagement ramp), and a sprocket pair's shoe pressed 0.2 mm onto its nearer tooth; each
/// at rest and with every body moving (so friction's slip terms, the dampers and the
/// guide's rate count). Each 3×3 part (translation, rotation) within `PAIR_TOL` of the
/// block's largest entry. Pairs with a point within 1 µm of touching are skipped: there
/// the differences (steps up to 1e-7 m, and 1e-7 rad on 0.3 m arms) straddle the law's
/// kink at zero depth (at the wrapped state four idler pairs touch at exactly 0 depth).
#[test]
fn pair_blocks_match_their_differences() {
    use trackdyn::engine::contact::pair_blocks::{deepest, pair_blocks, pair_points};
    let (p, rest) = wrapped_tank();
    let mech = &p.mechanism;
    let model = mech.contact.as_ref().unwrap();
    let mut moving = rest.clone();
    for (i, b) in moving.bodies.iter_mut().enumerate() {
        b.velocity_mps = Vec3::new(0.02 * (i % 3) as f64, -0.01, 0.005 * (i % 5) as f64);
        b.angular_velocity_radps = Vec3::new(0.01, 0.1 * (i % 4) as f64 - 0.15, 0.02);
    }
    let mut scratch = Wrenches::zeros(mech.n_bodies());
    let mut worst = (0.0_f64, String::new());
    let mut compared = 0;
    for (element, bodies) in model.elements(&rest) {
        let ContactElement::Pair(ci, cj) = element else {
            continue;
        };
        let shoe = bodies[1].unwrap().0;
        // The shoe moved by `−n·s` presses `s` deeper along the normal `n`.
        let pressed = |base: &State, n: Vec3, deeper_m: f64| {
            let mut s = base.clone();
            s.bodies[shoe].position_m -= n * deeper_m;
            s
        };
        let mut cases = Vec::new();
        for base in [&rest, &moving] {
            let (rims, teeth) = pair_points(model, base, (ci, cj)).unwrap();
            let (rim, _) = deepest(&rims).unwrap();
            cases.push(("as wrapped", base.clone()));
            for target in [3e-4, 5e-5] {
                cases.push((
                    "on the rim",
                    pressed(base, rim.normal, target - rim.depth_m),
                ));
            }
            if let Some(tooth) = teeth
                .iter()
                .flatten()
                .max_by(|a, b| a.depth_m.total_cmp(&b.depth_m))
            {
                cases.push((
                    "on a tooth",
                    pressed(base, tooth.normal, 2e-4 - tooth.depth_m),
                ));
            }
        }
        for (case, state) in cases {
            let (rims, teeth) = pair_points(model, &state, (ci, cj)).unwrap();
            let (rim, _) = deepest(&rims).unwrap();
            if rims
                .iter()
                .flatten()
                .map(|(cp, _)| cp)
                .chain(teeth.iter().flatten())
                .any(|cp| cp.depth_m.abs() < 1e-6)
            {
                continue;
            }
            let a = pair_blocks(model, &state, (ci, cj)).unwrap();
            let fd = contact_differences(model, &state, element, bodies, &mut scratch);
            let mut analytic = Vec::new();
            jacobian::push_pair_blocks(&a, &mut analytic);
            assert_eq!(analytic.len(), fd.len());
            if fd.iter().all(|e| e.stiffness.abs().max() == 0.0) {
                continue;
            }
            compared += 1;
            for (x, y) in analytic.iter().zip(&fd) {
                assert_eq!((x.row, x.col), (y.row, y.col));
                for (name, u, v) in [
                    ("K", &x.stiffness, &y.stiffness),
                    ("C", &x.damping, &y.damping),
                ] {
                    let whole = u.abs().max().max(v.abs().max());
                    if whole == 0.0 {
                        continue;
                    }
                    for (r, c) in [(0, 0), (0, 3), (3, 0), (3, 3)] {
                        let (us, vs) = (u.fixed_view::<3, 3>(r, c), v.fixed_view::<3, 3>(r, c));
                        let rel = (us - vs).abs().max() / whole;
                        if rel > worst.0 {
                            worst = (
                                rel,
                                format!(
                                    "pair ({ci}, {cj}) {case}, rim depth {:.2e}, ({}, {}) {name}[{r}, {c}]\nanalytic {u}\ndifferences {v}",
                                    rim.depth_m, x.row, x.col
                                ),
                            );
                        }
                    }
                }
            }
        }
    }
    eprintln!(
        "{compared} loaded pair states; worst {:.3e} of the block at {}",
        worst.0, worst.1
    );
    assert!(
        worst.0 <= PAIR_TOL,
        "{:.3e} > {PAIR_TOL:e} at {}",
        worst.0,
        worst.1
    );
    assert!(compared > 100, "{compared} loaded pair states compared");
}
