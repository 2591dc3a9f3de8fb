//! The mechanism: bodies and force elements, built once (by `model/`) and constant
//! during a run — trackdyn's counterpart of MuJoCo's `mjModel`.

use super::contact::dispatch::ContactModel;
use super::force::{Bushing, ConstantLoad, DriveTorque, Gravity, Tensioner};
use super::partition::TrackPartition;
use super::{Body, BodyId, Vec3};

#[derive(Debug, Clone)]
pub struct Mechanism {
    pub bodies: Vec<Body>,
    pub gravity: Gravity,
    pub bushings: Vec<Bushing>,
    pub loads: Vec<ConstantLoad>,
    pub tensioners: Vec<Tensioner>,
    /// Controlled axle torques (the sprocket drives); their torques are set per step.
    pub drives: Vec<DriveTorque>,
    pub contact: Option<ContactModel>,
    /// Which track each body belongs to, for the halves of a step (none marked: every
    /// body shared, the step split as for one track).
    pub partition: TrackPartition,
}

impl Mechanism {
    /// A mechanism of free bodies under uniform gravity [m/s², world frame], no elements yet.
    pub fn new(bodies: Vec<Body>, gravity_mps2: Vec3) -> Self {
        let gravity = Gravity::new(gravity_mps2, &bodies);
        Self {
            bodies,
            gravity,
            bushings: Vec::new(),
            loads: Vec::new(),
            tensioners: Vec::new(),
            drives: Vec::new(),
            contact: None,
            partition: TrackPartition::default(),
        }
    }

    pub fn n_bodies(&self) -> usize {
        self.bodies.len()
    }

    pub fn body_id(&self, name: &str) -> Option<BodyId> {
        self.bodies.iter().position(|b| b.name == name).map(BodyId)
    }
}
