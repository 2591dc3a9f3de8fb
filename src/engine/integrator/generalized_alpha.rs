//! Lie-group generalized-α (Chung & Hulbert 1993; Arnold & Brüls 2007) at a fixed step,
//! solved by modified Newton on the residual `M v̇ − Q(x)`.
//!
//! **Scheme.** Per body the velocity `ν = (v, ω)` (world linear, body angular) and an
//! auxiliary acceleration `a`:
//!
//! ```text
//! p ← p + h·Δ_v,  q ← q ∘ exp(h·Δ_ω),   Δ = ν_n + h(½ − β)·a_n + hβ·a_{n+1}
//! ν_{n+1} = ν_n + h(1 − γ)·a_n + hγ·a_{n+1}
//! (1 − αm)·a_{n+1} + αm·a_n = (1 − αf)·v̇_{n+1} + αf·v̇_n
//! M v̇_{n+1} = Q(x_{n+1})                (f itself: every element, contact and gyroscopic term)
//! ```
//!
//! with `αm = (2ρ∞ − 1)/(ρ∞ + 1)`, `αf = ρ∞/(ρ∞ + 1)`, `γ = ½ + αf − αm`,
//! `β = ¼(γ + ½)²` — second order, unconditionally stable, and with ρ∞ the spectral
//! radius at `h·ω → ∞`. `a₀ = v̇₀ = f(x₀)`.
//!
//! **Numerical damping and frequency error** of an undamped oscillator at h = 5e-4 s,
//! ρ∞ = 0.8 (the amplification matrix's eigenvalues): ξ̄ = 0.000 / 0.001
//! / 0.005 % and frequency error −0.08 / −0.55 / −1.43 % at 30 / 80 / 130 Hz (the
//! period is 0.08 / 0.55 / 1.45 % long), so the chain modes (ζ 0.05–5 %) keep their
//! physical damping; the 4.2 kHz shoe-pitch link mode (h·ω = 13, ρ = 0.914 a step) is
//! damped to 1.2 % within 50 steps. At 1e-3 s the same errors are those of 60 / 160 / 260 Hz.
//! `tests/implicit.rs` measures both against theory.
//!
//! **Newton.** The unknown is `v̇_{n+1}`. The iteration matrix is
//! `S = M + γ'·C + β'·K` with `γ' = hγ(1 − αf)/(1 − αm)`, `β' = h²β(1 − αf)/(1 − αm)` and
//! the symmetrized element blocks `K`, `C` ([`crate::engine::jacobian`]), factored by
//! sparse Cholesky ([`super::sparse`]). It is kept across steps (modified Newton) and
//! refreshed when the iteration contracts slowly or fails; a step that fails with a fresh
//! matrix is taken again as two half steps (down to 1/1024 of the step; the next step starts
//! at the substep that worked and grows back a level a step), and if that fails
//! too the run stops with [`StepError::NotConverged`]: an unconverged step is never
//! accepted. The contact history is frozen over a step and synced after it.
//!
//! **Convergence** is measured on the velocity correction of each iteration, per degree
//! of freedom against `atol + rtol·|ν|`, in the max norm, and the step is accepted when
//! the estimated remaining error `θ/(1 − θ)·‖Δν‖` (θ the contraction rate) or the
//! correction itself is within the tolerance. The first correction has no rate of its own
//! yet: it takes the last step's, at least [`MIN_FIRST_RATE`] (as Hairer &
//! Wanner's RADAU5 does), so a step whose start the matrix already describes takes one
//! iteration instead of two.
//!
//! **Line search.** Each correction `Δ` is searched along: the residual's directional
//! derivative `g(α) = Δᵀ r(v̇ + αΔ)` starts negative (`S` is positive definite) and the
//! full step is taken when `g(1) ≤ 0`; otherwise regula falsi finds where `g` has fallen
//! to half its start ([`GeneralizedAlpha::line_search`]), with `f` itself — geometry and
//! contacts — evaluated at every trial, and the last trial is the next iterate's residual,
//! so a step the full correction suits costs nothing extra. With the ground's friction cap
//! lagged to the step's start (`contact::stick`) the ground points' forces are monotone
//! along any direction, and the search is what keeps their kinks (a point reaching its
//! cap, touching down, lifting off) from cycling the iteration. The shoe–wheel friction
//! is not convex: before the search, the slip limit (`contact::slip_limit`, off by
//! default) shortens a correction that would carry a point's slip across its stiction
//! circle or turn it by more than 60°, and the search works within that. On `ride_iso_e` (40 s of
//! ride at 2.5e-4 s, alone, one after the other) against the rule it replaced — "take
//! back half of a correction that grew": 2.71 iterations, 3.74 evaluations of `f`, 0.34
//! refreshes and 0.0009 halvings a step instead of 3.22, 3.22, 0.55 and 0.0048; 51.9–53.0 s
//! instead of 54.9–62.2 s; the energy ledger −0.05 to −0.07 % of the drive work instead of
//! +0.44–0.49 %.
//!
//! **Where it stands** (measured on this 2-core machine, half tank): settling to static
//! equilibrium it takes 1–3 iterations a step and, with the settle's step growth
//! (`scenario::settle`), reaches the explicit scheme's state in 0.5 s instead of 8.5 s;
//! a step of the parked, settled tank costs 52 µs (one iteration and the midpoint's
//! evaluation), the Jacobian blocks 0.19 ms (all analytic), summing and factoring
//! 10.5 µs and a solve 1 µs (`benches/engine.rs`). On `ride_iso_e` at the default step
//! ([`default_dt_s`], 5e-4 s) it takes 4.0 iterations, 5.96 evaluations of `f` and
//! 0.91 refreshes a step, 62–67 s for the 44 s simulated (2.5e-4 s: 2.71, 3.74 and 0.34,
//! 69–75 s, alone, one after the other; with `FULL_STEP_RISE` 5.13–5.19 evaluations
//! and 4 % less time), with the ride's RMS +1.2–1.4 % over the explicit scheme's and the
//! energy ledger ([`GeneralizedAlpha::midpoint_power`]) within 0.35 % of the drive work
//! (the README's "The ride's step"). Once running, a step allocates nothing
//! outside rapier's pair finding (`tests/allocation.rs`).
//!
//! **Why more than 2 iterations** (measured before the line search, at 3.2 a step). Half the ride's steps take 1 or 2 (1 where the last
//! step's contraction rate says the first correction is enough); most others find the
//! matrix stale at the second iterate (contraction above `refresh_rate`) and factor it
//! there. At two instants of `smoke_short`'s ride,
//! Newton on the same step from the same start measured (tolerance units, the largest
//! correction):
//! - the difference Jacobian of the whole residual at every iterate: 229 → 0.28 → 7e-5
//!   (quadratic: the analytic blocks miss nothing that matters);
//! - the analytic blocks at the step's start, unsymmetric: 230 → 0.76 → 0.015; symmetrized
//!   (what is factored): 231 → 2.4 → 0.16, about an iteration more;
//! - the matrix the run was using, factored some steps before: 338 → 167 → 78 → 38.
//!
//! What aged it is the ground: the largest differences sit on the pitch and yaw of
//! lower-run shoes, about 10 % of their diagonal per ground point. A point sliding at its
//! cap `μd·N` (about 50 of the 200 in touch) has almost no tangential damping left in the
//! Jacobian, one within the cap has the stick damper's 2e4 N·s/m (0.022 kg·m² on a shoe's
//! pitch of 0.22), and points change between the two from step to step. Not kept: the
//! uncapped damper for every point (7.9 iterations a step), 10 % of it for capped ones
//! (3.29 against 3.34), cost-based refreshes and rates carried across a refresh (within
//! 3 %), refresh rates 0.1, 0.15 and 0.3–0.6 (0.2 became the default once a refresh cost
//! 110 µs instead of 160: on three 8 s rides 4.5 % faster than 0.3, 2.84–2.93 iterations
//! a step instead of 3.02–3.07); earlier, the unsymmetric matrix by sparse LU (5.55 against
//! 5.95 iterations, slower), extrapolated predictors, ρ∞ 0.5–1.0, a stick damper `∝ N`
//! (fewer iterations, but the lower run's modal damping changes).

use super::sparse::{FactorError, SparseCholesky};
use super::{Integrator, IntegratorMemory, IntegratorStats, StepError};
use crate::engine::contact::slip_limit;
use crate::engine::force::Power;
use crate::engine::jacobian::SplitBlocks;
use crate::engine::{Mechanism, State, Vec3, Workspace, dynamics, rotation};
use serde::{Deserialize, Serialize};

mod ledger_check;
mod memory;

pub use ledger_check::LedgerCheck;
pub use memory::AlphaMemory;

/// A failed step is retaken in halves down to `dt / 2^MAX_HALVINGS` (1/1024: the wrap's
/// first milliseconds, when the shoes snap onto the wheels and the ground, need
/// ~1e-5 s).
const MAX_HALVINGS: u32 = 10;

/// Evaluations of `f` a line search may add to the full step's.
const MAX_LINE_SEARCH: u32 = 4;

/// The full Newton step is taken while the residual's directional derivative there has
/// risen to at most this fraction of its start's magnitude, `g(1) ≤ c·|g(0)|` (a curvature
/// condition, looser than the search's own stop at ½ inside the bracket). On `ride_iso_e`
/// (10 s, 5e-4 s) c = 0 searched 34 000 times, 5.40 evaluations of `f` a step;
/// c = 0.1: 19 900 searches, 4.71 evaluations, 3.659 → 3.670 iterations and 0.814 →
/// 0.819 refreshes a step; c = 0.5: 4.41 evaluations but 3.82 iterations, 0.94 refreshes
/// and 483 halvings instead of 298.
const FULL_STEP_RISE: f64 = 0.1;

/// The least contraction rate the first correction's convergence test assumes.
const MIN_FIRST_RATE: f64 = 0.05;

/// The largest step whose rides meet the acceptance against the explicit scheme (the
/// README's "The ride's step"): `ride_iso_e` from four starts at 5e-4 s, RMS and
/// Wk-weighted RMS +1.40 / +1.37 % (bound 2 %), the energy ledger −0.30 to −0.35 % of the
/// drive work (bound 0.5 %); at 1e-3 s +2.67 / +3.23 % and −0.87 to −0.94 %.
pub fn default_dt_s() -> f64 {
    5e-4
}

pub fn default_rho_inf() -> f64 {
    0.8
}

/// Tolerances and limits of the Newton iteration.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct NewtonOptions {
    /// Absolute tolerance of linear velocities [m/s].
    pub velocity_tol_mps: f64,
    /// Absolute tolerance of angular velocities [rad/s].
    pub angular_velocity_tol_radps: f64,
    /// Relative tolerance of both.
    pub rel_tol: f64,
    /// Iterations before a step counts as failed.
    pub max_iterations: usize,
    /// A contraction rate above this refreshes the iteration matrix (at the iterate
    /// within a step, at the next step's start after an accepted one).
    pub refresh_rate: f64,
    /// Shorten corrections that would carry a shoe–wheel point's slip across its
    /// stiction circle or turn it by more than 60° (`contact::slip_limit`). Off by
    /// default: on `ride_iso_e` (5e-4 s) it saves 1.4 % of the evaluations of `f`, 18 %
    /// of the halvings and 4.7 % of the time, but the Newton path it takes, within the
    /// same tolerances, moves the Wk-weighted RMS by +1.0 % (four starts, 40 s: 1.3142
    /// against 1.3008 m/s²; +1.36 % from the same start).
    pub slip_limit: bool,
}

impl Default for NewtonOptions {
    /// 1e-4 m/s, 1e-3 rad/s and 1e-4 relative: 100× the first tolerances, which the ride's
    /// statistics do not need. On `ride_iso_e` at 2.5e-4 s (the README's "Newton
    /// tolerance") Newton takes 3.4 iterations a step instead of 5.0 and the ride 82 s
    /// instead of 117 s; the hull's vertical acceleration over the ride's first 0.5 s,
    /// before the two runs' contact events part, stays within 6e-5 m/s² of the tight
    /// tolerances' (RMS there 0.05 m/s²), and the ledger, RMS and mean speed move within the
    /// ride's own scatter between starts.
    fn default() -> Self {
        Self {
            velocity_tol_mps: 1e-4,
            angular_velocity_tol_radps: 1e-3,
            rel_tol: 1e-4,
            max_iterations: 10,
            refresh_rate: 0.2,
            slip_limit: false,
        }
    }
}

impl NewtonOptions {
    /// The first defaults' tolerances (1e-6 m/s, 1e-5 rad/s, 1e-6 relative), which a
    /// relaxation to static equilibrium keeps: at the rides' 100× looser ones the settled
    /// full tank is no longer its own mirror within 1e-9 m (8.9e-8 m measured), so its
    /// modal analysis could not split in halves (`modal::mirror`).
    pub fn at_most_relaxation_tolerances(self) -> Self {
        Self {
            velocity_tol_mps: self.velocity_tol_mps.min(1e-6),
            angular_velocity_tol_radps: self.angular_velocity_tol_radps.min(1e-5),
            rel_tol: self.rel_tol.min(1e-6),
            ..self
        }
    }
}

/// The scheme's coefficients for a spectral radius ρ∞.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AlphaCoefficients {
    pub alpha_m: f64,
    pub alpha_f: f64,
    pub gamma: f64,
    pub beta: f64,
}

impl AlphaCoefficients {
    pub fn new(rho_inf: f64) -> Self {
        let alpha_m = (2.0 * rho_inf - 1.0) / (rho_inf + 1.0);
        let alpha_f = rho_inf / (rho_inf + 1.0);
        let gamma = 0.5 + alpha_f - alpha_m;
        Self {
            alpha_m,
            alpha_f,
            gamma,
            beta: 0.25 * (gamma + 0.5).powi(2),
        }
    }

    /// `∂a_{n+1}/∂v̇_{n+1}`.
    fn c_a(&self) -> f64 {
        (1.0 - self.alpha_f) / (1.0 - self.alpha_m)
    }
}

/// Per-body 6-vectors (linear world, angular body), flat.
type Flat = Vec<f64>;

/// The Newton iteration's vectors, kept across steps so a step allocates nothing.
#[derive(Debug, Default)]
struct NewtonScratch {
    /// The iterate `v̇_{n+1}` and its `a_{n+1}`.
    acc_new: Flat,
    aux_new: Flat,
    /// `f` at the iterate.
    trial_acc: Flat,
    /// `M (v̇ − f(x))` at the iterate, the Newton correction, and the iterate the line
    /// search starts from.
    residual: Flat,
    correction: Flat,
    line_start: Flat,
    /// The correction's change of the velocities, for the slip limit.
    velocity_change: Flat,
}

/// What a step retaken in halves goes back to on failure: `v̇_n`, `a_n`, the stick
/// springs' energy and the state.
#[derive(Debug)]
struct Checkpoint {
    acc: Flat,
    aux: Flat,
    stick_j: f64,
    state: State,
}

impl Default for Checkpoint {
    fn default() -> Self {
        Self {
            acc: Flat::new(),
            aux: Flat::new(),
            stick_j: 0.0,
            state: State::new(0.0, Vec::new()),
        }
    }
}

/// Why one attempt at a step failed.
enum Attempt {
    Diverged { error: f64 },
    Factor,
}

#[derive(Debug)]
pub struct GeneralizedAlpha {
    pub dt_s: f64,
    pub rho_inf: f64,
    pub coefficients: AlphaCoefficients,
    pub newton: NewtonOptions,
    /// `v̇_n` and `a_n`; empty before the first step.
    acc: Flat,
    aux: Flat,
    /// The stick springs' energy at the start of the (sub)step [J].
    stick_start_j: f64,
    /// The step's midpoint state and its evaluation, for the step's work
    /// ([`Self::midpoint_power`]).
    mid: State,
    mid_ws: Option<Workspace>,
    /// The step the factored matrix is for; `None`: no valid factorization.
    factored_for: Option<f64>,
    refresh_next: bool,
    /// The matrix of the current attempt was factored for it.
    fresh_matrix: bool,
    chol: SparseCholesky,
    /// The iteration matrix's blocks of the last refresh, per half of a step: each
    /// half's force elements' first (from the step's start), then its contacts'.
    blocks: Option<SplitBlocks>,
    trial: State,
    newton_scratch: NewtonScratch,
    /// One per halving level in use (the retaken step recurses).
    checkpoints: Vec<Checkpoint>,
    stats: IntegratorStats,
    iterations: u64,
    /// Evaluations of `f` inside Newton (the iterates and the line searches' trials).
    evaluations: u64,
    /// The contraction rate of the last step that measured one.
    last_rate: Option<f64>,
    /// Halvings the current step starts at, and the deepest one the last step needed.
    level: u32,
    deepest: u32,
    /// The ledger diagnostic, when it runs.
    ledger_check: Option<LedgerCheck>,
}

impl GeneralizedAlpha {
    pub fn new(dt_s: f64, rho_inf: f64, newton: NewtonOptions) -> Self {
        Self {
            dt_s,
            rho_inf,
            coefficients: AlphaCoefficients::new(rho_inf),
            newton,
            acc: Vec::new(),
            aux: Vec::new(),
            stick_start_j: 0.0,
            mid: State::new(0.0, Vec::new()),
            mid_ws: None,
            factored_for: None,
            refresh_next: false,
            fresh_matrix: false,
            chol: SparseCholesky::default(),
            blocks: None,
            trial: State::new(0.0, Vec::new()),
            newton_scratch: NewtonScratch::default(),
            checkpoints: Vec::new(),
            stats: IntegratorStats {
                kind: super::Scheme::GeneralizedAlpha,
                dt: dt_s,
                ..IntegratorStats::default()
            },
            iterations: 0,
            evaluations: 0,
            last_rate: None,
            level: 0,
            deepest: 0,
            ledger_check: None,
        }
    }

    /// `v̇ = f(x)` at `state` into `acc`, and the power there.
    fn accelerations(mech: &Mechanism, state: &State, ws: &mut Workspace, acc: &mut Flat) -> Power {
        dynamics::evaluate(mech, state, ws);
        acc.clear();
        for i in 0..state.bodies.len() {
            acc.extend_from_slice(ws.linear_acc[i].as_slice());
            acc.extend_from_slice(ws.angular_acc[i].as_slice());
        }
        ws.power
    }

    /// Factors `S` for the step `h` at `state`; `contacts_only` keeps the force elements'
    /// blocks of the last refresh, which at an iterate are the step's start's: within a
    /// step the links turn by milliradians, and a contact closing or opening is what
    /// slowed the iteration (`smoke_short`'s implicit ride 11.5 → 10.1 s, the same 7.0
    /// iterations a step). Kept across steps too they cost iterations: 7.2 and 7.9 a
    /// step when up to 5 and 10 ms old.
    fn refresh(
        &mut self,
        mech: &Mechanism,
        state: &State,
        h: f64,
        contacts_only: bool,
    ) -> Result<(), FactorError> {
        let c = self.coefficients;
        let blocks = self.blocks.get_or_insert_with(|| SplitBlocks::new(mech));
        blocks.assemble(mech, state, contacts_only);
        self.factored_for = None;
        self.chol.factor_halves(
            &mech.bodies,
            &mech.partition,
            blocks.halves(),
            h * c.gamma * c.c_a(),
            h * h * c.beta * c.c_a(),
        )?;
        self.stats.jacobian_refreshes += 1;
        self.stats.symbolic_analyses = self.chol.symbolic_analyses;
        self.factored_for = Some(h);
        Ok(())
    }

    /// The elements' power at the step's midpoint — poses, velocities and time halfway
    /// between `start` and the accepted `self.trial`, under the step's contact history
    /// and input — whose product with the step is the step's work. For the trapezoidal
    /// rule (ρ∞ = 1) on linear elements that is the discrete balance exactly: a damper's
    /// force at the mean velocity times the step's displacement, `h c v̄²`, and a spring's
    /// work, `k x̄ Δx`, its energy change. The trapezoid of the end powers,
    /// `h c (v_n² + v_{n+1}²)/2`, books `h c (Δv)²/4` more per step: on `smoke_short`'s
    /// ride, where the stiff contact and friction dampers ring between steps, +0.58 % of the
    /// drive work over 4 s against +0.14 % (`ride_iso_e`: +0.74 %, the README's table). At
    /// ρ∞ < 1 the midpoint is not the scheme's balance: on a 4.2 kHz oscillator with ζ 0.9
    /// the ledger ends at +84 % of the start's energy at ρ∞ = 0.8 (+68 % with the damper's
    /// force filtered as the scheme filters its accelerations), 4e-15 at ρ∞ = 1
    /// (`tests/implicit.rs`); on the rides ρ∞ changes it little (`ride_iso_e` +0.71 %).
    fn midpoint_power(&mut self, mech: &Mechanism, start: &State) -> Power {
        self.mid.clone_from(start);
        self.mid.t_s = 0.5 * (start.t_s + self.trial.t_s);
        for (m, e) in self.mid.bodies.iter_mut().zip(&self.trial.bodies) {
            m.position_m = 0.5 * (m.position_m + e.position_m);
            m.orientation = m.orientation.nlerp(&e.orientation, 0.5);
            m.velocity_mps = 0.5 * (m.velocity_mps + e.velocity_mps);
            m.angular_velocity_radps = 0.5 * (m.angular_velocity_radps + e.angular_velocity_radps);
        }
        let ws = self.mid_ws.get_or_insert_with(|| Workspace::new(mech));
        dynamics::evaluate(mech, &self.mid, ws);
        ws.power
    }

    /// The trial state at `start + h` for the accelerations `acc_new`; `aux_new` gets
    /// `a_{n+1}`.
    fn configure(&mut self, start: &State, h: f64, acc_new: &[f64], aux_new: &mut Flat) {
        let c = self.coefficients;
        let (ca, cb) = (c.c_a(), (c.alpha_f, c.alpha_m));
        aux_new.clear();
        aux_new.extend(
            acc_new
                .iter()
                .zip(&self.acc)
                .zip(&self.aux)
                .map(|((w, v), a)| ca * w + (cb.0 * v - cb.1 * a) / (1.0 - c.alpha_m)),
        );
        // The contact history and control are the start's (copied once an attempt, in
        // `iterate`): only the bodies move.
        self.trial.t_s = start.t_s + h;
        for (i, (b, s)) in self.trial.bodies.iter_mut().zip(&start.bodies).enumerate() {
            let at =
                |v: &[f64], k: usize| Vec3::new(v[6 * i + k], v[6 * i + k + 1], v[6 * i + k + 2]);
            let (a_n, a_new) = (
                (at(&self.aux, 0), at(&self.aux, 3)),
                (at(aux_new, 0), at(aux_new, 3)),
            );
            let dv = s.velocity_mps + h * ((0.5 - c.beta) * a_n.0 + c.beta * a_new.0);
            let dw = s.angular_velocity_radps + h * ((0.5 - c.beta) * a_n.1 + c.beta * a_new.1);
            b.position_m = s.position_m + h * dv;
            b.orientation = s.orientation * rotation::exp(&(h * dw));
            b.orientation.renormalize();
            b.velocity_mps = s.velocity_mps + h * ((1.0 - c.gamma) * a_n.0 + c.gamma * a_new.0);
            b.angular_velocity_radps =
                s.angular_velocity_radps + h * ((1.0 - c.gamma) * a_n.1 + c.gamma * a_new.1);
        }
    }

    /// One attempt at the step `h` from `start`; on success `self.trial` is the new state,
    /// and `acc`/`aux` are replaced by the step's.
    fn attempt(
        &mut self,
        mech: &Mechanism,
        start: &State,
        h: f64,
        ws: &mut Workspace,
    ) -> Result<(), Attempt> {
        let mut scratch = std::mem::take(&mut self.newton_scratch);
        let result = self.iterate(mech, start, h, ws, &mut scratch);
        self.newton_scratch = scratch;
        result
    }

    /// `f` at the iterate `acc_new`: configures `self.trial` there, and leaves the residual
    /// `r = M (v̇ − f(x))` in `residual`.
    #[allow(clippy::too_many_arguments)]
    fn residual_at(
        &mut self,
        mech: &Mechanism,
        start: &State,
        h: f64,
        ws: &mut Workspace,
        acc_new: &[f64],
        aux_new: &mut Flat,
        trial_acc: &mut Flat,
        residual: &mut Flat,
    ) {
        self.configure(start, h, acc_new, aux_new);
        Self::accelerations(mech, &self.trial, ws, trial_acc);
        residual.clear();
        for (i, body) in mech.bodies.iter().enumerate() {
            for (k, m) in body.mass_diagonal().into_iter().enumerate() {
                let j = 6 * i + k;
                residual.push(m * (acc_new[j] - trial_acc[j]));
            }
        }
        self.evaluations += 1;
    }

    /// [`Self::attempt`]'s Newton iteration, in `scratch`'s vectors.
    fn iterate(
        &mut self,
        mech: &Mechanism,
        start: &State,
        h: f64,
        ws: &mut Workspace,
        scratch: &mut NewtonScratch,
    ) -> Result<(), Attempt> {
        self.fresh_matrix = false;
        if self.factored_for != Some(h) || self.refresh_next {
            self.refresh_next = false;
            self.fresh_matrix = true;
            self.refresh(mech, start, h, false)
                .map_err(|_: FactorError| Attempt::Factor)?;
        }
        let NewtonScratch {
            acc_new,
            aux_new,
            trial_acc,
            residual,
            correction,
            line_start,
            velocity_change,
        } = scratch;
        acc_new.clone_from(&self.acc);
        self.trial.clone_from(start);
        let gamma_h = h * self.coefficients.gamma * self.coefficients.c_a();
        let opts = self.newton;
        let mut previous: Option<f64> = None;
        let mut refreshed_at_iterate = 0;
        // The matrix was factored inside this attempt (at its start or at an iterate).
        let mut factored_here = self.fresh_matrix;
        self.residual_at(mech, start, h, ws, acc_new, aux_new, trial_acc, residual);
        for iteration in 1..=opts.max_iterations {
            // The Newton correction solves S Δ = −r.
            correction.clear();
            correction.extend(residual.iter().map(|r| -r));
            self.chol.solve_in_place(correction);
            let mut error = 0.0_f64;
            for (i, b) in self.trial.bodies.iter().enumerate() {
                for k in 0..6 {
                    let j = 6 * i + k;
                    let (atol, v) = if k < 3 {
                        (opts.velocity_tol_mps, b.velocity_mps[k])
                    } else {
                        (
                            opts.angular_velocity_tol_radps,
                            b.angular_velocity_radps[k - 3],
                        )
                    };
                    let dv = gamma_h * correction[j];
                    error = error.max(dv.abs() / (atol + opts.rel_tol * v.abs()));
                }
            }
            self.iterations += 1;
            let rate = previous.map(|p| error / p);
            let converged = match rate {
                _ if error <= 0.1 => true,
                Some(theta) if theta < 1.0 => theta / (1.0 - theta) * error <= 1.0,
                // The first correction: the last step's contraction estimates the rest.
                None if iteration == 1 => self.last_rate.is_some_and(|theta| {
                    let theta = theta.max(MIN_FIRST_RATE);
                    theta / (1.0 - theta) * error <= 1.0
                }),
                _ => false,
            };
            if converged {
                if let Some(theta) = rate {
                    self.last_rate = Some(theta);
                }
                if rate.is_some_and(|t| t > opts.refresh_rate)
                    || iteration > opts.max_iterations / 2
                {
                    self.refresh_next = true;
                }
                // The accepted state takes the last correction (velocities and poses).
                for (a, d) in acc_new.iter_mut().zip(correction.iter()) {
                    *a += d;
                }
                self.configure(start, h, acc_new, aux_new);
                for (i, _) in mech.bodies.iter().enumerate() {
                    ws.linear_acc[i] =
                        Vec3::new(acc_new[6 * i], acc_new[6 * i + 1], acc_new[6 * i + 2]);
                    ws.angular_acc[i] =
                        Vec3::new(acc_new[6 * i + 3], acc_new[6 * i + 4], acc_new[6 * i + 5]);
                }
                std::mem::swap(&mut self.acc, acc_new);
                std::mem::swap(&mut self.aux, aux_new);
                return Ok(());
            }
            // Growing corrections on a matrix of this attempt's own: give up early (a stale
            // matrix is refreshed below first).
            if rate.is_some_and(|t| t >= 1.0) && error > 1.0 && factored_here {
                return Err(Attempt::Diverged { error });
            }
            // The slip limit, on the velocities the correction would change (the
            // iterate's evaluation, in `ws`, recorded its points).
            let reach = if opts.slip_limit {
                velocity_change.clear();
                velocity_change.extend(correction.iter().map(|d| gamma_h * d));
                slip_limit::correction_limit(ws.slip_samples(), &self.trial, velocity_change)
            } else {
                1.0
            };
            if reach < 1.0 {
                self.stats.slip_limited += 1;
            }
            line_start.clone_from(acc_new);
            self.line_search(
                mech, start, h, ws, line_start, correction, reach, acc_new, aux_new, trial_acc,
                residual,
            );
            // Slow contraction: the matrix of the step's start no longer describes the
            // iterate (a contact closing, a large rotation): factor it at the iterate,
            // where the line search left `self.trial`.
            if rate.is_some_and(|t| t > opts.refresh_rate) && refreshed_at_iterate < 2 {
                refreshed_at_iterate += 1;
                let trial = std::mem::replace(&mut self.trial, State::new(0.0, Vec::new()));
                let r = self.refresh(mech, &trial, h, true);
                self.trial = trial;
                r.map_err(|_: FactorError| Attempt::Factor)?;
                factored_here = true;
                previous = None;
                continue;
            }
            previous = Some(error);
        }
        Err(Attempt::Diverged {
            error: previous.unwrap_or(f64::INFINITY),
        })
    }

    /// The exact line search along the correction `dir` from `from`: the root in
    /// (0, `reach`] of the residual's directional derivative `g(α) = dirᵀ r(from + α·dir)`,
    /// which starts negative (`g(0) = −rᵀS⁻¹r`, `S` positive definite). The longest step,
    /// `reach` (1, or less where the slip limit cut it), is taken when
    /// `g(reach) ≤ c·|g(0)|` ([`FULL_STEP_RISE`]); otherwise regula falsi (Illinois) on
    /// the bracket until `|g| ≤ ½|g(0)|`, at most [`MAX_LINE_SEARCH`] more evaluations.
    /// `r` is `f` itself at every trial (geometry and contacts re-evaluated): what
    /// replaced the rule "halve the last correction when it grew". Leaves `acc_new`,
    /// `self.trial` and `residual` at the point taken.
    #[allow(clippy::too_many_arguments)]
    fn line_search(
        &mut self,
        mech: &Mechanism,
        start: &State,
        h: f64,
        ws: &mut Workspace,
        from: &[f64],
        dir: &[f64],
        reach: f64,
        acc_new: &mut Flat,
        aux_new: &mut Flat,
        trial_acc: &mut Flat,
        residual: &mut Flat,
    ) {
        let dot = |r: &[f64]| dir.iter().zip(r).map(|(d, r)| d * r).sum::<f64>();
        let g0 = dot(residual);
        let at = |acc_new: &mut Flat, alpha: f64| {
            acc_new.clear();
            acc_new.extend(from.iter().zip(dir).map(|(a, d)| a + alpha * d));
        };
        at(acc_new, reach);
        self.residual_at(mech, start, h, ws, acc_new, aux_new, trial_acc, residual);
        let g1 = dot(residual);
        if g0.is_nan() || g0 >= 0.0 || g1 <= FULL_STEP_RISE * g0.abs() {
            return;
        }
        self.stats.line_searches += 1;
        // Bracket [lo, hi] with g(lo) < 0 < g(hi).
        let (mut lo, mut g_lo, mut hi, mut g_hi) = (0.0, g0, reach, g1);
        let mut side = 0;
        for _ in 0..MAX_LINE_SEARCH {
            // The secant's root, kept off the bracket's ends; the midpoint where `f`
            // overflowed at `hi`.
            let alpha = if g_hi.is_finite() {
                (lo - g_lo * (hi - lo) / (g_hi - g_lo))
                    .clamp(lo + 0.01 * (hi - lo), hi - 0.01 * (hi - lo))
            } else {
                0.5 * (lo + hi)
            };
            at(acc_new, alpha);
            self.residual_at(mech, start, h, ws, acc_new, aux_new, trial_acc, residual);
            let g = dot(residual);
            if g.abs() <= 0.5 * g0.abs() {
                return;
            }
            if g < 0.0 {
                (lo, g_lo) = (alpha, g);
                if side == -1 {
                    g_hi *= 0.5;
                }
                side = -1;
            } else {
                (hi, g_hi) = (alpha, g);
                if side == 1 {
                    g_lo *= 0.5;
                }
                side = 1;
            }
        }
    }

    /// `g(α) = Δᵀ r(v̇ + αΔ)` at each of `alphas` along the first Newton correction `Δ`
    /// of a step from `state` (the matrix factored there, the predictor `v̇ = v̇_n`): the
    /// function [`Self::line_search`] seeks the root of, for checking that it rises
    /// along the direction. `state` must have been stepped to once (its `v̇_n` known).
    pub fn directional_derivatives(
        &mut self,
        mech: &Mechanism,
        state: &State,
        ws: &mut Workspace,
        alphas: &[f64],
    ) -> Result<Vec<f64>, FactorError> {
        let h = self.dt_s;
        self.refresh(mech, state, h, false)?;
        let mut s = std::mem::take(&mut self.newton_scratch);
        s.acc_new.clone_from(&self.acc);
        self.trial.clone_from(state);
        let (acc, aux, trial_acc, res) = (
            &mut s.acc_new,
            &mut s.aux_new,
            &mut s.trial_acc,
            &mut s.residual,
        );
        self.residual_at(mech, state, h, ws, acc, aux, trial_acc, res);
        s.correction.clear();
        s.correction.extend(res.iter().map(|r| -r));
        self.chol.solve_in_place(&mut s.correction);
        s.line_start.clone_from(acc);
        let mut out = Vec::with_capacity(alphas.len());
        for &alpha in alphas {
            acc.clear();
            acc.extend(
                s.line_start
                    .iter()
                    .zip(&s.correction)
                    .map(|(a, d)| a + alpha * d),
            );
            self.residual_at(mech, state, h, ws, acc, aux, trial_acc, res);
            out.push(
                s.correction
                    .iter()
                    .zip(res.iter())
                    .map(|(d, r)| d * r)
                    .sum(),
            );
        }
        self.newton_scratch = s;
        Ok(out)
    }

    /// The step `h` (at halving level `depth`) from `state`, halved on failure down to
    /// `dt_s / 2^MAX_HALVINGS`. Returns the step's work in `Power`'s fields (W·s, not W).
    fn step_h(
        &mut self,
        mech: &Mechanism,
        state: &mut State,
        ws: &mut Workspace,
        h: f64,
        depth: u32,
    ) -> Result<Power, StepError> {
        let depth_index = depth as usize;
        if self.checkpoints.len() <= depth_index {
            self.checkpoints
                .resize_with(depth_index + 1, Checkpoint::default);
        }
        let mut saved = std::mem::take(&mut self.checkpoints[depth_index]);
        saved.acc.clone_from(&self.acc);
        saved.aux.clone_from(&self.aux);
        saved.stick_j = self.stick_start_j;
        let result = self.step_from(mech, state, ws, h, depth, &mut saved);
        self.checkpoints[depth_index] = saved;
        result
    }

    /// [`Self::step_h`] with its checkpoint `saved` (`v̇_n` and `a_n` in it).
    fn step_from(
        &mut self,
        mech: &Mechanism,
        state: &mut State,
        ws: &mut Workspace,
        h: f64,
        depth: u32,
        saved: &mut Checkpoint,
    ) -> Result<Power, StepError> {
        let mut last_error = f64::INFINITY;
        // A stale matrix first, then a fresh one.
        for fresh in [false, true] {
            if fresh {
                if self.fresh_matrix {
                    break;
                }
                self.factored_for = None;
            }
            match self.attempt(mech, state, h, ws) {
                Ok(()) => {
                    let mid = self.midpoint_power(mech, state);
                    self.check_ledger(mech, state, &saved.aux, h, mid);
                    std::mem::swap(state, &mut self.trial);
                    self.deepest = self.deepest.max(depth);
                    let stick_end_j = dynamics::sync_history(mech, state, ws, h);
                    let released_j = self.stick_start_j - stick_end_j;
                    self.stick_start_j = stick_end_j;
                    return Ok(Power {
                        dissipated_w: mid.dissipated_w * h,
                        external_w: mid.external_w * h,
                        released_j,
                    });
                }
                Err(Attempt::Diverged { error }) => last_error = error,
                Err(Attempt::Factor) => last_error = f64::INFINITY,
            }
            self.acc.clone_from(&saved.acc);
            self.aux.clone_from(&saved.aux);
        }
        if depth >= MAX_HALVINGS {
            return Err(StepError::NotConverged {
                t_s: state.t_s,
                dt_s: h,
                error: last_error,
            });
        }
        self.stats.rejected_steps += 1;
        saved.state.clone_from(state);
        let mut total = Power::default();
        for _ in 0..2 {
            match self.step_h(mech, state, ws, 0.5 * h, depth + 1) {
                Ok(p) => total += p,
                Err(e) => {
                    state.clone_from(&saved.state);
                    self.acc.clone_from(&saved.acc);
                    self.aux.clone_from(&saved.aux);
                    self.stick_start_j = saved.stick_j;
                    return Err(e);
                }
            }
        }
        Ok(total)
    }
}

impl Integrator for GeneralizedAlpha {
    fn dt_s(&self) -> f64 {
        self.dt_s
    }

    fn step(
        &mut self,
        mech: &Mechanism,
        state: &mut State,
        ws: &mut Workspace,
    ) -> Result<Power, StepError> {
        dynamics::ensure_history(mech, state, ws);
        ws.record_slips = self.newton.slip_limit;
        if self.acc.len() != 6 * state.bodies.len() {
            // The first step: `a₀ = v̇₀ = f(x₀)`; later steps start from the last one's
            // synced end, whose stick energy `sync_history` returned.
            let mut acc = Flat::new();
            Self::accelerations(mech, state, ws, &mut acc);
            self.stick_start_j = ws.contact_totals.stick_energy_j;
            self.aux.clone_from(&acc);
            self.acc = acc;
        }
        let h = self.dt_s;
        // A step that needed halving starts the next one at the substep that worked and
        // grows back one level per step (no failed attempts at the full step while a
        // contact transient lasts).
        let level = self.level;
        let substeps = 1u32 << level;
        let sub = h / f64::from(substeps);
        self.deepest = level;
        let mut p = Power::default();
        for _ in 0..substeps {
            // Energy: each substep's work (power × time) comes back; the trait reports power.
            p += self.step_h(mech, state, ws, sub, level)?;
        }
        self.level = if self.deepest > level {
            self.deepest
        } else {
            level.saturating_sub(1)
        };
        self.stats.steps += 1;
        self.stats.newton_iterations_mean = self.iterations as f64 / self.stats.steps as f64;
        self.stats.evaluations_mean = self.evaluations as f64 / self.stats.steps as f64;
        Ok(Power {
            dissipated_w: p.dissipated_w / h,
            external_w: p.external_w / h,
            released_j: p.released_j,
        })
    }

    fn stats(&self) -> IntegratorStats {
        IntegratorStats {
            ledger_check: self.ledger_check,
            ..self.stats.clone()
        }
    }

    fn set_dt_s(&mut self, dt_s: f64) -> bool {
        self.dt_s = dt_s;
        true
    }

    fn memory(&self, _state: &State) -> IntegratorMemory {
        IntegratorMemory::GeneralizedAlpha(Box::new(GeneralizedAlpha::memory(self)))
    }

    fn restore(
        &mut self,
        mech: &Mechanism,
        _state: &mut State,
        memory: IntegratorMemory,
    ) -> Result<(), String> {
        match memory {
            IntegratorMemory::GeneralizedAlpha(m) => GeneralizedAlpha::restore(self, mech, *m),
            IntegratorMemory::Explicit { .. } => {
                Err("it was taken with the explicit scheme (the scenario is implicit)".into())
            }
        }
    }
}
