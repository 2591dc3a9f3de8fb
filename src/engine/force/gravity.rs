//! Uniform gravity on every body's centre of mass.

use super::{ForceElement, Power, Wrenches};
use crate::engine::{Body, BodyId, State, Vec3};

/// Uniform gravity field; the bodies' masses are copied in at build time.
#[derive(Debug, Clone, PartialEq)]
pub struct Gravity {
    /// Gravitational acceleration in the world frame [m/s²].
    pub acceleration_mps2: Vec3,
    masses_kg: Vec<f64>,
}

impl Gravity {
    pub fn new(acceleration_mps2: Vec3, bodies: &[Body]) -> Self {
        Self {
            acceleration_mps2,
            masses_kg: bodies.iter().map(|b| b.mass_kg).collect(),
        }
    }
}

impl ForceElement for Gravity {
    fn apply(&self, _state: &State, out: &mut Wrenches) -> Power {
        for (i, m) in self.masses_kg.iter().enumerate() {
            out.add_force_at(BodyId(i), *m * self.acceleration_mps2, Vec3::zeros());
        }
        Power::default()
    }

    /// `−Σ m g·p`, zero at the world origin.
    fn potential_energy_j(&self, state: &State) -> f64 {
        self.masses_kg
            .iter()
            .zip(&state.bodies)
            .map(|(m, b)| -m * self.acceleration_mps2.dot(&b.position_m))
            .sum()
    }

    /// Uniform gravity acts on every body but depends on no state: no Jacobian blocks.
    fn bodies(&self) -> [Option<BodyId>; 2] {
        [None, None]
    }
}
