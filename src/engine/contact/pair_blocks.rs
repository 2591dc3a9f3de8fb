//! Analytic Jacobian blocks of a shoe–wheel pair (`dispatch`'s `apply_pair`): the
//! stiffness `K = −∂Q/∂ξ` and damping `C = −∂Q/∂ν` between the wheel and the shoe, in the
//! integrator's coordinates (world translation and body rotation `q∘exp(δθ)`; world
//! velocity and body angular velocity; `Q` = world force and body torque) — the model of
//! `ground_blocks` applied to two bodies.
//!
//! **Modelled.** Each contact point of the pair (the shoe face on the rim, the pin on
//! each of the two nearest teeth) is a two-body point contact with the point `p` taken as
//! a material point of either body (arm `r_b` fixed in body `b`'s frame). The depth
//! changes by `−n·(δp_shoe − δp_wheel)`, the relative velocity `v_rel` of the two material
//! points by their velocities' change (including their turning with the bodies'
//! rotation); the normal force `N(δ, −n·v_rel)` follows the normal law's derivatives
//! (stiffness, damping and its ramp, the clamp), the friction `F_f(N, P·v_rel)` its exact
//! derivative in the slip and in `N` (`FrictionLaw::force_derivatives`). Each body's
//! torque takes its moment arm and the turn of the force into its frame,
//! `[r_b]×[R_bᵀF_b]×`. The normal turns with the wheel plane as the wheel tilts
//! (`δn = −a·(n·δa)`, N·δn a lateral force), and for a tooth and a pin with the two
//! centres' relative motion (`N·δn`, δn of order δx/(r₁ + r₂): the tooth and pin are
//! small, so this is the largest curvature term: 2.9e-2 of the block where a tooth bears).
//! The guide horn's lateral spring–damper is exact in both bodies' motion (its offset,
//! rate and the wheel axis turning) and in the engagement ramp's depth dependence.
//!
//! **Left out** (they shape Newton's iteration only: the residual is `f` itself): how the
//! contact point slides over the surfaces as the bodies move (it stays in the wheel's
//! plane and at the foot of the normal, not on either body) — a change of the moment arms,
//! order `N` in the torque per unit translation —, the rim normal turning with the shoe's
//! face (order `N`·δθ, against the material stiffness `k·r` per radian), the friction
//! direction turning with the normal, and the relative velocity's change as the point
//! slides (order `c·ω`). Measured on the 15 kN half tank against central differences of
//! the pair's force (`tests/jacobian.rs`, `pair_blocks_match_their_differences`): at most
//! 3.5e-3 of a block's largest entry (a sprocket pair with a tooth bearing: the shoe's
//! torque per lateral wheel translation, 2.7e5 N·m/m against 9.4e7 N/m).

use super::dispatch::{
    ContactModel, MAX_STATIONS, Owner, PairLaw, ShoeContact, Teeth, WheelContact, world_point,
};
use super::geometry::{ContactPoint, circle_circle, circle_segment};
use super::law::{step, step_slope};
use crate::engine::rotation::skew;
use crate::engine::{BodyId, BodyState, Mat3, State, Vec3};
use nalgebra::SMatrix;
use std::f64::consts::TAU;

/// A 12 × 12 map over (wheel, shoe) × (translation, rotation).
pub type Block12 = SMatrix<f64, 12, 12>;
type Map3x6 = SMatrix<f64, 3, 6>;

/// The blocks of one pair: rows and columns wheel first (0–5), then shoe (6–11).
#[derive(Debug, Clone, PartialEq)]
pub struct PairBlocks {
    pub wheel: BodyId,
    pub shoe: BodyId,
    /// `−∂Q/∂ξ`.
    pub stiffness: Block12,
    /// `−∂Q/∂ν`.
    pub damping: Block12,
}

/// Offsets of the wheel's and the shoe's coordinates in a [`Block12`].
const WHEEL: usize = 0;
const SHOE: usize = 6;

/// The shoe face on each of a wheel's contact stations, with the station's weight.
pub type RimPoints = [Option<(ContactPoint, f64)>; MAX_STATIONS];

/// The deepest of the rim points.
pub fn deepest(rim: &RimPoints) -> Option<(ContactPoint, f64)> {
    rim.iter()
        .flatten()
        .copied()
        .fold(None, |best: Option<(ContactPoint, f64)>, p| match best {
            Some(b) if b.0.depth_m >= p.0.depth_m => Some(b),
            _ => Some(p),
        })
}

/// Centres (sprocket body frame) of the two teeth either side of a point at `local`.
fn nearest_teeth(teeth: &Teeth, local: &Vec3) -> [Vec3; 2] {
    let spacing = TAU / teeth.count as f64;
    let angle = local.z.atan2(local.x) - teeth.seat_phase_rad;
    // Teeth sit half a spacing from the seats: k + ½.
    let k = (angle / spacing - 0.5).floor();
    [k, k + 1.0].map(|j| {
        let a = teeth.seat_phase_rad + (j + 0.5) * spacing;
        teeth.pitch_radius_m * Vec3::new(a.cos(), 0.0, a.sin())
    })
}

/// The contact points of the pair (shoe collider `ci`, wheel collider `cj`) at `state`,
/// as `apply_pair` finds them: the shoe face on the rim at each station, and the pin on
/// each of the two nearest teeth (`None` without teeth); `None` for a pair of other owners.
///
/// A station is the plane at its offset along the wheel axis: the face's line in it is
/// the face's centre line moved along the shoe's lateral axis into that plane, so a shoe
/// that rolls under a wide wheel presses harder on one side: the stations carry the roll
/// moment.
pub fn pair_points(
    model: &ContactModel,
    state: &State,
    (ci, cj): (usize, usize),
) -> Option<(RimPoints, [Option<ContactPoint>; 2])> {
    let (Owner::Shoe(s), Owner::Wheel(w)) = (model.owners[ci], model.owners[cj]) else {
        return None;
    };
    let (shoe, wheel) = (&model.shoes[s], &model.wheels[w]);
    let wb = &state.bodies[wheel.body.0];
    let axis = wb.orientation * Vec3::y();
    let a = world_point(state, shoe.body, &shoe.wheel_face_m[0]);
    let b = world_point(state, shoe.body, &shoe.wheel_face_m[1]);
    let lateral = state.bodies[shoe.body.0].orientation * Vec3::y();
    let across = lateral.dot(&axis);
    let mut rim: RimPoints = [None; MAX_STATIONS];
    for (slot, st) in rim.iter_mut().zip(&wheel.stations) {
        let centre = wb.position_m + st.offset_m * axis;
        // Along the shoe's lateral axis into the station's plane (a shoe turned across the
        // wheel, |across| < ½, keeps its centre line: projected along the axis).
        let into = |p: &Vec3| {
            if across.abs() > 0.5 {
                p + lateral * ((centre - p).dot(&axis) / across)
            } else {
                *p
            }
        };
        let cp = circle_segment(&centre, wheel.radius_m, &axis, &into(&a), &into(&b));
        *slot = Some((cp, st.weight));
    }
    let teeth = wheel.teeth.map_or([None, None], |teeth| {
        let pin = world_point(state, shoe.body, &shoe.pin_m);
        let local = wb.orientation.inverse() * (pin - wb.position_m);
        nearest_teeth(&teeth, &local).map(|centre| {
            let tooth = wb.position_m + wb.orientation * centre;
            Some(circle_circle(
                &tooth,
                teeth.tooth_radius_m,
                &pin,
                shoe.pin_radius_m,
                &axis,
            ))
        })
    });
    Some((rim, teeth))
}

/// The blocks of the pair (shoe collider `ci`, wheel collider `cj`) at `state`, the
/// counterpart of `apply_pair` (zero out of touch); `None` for a pair of other owners.
pub fn pair_blocks(
    model: &ContactModel,
    state: &State,
    pair: (usize, usize),
) -> Option<PairBlocks> {
    let (rim, teeth) = pair_points(model, state, pair)?;
    let (Owner::Shoe(s), Owner::Wheel(w)) = (model.owners[pair.0], model.owners[pair.1]) else {
        return None;
    };
    let (shoe, wheel) = (&model.shoes[s], &model.wheels[w]);
    let law = model.law(wheel.kind);
    let mut out = PairBlocks {
        wheel: wheel.body,
        shoe: shoe.body,
        stiffness: Block12::zeros(),
        damping: Block12::zeros(),
    };
    let wb = &state.bodies[wheel.body.0];
    let sb = &state.bodies[shoe.body.0];
    // The guide engages with the deepest station (the first of equals, as `deepest`).
    let mut guide: Option<(f64, SMatrix<f64, 1, 12>)> = None;
    for (cp, weight) in rim.iter().flatten() {
        if let Some(depth_row) = add_point(wb, sb, cp, &law.scaled(*weight), None, &mut out)
            && guide.is_none_or(|(d, _)| cp.depth_m > d)
        {
            guide = Some((cp.depth_m, depth_row));
        }
    }
    if let Some((depth, depth_row)) = guide {
        let ramp = law.normal.damping_ramp_m;
        let engagement = step(depth, 0.0, 0.0, ramp, 1.0);
        let engagement_slope = step_slope(depth, 0.0, 0.0, ramp, 1.0);
        let d_engagement = engagement_slope * depth_row;
        add_guide(
            model,
            (wheel, shoe),
            wb,
            sb,
            engagement,
            &d_engagement,
            &mut out,
        );
    }
    if let Some(tooth_radius_m) = wheel.teeth.map(|t| t.tooth_radius_m) {
        for cp in teeth.iter().flatten() {
            // The centres back from the point: tooth c₁ = p − n·(r₁ − δ/2), pin c₁ + n·d.
            let tooth = cp.point_m - cp.normal * (tooth_radius_m - 0.5 * cp.depth_m);
            let pin = tooth + cp.normal * (tooth_radius_m + shoe.pin_radius_m - cp.depth_m);
            add_point(wb, sb, cp, law, Some((tooth, pin)), &mut out);
        }
    }
    Some(out)
}

/// How a material point of body `b` at world `point` moves: `(J, J_θ)` with the point's
/// displacement (and velocity) `J·(δp, δθ)` (`J·(v, ω)`), and its velocity's change with
/// the body's turn `J_θ·(δp, δθ)` (the arm turning with the body), and the arm in the
/// body frame.
fn material_point(b: &BodyState, point: &Vec3) -> (Map3x6, Map3x6, Vec3) {
    let rot = b.orientation.to_rotation_matrix().into_inner();
    let arm_b = rot.transpose() * (point - b.position_m);
    let mut j = Map3x6::zeros();
    j.fixed_view_mut::<3, 3>(0, 0).copy_from(&Mat3::identity());
    j.fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&(-rot * skew(&arm_b)));
    let mut j_theta = Map3x6::zeros();
    j_theta
        .fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&(-rot * skew(&b.angular_velocity_radps.cross(&arm_b))));
    (j, j_theta, arm_b)
}

/// `(∂F/∂Δ, ∂F/∂v_rel)` of the force `F = N·n + F_f` on the shoe (Δ: the shoe point's
/// displacement relative to the wheel point's), with `n` fixed, and `F` itself.
fn point_force_rates(cp: &ContactPoint, v_rel: &Vec3, law: &PairLaw) -> (Mat3, Mat3, Vec3) {
    let n = cp.normal;
    let approach = -n.dot(v_rel);
    let p = Mat3::identity() - n * n.transpose();
    let slip = p * v_rel;
    let normal = law.normal.force_n(cp.depth_m, approach);
    let (dn_ddepth, dn_dapproach) = law.normal.force_derivatives(cp.depth_m, approach);
    let (df_dslip, df_dnormal) = law.friction.force_derivatives(normal, &slip);
    let force = normal * n + law.friction.force_n(normal, &slip);
    // depth = −n·Δ, approach = −n·v_rel: both enter through N along n + ∂F_f/∂N.
    let along = n + df_dnormal;
    let d_delta = -dn_ddepth * along * n.transpose();
    let d_vel = -dn_dapproach * along * n.transpose() + df_dslip * p;
    (d_delta, d_vel, force)
}

/// Adds the point contact `cp` between the wheel `wb` and the shoe `sb` to `out`; returns
/// the depth's rate `∂δ/∂ξ` over (wheel, shoe) poses, `None` out of touch. For two
/// circles, `centres` (the wheel's, the shoe's; world) turn the normal with their
/// relative motion, `δn = (I − nnᵀ − aaᵀ)·(δc₂ − δc₁)/d`, and the normal force with it.
fn add_point(
    wb: &BodyState,
    sb: &BodyState,
    cp: &ContactPoint,
    law: &PairLaw,
    centres: Option<(Vec3, Vec3)>,
    out: &mut PairBlocks,
) -> Option<SMatrix<f64, 1, 12>> {
    if cp.depth_m <= 0.0 {
        return None;
    }
    let (jw, jw_theta, arm_w) = material_point(wb, &cp.point_m);
    let (js, js_theta, arm_s) = material_point(sb, &cp.point_m);
    let v_rel = (sb.velocity_mps
        + sb.angular_velocity_world()
            .cross(&(cp.point_m - sb.position_m)))
        - (wb.velocity_mps
            + wb.angular_velocity_world()
                .cross(&(cp.point_m - wb.position_m)));
    let (d_delta, d_vel, force) = point_force_rates(cp, &v_rel, law);
    // ∂F (on the shoe) over (wheel, shoe) coordinates.
    let mut df_dxi = SMatrix::<f64, 3, 12>::zeros();
    let mut df_dnu = SMatrix::<f64, 3, 12>::zeros();
    df_dxi
        .fixed_view_mut::<3, 6>(0, WHEEL)
        .copy_from(&(-(d_delta * jw + d_vel * jw_theta)));
    df_dxi
        .fixed_view_mut::<3, 6>(0, SHOE)
        .copy_from(&(d_delta * js + d_vel * js_theta));
    df_dnu
        .fixed_view_mut::<3, 6>(0, WHEEL)
        .copy_from(&(-(d_vel * jw)));
    df_dnu
        .fixed_view_mut::<3, 6>(0, SHOE)
        .copy_from(&(d_vel * js));
    // The normal lies in the wheel plane: as the axis a = R_w·y tilts by −R_w[y]×δθ_w, n
    // loses its component along the new axis, δn = −a·(n·δa), and N turns with it.
    let rot_w = wb.orientation.to_rotation_matrix().into_inner();
    let axis = rot_w * Vec3::y();
    let tilt = (force.dot(&cp.normal) * axis) * (cp.normal.transpose() * rot_w * skew(&Vec3::y()));
    let mut part = df_dxi.fixed_view_mut::<3, 3>(0, WHEEL + 3);
    part += tilt;
    if let Some((c1, c2)) = centres {
        let normal = force.dot(&cp.normal);
        let (j1, _, _) = material_point(wb, &c1);
        let (j2, _, _) = material_point(sb, &c2);
        let across =
            (Mat3::identity() - cp.normal * cp.normal.transpose() - axis * axis.transpose())
                * (normal / (c2 - c1).norm());
        let mut part = df_dxi.fixed_view_mut::<3, 6>(0, WHEEL);
        part -= across * j1;
        let mut part = df_dxi.fixed_view_mut::<3, 6>(0, SHOE);
        part += across * j2;
    }
    for (offset, body, arm, sign) in [(WHEEL, wb, arm_w, -1.0), (SHOE, sb, arm_s, 1.0)] {
        let rot_t = body
            .orientation
            .to_rotation_matrix()
            .into_inner()
            .transpose();
        let lever = skew(&arm) * rot_t;
        // Q_b = sign·(F, [r_b]·R_bᵀ·F); K = −∂Q/∂ξ.
        let mut rows = out.stiffness.fixed_rows_mut::<3>(offset);
        rows -= sign * df_dxi;
        let mut rows = out.stiffness.fixed_rows_mut::<3>(offset + 3);
        rows -= sign * lever * df_dxi;
        let mut rows = out.damping.fixed_rows_mut::<3>(offset);
        rows -= sign * df_dnu;
        let mut rows = out.damping.fixed_rows_mut::<3>(offset + 3);
        rows -= sign * lever * df_dnu;
        // The body torque r_b × (R_bᵀ F_b) also turns with the body: [r_b]×[R_bᵀF_b]×.
        let turn = skew(&arm) * skew(&(rot_t * (sign * force)));
        let mut part = out.stiffness.fixed_view_mut::<3, 3>(offset + 3, offset + 3);
        part -= turn;
    }
    // δ = −n·(δp_shoe − δp_wheel).
    let mut depth_row = SMatrix::<f64, 1, 12>::zeros();
    depth_row
        .fixed_view_mut::<1, 6>(0, WHEEL)
        .copy_from(&(cp.normal.transpose() * jw));
    depth_row
        .fixed_view_mut::<1, 6>(0, SHOE)
        .copy_from(&(-cp.normal.transpose() * js));
    Some(depth_row)
}

/// Adds the guide horn (`apply_guide`: lateral force `L·a` on the shoe's centre, `−L·a`
/// on the wheel there, `a` the wheel axis) at `engagement`, which changes with the
/// poses at `d_engagement`, to `out`.
fn add_guide(
    model: &ContactModel,
    (wheel, shoe): (&WheelContact, &ShoeContact),
    wb: &BodyState,
    sb: &BodyState,
    engagement: f64,
    d_engagement: &SMatrix<f64, 1, 12>,
    out: &mut PairBlocks,
) {
    // The guide acts at the shoe's material point `l` (its centre, or a horn's).
    let (guide, l) = model.guide_of(wheel, shoe);
    let rot_w = wb.orientation.to_rotation_matrix().into_inner();
    let rot_s = sb.orientation.to_rotation_matrix().into_inner();
    let y = Vec3::y();
    let axis = rot_w * y;
    let point = sb.position_m + rot_s * l;
    let d = point - wb.position_m;
    let d_b = rot_w.transpose() * d;
    let offset = d.dot(&axis);
    let w_s = sb.angular_velocity_radps;
    let v_diff = sb.velocity_mps + rot_s * w_s.cross(&l) - wb.velocity_mps;
    let rate = (v_diff - wb.angular_velocity_world().cross(&d)).dot(&axis);
    let lateral = guide.force_n(offset, rate, engagement);
    // The spring acts beyond the clearance, and at its edge (with no clearance a centred
    // horn has the spring's slope on both sides); the damper only strictly beyond it, as
    // `GuideLaw::force_n` switches it.
    let excess = offset.abs() - guide.clearance_m;
    let dl_doffset = if excess >= 0.0 {
        -engagement * guide.stiffness_n_per_m
    } else {
        0.0
    };
    let dl_drate = if excess > 0.0 {
        -engagement * guide.damping_ns_per_m
    } else {
        0.0
    };
    // The point moves with the shoe's turn: δp = δx_s − R_s[l]×δθ_s.
    let arm_turn = -rot_s * skew(&l);
    // Rows over (wheel, shoe) pose coordinates: the offset d·a, the rate, the axis a.
    let mut d_offset = SMatrix::<f64, 1, 12>::zeros();
    let mut d_rate_xi = SMatrix::<f64, 1, 12>::zeros();
    let mut d_rate_nu = SMatrix::<f64, 1, 12>::zeros();
    let mut d_axis = SMatrix::<f64, 3, 12>::zeros();
    // a = R_w·y turns as −R_w[y]×δθ_w.
    let axis_turn = -rot_w * skew(&y);
    d_axis
        .fixed_view_mut::<3, 3>(0, WHEEL + 3)
        .copy_from(&axis_turn);
    d_offset
        .fixed_view_mut::<1, 3>(0, WHEEL)
        .copy_from(&(-axis.transpose()));
    d_offset
        .fixed_view_mut::<1, 3>(0, SHOE)
        .copy_from(&axis.transpose());
    d_offset
        .fixed_view_mut::<1, 3>(0, WHEEL + 3)
        .copy_from(&(d.transpose() * axis_turn));
    d_offset
        .fixed_view_mut::<1, 3>(0, SHOE + 3)
        .copy_from(&(axis.transpose() * arm_turn));
    // d_b = R_wᵀ(p − x_w), turning as [d_b]×δθ_w.
    let mut d_db = SMatrix::<f64, 3, 12>::zeros();
    d_db.fixed_view_mut::<3, 3>(0, WHEEL)
        .copy_from(&(-rot_w.transpose()));
    d_db.fixed_view_mut::<3, 3>(0, SHOE)
        .copy_from(&rot_w.transpose());
    d_db.fixed_view_mut::<3, 3>(0, WHEEL + 3)
        .copy_from(&skew(&d_b));
    d_db.fixed_view_mut::<3, 3>(0, SHOE + 3)
        .copy_from(&(rot_w.transpose() * arm_turn));
    // rate = (v_p − v_w)·a − (ω_w × d_b)·y in the wheel frame (ω_w body), with
    // v_p = v_s + R_s(ω_s × l), whose arm turns with the shoe: −R_s[ω_s × l]×δθ_s.
    let omega_cross = skew(&wb.angular_velocity_radps);
    let d_rate_d_b = -(y.transpose() * omega_cross);
    d_rate_xi += d_rate_d_b * d_db;
    let mut part = d_rate_xi.fixed_view_mut::<1, 3>(0, WHEEL + 3);
    part += v_diff.transpose() * axis_turn;
    let mut part = d_rate_xi.fixed_view_mut::<1, 3>(0, SHOE + 3);
    part += axis.transpose() * (-rot_s * skew(&w_s.cross(&l)));
    d_rate_nu
        .fixed_view_mut::<1, 3>(0, WHEEL)
        .copy_from(&(-axis.transpose()));
    d_rate_nu
        .fixed_view_mut::<1, 3>(0, SHOE)
        .copy_from(&axis.transpose());
    // −(ω × d_b)·y = −(d_b × y)·ω.
    d_rate_nu
        .fixed_view_mut::<1, 3>(0, WHEEL + 3)
        .copy_from(&(-d_b.cross(&y).transpose()));
    d_rate_nu
        .fixed_view_mut::<1, 3>(0, SHOE + 3)
        .copy_from(&(axis.transpose() * arm_turn));
    // L = engagement·L₁(offset, rate).
    let per_engagement = guide.force_n(offset, rate, 1.0);
    let dl_dxi = dl_doffset * d_offset + dl_drate * d_rate_xi + per_engagement * *d_engagement;
    let dl_dnu = dl_drate * d_rate_nu;
    // Shoe: F = L·a at p, the body torque l × (R_sᵀF).
    let force = lateral * axis;
    let df_dxi = axis * dl_dxi + lateral * d_axis;
    let df_dnu = axis * dl_dnu;
    let shoe_lever = skew(&l) * rot_s.transpose();
    // Wheel: −F, and the body torque τ = d_b × (R_wᵀ(−F)) = −L·(d_b × y).
    let lever = -d_b.cross(&y);
    // ∂(d_b × y) = −[y]×·∂d_b.
    let dtau_dxi = lever * dl_dxi + lateral * skew(&y) * d_db;
    let dtau_dnu = lever * dl_dnu;
    let mut rows = out.stiffness.fixed_rows_mut::<3>(SHOE);
    rows -= df_dxi;
    let mut rows = out.stiffness.fixed_rows_mut::<3>(SHOE + 3);
    rows -= shoe_lever * df_dxi;
    let mut part = out.stiffness.fixed_view_mut::<3, 3>(SHOE + 3, SHOE + 3);
    part -= skew(&l) * skew(&(rot_s.transpose() * force));
    let mut rows = out.stiffness.fixed_rows_mut::<3>(WHEEL);
    rows += df_dxi;
    let mut rows = out.stiffness.fixed_rows_mut::<3>(WHEEL + 3);
    rows -= dtau_dxi;
    let mut rows = out.damping.fixed_rows_mut::<3>(SHOE);
    rows -= df_dnu;
    let mut rows = out.damping.fixed_rows_mut::<3>(SHOE + 3);
    rows -= shoe_lever * df_dnu;
    let mut rows = out.damping.fixed_rows_mut::<3>(WHEEL);
    rows += df_dnu;
    let mut rows = out.damping.fixed_rows_mut::<3>(WHEEL + 3);
    rows -= dtau_dnu;
}
