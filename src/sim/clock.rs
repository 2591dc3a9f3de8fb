//! A phase's simulated clock in whole ticks of its base step: t = t₀ + n·h. An
//! accumulated sum of steps drifts (by 1e-10 s and more over a long ride), and every
//! comparison with it needs a fudge; ticks compare exactly.

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Clock {
    /// Simulated time at tick 0 [s].
    pub t0_s: f64,
    /// The base step h [s]: every step is a whole number of ticks.
    pub tick_s: f64,
    pub ticks: u64,
}

impl Clock {
    pub fn starting(t0_s: f64, tick_s: f64) -> Self {
        Self {
            t0_s,
            tick_s,
            ticks: 0,
        }
    }

    /// Simulated time now [s].
    pub fn t_s(&self) -> f64 {
        self.at_s(self.ticks)
    }

    /// Simulated time at tick `n` [s].
    pub fn at_s(&self, n: u64) -> f64 {
        self.t0_s + n as f64 * self.tick_s
    }

    /// The tick nearest `t_s` (the first within half a tick of it, at least 0): where a
    /// run takes a modal instant, a checkpoint, its end.
    pub fn nearest(&self, t_s: f64) -> u64 {
        ((t_s - self.t0_s) / self.tick_s - 0.5).ceil().max(0.0) as u64
    }

    /// The first tick at or past `t_s` (bar a billionth of a tick's round-off): where a
    /// phase of a given duration ends.
    pub fn reaching(&self, t_s: f64) -> u64 {
        ((t_s - self.t0_s) / self.tick_s - 1e-9).ceil().max(0.0) as u64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_name_the_boundaries_the_rules_say() {
        let c = Clock::starting(1.0, 0.25);
        assert_eq!(c.nearest(1.0), 0);
        assert_eq!(c.nearest(1.6), 2); // 1.5 is within half a tick
        assert_eq!(c.nearest(1.625), 2); // half-way: the earlier, as `t + h/2 ≥ end` said
        assert_eq!(c.reaching(1.5), 2);
        assert_eq!(c.reaching(1.5 + 1e-12), 2);
        assert_eq!(c.reaching(1.51), 3);
        assert_eq!(c.nearest(0.0), 0);
        assert_eq!(c.at_s(4), 2.0);
    }
}
