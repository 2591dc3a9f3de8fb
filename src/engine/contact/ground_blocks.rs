//! Analytic Jacobian blocks of a ground sample point with stiction (`dispatch`'s
//! `stuck_point`): the shoe's stiffness `K = −∂Q/∂ξ` and damping `C = −∂Q/∂ν` in the
//! integrator's coordinates (world translation and body rotation `q∘exp(δθ)`; world
//! velocity and body angular velocity; `Q` = world force and body torque).
//!
//! The road is taken as its tangent plane at the point (its curvature left out: it only
//! shapes Newton's iteration, the residual is f itself). With `p = x + R·r` the sample
//! point, `n` the road normal, depth `δ = −n·(p − p₀)` and approach `a = −n·v`, the normal
//! force `N = k·δ^e + STEP(δ)·c·a`; the tangential force is the stick spring and damper
//! `−k_s·P(p − anchor) − c_s·P·v` (`P = I − nnᵀ`), projected onto the disc of the
//! anchor's cap `μ·N₀` (a constant over the step: `contact::stick`), or of `μs·N` for a
//! released point.

use super::dispatch::{ContactModel, anchor_of, world_point};
use crate::engine::jacobian::Block6;
use crate::engine::rotation::skew;
use crate::engine::{BodyId, Mat3, State, Vec3};
use nalgebra::SMatrix;

type Map3x6 = SMatrix<f64, 3, 6>;

/// The blocks `(K, C)` of ground point `index` (of shoe `body`, at `local` in its frame),
/// `Some(None)` out of touch (zero); `None` where the model has no stiction law (the
/// regularized friction: differenced).
pub fn ground_point_blocks(
    model: &ContactModel,
    state: &State,
    index: usize,
    body: BodyId,
    local: &Vec3,
) -> Option<Option<(Block6, Block6)>> {
    let ground = model.ground.as_ref()?;
    let stick = ground.stick.as_ref()?;
    let cp = ContactModel::ground_contact(ground, world_point(state, body, local));
    if cp.depth_m <= 0.0 {
        return Some(None);
    }
    let b = &state.bodies[body.0];
    let rot = b.orientation.to_rotation_matrix().into_inner();
    let n = cp.normal;
    // The force acts at the sample point itself (`dispatch`'s `stuck_point`).
    let arm_b = *local;
    let arm_w = rot * arm_b;
    let omega_w = b.angular_velocity_world();
    let v = b.velocity_mps + omega_w.cross(&arm_w);
    let approach = -n.dot(&v);
    let law = &ground.law;
    let delta = cp.depth_m;
    let normal = law.normal.force_n(delta, approach);
    // ∂N/∂p and ∂N/∂v (row vectors): δ = −n·(p − p₀), approach = −n·v.
    let (dn_ddelta, dn_dapproach) = law.normal.force_derivatives(delta, approach);
    let (dn_dp, dn_dv) = (-dn_ddelta * n.transpose(), -dn_dapproach * n.transpose());
    let p = Mat3::identity() - n * n.transpose();
    let foot = cp.point_m + n * (0.5 * delta);
    let slip = p * v;
    let anchor = anchor_of(state, index);
    // A released point has no spring (its anchor moves with it) and its cap follows the
    // normal force; an anchored one's cap is the step start's `μ·N₀`, a constant.
    let (stretch, k_s, cap, dcap_dn) = match anchor {
        Some(a) => (
            p * (foot - a.point_m),
            stick.stiffness_n_per_m,
            a.cap_n(&law.friction),
            0.0,
        ),
        None => {
            let mu = law.friction.static_coefficient;
            (Vec3::zeros(), 0.0, mu * normal, mu)
        }
    };
    let trial = -k_s * stretch - stick.damping_ns_per_m * slip;
    let d_trial_dp = -k_s * p;
    let d_trial_dv = -stick.damping_ns_per_m * p;
    let size = trial.norm();
    let (tangential, dt_dp, dt_dv) = if size <= cap {
        (trial, d_trial_dp, d_trial_dv)
    } else {
        // The return mapping's tangent: the trial's change across its direction, scaled
        // by cap/|trial|, plus the cap's own change along it.
        let t = trial / size;
        let perp = (Mat3::identity() - t * t.transpose()) * (cap / size);
        (
            t * cap,
            dcap_dn * t * dn_dp + perp * d_trial_dp,
            dcap_dn * t * dn_dv + perp * d_trial_dv,
        )
    };
    let force = normal * n + tangential;
    let df_dp = n * dn_dp + dt_dp;
    let df_dv = n * dn_dv + dt_dv;
    // Body coordinates: the sample point moves with dx − R[r]×dθ, the contact point's
    // velocity with dv − R[r_c]×dω − R[ω_b × r_c]×dθ.
    let mut jp = Map3x6::zeros();
    jp.fixed_view_mut::<3, 3>(0, 0).copy_from(&Mat3::identity());
    jp.fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&(-rot * skew(local)));
    let mut jv = Map3x6::zeros();
    jv.fixed_view_mut::<3, 3>(0, 0).copy_from(&Mat3::identity());
    jv.fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&(-rot * skew(&arm_b)));
    let mut jv_theta = Map3x6::zeros();
    let w_b = b.angular_velocity_radps;
    jv_theta
        .fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&(-rot * skew(&w_b.cross(&arm_b))));
    let dq_f_dxi = df_dp * jp + df_dv * jv_theta;
    let dq_f_dnu = df_dv * jv;
    let lever = skew(&arm_b) * rot.transpose();
    let mut dq_dxi = Block6::zeros();
    dq_dxi.fixed_view_mut::<3, 6>(0, 0).copy_from(&dq_f_dxi);
    dq_dxi
        .fixed_view_mut::<3, 6>(3, 0)
        .copy_from(&(lever * dq_f_dxi));
    // The body torque r_c × (Rᵀ F) also turns with the body: [r_c]×[RᵀF]×.
    let f_b = rot.transpose() * force;
    let turn = skew(&arm_b) * skew(&f_b);
    let mut t3 = dq_dxi.fixed_view_mut::<3, 3>(3, 3);
    t3 += turn;
    let mut dq_dnu = Block6::zeros();
    dq_dnu.fixed_view_mut::<3, 6>(0, 0).copy_from(&dq_f_dnu);
    dq_dnu
        .fixed_view_mut::<3, 6>(3, 0)
        .copy_from(&(lever * dq_f_dnu));
    Some(Some((-dq_dxi, -dq_dnu)))
}
