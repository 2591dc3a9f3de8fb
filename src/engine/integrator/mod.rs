//! Time integration at a fixed step: the implicit Lie-group generalized-α scheme
//! ([`GeneralizedAlpha`]) and semi-implicit Euler ([`SemiImplicitEuler`], the explicit
//! reference and still the default). Both advance the contact history at step boundaries only
//! ([`dynamics::sync_history`]), so `f` stays pure inside a step.

mod block_cholesky;
pub mod generalized_alpha;
pub mod sparse;

pub use generalized_alpha::{GeneralizedAlpha, NewtonOptions};

use super::force::Power;
use super::{Mechanism, State, Vec3, Workspace, dynamics, rotation};
use serde::{Deserialize, Serialize};

/// Why a step could not be taken.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StepError {
    #[error(
        "Newton's iteration did not converge at t = {t_s:.6} s, even at the step {dt_s:.3e} s \
         (the largest correction was {error:.3e} of the tolerance)"
    )]
    NotConverged { t_s: f64, dt_s: f64, error: f64 },
}

/// What an integrator did, for the run summary (docs/src/reference/outputs.md `integrator`).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct IntegratorStats {
    pub kind: Scheme,
    pub dt: f64,
    pub steps: u64,
    /// Newton iterations per accepted step (0 for the explicit scheme).
    pub newton_iterations_mean: f64,
    /// Evaluations of `f` per accepted step inside Newton: one per iterate, plus the
    /// line searches' trials (0 for the explicit scheme).
    pub evaluations_mean: f64,
    /// Newton corrections whose full step overshot and were line-searched.
    pub line_searches: u64,
    /// Newton corrections the shoe–wheel slip limit shortened.
    pub slip_limited: u64,
    pub jacobian_refreshes: u64,
    /// Steps whose Newton iteration failed and that were retaken in halves.
    pub rejected_steps: u64,
    /// Symbolic analyses of the iteration matrix's pattern (a new contact pattern).
    pub symbolic_analyses: u64,
    /// The ledger diagnostic's sums, when it runs (`ledger_check_every`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ledger_check: Option<generalized_alpha::LedgerCheck>,
}

/// The time integration scheme (`integrator.kind` of a summary).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Scheme {
    #[default]
    Explicit,
    GeneralizedAlpha,
}

/// What a scheme carries from one step to the next besides the [`State`], so that a
/// restored run takes the steps the uninterrupted one would have, bit for bit.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
pub enum IntegratorMemory {
    /// Semi-implicit Euler: its steps, and the velocities as it stores them, half a step
    /// behind the positions (a checkpoint's state holds them synchronized).
    Explicit {
        dt_s: f64,
        steps: u64,
        velocities: Vec<(Vec3, Vec3)>,
    },
    GeneralizedAlpha(Box<generalized_alpha::AlphaMemory>),
}

/// A fixed-step time integrator.
pub trait Integrator {
    /// Time step [s].
    fn dt_s(&self) -> f64;

    /// Advances `state` by one step and returns the mean power dissipated and injected by
    /// the elements during it, for the energy ledger. On error `state` is unchanged.
    fn step(
        &mut self,
        mech: &Mechanism,
        state: &mut State,
        ws: &mut Workspace,
    ) -> Result<Power, StepError>;

    /// The state with velocities at the same instant as the positions, for energy and
    /// output (a staggered scheme stores them half a step off).
    fn synchronized(&self, _mech: &Mechanism, state: &State, _ws: &mut Workspace) -> State {
        state.clone()
    }

    /// What the integrator did so far.
    fn stats(&self) -> IntegratorStats;

    /// Takes the following steps at `dt_s` if the scheme allows it (an implicit one; the
    /// explicit step is bound by stability) and says whether it did.
    fn set_dt_s(&mut self, _dt_s: f64) -> bool {
        false
    }

    /// The scheme's memory at `state` (the state it has stepped to), for a checkpoint.
    fn memory(&self, state: &State) -> IntegratorMemory;

    /// Takes `memory` over (and puts into `state`, restored from a checkpoint, what the
    /// scheme keeps there its own way); the error says why it does not fit.
    fn restore(
        &mut self,
        mech: &Mechanism,
        state: &mut State,
        memory: IntegratorMemory,
    ) -> Result<(), String>;
}

/// The step choice of a scenario.
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub enum StepSection {
    /// Semi-implicit Euler; the step defaults to 0.9 of the stability estimate
    /// (`step_size::default_step`).
    Explicit {
        #[serde(
            default,
            deserialize_with = "some_f64",
            skip_serializing_if = "Option::is_none"
        )]
        dt_s: Option<f64>,
    },
    /// Generalized-α.
    Implicit {
        #[serde(default = "generalized_alpha::default_dt_s")]
        dt_s: f64,
        /// Spectral radius at infinite frequency: 1 conserves, 0 damps the highest
        /// modes at once; 0.8 damps the kHz link modes, not the 1–130 Hz band.
        #[serde(default = "generalized_alpha::default_rho_inf")]
        rho_inf: f64,
        #[serde(default)]
        newton: NewtonOptions,
        /// The ledger diagnostic: on every this many steps the elements' power is also
        /// integrated by 3-point Gauss along the scheme's interpolant
        /// ([`generalized_alpha::LedgerCheck`]; three more evaluations of `f` each time);
        /// 0, the default: off.
        #[serde(default)]
        ledger_check_every: u32,
    },
}

impl StepSection {
    /// The step of a relaxation to static equilibrium: an implicit one's Newton held to
    /// [`NewtonOptions::at_most_relaxation_tolerances`], without the ledger diagnostic.
    pub fn for_relaxation(self) -> Self {
        match self {
            Self::Implicit {
                dt_s,
                rho_inf,
                newton,
                ..
            } => Self::Implicit {
                dt_s,
                rho_inf,
                newton: newton.at_most_relaxation_tolerances(),
                // A relaxation's work is not the ride's ledger.
                ledger_check_every: 0,
            },
            explicit => explicit,
        }
    }
}

/// `dt_s: 4e-4` in a file reads as `Some(4e-4)`.
fn some_f64<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
    <f64 as serde::Deserialize>::deserialize(d).map(Some)
}

impl Default for StepSection {
    /// Generalized-α at its default step and ρ∞: the largest step whose `ride_iso_e`
    /// stays within the acceptance of the explicit reference (the README's "The ride's
    /// step").
    fn default() -> Self {
        Self::Implicit {
            dt_s: generalized_alpha::default_dt_s(),
            rho_inf: generalized_alpha::default_rho_inf(),
            newton: NewtonOptions::default(),
            ledger_check_every: 0,
        }
    }
}

/// Semi-implicit Euler: velocities from the forces at `x_n`, then positions and
/// orientations from the new velocities (`q ← q ⊗ exp(ω dt)`, exact for the step's ω).
///
/// It is Störmer–Verlet with the stored velocity half a step behind the positions, so
/// energy measured with the stored velocity oscillates by `O(ω·dt)`; measured with the
/// [synchronized](Integrator::synchronized) velocity `v + (dt/2)·a(x)` it is `O((ω·dt)²)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SemiImplicitEuler {
    pub dt_s: f64,
    pub steps: u64,
}

impl SemiImplicitEuler {
    pub fn new(dt_s: f64) -> Self {
        Self { dt_s, steps: 0 }
    }
}

impl Integrator for SemiImplicitEuler {
    fn dt_s(&self) -> f64 {
        self.dt_s
    }

    fn step(
        &mut self,
        mech: &Mechanism,
        state: &mut State,
        ws: &mut Workspace,
    ) -> Result<Power, StepError> {
        let dt = self.dt_s;
        dynamics::ensure_history(mech, state, ws);
        dynamics::evaluate(mech, state, ws);
        let stick_start_j = ws.contact_totals.stick_energy_j;
        for (i, b) in state.bodies.iter_mut().enumerate() {
            b.velocity_mps += dt * ws.linear_acc[i];
            b.angular_velocity_radps += dt * ws.angular_acc[i];
            b.position_m += dt * b.velocity_mps;
            b.orientation *= rotation::exp(&(dt * b.angular_velocity_radps));
            b.orientation.renormalize();
        }
        state.t_s += dt;
        self.steps += 1;
        let mut power = ws.power;
        power.released_j += stick_start_j - dynamics::sync_history(mech, state, ws, dt);
        Ok(power)
    }

    fn synchronized(&self, mech: &Mechanism, state: &State, ws: &mut Workspace) -> State {
        dynamics::evaluate(mech, state, ws);
        let mut s = state.clone();
        let half = 0.5 * self.dt_s;
        for (i, b) in s.bodies.iter_mut().enumerate() {
            b.velocity_mps += half * ws.linear_acc[i];
            b.angular_velocity_radps += half * ws.angular_acc[i];
        }
        s
    }

    fn memory(&self, state: &State) -> IntegratorMemory {
        IntegratorMemory::Explicit {
            dt_s: self.dt_s,
            steps: self.steps,
            velocities: state
                .bodies
                .iter()
                .map(|b| (b.velocity_mps, b.angular_velocity_radps))
                .collect(),
        }
    }

    fn restore(
        &mut self,
        mech: &Mechanism,
        state: &mut State,
        memory: IntegratorMemory,
    ) -> Result<(), String> {
        let IntegratorMemory::Explicit {
            dt_s,
            steps,
            velocities,
        } = memory
        else {
            return Err("it was taken with the implicit scheme (the scenario is explicit)".into());
        };
        if velocities.len() != mech.bodies.len() {
            return Err(format!(
                "its velocities are for {} bodies (the model has {})",
                velocities.len(),
                mech.bodies.len()
            ));
        }
        for (b, (v, w)) in state.bodies.iter_mut().zip(velocities) {
            b.velocity_mps = v;
            b.angular_velocity_radps = w;
        }
        self.dt_s = dt_s;
        self.steps = steps;
        Ok(())
    }

    fn stats(&self) -> IntegratorStats {
        IntegratorStats {
            kind: Scheme::Explicit,
            dt: self.dt_s,
            steps: self.steps,
            ..IntegratorStats::default()
        }
    }
}
