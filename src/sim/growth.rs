//! The relaxation's step policy: an implicit relaxation doubles its step, up to
//! [`MAX_GROWTH`] times its base step, after each window of [`WINDOW_STEPS`] steps that
//! needed no halving and at most [`QUIET_ITERATIONS`] Newton iterations a step. The
//! relaxation's end state is what matters, not its path, and once the wrap's contact
//! transient has passed, large steps relax the slow hull and span modes in fewer of them.
//! On the 15 kN tank 16× / 25 / 3 take 1407 steps where 8× / 100 / 2 took 2850, to the
//! same state after Newton (span tensions within 2e-6; at 60 kN and on the modified tank
//! within 1e-6).

use crate::engine::integrator::{Integrator, IntegratorStats};

const MAX_GROWTH: u64 = 16;
const WINDOW_STEPS: u64 = 25;
const QUIET_ITERATIONS: f64 = 3.0;

/// The step as a number of base steps, and the window it is judged over.
#[derive(Debug)]
pub struct Growth {
    /// Ticks per step now.
    pub factor: u64,
    window: Window,
}

/// The integrator's counters at the start of a window of steps.
#[derive(Debug)]
struct Window {
    steps: u64,
    rejected: u64,
    iterations: f64,
}

impl Growth {
    pub fn start(integ: &dyn Integrator) -> Self {
        Self {
            factor: 1,
            window: Window::start(&integ.stats()),
        }
    }

    /// After a step: doubles the step once a window was quiet (if the scheme takes it),
    /// starts a new window once one is over.
    pub fn after_step(&mut self, integ: &mut dyn Integrator, tick_s: f64) {
        let stats = integ.stats();
        if self.window.is_quiet(&stats)
            && self.factor < MAX_GROWTH
            && integ.set_dt_s((2 * self.factor) as f64 * tick_s)
        {
            self.factor *= 2;
            self.window = Window::start(&stats);
        } else if self.window.is_over(&stats) {
            self.window = Window::start(&stats);
        }
    }
}

impl Window {
    fn start(stats: &IntegratorStats) -> Self {
        Self {
            steps: stats.steps,
            rejected: stats.rejected_steps,
            iterations: stats.newton_iterations_mean * stats.steps as f64,
        }
    }

    fn is_over(&self, stats: &IntegratorStats) -> bool {
        stats.steps >= self.steps + WINDOW_STEPS
    }

    fn is_quiet(&self, stats: &IntegratorStats) -> bool {
        let n = stats.steps - self.steps;
        self.is_over(stats)
            && stats.rejected_steps == self.rejected
            && (stats.newton_iterations_mean * stats.steps as f64 - self.iterations)
                <= QUIET_ITERATIONS * n as f64
    }
}
