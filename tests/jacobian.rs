//! The assembled element blocks against a central difference of the whole `f`: the
//! generalized forces `M·f(x)` of the half tank at its wrapped design state (bushings,
//! joints, tensioner, 34 shoe–wheel pairs with teeth and guides, the ground points),
//! moved along a pseudo-random direction of every body's pose tangent (world translation,
//! body rotation; step 1e-8) or velocity (1e-6). Agreement within 1e-4 of the largest
//! generalized-force rate (measured: 1.3e-5 for poses, 1e-9 for velocities; the
//! velocity blocks leave out only the gyroscopic term).

use std::path::Path;
use trackdyn::engine::force::ForceElement;
use trackdyn::engine::jacobian::{self, JacobianScratch};
use trackdyn::engine::{State, Vec3, Workspace, dynamics, evaluate, rotation};
use trackdyn::scenario::Scenario;

fn generalized(p: &trackdyn::scenario::study::Prepared, s: &State, ws: &mut Workspace) -> Vec<f64> {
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

#[test]
fn blocks_match_a_difference_of_f_on_the_tank() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/atv_default_static_15kN.ron");
    let p = Scenario::load(&path).unwrap().prepare().unwrap();
    let mech = &p.mechanism;
    let mut ws = Workspace::new(mech);
    let mut x0 = p.initial.clone();
    dynamics::sync_history(mech, &mut x0, &mut ws, 0.0);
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
        let mut jv = vec![0.0; 6 * n];
        for b in &blocks {
            let m = if kind == "pose" {
                b.stiffness
            } else {
                b.damping
            };
            for r in 0..6 {
                for c in 0..6 {
                    jv[6 * b.row + r] -= m[(r, c)] * e[6 * b.col + c];
                }
            }
        }
        let scale = fd.iter().map(|v| v.abs()).fold(0.0, f64::max);
        let mut worst = (0.0, 0);
        for i in 0..6 * n {
            let d = (jv[i] - fd[i]).abs();
            if d > worst.0 {
                worst = (d, i);
            }
        }
        assert!(
            worst.0 < 1e-4 * scale,
            "{kind}: {:.3e} of {scale:.3e} at {} ({}): blocks {:.4e}, f {:.4e}",
            worst.0,
            worst.1,
            mech.bodies[worst.1 / 6].name,
            jv[worst.1],
            fd[worst.1]
        );
    }
}

/// The analytic blocks of the ground points against central differences of each point's
/// own force (`jacobian::element_blocks` on `apply_element`), on the tank at its design
/// state: released anchors (the settle), sticking anchors stretched by 20 µm, and
/// anchors stretched by 1 mm and sliding. Agreement within 1e-3 of each block's largest entry (the
/// analytic blocks leave out the 0.25 mm shift of the contact point with the depth).
#[test]
fn ground_point_blocks_match_their_differences() {
    use trackdyn::engine::contact::dispatch::ContactElement;
    use trackdyn::engine::contact::ground_blocks::ground_point_blocks;
    use trackdyn::engine::contact::stick::{Anchor, Anchoring};
    use trackdyn::engine::force::Wrenches;
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/atv_default_static_15kN.ron");
    let p = Scenario::load(&path).unwrap().prepare().unwrap();
    let mech = &p.mechanism;
    let model = mech.contact.as_ref().unwrap();
    let mut ws = Workspace::new(mech);
    let mut base = p.initial.clone();
    dynamics::sync_history(mech, &mut base, &mut ws, 0.0);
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
            let (k, c) = ground_point_blocks(model, &state, index, body, &local_m).unwrap();
            let mut fd = Vec::new();
            let mut s = state.clone();
            jacobian::element_blocks(
                bodies,
                &mut s,
                &mut scratch,
                &mut |st, w| model.apply_element(st, element, w),
                true,
                &mut fd,
            );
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
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/atv_default_static_15kN.ron");
    let p = Scenario::load(&path).unwrap().prepare().unwrap();
    let mech = &p.mechanism;
    let mut state = p.initial.clone();
    for (i, b) in state.bodies.iter_mut().enumerate() {
        b.velocity_mps = Vec3::new(0.3 * (i % 3) as f64, -0.1, 0.05 * (i % 5) as f64);
        b.angular_velocity_radps = Vec3::new(0.2, 2.0 * (i % 4) as f64 - 3.0, 0.1);
    }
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
