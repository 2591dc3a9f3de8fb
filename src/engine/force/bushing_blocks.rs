//! Analytic Jacobian blocks of a [`Bushing`]: the stiffness `K = −∂Q/∂ξ` and damping
//! `C = −∂Q/∂ν` between its two bodies, in the integrator's coordinates (per body a world
//! translation `δp` and a body rotation `δθ`, `q ∘ exp(δθ)`; world linear and body angular
//! velocity; `Q` = world force and body torque).
//!
//! **Rate map.** With `Fᵢ = RᵢMᵢ` the frame rotations (body times marker), `aᵢ = Rᵢoᵢ`
//! the arms and `Q = F₁ᵀF₂` the relative rotation, the deflection `d = F₁ᵀ(x₂ − x₁)` and
//! the rotation coordinates `c(Q)` move as
//!
//! ```text
//! δd = F₁ᵀ(δx₂ − δx₁) + [d]×M₁ᵀδθ₁,   δxᵢ = δpᵢ − [aᵢ]×Rᵢδθᵢ
//! δc = J·δ,                          δ = M₂ᵀδθ₂ − QᵀM₁ᵀδθ₁   (Q ∘ exp(δ), frame 2)
//! ```
//!
//! — the map `G = ∂(d, c)/∂ξ`; the rates follow the velocities by the same map,
//! `ė = G·ν`. The loads are the virtual work of the generalized stresses
//! `σ = (K_d·d + C_d·ḋ, K_r·(c − c₀) + C_r·ċ)`: `Q = −Gᵀσ` for both bodies.
//!
//! **Blocks.** `C = GᵀC_σG` exactly. `K = Gᵀ·∂σ/∂ξ + ∂(Gᵀ)/∂ξ·σ`: the material stiffness
//! `GᵀK_σG`, the dampers' dependence on the pose (the rates `ḋ = F₁ᵀ(u₂ − u₁) +
//! [d]×F₁ᵀΩ₁` and `ċ = J·F₂ᵀ(Ω₂ − Ω₁)` turn with the frames), and the geometric stiffness
//! of the stresses held fixed while the frames turn (the link tension's `T/L` that
//! makes a string of the chain). Every term is closed-form except `∂J/∂δ`, the second
//! derivative of the swing–twist coordinates, which is a central difference of
//! [`relative_rotation`] alone (a few dozen flops). `tests/jacobian.rs` checks the blocks
//! against central differences of the bushing's own loads.

use super::bushing::{Bushing, relative_rotation};
use crate::engine::rotation::{self, skew};
use crate::engine::{Mat3, Quat, State, Vec3};
use nalgebra::SMatrix;

pub use super::Block12;

type Map3x12 = SMatrix<f64, 3, 12>;

/// `k[r.., c..] += m`.
fn add<const R: usize, const C: usize>(
    k: &mut Block12,
    r: usize,
    c: usize,
    m: &SMatrix<f64, R, C>,
) {
    let mut v = k.fixed_view_mut::<R, C>(r, c);
    v += m;
}

fn matrix(q: &Quat) -> Mat3 {
    q.to_rotation_matrix().into_inner()
}

/// Step of the difference of `J` [rad]: `J` varies on the scale of a radian, so the
/// truncation is ~1e-12 and the rounding ~1e-10.
const J_STEP_RAD: f64 = 1e-6;

/// The bushing's stiffness and damping blocks `(K, C)` at `state`.
pub fn bushing_blocks(bushing: &Bushing, state: &State) -> (Block12, Block12) {
    let (r, [f1, f2], jac) = bushing.evaluate(state);
    let law = &bushing.law;
    let (fr1, fr2) = (matrix(&f1.rotation), matrix(&f2.rotation));
    let (m1, m2) = (
        matrix(&bushing.frame1.pose.rotation),
        matrix(&bushing.frame2.pose.rotation),
    );
    let (r1, r2) = (fr1 * m1.transpose(), fr2 * m2.transpose());
    let q_rel = fr1.transpose() * fr2;

    // The rate map G = (G_d; G_c) (module doc), and δ of the relative rotation (frame 2)
    // per body rotation. A ground frame's columns are never read.
    let mut delta = Map3x12::zeros();
    delta
        .fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&(-q_rel.transpose() * m1.transpose()));
    delta
        .fixed_view_mut::<3, 3>(0, 9)
        .copy_from(&m2.transpose());
    let mut gd = Map3x12::zeros();
    gd.fixed_view_mut::<3, 3>(0, 0).copy_from(&-fr1.transpose());
    gd.fixed_view_mut::<3, 3>(0, 3).copy_from(
        &(fr1.transpose() * skew(&f1.arm) * r1 + skew(&r.deflection_m) * m1.transpose()),
    );
    gd.fixed_view_mut::<3, 3>(0, 6).copy_from(&fr1.transpose());
    gd.fixed_view_mut::<3, 3>(0, 9)
        .copy_from(&(-fr1.transpose() * skew(&f2.arm) * r2));
    let gc = jac * delta;

    // The stresses: σ_d = K_d·d + C_d·ḋ, σ_c = K_r·(c − c₀) + C_r·ċ.
    let sigma_d = -r.force_n;
    let sigma_c = -r.torque_nm;
    let (om1, om2) = (f1.omega_world, f2.omega_world);
    let omega_rel2 = fr2.transpose() * (om2 - om1);
    // ∂(Jᵀσ_c)/∂δ and ∂(J·ω_rel)/∂δ.
    let q = f1.rotation.inverse() * f2.rotation;
    let (mut h_torque, mut h_rate) = (Mat3::zeros(), Mat3::zeros());
    for k in 0..3 {
        let mut e = Vec3::zeros();
        e[k] = J_STEP_RAD;
        let jp = relative_rotation((q * rotation::exp(&e)).quaternion()).jacobian;
        let jm = relative_rotation((q * rotation::exp(&-e)).quaternion()).jacobian;
        let dj = (jp - jm) / (2.0 * J_STEP_RAD);
        h_torque.set_column(k, &(dj.transpose() * sigma_c));
        h_rate.set_column(k, &(dj * omega_rel2));
    }

    // The rates' dependence on the poses, velocities held.
    let u = f2.velocity - f1.velocity;
    let mut d_rate = -skew(&(fr1.transpose() * om1)) * gd;
    {
        let mut c1 = d_rate.fixed_view_mut::<3, 3>(0, 3);
        c1 += skew(&(fr1.transpose() * u)) * m1.transpose()
            - fr1.transpose() * skew(&f1.arm.cross(&om1)) * r1;
    }
    {
        let mut c2 = d_rate.fixed_view_mut::<3, 3>(0, 9);
        c2 += fr1.transpose() * skew(&f2.arm.cross(&om2)) * r2;
    }
    let mut d_omega_rel = Map3x12::zeros();
    d_omega_rel
        .fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&(fr2.transpose() * skew(&om1) * r1));
    d_omega_rel
        .fixed_view_mut::<3, 3>(0, 9)
        .copy_from(&(-skew(&(fr2.transpose() * om1)) * m2.transpose()));
    let c_rate = h_rate * delta + jac * d_omega_rel;

    // Gᵀ·∂σ/∂ξ: material stiffness and the dampers' dependence on the pose.
    let diag = |v: &Vec3| Mat3::from_diagonal(v);
    let (damping_d, damping_c) = (
        diag(&law.damping_ns_per_m),
        diag(&law.rot_damping_nms_per_rad),
    );
    let mut k = gd.transpose() * (diag(&law.stiffness_n_per_m) * gd + damping_d * d_rate)
        + gc.transpose() * (diag(&law.rot_stiffness_nm_per_rad) * gc + damping_c * c_rate);

    // Geometric stiffness: ∂(Gᵀσ)/∂ξ with σ held.
    let force_w = fr1 * sigma_d;
    let turn1 = skew(&force_w) * r1;
    add(&mut k, 0, 3, &turn1);
    add(&mut k, 6, 3, &-turn1);
    let sigma_x = m1 * skew(&sigma_d) * gd;
    add(&mut k, 3, 0, &sigma_x);
    let lever2 = r2.transpose() * skew(&f2.arm) * skew(&force_w);
    add(&mut k, 9, 3, &(-lever2 * r1));
    add(&mut k, 9, 9, &(lever2 * r2));
    let tau = jac.transpose() * sigma_c;
    add(&mut k, 9, 0, &(m2 * h_torque * delta));
    let mut rot1 = -m1 * q_rel * h_torque * delta;
    {
        let mut c1 = rot1.fixed_view_mut::<3, 3>(0, 3);
        c1 -= m1 * skew(&(q_rel * tau)) * m1.transpose();
    }
    {
        let mut c2 = rot1.fixed_view_mut::<3, 3>(0, 9);
        c2 += m1 * q_rel * skew(&tau) * m2.transpose();
    }
    add(&mut k, 3, 0, &rot1);

    let c = gd.transpose() * damping_d * gd + gc.transpose() * damping_c * gc;
    (k, c)
}
