//! The manoeuvre after the settle: the sprocket holds released, a drive torque on each
//! sprocket set by its speed controller every step, the vehicle rolling over the road.

use super::drive::{DriveSection, SpeedController};
use super::study::Prepared;
use crate::engine::force::DriveTorque;
use crate::engine::{Mechanism, State, Vec3};
use crate::sim::Phase;

/// A vehicle driven by its controllers; `mechanism` is the prepared one with the holds
/// released and the drives added. What changes as it rides — the drives' torques and the
/// controllers' memory — is in the state (`State::control`).
#[derive(Debug, Clone)]
pub struct Ride {
    pub mechanism: Mechanism,
    pub controllers: Vec<SpeedController>,
    /// Simulated time at which the ride starts (ride time 0) [s].
    pub t0_s: f64,
    /// Where it started from, for a checkpoint.
    pub start: RideStart,
}

/// What a ride takes from the state it starts at: its clock origin and, with the
/// tensioner locked, each side's settled stroke and force.
#[derive(Debug, Clone, PartialEq, serde::Deserialize, serde::Serialize)]
pub struct RideStart {
    pub t0_s: f64,
    /// Per side: the tensioner's stroke [m] and force [N] at the start, where a locked
    /// tensioner holds it.
    pub locked_tensioners: Option<Vec<(f64, f64)>>,
}

impl Ride {
    /// The ride of a prepared vehicle starting from `state` (whose control it sets: the
    /// controllers at rest, no torque yet). With `tensioner_lock`
    /// (stiffness [N/m], damping [N·s/m]) each idler is held at its settled stroke by a
    /// spring of that rate carrying the settled force: a grease-cylinder tensioner is set
    /// at rest and then holds its length. Without it the constant force yields to the
    /// drive: the tight upper run pulls the idler in and the track goes slack below.
    pub fn new(
        p: &Prepared,
        drive: &DriveSection,
        state: &mut State,
        tensioner_lock: Option<(f64, f64)>,
    ) -> Self {
        let parts = p.vehicle.as_ref().expect("a ride needs a vehicle");
        let start = RideStart {
            t0_s: state.t_s,
            locked_tensioners: tensioner_lock.map(|_| {
                parts
                    .sides
                    .iter()
                    .map(|side| p.mechanism.tensioners[side.tensioner].stroke_and_force(state))
                    .collect()
            }),
        };
        let ride = Self::resumed(p, drive, start, tensioner_lock);
        ride.start_control(state);
        ride
    }

    /// Sets the control of `state` for the ride's start: each drive's controller at rest
    /// at the speed it measures there, no torque yet.
    pub fn start_control(&self, state: &mut State) {
        state.control = Default::default();
        for (d, c) in self.mechanism.drives.iter().zip(&self.controllers) {
            let speed = d.relative_speed_radps(state) * c.section.effective_radius_m;
            state.control.drive_torque_nm.push(0.0);
            state
                .control
                .controllers
                .push(SpeedController::at_rest(speed));
        }
    }

    /// The ride that started at `start`, its controllers' memory in the state.
    pub fn resumed(
        p: &Prepared,
        drive: &DriveSection,
        start: RideStart,
        tensioner_lock: Option<(f64, f64)>,
    ) -> Self {
        let parts = p.vehicle.as_ref().expect("a ride needs a vehicle");
        let mut mechanism = p.mechanism.clone();
        let mut controllers = Vec::new();
        for (k, side) in parts.sides.iter().enumerate() {
            if let (Some((stiffness, damping)), Some(locked)) =
                (tensioner_lock, &start.locked_tensioners)
            {
                let t = &mut mechanism.tensioners[side.tensioner];
                (t.free_stroke_m, t.force_n) = locked[k];
                t.stiffness_n_per_m = stiffness;
                t.damping_ns_per_m = damping;
            }
            let hold = &mut mechanism.bushings[side.sprocket_joint].law;
            hold.rot_stiffness_nm_per_rad.z = 0.0;
            hold.rot_damping_nms_per_rad.z = 0.0;
            let d = DriveTorque {
                name: format!("{}_drive", side.name),
                carrier: parts.hull,
                wheel: side.sprocket,
                // The wheels' body y is the world's +y (left); forward travel spins it positive.
                axis_body: Vec3::y(),
                input: mechanism.drives.len(),
            };
            controllers.push(SpeedController::new(drive.clone()));
            mechanism.drives.push(d);
        }
        Self {
            mechanism,
            controllers,
            t0_s: start.t0_s,
            start,
        }
    }

    /// Ride time of `state` [s].
    pub fn time_s(&self, state: &State) -> f64 {
        state.t_s - self.t0_s
    }

    /// When the target profile's last point is reached: the steady part of the ride
    /// starts, simulated time [s].
    pub fn steady_from_s(&self) -> f64 {
        let last = self
            .controllers
            .first()
            .and_then(|c| c.section.target_mps.last());
        self.t0_s + last.map_or(0.0, |p| p.0.max(0.0))
    }

    /// Target speed now [m/s].
    pub fn target_mps(&self, state: &State) -> f64 {
        self.controllers
            .first()
            .map_or(0.0, |c| c.section.target_at(self.time_s(state)))
    }
}

/// Riding: before each step the controllers, sampling the state, set the drives' torques.
impl Phase for Ride {
    fn name(&self) -> &str {
        "ride"
    }

    fn mechanism(&self) -> &Mechanism {
        &self.mechanism
    }

    fn inputs(&self, state: &mut State, dt_s: f64) {
        let t = self.time_s(state);
        for (c, d) in self.controllers.iter().zip(&self.mechanism.drives) {
            let omega = d.relative_speed_radps(state);
            let mut memory = state.control.controllers[d.input];
            state.control.drive_torque_nm[d.input] = c.update(&mut memory, t, dt_s, omega);
            state.control.controllers[d.input] = memory;
        }
    }
}
