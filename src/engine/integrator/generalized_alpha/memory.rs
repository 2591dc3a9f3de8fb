//! What generalized-α carries from one step to the next besides the `State`: `v̇ₙ` and
//! its auxiliary acceleration `aₙ` (state variables of the scheme: restarting from
//! `a₀ = f(x₀)` leaves the trajectory), the stick springs' energy at the step's start,
//! the halving level, the last contraction rate, and the iteration matrix — kept as its
//! blocks, whose factor is rebuilt from them bit for bit, since modified Newton reuses a
//! matrix assembled steps before.

use super::{GeneralizedAlpha, IntegratorStats, LedgerCheck};
use crate::engine::Mechanism;
use crate::engine::jacobian::{SavedBlocks, SplitBlocks};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
pub struct AlphaMemory {
    /// The step the following steps take [s] (a settle grows it).
    pub dt_s: f64,
    pub rho_inf: f64,
    /// `v̇ₙ` and `aₙ`, six per body (linear world, angular body); empty before the
    /// first step.
    pub acc: Vec<f64>,
    pub aux: Vec<f64>,
    pub stick_start_j: f64,
    /// The step the iteration matrix was factored for, and its blocks.
    pub factored_for_s: Option<f64>,
    pub blocks: Option<SavedBlocks>,
    pub refresh_next: bool,
    pub last_rate: Option<f64>,
    pub level: u32,
    pub stats: IntegratorStats,
    pub iterations: u64,
    pub evaluations: u64,
    pub ledger_check: Option<LedgerCheck>,
}

impl GeneralizedAlpha {
    pub fn memory(&self) -> AlphaMemory {
        AlphaMemory {
            dt_s: self.dt_s,
            rho_inf: self.rho_inf,
            acc: self.acc.clone(),
            aux: self.aux.clone(),
            stick_start_j: self.stick_start_j,
            factored_for_s: self.factored_for,
            blocks: self.blocks.as_ref().map(SplitBlocks::saved),
            refresh_next: self.refresh_next,
            last_rate: self.last_rate,
            level: self.level,
            stats: self.stats.clone(),
            iterations: self.iterations,
            evaluations: self.evaluations,
            ledger_check: self.ledger_check,
        }
    }

    /// Takes `m` over: the next step is the one the integrator `m` came from would take.
    /// Refused if `m` is for another scheme's ρ∞ or another number of bodies, or its
    /// matrix no longer factors.
    pub fn restore(&mut self, mech: &Mechanism, m: AlphaMemory) -> Result<(), String> {
        let n = 6 * mech.bodies.len();
        if m.rho_inf != self.rho_inf {
            return Err(format!(
                "it was taken with rho_inf {} (the scenario has {})",
                m.rho_inf, self.rho_inf
            ));
        }
        if !(m.acc.is_empty() || m.acc.len() == n && m.aux.len() == n) {
            return Err(format!(
                "its accelerations are for {} bodies (the model has {})",
                m.acc.len() / 6,
                mech.bodies.len()
            ));
        }
        self.dt_s = m.dt_s;
        self.acc = m.acc;
        self.aux = m.aux;
        self.stick_start_j = m.stick_start_j;
        self.refresh_next = m.refresh_next;
        self.last_rate = m.last_rate;
        self.level = m.level;
        self.iterations = m.iterations;
        self.evaluations = m.evaluations;
        self.ledger_check = m.ledger_check;
        self.blocks = m.blocks.map(|b| SplitBlocks::restored(mech, b));
        self.factored_for = None;
        if let (Some(h), Some(blocks)) = (m.factored_for_s, &self.blocks) {
            let c = self.coefficients;
            self.chol
                .factor_halves(
                    &mech.bodies,
                    &mech.partition,
                    blocks.halves(),
                    h * c.gamma * c.c_a(),
                    h * h * c.beta * c.c_a(),
                )
                .map_err(|e| format!("its iteration matrix: {e}"))?;
            self.factored_for = Some(h);
        }
        self.chol.symbolic_analyses = m.stats.symbolic_analyses;
        self.stats = m.stats;
        Ok(())
    }
}
