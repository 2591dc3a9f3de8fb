//! A dead load: a force of fixed world direction at a body-fixed point, and a torque of
//! fixed world direction. Its only block is the body-frame torque turning with the body,
//! `τ_b = r × RᵀF + Rᵀτ_w` ([`ConstantLoad::blocks`]).

use super::{Block12, ForceElement, Power, Wrenches};
use crate::engine::rotation::skew;
use crate::engine::{BodyId, State, Vec3};

/// Constant force at a body point plus a constant torque, both fixed in the world frame.
///
/// The force is conservative (potential `−F·x_point`); the torque is not (a fixed-axis
/// torque on a body free to tilt does path-dependent work), so its work is booked as
/// external power.
#[derive(Debug, Clone, PartialEq)]
pub struct ConstantLoad {
    pub name: String,
    pub body: BodyId,
    /// Application point in body axes, from the centre of mass [m].
    pub point_body_m: Vec3,
    pub force_world_n: Vec3,
    pub torque_world_nm: Vec3,
}

impl ConstantLoad {
    /// The stiffness and damping blocks `(K, C)` at `state` (the body first, the second
    /// body's rows and columns zero): `−∂τ_b/∂θ = −[r]×[RᵀF]× − [Rᵀτ_w]×`; no damping.
    pub fn blocks(&self, state: &State) -> (Block12, Block12) {
        let inv = state.bodies[self.body.0].orientation.inverse();
        let mut k = Block12::zeros();
        k.fixed_view_mut::<3, 3>(3, 3).copy_from(
            &(-skew(&self.point_body_m) * skew(&(inv * self.force_world_n))
                - skew(&(inv * self.torque_world_nm))),
        );
        (k, Block12::zeros())
    }
}

impl ForceElement for ConstantLoad {
    fn apply(&self, state: &State, out: &mut Wrenches) -> Power {
        let b = &state.bodies[self.body.0];
        out.add_force_at(
            self.body,
            self.force_world_n,
            b.orientation * self.point_body_m,
        );
        out.add_torque(self.body, self.torque_world_nm);
        Power {
            dissipated_w: 0.0,
            external_w: self.torque_world_nm.dot(&b.angular_velocity_world()),
            ..Power::default()
        }
    }

    fn potential_energy_j(&self, state: &State) -> f64 {
        let b = &state.bodies[self.body.0];
        -self
            .force_world_n
            .dot(&(b.position_m + b.orientation * self.point_body_m))
    }

    fn bodies(&self) -> [Option<BodyId>; 2] {
        [Some(self.body), None]
    }
}
