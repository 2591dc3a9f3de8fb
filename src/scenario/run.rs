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
    #[error(transparent)]
    Step(#[from] crate::engine::integrator::StepError),
}

/// Advances `state` to `t_end_s` (the last step may overshoot by less than one step),
/// recording dissipated and external work in `ledger`.
pub fn advance(
    mech: &Mechanism,
    state: &mut State,
    integrator: &mut dyn Integrator,
    ledger: &mut Ledger,
    t_end_s: f64,
) -> Result<(), SimError> {
    let mut ws = Workspace::new(mech);
    let dt = integrator.dt_s();
    let steps = ((t_end_s - state.t_s) / dt - 1e-9).ceil().max(0.0) as u64;
    for _ in 0..steps {
        let p = integrator.step(mech, state, &mut ws)?;
        ledger.record(p, dt);
        super::settle::check_finite(mech, state)?;
    }
    Ok(())
}
