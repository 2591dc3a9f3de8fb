//! Settling at a target span tension: the tensioner's force (or a spring's preload) is
//! solved so that span 1 carries `rig.target_tension_n` at the end of the settle, so that
//! modes compare with another tool's at the same span tension.
//!
//! The span tension is a smooth, increasing function of the force (about `F/(1 + cos α)`
//! for a constant force), so the secant method from the scenario's own force converges
//! in a few settles; each trial is a whole settle from the wrapped state, so the result
//! does not depend on the path.

use super::settle::settle;
use super::{Rig, Scenario};
use crate::sim::SimError;
use serde::Serialize;

/// Span 1's tension is matched to this fraction of the target.
pub const RELATIVE_TOLERANCE: f64 = 1e-4;
/// Settles tried before giving up.
pub const MAX_SETTLES: u32 = 12;

/// How the tensioner force for a target tension was found.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct TensionMatch {
    pub target_n: f64,
    /// The force (or preload) found [N].
    pub force_n: f64,
    /// Span 1's tension with it [N].
    pub tension_n: f64,
    /// Settles run to find it.
    pub settles: u32,
}

/// `scenario` with its target tension (if any) solved: `tensioner_force_n` set, the
/// target cleared, the match kept for the settle report.
pub fn resolve(scenario: &Scenario) -> Result<Scenario, SimError> {
    let Rig::Vehicle(rig) = &scenario.rig else {
        return Ok(scenario.clone());
    };
    let Some(target_n) = rig.target_tension_n else {
        return Ok(scenario.clone());
    };
    let mut f0 = rig
        .tensioner_force_n
        .unwrap_or(rig.model().1.idler.tensioner.force_n)
        .max(1.0);
    let mut trial = scenario.clone();
    if let Rig::Vehicle(r) = &mut trial.rig {
        r.target_tension_n = None;
    }
    let mut t0 = span1_tension(&mut trial, f0)?;
    let mut f1 = f0 * target_n / t0.max(1.0);
    let mut t1 = span1_tension(&mut trial, f1)?;
    let mut settles = 2;
    while (t1 - target_n).abs() > RELATIVE_TOLERANCE * target_n {
        let slope = (t1 - t0) / (f1 - f0);
        if settles >= MAX_SETTLES || slope.is_nan() || slope <= 0.0 {
            return Err(SimError::TensionTarget {
                target_n,
                force_n: f1,
                tension_n: t1,
                settles,
            });
        }
        (f0, t0) = (f1, t1);
        f1 = (f1 + (target_n - t1) / slope).max(0.0);
        t1 = span1_tension(&mut trial, f1)?;
        settles += 1;
    }
    if let Rig::Vehicle(r) = &mut trial.rig {
        r.tension_match = Some(TensionMatch {
            target_n,
            force_n: f1,
            tension_n: t1,
            settles,
        });
    }
    Ok(trial)
}

/// `scenario` with the tensioner force of an earlier [`resolve`] (a checkpoint's).
pub fn with_match(scenario: &Scenario, m: TensionMatch) -> Scenario {
    let mut s = scenario.clone();
    if let Rig::Vehicle(r) = &mut s.rig {
        r.target_tension_n = None;
        r.tensioner_force_n = Some(m.force_n);
        r.tension_match = Some(m);
    }
    s
}

/// Span 1's settled tension with the tensioner force `force_n` [N].
fn span1_tension(trial: &mut Scenario, force_n: f64) -> Result<f64, SimError> {
    if let Rig::Vehicle(r) = &mut trial.rig {
        r.tensioner_force_n = Some(force_n);
    }
    let p = trial.prepare().expect("a loaded scenario builds");
    let (_, report) = settle(&trial.name, &p, &trial.settle)?;
    Ok(report.spans[0].span.tension_n)
}
