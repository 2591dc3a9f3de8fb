//! The studies a scenario runs: build, advance to the requested instants, linearize and
//! classify; and the analytic models for the same parameters.

use super::run::{SimError, advance};
use super::{Rig, Scenario};
use crate::engine::energy::Ledger;
use crate::engine::{Mechanism, SemiImplicitEuler, State, default_step};
use crate::modal::{self, ChainLayout, Span};
use crate::output::{AnalyticReport, InstantReport, ModalReport, SpanReport};
use std::time::Duration;

/// A scenario built and ready to run.
#[derive(Debug, Clone)]
pub struct Prepared {
    pub mechanism: Mechanism,
    pub initial: State,
    pub layout: ChainLayout,
    /// Integration step [s]: the scenario's, else the default from the model.
    pub dt_s: f64,
}

impl Scenario {
    pub fn prepare(&self) -> Prepared {
        let built = match &self.rig {
            Rig::StraightChain(spec) => spec.build(self.gravity_vector()),
        };
        let dt_s = self
            .step_s
            .unwrap_or_else(|| default_step(&built.mechanism, &built.equilibrium).dt_s);
        Prepared {
            mechanism: built.mechanism,
            initial: built.equilibrium,
            layout: built.layout,
            dt_s,
        }
    }

    /// The analytic chain models at the scenario's tension, or at `tension_n` if given.
    pub fn analytic(&self, tension_n: Option<f64>) -> AnalyticReport {
        match &self.rig {
            Rig::StraightChain(spec) => spec.analytic(tension_n.unwrap_or(spec.tension_n)),
        }
    }
}

/// Why a study failed.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    #[error(transparent)]
    Simulation(#[from] SimError),
    #[error(transparent)]
    Eigen(#[from] modal::eigen::EigenError),
}

/// Wall time of each stage of one modal instant.
#[derive(Debug, Clone, Copy)]
pub struct ModalTiming {
    pub t_s: f64,
    pub linearize: Duration,
    pub eigen: Duration,
}

/// Span length (first to last shoe centre) and mean link tension at `state`.
pub fn span_report(mech: &Mechanism, state: &State, span: &Span) -> SpanReport {
    let (first, last) = (span.shoes[0], span.shoes[span.shoes.len() - 1]);
    let length_m = (state.bodies[last.0].position_m - state.bodies[first.0].position_m).norm();
    let tension_n = span
        .links
        .iter()
        .map(|&l| -mech.bushings[l].response(state).force_n.x)
        .sum::<f64>()
        / span.links.len().max(1) as f64;
    SpanReport {
        index: span.index,
        from: span.from.clone(),
        to: span.to.clone(),
        shoes: span.shoes.len(),
        length_m,
        tension_n,
    }
}

/// Runs the modal study at `instants_s` (empty: the scenario's instants, else t = 0).
pub fn modal_study(
    scenario: &Scenario,
    instants_s: &[f64],
) -> Result<(ModalReport, Vec<ModalTiming>), StudyError> {
    let p = scenario.prepare();
    let mut instants: Vec<f64> = if instants_s.is_empty() {
        scenario.modal.instants_s.clone()
    } else {
        instants_s.to_vec()
    };
    if instants.is_empty() {
        instants.push(0.0);
    }
    instants.sort_by(f64::total_cmp);
    let opts = scenario.modal.options();
    let mut state = p.initial.clone();
    let mut integrator = SemiImplicitEuler { dt_s: p.dt_s };
    let mut ledger = Ledger::default();
    let mut reports = Vec::new();
    let mut timings = Vec::new();
    for t in instants {
        advance(&p.mechanism, &mut state, &mut integrator, &mut ledger, t)?;
        let result = modal::analyze(&p.mechanism, &state, &p.layout, &opts)?;
        timings.push(ModalTiming {
            t_s: state.t_s,
            linearize: result.linearize_time,
            eigen: result.eigen_time,
        });
        reports.push(InstantReport {
            t: state.t_s,
            n_states: result.n_states,
            modes: result.modes,
            spans: p
                .layout
                .vertical_spans
                .iter()
                .map(|s| span_report(&p.mechanism, &state, s))
                .collect(),
        });
    }
    Ok((
        ModalReport {
            scenario: scenario.name.clone(),
            instants: reports,
        },
        timings,
    ))
}
