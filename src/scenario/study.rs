//! The studies a scenario runs: build, advance to the requested instants, linearize and
//! classify; and the analytic models for the same parameters.

use super::settle::{SettleReport, settle};
use super::{Rig, Scenario};
use crate::analytic;
use crate::engine::contact::ground::Raised;
use crate::engine::integrator::{GeneralizedAlpha, Integrator, StepSection};
use crate::engine::jacobian::{self, JacobianScratch};
use crate::engine::{BodyId, Mechanism, SemiImplicitEuler, State, default_step};
use crate::input::InputError;
use crate::modal::{self, ChainLayout, Span};
use crate::model::build::VehicleParts;
use crate::model::chain_models::{ChainModels, ChainSpan};
use crate::model::vehicle::VehicleSpec;
use crate::output::{AnalyticReport, GroundLinearization, InstantReport, ModalReport, SpanReport};
use crate::sim::{Free, Phase, SimError, Stepper, unobserved};
use std::time::Duration;

/// A scenario built and ready to run.
#[derive(Debug, Clone)]
pub struct Prepared {
    pub mechanism: Mechanism,
    pub initial: State,
    /// The chain layout modes are classified on (a vehicle's: its first side's upper run).
    pub layout: ChainLayout,
    /// Integration step [s]: the scenario's, else the default of its scheme.
    pub dt_s: f64,
    /// The scenario's integrator choice, its explicit step resolved.
    pub step: StepSection,
    /// A vehicle's parts; `None` for a rig.
    pub vehicle: Option<VehicleParts>,
    /// How the scenario's target tension was met (`target::resolve`).
    pub tension_match: Option<super::target::TensionMatch>,
}

impl Scenario {
    /// Builds the scenario's mechanism at its initial state. A vehicle whose track cannot
    /// be wrapped is bad input, named by its model file and field.
    pub fn prepare(&self) -> Result<Prepared, InputError> {
        let (mechanism, initial, layout, vehicle) = match &self.rig {
            Rig::StraightChain(spec) => {
                let b = spec.build(self.gravity_vector());
                (b.mechanism, b.equilibrium, b.layout, None)
            }
            Rig::Vehicle(rig) => {
                let (path, spec) = rig.model();
                let shoe_speed = super::step_rule::shoe_speed_bound_mps(self.drive.as_ref());
                let v = spec
                    .build(&rig.build_options(self.gravity_mps2, shoe_speed))
                    .map_err(|e| InputError::invalid(path, "track.shoes", e.to_string()))?;
                let layout = v.parts.sides[0].layout.clone();
                let mut mechanism = v.mechanism;
                if let (Some(road), Some(ground)) = (
                    &rig.road_built,
                    mechanism.contact.as_mut().and_then(|c| c.ground.as_mut()),
                ) {
                    ground.surface = std::sync::Arc::new(Raised {
                        surface: road.clone(),
                        by_m: rig.ground_z_m,
                    });
                }
                (mechanism, v.initial, layout, Some(v.parts))
            }
        };
        let (step, dt_s) = resolved(self.step, &mechanism, &initial);
        Ok(Prepared {
            mechanism,
            initial,
            layout,
            dt_s,
            step,
            vehicle,
            tension_match: match &self.rig {
                Rig::Vehicle(rig) => rig.tension_match,
                Rig::StraightChain(_) => None,
            },
        })
    }
}

impl Prepared {
    /// A fresh integrator of the scenario's kind and step.
    pub fn integrator(&self) -> Box<dyn Integrator> {
        integrator_of(&self.step, self.dt_s)
    }
}

/// `step` with an explicit step's `dt_s` resolved (0.9 of the stability estimate of `mech`
/// at `state`), and its step [s].
pub fn resolved(step: StepSection, mech: &Mechanism, state: &State) -> (StepSection, f64) {
    match step {
        StepSection::Explicit { dt_s } => {
            let dt_s = dt_s.unwrap_or_else(|| default_step(mech, state).dt_s);
            (StepSection::Explicit { dt_s: Some(dt_s) }, dt_s)
        }
        s @ StepSection::Implicit { dt_s, .. } => (s, dt_s),
    }
}

/// A fresh integrator of a resolved `step`'s kind at `dt_s`.
pub fn integrator_of(step: &StepSection, dt_s: f64) -> Box<dyn Integrator> {
    match *step {
        StepSection::Explicit { .. } => Box::new(SemiImplicitEuler::new(dt_s)),
        StepSection::Implicit {
            rho_inf,
            newton,
            ledger_check_every,
            ..
        } => {
            let integrator = GeneralizedAlpha::new(dt_s, rho_inf, newton);
            Box::new(match ledger_check_every {
                0 => integrator,
                every => integrator.with_ledger_check(every),
            })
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

/// Tension (`k·d_x`, the axial link force) of each of `links` [N].
pub fn link_tensions(mech: &Mechanism, state: &State, links: &[usize]) -> Vec<f64> {
    links
        .iter()
        .map(|&l| -mech.bushings[l].response(state).force_n.x)
        .collect()
}

/// Span length (between its wheel centres, else its end shoes' centres) and mean link
/// tension at `state`.
pub fn span_report(mech: &Mechanism, state: &State, span: &Span) -> SpanReport {
    let [first, last] = span
        .ends
        .unwrap_or([span.shoes[0], span.shoes[span.shoes.len() - 1]]);
    let length_m = (state.bodies[last.0].position_m - state.bodies[first.0].position_m).norm();
    let tension_n = link_tensions(mech, state, &span.links).iter().sum::<f64>()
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

/// The analytic models of a vehicle's spans (lengths between wheel centres, as the
/// study measures them) at their tensions.
pub fn vehicle_analytic(
    spec: &VehicleSpec,
    spans: &[SpanReport],
    run_shoes: usize,
) -> AnalyticReport {
    let chain_spans: Vec<ChainSpan> = spans
        .iter()
        .map(|s| ChainSpan {
            index: s.index,
            shoes: s.shoes,
            // Pinned at its end shoes' centres, with the tension on their outer pins, the
            // discrete model bends like a string of (n − 1.5) pitches (see the straight
            // rig's string length): the shoe count whose effective length is the span's.
            model_shoes: (s.length_m / spec.track.shoe.pitch_m + 1.5).round() as usize,
            length_m: s.length_m,
            string_length_m: s.length_m,
            tension_n: s.tension_n,
        })
        .collect();
    let run_length: f64 = spans.iter().map(|s| s.length_m).sum();
    let run_tension = spans
        .iter()
        .map(|s| s.tension_n * s.shoes as f64)
        .sum::<f64>()
        / spans.iter().map(|s| s.shoes).sum::<usize>().max(1) as f64;
    ChainModels {
        shoe: &spec.track.shoe,
        link: &spec.track.link,
    }
    .report(&chain_spans, run_shoes, run_length, run_tension)
}

/// The analytic models of a model file's spans at its design position (half vehicle,
/// the track wrapped), all at `tension_n`.
pub fn model_analytic(spec: &VehicleSpec, tension_n: f64) -> AnalyticReport {
    let opts = crate::model::build::BuildOptions::design(spec);
    let v = spec
        .build(&opts)
        .expect("VehicleSpec::load wrapped this model");
    let layout = &v.parts.sides[0].layout;
    let mut spans: Vec<SpanReport> = layout
        .vertical_spans
        .iter()
        .map(|s| span_report(&v.mechanism, &v.initial, s))
        .collect();
    spans.iter_mut().for_each(|s| s.tension_n = tension_n);
    vehicle_analytic(spec, &spans, layout.run.shoes.len())
}

/// Where the studies start: the rig's equilibrium, or the vehicle settled (with its
/// report), its clock at the settle's end as in `run` (instants count from there: a
/// clock reset to 0 rounds the ride's time differently, and a ride's contacts amplify
/// that into another trajectory within a second).
pub fn starting_state(
    scenario: &Scenario,
    p: &Prepared,
) -> Result<(State, Option<SettleReport>), StudyError> {
    if p.vehicle.is_none() {
        return Ok((p.initial.clone(), None));
    }
    let (state, report) = settle(&scenario.name, p, &scenario.settle)?;
    Ok((state, Some(report)))
}

/// The analytic chain models for the scenario's spans: a rig's at its tension (or
/// `tension_n`); a vehicle's at `tension_n`, else at the settled span tensions.
pub fn analytic_study(
    scenario: &Scenario,
    tension_n: Option<f64>,
) -> Result<AnalyticReport, StudyError> {
    match &scenario.rig {
        Rig::StraightChain(spec) => Ok(spec.analytic(tension_n.unwrap_or(spec.tension_n))),
        Rig::Vehicle(rig) => {
            let scenario = &super::target::resolve(scenario)?;
            let p = scenario.prepare().expect("a loaded scenario builds");
            let state = match tension_n {
                Some(_) => p.initial.clone(),
                None => starting_state(scenario, &p)?.0,
            };
            let mut spans: Vec<SpanReport> = p
                .layout
                .vertical_spans
                .iter()
                .map(|s| span_report(&p.mechanism, &state, s))
                .collect();
            if let Some(t) = tension_n {
                spans.iter_mut().for_each(|s| s.tension_n = t);
            }
            Ok(vehicle_analytic(
                &rig.model().1,
                &spans,
                p.layout.run.shoes.len(),
            ))
        }
    }
}

/// Modes at each instant with the analytic models beside them.
pub struct ModalStudy {
    pub report: ModalReport,
    pub timings: Vec<ModalTiming>,
    /// Per instant, the analytic models at that instant's span tensions.
    pub analytic: Vec<AnalyticReport>,
    pub settle: Option<SettleReport>,
    /// The mechanism and the states it was linearized at, for mode animations.
    pub prepared: Prepared,
    pub states: Vec<State>,
}

/// Runs the modal study at `instants_s` after the start (empty: the scenario's instants,
/// else the starting state: a rig's equilibrium, a vehicle's settled state).
pub fn modal_study(scenario: &Scenario, instants_s: &[f64]) -> Result<ModalStudy, StudyError> {
    let scenario = &super::target::resolve(scenario)?;
    let p = scenario.prepare().expect("a loaded scenario builds");
    let (mut state, settle) = starting_state(scenario, &p)?;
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
    let (mut reports, mut timings, mut analytic, mut states) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    // A ride drives to its instants; anything else stands (or swings) on its own.
    let ride = scenario.ride(&p, &mut state);
    let parked = Free {
        name: "to the instant",
        mechanism: &p.mechanism,
    };
    let phase: &dyn Phase = ride.as_ref().map_or(&parked, |r| r);
    let mech = phase.mechanism();
    let start = state.t_s;
    let last = instants.last().copied().unwrap_or(0.0);
    let mut stepper = Stepper::new(p.integrator(), mech, start, last);
    for t in instants {
        let instant = stepper.clock.nearest(start + t);
        stepper.advance(phase, &mut state, instant, &mut unobserved)?;
        let result = modal::analyze(mech, &state, &p.layout, &opts)?;
        timings.push(ModalTiming {
            t_s: t,
            linearize: result.linearize_time,
            eigen: result.eigen_time,
        });
        let (mut report, models) = instant_report(scenario, mech, &state, &p, result);
        report.t = t;
        analytic.push(models);
        states.push(state.clone());
        reports.push(report);
    }
    Ok(ModalStudy {
        report: ModalReport::new(scenario.name.clone(), reports),
        timings,
        analytic,
        settle,
        prepared: p,
        states,
    })
}

/// An instant's modes and spans, and the analytic models at its span tensions; each
/// vertical-bending mode gets its ratio to the string model of its span.
fn instant_report(
    scenario: &Scenario,
    mech: &Mechanism,
    state: &State,
    p: &Prepared,
    result: modal::ModalResult,
) -> (InstantReport, AnalyticReport) {
    let spans: Vec<SpanReport> = p
        .layout
        .vertical_spans
        .iter()
        .map(|s| span_report(mech, state, s))
        .collect();
    let models = match &scenario.rig {
        Rig::StraightChain(spec) => spec.analytic(spans[0].tension_n),
        Rig::Vehicle(rig) => {
            let spec = &rig.model().1;
            let mut models = vehicle_analytic(spec, &spans, p.layout.run.shoes.len());
            if let Some(parts) = &p.vehicle {
                models.torsion_on_wheels_hz = torsion_on_wheels_hz(
                    mech,
                    state,
                    &parts.sides[0].shoes,
                    &p.layout.run.shoes,
                    spec.track.link.rot_stiffness_nm_per_rad.x,
                    spec.track.shoe.inertia_kg_m2.along_track,
                );
            }
            models
        }
    };
    let mut modes = result.modes;
    for m in &mut modes {
        m.string_ratio = match (m.class, m.span, m.harmonic) {
            (modal::ModeClass::VerticalBending, Some(span), Some(h)) => models
                .spans
                .iter()
                .find(|s| s.index == span)
                .and_then(|s| s.string_hz.get(h.checked_sub(1)?))
                .map(|f| m.freq_hz / f),
            _ => None,
        };
    }
    let report = InstantReport {
        t: state.t_s,
        n_states: result.n_states,
        modes,
        spans,
        dense_eigenvectors: result.dense_vectors,
        ground: match mech.contact.as_ref().and_then(|c| c.ground.as_ref()) {
            None => GroundLinearization::None,
            Some(g) if g.stick.is_some() => GroundLinearization::Released,
            Some(_) => GroundLinearization::Regularized,
        },
    };
    (report, models)
}

/// The upper run's torsion reference at `state`: the whole loop as a closed torsion
/// chain (`analytic::torsion_chain_on_springs`), each shoe on the roll stiffness its wheel
/// and ground contacts give it there (the roll entry of its contact blocks, the wheels
/// held), `k_t` the links' roll stiffness [N·m/rad], `inertia` a shoe's roll inertia
/// [kg·m²]. A loop mode that puts over half its weight on the run is numbered as the
/// classification numbers torsion (sign changes of the roll along the run), the purest
/// per harmonic; index h − 1 holds harmonic h.
fn torsion_on_wheels_hz(
    mech: &Mechanism,
    state: &State,
    loop_shoes: &[BodyId],
    run: &[BodyId],
    k_t: f64,
    inertia: f64,
) -> Vec<Option<f64>> {
    let mut blocks = Vec::new();
    jacobian::assemble_contacts(mech, state, &mut JacobianScratch::new(mech), &mut blocks);
    let mut roll = vec![0.0; mech.n_bodies()];
    for b in blocks.iter().filter(|b| b.row == b.col) {
        // Shoe axes: x along the track, so index 3 is the roll.
        roll[b.row] += b.stiffness[(3, 3)];
    }
    let springs: Vec<f64> = loop_shoes.iter().map(|s| roll[s.0]).collect();
    let at_run: Vec<usize> = run
        .iter()
        .filter_map(|r| loop_shoes.iter().position(|s| s == r))
        .collect();
    let mut best: Vec<Option<(f64, f64)>> = Vec::new();
    for (hz, shape) in analytic::torsion_chain_on_springs(k_t, inertia, &springs, true) {
        let along: Vec<f64> = at_run.iter().map(|&j| shape[j]).collect();
        let share = along.iter().map(|v| v * v).sum::<f64>();
        if share <= 0.5 {
            continue;
        }
        let h = modal::classify::harmonic_from_signs(&along);
        if best.len() < h {
            best.resize(h, None);
        }
        if best[h - 1].is_none_or(|(s, _)| share > s) {
            best[h - 1] = Some((share, hz));
        }
    }
    best.into_iter().map(|b| b.map(|(_, hz)| hz)).collect()
}

/// The modes of `mech` linearized at `state` (a run's modal instant), with the span
/// tensions there. A run keeps the modes' signatures for tracking but not their shapes
/// (12 complex states per body: 14 MB per instant of the full tank), which only
/// `modal --animate` draws.
pub fn modal_instant(
    scenario: &Scenario,
    mech: &Mechanism,
    state: &State,
    p: &Prepared,
) -> Result<InstantReport, modal::eigen::EigenError> {
    let result = modal::analyze(mech, state, &p.layout, &scenario.modal.options())?;
    let mut report = instant_report(scenario, mech, state, p, result).0;
    for m in &mut report.modes {
        m.shape = Vec::new();
    }
    Ok(report)
}
