//! The state: per body, world position, orientation, world linear velocity and
//! body-frame angular velocity; the contact history; and the control — the drives'
//! torques held over the next step (the input `u` of `f(t, x, u)`) and the state of the
//! controllers that set them — so a `State` is a complete checkpoint of a run
//! (docs/src/physics/formulation.md).

use super::contact::history::ContactHistory;
use super::{Quat, Vec3};
use serde::{Deserialize, Serialize};

/// One body's state.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
pub struct BodyState {
    /// Centre of mass in the world frame [m].
    pub position_m: Vec3,
    /// Body → world rotation.
    pub orientation: Quat,
    /// Centre-of-mass velocity in the world frame [m/s].
    pub velocity_mps: Vec3,
    /// Angular velocity in the body frame [rad/s].
    pub angular_velocity_radps: Vec3,
}

impl BodyState {
    pub fn at_rest(position_m: Vec3, orientation: Quat) -> Self {
        Self {
            position_m,
            orientation,
            velocity_mps: Vec3::zeros(),
            angular_velocity_radps: Vec3::zeros(),
        }
    }

    /// Angular velocity in the world frame [rad/s].
    pub fn angular_velocity_world(&self) -> Vec3 {
        self.orientation * self.angular_velocity_radps
    }

    /// True when every number of the body's state is finite.
    pub fn is_finite(&self) -> bool {
        self.position_m.iter().all(|v| v.is_finite())
            && self.orientation.coords.iter().all(|v| v.is_finite())
            && self.velocity_mps.iter().all(|v| v.is_finite())
            && self.angular_velocity_radps.iter().all(|v| v.is_finite())
    }

    /// World velocity of the body-fixed point at `offset_body` from the centre of mass.
    pub fn point_velocity(&self, offset_body: &Vec3) -> Vec3 {
        self.velocity_mps
            + self
                .angular_velocity_world()
                .cross(&(self.orientation * offset_body))
    }
}

/// The state of a whole mechanism at time `t_s`.
#[derive(Debug, PartialEq, Deserialize, Serialize)]
pub struct State {
    pub t_s: f64,
    pub bodies: Vec<BodyState>,
    /// Near contact pairs and ground anchors: history that `f` reads and never writes;
    /// updated at accepted step boundaries only ([`ContactHistory::sync`]).
    pub contact: ContactHistory,
    /// Inputs and controller state: set between steps, read by `f`, never written by it.
    pub control: Control,
}

/// Cloning into an existing state reuses its buffers (`clone_from`): the implicit step
/// copies its start into a trial state at every Newton iterate.
impl Clone for State {
    fn clone(&self) -> Self {
        Self {
            t_s: self.t_s,
            bodies: self.bodies.clone(),
            contact: self.contact.clone(),
            control: self.control.clone(),
        }
    }

    fn clone_from(&mut self, source: &Self) {
        self.t_s = source.t_s;
        self.bodies.clone_from(&source.bodies);
        self.contact.clone_from(&source.contact);
        self.control.clone_from(&source.control);
    }
}

/// What the controllers hold between steps.
#[derive(Debug, Default, PartialEq, Deserialize, Serialize)]
pub struct Control {
    /// Torque of each drive (`Mechanism::drives`, in order) over the next step [N·m];
    /// a drive without an entry exerts none.
    pub drive_torque_nm: Vec<f64>,
    /// Each drive's speed controller (`scenario::drive`), in the same order.
    pub controllers: Vec<ControllerState>,
}

impl Clone for Control {
    fn clone(&self) -> Self {
        Self {
            drive_torque_nm: self.drive_torque_nm.clone(),
            controllers: self.controllers.clone(),
        }
    }

    fn clone_from(&mut self, source: &Self) {
        self.drive_torque_nm.clone_from(&source.drive_torque_nm);
        self.controllers.clone_from(&source.controllers);
    }
}

/// A speed controller's memory: its filtered speed and the integral of its error.
#[derive(Debug, Clone, Copy, Default, PartialEq, Deserialize, Serialize)]
pub struct ControllerState {
    /// Low-pass filtered measured speed [m/s].
    pub speed_mps: f64,
    /// ∫(target − speed) dt [m].
    pub distance_error_m: f64,
}

/// Numbers per body in the flat layout: position 3, quaternion 4 (w, i, j, k), velocity 3,
/// angular velocity 3.
pub const FLAT_PER_BODY: usize = 13;

impl State {
    /// The flat state vector `x` (13 numbers per body, see [`FLAT_PER_BODY`]).
    pub fn to_flat(&self) -> Vec<f64> {
        let mut x = Vec::with_capacity(self.bodies.len() * FLAT_PER_BODY);
        for b in &self.bodies {
            let q = b.orientation.quaternion();
            x.extend_from_slice(b.position_m.as_slice());
            x.extend_from_slice(&[q.w, q.i, q.j, q.k]);
            x.extend_from_slice(b.velocity_mps.as_slice());
            x.extend_from_slice(b.angular_velocity_radps.as_slice());
        }
        x
    }

    /// A state of these bodies with no contact history yet (it is found before the
    /// first step).
    pub fn new(t_s: f64, bodies: Vec<BodyState>) -> Self {
        Self {
            t_s,
            bodies,
            contact: ContactHistory::default(),
            control: Control::default(),
        }
    }

    /// Rebuilds a state (without contact history) from a flat vector; quaternions are
    /// renormalized.
    pub fn from_flat(t_s: f64, x: &[f64]) -> Self {
        assert_eq!(
            x.len() % FLAT_PER_BODY,
            0,
            "flat state length must be a multiple of 13"
        );
        let bodies = x
            .chunks_exact(FLAT_PER_BODY)
            .map(|c| BodyState {
                position_m: Vec3::new(c[0], c[1], c[2]),
                orientation: Quat::from_quaternion(nalgebra::Quaternion::new(
                    c[3], c[4], c[5], c[6],
                )),
                velocity_mps: Vec3::new(c[7], c[8], c[9]),
                angular_velocity_radps: Vec3::new(c[10], c[11], c[12]),
            })
            .collect();
        Self::new(t_s, bodies)
    }

    /// True when every number of the state is finite.
    pub fn is_finite(&self) -> bool {
        self.bodies.iter().all(BodyState::is_finite)
    }
}
