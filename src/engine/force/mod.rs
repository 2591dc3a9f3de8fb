//! Force elements, one per file. Each element touches at most two bodies and adds its
//! world-frame forces and torques to a [`Wrenches`] buffer of its own kind, so tests and
//! logs can ask for a kind's share by name.

pub mod bushing;
pub mod bushing_blocks;
pub mod constant_load;
pub mod drive;
pub mod gravity;
pub mod tensioner;

pub use bushing::{Bushing, BushingLaw};
pub use constant_load::ConstantLoad;
pub use drive::DriveTorque;
pub use gravity::Gravity;
pub use tensioner::Tensioner;

use super::{BodyId, State, Vec3};

/// Both bodies' 12 × 12 stiffness `−∂Q/∂ξ` or damping `−∂Q/∂ν` of an element, rows and
/// columns `(p₁, θ₁, p₂, θ₂)` (`engine::jacobian`'s coordinates).
pub type Block12 = nalgebra::SMatrix<f64, 12, 12>;

/// Net world-frame force [N] and torque about the centre of mass [N·m] on each body.
#[derive(Debug, Clone, PartialEq)]
pub struct Wrenches {
    pub force_n: Vec<Vec3>,
    pub torque_nm: Vec<Vec3>,
}

impl Wrenches {
    pub fn zeros(n_bodies: usize) -> Self {
        Self {
            force_n: vec![Vec3::zeros(); n_bodies],
            torque_nm: vec![Vec3::zeros(); n_bodies],
        }
    }

    pub fn clear(&mut self) {
        self.force_n.iter_mut().for_each(|f| *f = Vec3::zeros());
        self.torque_nm.iter_mut().for_each(|t| *t = Vec3::zeros());
    }

    /// Adds `force` applied at `arm` (world vector from the centre of mass to the point).
    pub fn add_force_at(&mut self, body: BodyId, force: Vec3, arm: Vec3) {
        self.force_n[body.0] += force;
        self.torque_nm[body.0] += arm.cross(&force);
    }

    pub fn add_torque(&mut self, body: BodyId, torque: Vec3) {
        self.torque_nm[body.0] += torque;
    }

    /// Adds another buffer into this one.
    pub fn accumulate(&mut self, other: &Wrenches) {
        for (a, b) in self.force_n.iter_mut().zip(&other.force_n) {
            *a += b;
        }
        for (a, b) in self.torque_nm.iter_mut().zip(&other.torque_nm) {
            *a += b;
        }
    }
}

/// Where a contact's point forces go.
pub trait LoadSink {
    /// Adds `force` applied at `arm` (world vector from `body`'s centre of mass to the
    /// point).
    fn add_force_at(&mut self, body: BodyId, force: Vec3, arm: Vec3);
}

impl LoadSink for Wrenches {
    fn add_force_at(&mut self, body: BodyId, force: Vec3, arm: Vec3) {
        Wrenches::add_force_at(self, body, force, arm);
    }
}

/// Point forces kept one by one, in the order they were applied, with their torques:
/// added to a [`Wrenches`] later ([`PointLoads::add_into`]) they give the very bits of
/// adding them there directly, so work that fills one beside the rest of an evaluation
/// changes nothing in the sums.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PointLoads {
    loads: Vec<(BodyId, Vec3, Vec3)>,
}

impl PointLoads {
    /// Room for `n` loads before the buffer grows.
    pub fn with_capacity(n: usize) -> Self {
        Self {
            loads: Vec::with_capacity(n),
        }
    }

    pub fn clear(&mut self) {
        self.loads.clear();
    }

    /// Adds every load to `out`, in order.
    pub fn add_into(&self, out: &mut Wrenches) {
        for &(body, force, torque) in &self.loads {
            out.force_n[body.0] += force;
            out.torque_nm[body.0] += torque;
        }
    }
}

impl LoadSink for PointLoads {
    fn add_force_at(&mut self, body: BodyId, force: Vec3, arm: Vec3) {
        self.loads.push((body, force, arm.cross(&force)));
    }
}

/// Power an element exchanges with the mechanism besides its potential energy.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Power {
    /// Power dissipated by dampers and friction [W], never negative but for the ground's
    /// stick springs, whose whole power counts here (see `released_j`).
    pub dissipated_w: f64,
    /// Power of non-conservative applied loads put into the mechanism [W].
    pub external_w: f64,
    /// Energy given up by the ground's stick springs over a step [J]: their energy at
    /// the step's start less that at its synced end (negative while they load). Their
    /// force's power is in `dissipated_w` whole, so the pair closes the ledger exactly
    /// whatever the step (`contact::stick`; an evaluation reports 0).
    pub released_j: f64,
}

impl std::ops::AddAssign for Power {
    fn add_assign(&mut self, o: Self) {
        self.dissipated_w += o.dissipated_w;
        self.external_w += o.external_w;
        self.released_j += o.released_j;
    }
}

/// The interface every force element implements.
pub trait ForceElement {
    /// Adds the element's loads on its bodies to `out` and returns the power it dissipates
    /// or injects at this state.
    fn apply(&self, state: &State, out: &mut Wrenches) -> Power;

    /// Potential energy the element stores or represents at this state [J].
    fn potential_energy_j(&self, state: &State) -> f64;

    /// The (at most two) bodies the element's loads depend on and act on; `None` for the
    /// ground. The Jacobian of the element has blocks for these bodies only.
    fn bodies(&self) -> [Option<BodyId>; 2];
}
