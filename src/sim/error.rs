//! Why a simulation stopped before its end, and the divergence check every step takes.

use crate::engine::{BodyState, Mechanism, State};

/// Why a run stopped before its end.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    #[error(
        "the state diverged at t = {t_s:.6} s (body `{body}` is no longer finite or faster than 1 km/s)"
    )]
    Diverged { t_s: f64, body: String },
    #[error("interrupted at t = {t_s:.6} s")]
    Interrupted { t_s: f64 },
    #[error("the log could not be written: {0}")]
    Log(String),
    #[error("the checkpoint could not be written: {0}")]
    Checkpoint(String),
    #[error(transparent)]
    Step(#[from] crate::engine::integrator::StepError),
    #[error(
        "span 1 did not reach the target tension {target_n:.1} N (rig.Vehicle.target_tension_n): {tension_n:.1} N with a tensioner force of {force_n:.1} N after {settles} settles"
    )]
    TensionTarget {
        target_n: f64,
        force_n: f64,
        tension_n: f64,
        settles: u32,
    },
}

/// A body faster than this has blown up (a tracked vehicle's parts stay far below) [m/s].
pub const DIVERGED_SPEED_MPS: f64 = 1e3;

/// `Err(Diverged)` naming the first body whose state is no longer finite, or faster
/// than [`DIVERGED_SPEED_MPS`].
pub fn check_finite(mech: &Mechanism, state: &State) -> Result<(), SimError> {
    let blown = |b: &BodyState| !b.is_finite() || b.velocity_mps.norm() > DIVERGED_SPEED_MPS;
    match state.bodies.iter().position(blown) {
        Some(i) => Err(SimError::Diverged {
            t_s: state.t_s,
            body: mech.bodies[i].name.clone(),
        }),
        None => Ok(()),
    }
}
