//! Energy bookkeeping: kinetic, elastic, gravity and dead-load potentials at a state, and
//! a ledger of the work dissipated by dampers and put in by non-conservative loads.
//! `mechanical + dissipated − external work` stays constant up to the integrator's error;
//! with contacts, add the contact springs' energy (`ContactTotals::energy_j`, `contact_j`
//! on `/run`), which the ledger's dissipation (dampers, friction, released ground
//! anchors) balances.

use super::force::{ForceElement, Power};
use super::{Mechanism, State};

#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct Energy {
    pub kinetic_j: f64,
    /// Strain energy of the bushings.
    pub elastic_j: f64,
    /// Gravity potential, zero at the world origin.
    pub gravity_j: f64,
    /// Potential of the applied forces (dead loads, tensioners), zero at the world origin.
    pub load_j: f64,
    /// Work dissipated by dampers, friction and released ground anchors since the ledger
    /// started.
    pub dissipated_j: f64,
    /// Work of non-conservative applied loads since the ledger started.
    pub external_work_j: f64,
}

impl Energy {
    pub fn at(mech: &Mechanism, state: &State, ledger: &Ledger) -> Self {
        let kinetic_j = mech
            .bodies
            .iter()
            .zip(&state.bodies)
            .map(|(b, s)| {
                let w = s.angular_velocity_radps;
                0.5 * b.mass_kg * s.velocity_mps.norm_squared()
                    + 0.5 * w.dot(&b.inertia_kg_m2.component_mul(&w))
            })
            .sum();
        Self {
            kinetic_j,
            elastic_j: mech
                .bushings
                .iter()
                .map(|e| e.potential_energy_j(state))
                .sum(),
            gravity_j: mech.gravity.potential_energy_j(state),
            load_j: mech
                .loads
                .iter()
                .map(|e| e.potential_energy_j(state))
                .sum::<f64>()
                + mech
                    .tensioners
                    .iter()
                    .map(|e| e.potential_energy_j(state))
                    .sum::<f64>(),
            dissipated_j: ledger.dissipated_j,
            external_work_j: ledger.external_work_j,
        }
    }

    /// Kinetic plus all potentials [J].
    pub fn mechanical_j(&self) -> f64 {
        self.kinetic_j + self.elastic_j + self.gravity_j + self.load_j
    }

    /// The conserved total: mechanical energy plus what left through dampers, minus what
    /// came in through loads [J].
    pub fn total_j(&self) -> f64 {
        self.mechanical_j() + self.dissipated_j - self.external_work_j
    }
}

/// Accumulated non-conservative work.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Deserialize, serde::Serialize)]
pub struct Ledger {
    pub dissipated_j: f64,
    pub external_work_j: f64,
}

impl Ledger {
    pub fn record(&mut self, power: Power, dt_s: f64) {
        self.dissipated_j += power.dissipated_w * dt_s + power.released_j;
        self.external_work_j += power.external_w * dt_s;
    }
}
