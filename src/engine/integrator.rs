//! Time integration. The baseline is semi-implicit (symplectic) Euler at a fixed step;
//! [`Integrator`] is the strategy seam an implicit scheme can replace it through.

use super::force::Power;
use super::{Mechanism, State, Workspace, dynamics, rotation};

/// A fixed-step time integrator.
pub trait Integrator {
    /// Time step [s].
    fn dt_s(&self) -> f64;

    /// Advances `state` by one step and returns the mean power dissipated and injected by
    /// the elements during it, for the energy ledger.
    fn step(&mut self, mech: &Mechanism, state: &mut State, ws: &mut Workspace) -> Power;

    /// The state with velocities at the same instant as the positions, for energy and
    /// output (a staggered scheme stores them half a step off).
    fn synchronized(&self, _mech: &Mechanism, state: &State, _ws: &mut Workspace) -> State {
        state.clone()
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
}

impl Integrator for SemiImplicitEuler {
    fn dt_s(&self) -> f64 {
        self.dt_s
    }

    fn step(&mut self, mech: &Mechanism, state: &mut State, ws: &mut Workspace) -> Power {
        let dt = self.dt_s;
        dynamics::evaluate(mech, state, ws);
        for (i, b) in state.bodies.iter_mut().enumerate() {
            b.velocity_mps += dt * ws.linear_acc[i];
            b.angular_velocity_radps += dt * ws.angular_acc[i];
            b.position_m += dt * b.velocity_mps;
            b.orientation *= rotation::exp(&(dt * b.angular_velocity_radps));
            b.orientation.renormalize();
        }
        state.t_s += dt;
        ws.power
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
}
