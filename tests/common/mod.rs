//! Scenarios the integration tests share.

use std::path::Path;
use trackdyn::engine::integrator::{NewtonOptions, StepSection};
use trackdyn::scenario::Scenario;

/// `scenarios/smoke_short.ron` on the implicit engine (generalized-α, 5e-4 s, ρ∞ 0.8),
/// riding `duration_s` after its settle, linearized at `instants_s` of ride time.
pub fn implicit_smoke(duration_s: f64, instants_s: Vec<f64>) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/smoke_short.ron");
    let mut scenario = Scenario::load(&path).unwrap();
    scenario.step = StepSection::Implicit {
        dt_s: 5e-4,
        rho_inf: 0.8,
        newton: NewtonOptions::default(),
    };
    scenario.duration_s = duration_s;
    scenario.modal.instants_s = instants_s;
    scenario
}
