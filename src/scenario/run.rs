//! The run loop: advance a mechanism with an integrator, watching for divergence.

use crate::engine::energy::Ledger;
use crate::engine::{Integrator, Mechanism, State, Workspace};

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

/// Advances `state` to the first step boundary within half a step of `t_end_s` (where
/// `run` takes a modal instant), recording dissipated and external work in `ledger`.
pub fn advance(
    mech: &Mechanism,
    state: &mut State,
    integrator: &mut dyn Integrator,
    ledger: &mut Ledger,
    t_end_s: f64,
) -> Result<(), SimError> {
    let mut ws = Workspace::new(mech);
    let dt = integrator.dt_s();
    // The run's rule: on to the first step boundary within half a step of the end.
    while state.t_s + 0.5 * dt < t_end_s {
        let p = integrator.step(mech, state, &mut ws)?;
        ledger.record(p, dt);
        super::settle::check_finite(mech, state)?;
        super::progress::report("to the instant", state.t_s, t_end_s);
    }
    Ok(())
}
