//! Scenario files: what to build (a rig or, later, a vehicle), the physics switches, the
//! step, and the analyses to run; plus the run loop that advances a mechanism in time.

pub mod run;
pub mod study;

use crate::engine::Vec3;
use crate::input::{Checker, InputError, parse_ron};
use crate::modal::{ClassifyOptions, DifferenceSteps, ModalOptions};
use crate::model::chain::StraightChainSpec;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Standard gravity [m/s²] (ISO 80000-3).
pub const STANDARD_GRAVITY_MPS2: f64 = 9.80665;

fn standard_gravity() -> f64 {
    STANDARD_GRAVITY_MPS2
}

/// What a scenario simulates.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub enum Rig {
    /// A straight chain held at its end shoes (`model::chain`).
    StraightChain(StraightChainSpec),
}

/// Modal-analysis settings of a scenario.
#[derive(Debug, Clone, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct ModalSection {
    /// Instants to linearize at [s]; empty: the initial (equilibrium) state.
    pub instants_s: Vec<f64>,
    /// Modes above this natural frequency are left out of reports [Hz].
    pub max_freq_hz: Option<f64>,
    pub classify: ClassifyOptions,
    pub difference_steps: DifferenceSteps,
}

impl ModalSection {
    pub fn options(&self) -> ModalOptions {
        ModalOptions {
            steps: self.difference_steps,
            classify: self.classify,
            max_freq_hz: self.max_freq_hz,
        }
    }
}

/// A scenario file.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    pub name: String,
    pub rig: Rig,
    /// Gravity acts along world −z with this magnitude; 0 switches it off [m/s²].
    #[serde(default = "standard_gravity")]
    pub gravity_mps2: f64,
    /// Integration step [s]; default: computed from the model's stiffness-to-mass ratios.
    #[serde(default)]
    pub step_s: Option<f64>,
    #[serde(default)]
    pub modal: ModalSection,
}

impl Scenario {
    /// Reads and validates a scenario file.
    pub fn load(path: &Path) -> Result<Self, InputError> {
        let s: Scenario = parse_ron(path)?;
        s.check(path)?;
        Ok(s)
    }

    pub fn check(&self, path: &Path) -> Result<(), InputError> {
        let mut c = Checker::default();
        if self.name.trim().is_empty() {
            c.fail("name", "must not be empty");
        }
        match &self.rig {
            Rig::StraightChain(chain) => chain.check(&mut c, "rig.StraightChain"),
        }
        c.non_negative("gravity_mps2", self.gravity_mps2);
        if let Some(dt) = self.step_s {
            c.positive("step_s", dt);
        }
        for (i, t) in self.modal.instants_s.iter().enumerate() {
            c.non_negative(&format!("modal.instants_s[{i}]"), *t);
        }
        if let Some(f) = self.modal.max_freq_hz {
            c.positive("modal.max_freq_hz", f);
        }
        c.finish(path)
    }

    pub fn gravity_vector(&self) -> Vec3 {
        Vec3::new(0.0, 0.0, -self.gravity_mps2)
    }
}
