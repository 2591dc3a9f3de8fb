//! The rigid-body engine: free bodies in maximal coordinates, force elements between
//! them, the equations of motion `ẋ = f(t, x)` and the time integrator.
//!
//! Frames and units: SI throughout; positions and linear velocities in the world frame,
//! angular velocities in the body frame, orientations as unit quaternions (body → world).
//!
//! Stages take `(&Mechanism, &State, &mut Workspace)`: the [`Mechanism`] is built once and
//! stays constant, the [`State`] is what the integrator advances, the [`Workspace`] holds
//! per-element force buffers and scratch.

pub mod body;
pub mod contact;
pub mod dynamics;
pub mod energy;
pub mod force;
pub mod integrator;
pub mod jacobian;
pub mod mechanism;
pub mod parallel;
pub mod partition;
pub mod rotation;
pub mod state;
pub mod statics;
pub mod step_size;

pub use body::{Body, BodyId, Marker};
pub use dynamics::{Workspace, derivative, evaluate};
pub use energy::Energy;
pub use integrator::{Integrator, SemiImplicitEuler};
pub use mechanism::Mechanism;
pub use state::{BodyState, Control, ControllerState, State};
pub use step_size::default_step;

/// 3-vector of f64 (the engine's only vector type).
pub type Vec3 = nalgebra::Vector3<f64>;
/// 3×3 matrix of f64.
pub type Mat3 = nalgebra::Matrix3<f64>;
/// Unit quaternion of f64 (body → world rotation).
pub type Quat = nalgebra::UnitQuaternion<f64>;
/// Rigid transform of f64.
pub type Pose = nalgebra::Isometry3<f64>;
