//! The default explicit time step, from the mechanism's stiffness-to-mass ratios.
//!
//! Each bushing's linear stiffness and damping are mapped onto the 6 DOFs (translation,
//! body-axis rotation) of the bodies it joins and normalized by their masses and
//! principal inertias. The absolute row sums of the mass-normalized stiffness bound the
//! largest squared eigenfrequency from above (Gershgorin; exact for a uniform chain), and
//! the explicit step of a damped oscillator, `h ≤ 2(√(1+ζ²) − ζ)/ω`, is taken per DOF.

use super::rotation::skew;
use super::{Mat3, Mechanism, State};
use nalgebra::{SMatrix, Vector6};

/// Fraction of the stability limit the default step uses.
pub const SAFETY: f64 = 0.9;
/// Step used when nothing in the mechanism is stiff [s].
pub const MAX_STEP_S: f64 = 1e-3;

/// Stability estimate: largest eigenfrequency bound and the resulting step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepEstimate {
    /// Upper bound of the highest undamped eigenfrequency [rad/s].
    pub omega_max_radps: f64,
    /// Default step: `SAFETY` × the tightest per-DOF limit [s].
    pub dt_s: f64,
}

type Map6x12 = SMatrix<f64, 6, 12>;

/// Default step for `mech` linearized at `state`.
pub fn default_step(mech: &Mechanism, state: &State) -> StepEstimate {
    let n = mech.n_bodies();
    let mut k_rows = vec![Vector6::<f64>::zeros(); n];
    let mut c_rows = vec![Vector6::<f64>::zeros(); n];
    for bushing in &mech.bushings {
        let markers = [&bushing.frame1, &bushing.frame2];
        let frame_rot = |m: &crate::engine::Marker| match m.body {
            Some(id) => state.bodies[id.0].orientation * m.pose.rotation,
            None => m.pose.rotation,
        };
        let r1 = frame_rot(markers[0]).to_rotation_matrix().into_inner();
        let r2 = frame_rot(markers[1]).to_rotation_matrix().into_inner();
        let law = &bushing.law;
        let world = |r: &Mat3, d: &crate::engine::Vec3| r * Mat3::from_diagonal(d) * r.transpose();
        // Relative translation and rotation (world) per unit body twist.
        let mut b = Map6x12::zeros();
        let mut inv_sqrt_mass = [0.0; 12];
        for (side, m) in markers.iter().enumerate() {
            let Some(id) = m.body else { continue };
            let sign = if side == 0 { -1.0 } else { 1.0 };
            let bs = &state.bodies[id.0];
            let rb = bs.orientation.to_rotation_matrix().into_inner();
            let arm = bs.orientation * m.offset_m();
            let col = 6 * side;
            b.fixed_view_mut::<3, 3>(0, col)
                .copy_from(&(sign * Mat3::identity()));
            b.fixed_view_mut::<3, 3>(0, col + 3)
                .copy_from(&(-sign * skew(&arm) * rb));
            b.fixed_view_mut::<3, 3>(3, col + 3).copy_from(&(sign * rb));
            let body = &mech.bodies[id.0];
            for k in 0..3 {
                inv_sqrt_mass[col + k] = 1.0 / body.mass_kg.sqrt();
                inv_sqrt_mass[col + 3 + k] = 1.0 / body.inertia_kg_m2[k].sqrt();
            }
        }
        let accumulate =
            |trans: &crate::engine::Vec3, rot: &crate::engine::Vec3, rows: &mut [Vector6<f64>]| {
                let mut d = SMatrix::<f64, 6, 6>::zeros();
                d.fixed_view_mut::<3, 3>(0, 0).copy_from(&world(&r1, trans));
                d.fixed_view_mut::<3, 3>(3, 3).copy_from(&world(&r2, rot));
                let ke = b.transpose() * d * b;
                for (side, m) in markers.iter().enumerate() {
                    let Some(id) = m.body else { continue };
                    for (k, row) in rows[id.0].iter_mut().enumerate() {
                        let i = 6 * side + k;
                        *row += (0..12)
                            .map(|j| (ke[(i, j)] * inv_sqrt_mass[i] * inv_sqrt_mass[j]).abs())
                            .sum::<f64>();
                    }
                }
            };
        accumulate(
            &law.stiffness_n_per_m,
            &law.rot_stiffness_nm_per_rad,
            &mut k_rows,
        );
        accumulate(
            &law.damping_ns_per_m,
            &law.rot_damping_nms_per_rad,
            &mut c_rows,
        );
    }
    let mut omega_max = 0.0_f64;
    let mut dt = MAX_STEP_S / SAFETY;
    for (k, c) in k_rows.iter().zip(&c_rows) {
        for i in 0..6 {
            let omega = k[i].sqrt();
            if omega == 0.0 {
                continue;
            }
            omega_max = omega_max.max(omega);
            let zeta = c[i] / (2.0 * omega);
            dt = dt.min(2.0 * ((1.0 + zeta * zeta).sqrt() - zeta) / omega);
        }
    }
    StepEstimate {
        omega_max_radps: omega_max,
        dt_s: SAFETY * dt,
    }
}
