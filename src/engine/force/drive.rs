//! The drive: a torque about a wheel's axle between the wheel (the sprocket) and the body
//! carrying it (the hull), set by a controller once per step and held over the step — an
//! input of the state (`State::control`), not of the element. The teeth pass it to the
//! track; nothing here pushes the vehicle directly.
//!
//! **Blocks.** Held over the step, the torque has no rate dependence, and on the wheel it
//! is fixed in the wheel's axes; only the carrier's body-frame reaction
//! `−τ R_cᵀR_w a` turns, with both rotations ([`DriveTorque::blocks`]).

use super::{Block12, ForceElement, Power, Wrenches};
use crate::engine::rotation::skew;
use crate::engine::{BodyId, State, Vec3};

#[derive(Debug, Clone, PartialEq)]
pub struct DriveTorque {
    pub name: String,
    /// The body the reaction goes to (the hull).
    pub carrier: BodyId,
    pub wheel: BodyId,
    /// The axle in the wheel's body frame (unit).
    pub axis_body: Vec3,
    /// Its entry in `State::control.drive_torque_nm`: the torque on the wheel about its
    /// axle, right-handed [N·m]; the carrier gets −τ.
    pub input: usize,
}

impl DriveTorque {
    /// The torque held over the step at `state` [N·m].
    pub fn torque_nm(&self, state: &State) -> f64 {
        state
            .control
            .drive_torque_nm
            .get(self.input)
            .copied()
            .unwrap_or(0.0)
    }

    /// The axle, world frame.
    pub fn axis(&self, state: &State) -> Vec3 {
        state.bodies[self.wheel.0].orientation * self.axis_body
    }

    /// Spin of the wheel relative to its carrier about the axle [rad/s].
    pub fn relative_speed_radps(&self, state: &State) -> f64 {
        relative_spin_radps(state, self.wheel, self.carrier, &self.axis(state))
    }

    /// The stiffness and damping blocks `(K, C)` at `state`, bodies `[carrier, wheel]`
    /// (`ForceElement::bodies`): `−∂τ_c/∂θ_c = −[R_cᵀt]×`, `−∂τ_c/∂θ_w = −τ R_cᵀ[R_w a]×R_w`
    /// with `t = −τ R_w a` the carrier's world torque; no damping.
    pub fn blocks(&self, state: &State) -> (Block12, Block12) {
        let tau = self.torque_nm(state);
        let rot = |id: BodyId| {
            state.bodies[id.0]
                .orientation
                .to_rotation_matrix()
                .into_inner()
        };
        let (rc, rw) = (rot(self.carrier), rot(self.wheel));
        let axle = rw * self.axis_body;
        let mut k = Block12::zeros();
        k.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&-skew(&(rc.transpose() * (-tau * axle))));
        k.fixed_view_mut::<3, 3>(3, 9)
            .copy_from(&(-tau * rc.transpose() * skew(&axle) * rw));
        (k, Block12::zeros())
    }
}

/// Spin of `wheel` relative to `carrier` about `axle` (world, unit) [rad/s]: what a drive
/// measures and what `/drive` logs.
pub fn relative_spin_radps(state: &State, wheel: BodyId, carrier: BodyId, axle: &Vec3) -> f64 {
    let (w, c) = (&state.bodies[wheel.0], &state.bodies[carrier.0]);
    (w.angular_velocity_world() - c.angular_velocity_world()).dot(axle)
}

impl ForceElement for DriveTorque {
    fn apply(&self, state: &State, out: &mut Wrenches) -> Power {
        let torque = self.torque_nm(state);
        let t = torque * self.axis(state);
        out.add_torque(self.wheel, t);
        out.add_torque(self.carrier, -t);
        Power {
            dissipated_w: 0.0,
            external_w: torque * self.relative_speed_radps(state),
            ..Power::default()
        }
    }

    /// A controlled torque stores nothing; its work is external.
    fn potential_energy_j(&self, _state: &State) -> f64 {
        0.0
    }

    fn bodies(&self) -> [Option<BodyId>; 2] {
        [Some(self.carrier), Some(self.wheel)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::{BodyState, Quat};

    fn spinning(omega: Vec3) -> BodyState {
        BodyState {
            position_m: Vec3::zeros(),
            orientation: Quat::from_axis_angle(&Vec3::x_axis(), 0.3),
            velocity_mps: Vec3::zeros(),
            angular_velocity_radps: omega,
        }
    }

    /// The pair of torques cancels (no net torque on the mechanism, to 1e-12 N·m), acts
    /// along the wheel's axle in the world, and its power is τ·(ω_wheel − ω_carrier)·axle.
    #[test]
    fn torque_pair_and_power() {
        let mut state = State::new(
            0.0,
            vec![
                spinning(Vec3::new(0.0, 0.5, 0.0)),
                spinning(Vec3::new(0.1, 4.0, 0.2)),
            ],
        );
        state.control.drive_torque_nm = vec![0.0, 250.0];
        let d = DriveTorque {
            name: "drive".into(),
            carrier: BodyId(0),
            wheel: BodyId(1),
            axis_body: Vec3::y(),
            input: 1,
        };
        let mut out = Wrenches::zeros(2);
        let p = d.apply(&state, &mut out);
        let axle = state.bodies[1].orientation * Vec3::y();
        assert!((out.torque_nm[0] + out.torque_nm[1]).norm() < 1e-12);
        assert!((out.torque_nm[1] - 250.0 * axle).norm() < 1e-12);
        assert!(
            (p.external_w - 250.0 * 3.5).abs() < 1e-9,
            "{}",
            p.external_w
        );
    }
}
