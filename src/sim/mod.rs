//! The one time loop. A [`Stepper`] owns a phase's clock (whole ticks of its base step),
//! its integrator and its workspace, and advances a [`State`] under a [`Phase`]: the
//! mechanism integrated, the inputs it sets before each step (the drives' controllers)
//! and what it does after one (the relaxation's damping). Settle, run, `modal --at` and
//! sweep cases are sequences of phases over this loop; what watches them (the logger,
//! the interrupt flag, the ledger) is an observer handed to [`Stepper::advance`].

mod clock;
mod error;
mod growth;
pub mod progress;

pub use clock::Clock;
pub use error::{DIVERGED_SPEED_MPS, SimError, check_finite};

use crate::engine::force::Power;
use crate::engine::{Integrator, Mechanism, State, Workspace};
use growth::Growth;

/// What a phase of a run sets around each step.
pub trait Phase {
    /// `settle`, `settle dynamics`, `run`, `ride`: for progress and the log.
    fn name(&self) -> &str;

    /// The mechanism integrated.
    fn mechanism(&self) -> &Mechanism;

    /// Sets the step's inputs from `state` (the drives' controllers), for a step of `dt_s`.
    fn inputs(&self, _state: &mut State, _dt_s: f64) {}

    /// What happens to the state after a step of `h_s` (the relaxation's damping).
    fn after_step(&self, _state: &mut State, _h_s: f64) {}
}

/// A phase whose inputs stay what the state holds: parked, free dynamics.
pub struct Free<'a> {
    pub name: &'static str,
    pub mechanism: &'a Mechanism,
}

impl Phase for Free<'_> {
    fn name(&self) -> &str {
        self.name
    }

    fn mechanism(&self) -> &Mechanism {
        self.mechanism
    }
}

/// A step taken, as its observers see it: the mechanism integrated, the state reached,
/// the evaluation the integrator left, the step's mean power and length.
pub struct Stepped<'a> {
    pub phase: &'a str,
    pub mech: &'a Mechanism,
    pub state: &'a State,
    pub ws: &'a Workspace,
    pub power: Power,
    pub h_s: f64,
}

/// What a loop calls after every step; an error stops it (an interrupt, a log that
/// cannot be written).
pub type Observe<'a> = dyn FnMut(&Stepped) -> Result<(), SimError> + 'a;

/// An observer that watches nothing.
pub fn unobserved(_: &Stepped) -> Result<(), SimError> {
    Ok(())
}

/// A phase's time loop: its clock, integrator and workspace.
pub struct Stepper {
    pub integ: Box<dyn Integrator>,
    pub ws: Workspace,
    pub clock: Clock,
    /// The phase's last tick.
    pub end: u64,
    /// Steps taken (a step is one tick or, growing, several).
    pub steps: u64,
    growth: Option<Growth>,
}

impl Stepper {
    /// A phase starting at `t0_s` on `integ`'s step, ending `duration_s` later (at the
    /// tick nearest it; an infinite duration never ends).
    pub fn new(integ: Box<dyn Integrator>, mech: &Mechanism, t0_s: f64, duration_s: f64) -> Self {
        let clock = Clock::starting(t0_s, integ.dt_s());
        Self::resumed(integ, mech, clock, clock.nearest(t0_s + duration_s))
    }

    /// A phase whose clock stands at `clock`, ending at tick `end`.
    pub fn resumed(integ: Box<dyn Integrator>, mech: &Mechanism, clock: Clock, end: u64) -> Self {
        Self {
            integ,
            ws: Workspace::new(mech),
            clock,
            end,
            steps: 0,
            growth: None,
        }
    }

    /// The relaxation's policy: the phase lasts until the first tick at or past
    /// `duration_s`, its step doubling once the iteration is quiet (an implicit scheme;
    /// the last step shortened to land on the end).
    pub fn relaxing(mut self, duration_s: f64) -> Self {
        self.end = self.clock.reaching(self.clock.t0_s + duration_s);
        self.growth = Some(Growth::start(self.integ.as_ref()));
        self
    }

    /// The step now [s].
    pub fn step_s(&self) -> f64 {
        self.clock.tick_s * self.growth.as_ref().map_or(1, |g| g.factor) as f64
    }

    pub fn at_end(&self) -> bool {
        self.clock.ticks >= self.end
    }

    /// Steps `state` under `phase` to tick `to` (at most the phase's end), calling
    /// `observe` after each step.
    pub fn advance(
        &mut self,
        phase: &dyn Phase,
        state: &mut State,
        to: u64,
        observe: &mut Observe<'_>,
    ) -> Result<(), SimError> {
        let mech = phase.mechanism();
        let to = to.min(self.end);
        while self.clock.ticks < to {
            let factor = self.growth.as_ref().map_or(1, |g| g.factor);
            let ticks = factor.min(to - self.clock.ticks);
            let h = ticks as f64 * self.clock.tick_s;
            if h != self.integ.dt_s() {
                self.integ.set_dt_s(h);
            }
            phase.inputs(state, self.integ.dt_s());
            let power = self.integ.step(mech, state, &mut self.ws)?;
            self.clock.ticks += ticks;
            self.steps += 1;
            state.t_s = self.clock.t_s();
            phase.after_step(state, h);
            check_finite(mech, state)?;
            observe(&Stepped {
                phase: phase.name(),
                mech,
                state,
                ws: &self.ws,
                power,
                h_s: h,
            })?;
            progress::report(
                phase.name(),
                self.clock.ticks as f64 * self.clock.tick_s,
                self.end as f64 * self.clock.tick_s,
            );
            if let Some(g) = self.growth.as_mut() {
                g.after_step(self.integ.as_mut(), self.clock.tick_s);
            }
        }
        Ok(())
    }

    /// One step, unobserved (a test's or a benchmark's loop).
    pub fn step(&mut self, phase: &dyn Phase, state: &mut State) -> Result<(), SimError> {
        self.advance(phase, state, self.clock.ticks + 1, &mut unobserved)
    }

    /// [`advance`](Self::advance) to the phase's end.
    pub fn finish(
        &mut self,
        phase: &dyn Phase,
        state: &mut State,
        observe: &mut Observe<'_>,
    ) -> Result<(), SimError> {
        self.advance(phase, state, self.end, observe)
    }
}
