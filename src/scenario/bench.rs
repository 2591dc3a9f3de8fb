//! `trackdyn bench`: times the standard work of the project on this machine — the half
//! tank's settle, its modal analysis at the settled state (linearization and
//! eigen-solution), a short ride on either integrator, and (without `--quick`) the full tank's settle and
//! modal analysis — and reports wall times, steps per second, real-time factors and the
//! implicit ride's Newton work per step, the median of `repeats` runs each. Speed is measured here and in `benches/`, never asserted
//! in tests.

use super::Scenario;
use super::runner::run;
use super::study::{StudyError, starting_state};
use crate::input::InputError;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// One timed piece of work.
#[derive(Debug, Clone, Serialize)]
pub struct BenchRow {
    pub work: String,
    pub scenario: String,
    /// Median wall time [s].
    pub wall_s: f64,
    /// Integration steps of the work (0 for a modal analysis).
    pub steps: u64,
    pub steps_per_s: f64,
    /// Simulated seconds per wall second (0 where nothing is simulated).
    pub real_time_factor: f64,
    pub repeats: usize,
    /// The implicit ride's Newton work per step (`None` for other work).
    pub newton: Option<NewtonPerStep>,
}

/// What an implicit step cost, per accepted step of the ride (the summary's
/// `integrator` divided out).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct NewtonPerStep {
    pub iterations: f64,
    /// Evaluations of `f`, the line searches' included.
    pub evaluations: f64,
    pub line_searches: f64,
    /// Corrections the shoe–wheel slip limit shortened.
    pub slip_limited: f64,
    pub refreshes: f64,
    /// Steps retaken in halves.
    pub halvings: f64,
}

impl NewtonPerStep {
    fn of(stats: &crate::engine::integrator::IntegratorStats) -> Option<Self> {
        let n = stats.steps as f64;
        (stats.kind == crate::engine::integrator::Scheme::GeneralizedAlpha && n > 0.0).then(|| {
            Self {
                iterations: stats.newton_iterations_mean,
                evaluations: stats.evaluations_mean,
                line_searches: stats.line_searches as f64 / n,
                slip_limited: stats.slip_limited as f64 / n,
                refreshes: stats.jacobian_refreshes as f64 / n,
                halvings: stats.rejected_steps as f64 / n,
            }
        })
    }
}

#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    #[error(transparent)]
    Input(#[from] InputError),
    #[error(transparent)]
    Study(#[from] StudyError),
    #[error(transparent)]
    Run(#[from] super::runner::RunError),
    #[error("the bench ride `{0}` did not complete: {1}")]
    Ride(String, String),
    #[error("--ride-s {0}: expected a positive number of seconds")]
    RideDuration(f64),
    #[error("no pool of two threads for the bench: {0}")]
    Threads(String),
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn row(work: &str, scenario: &str, walls: Vec<f64>, steps: u64, simulated_s: f64) -> BenchRow {
    let repeats = walls.len();
    let wall_s = median(walls);
    BenchRow {
        work: work.into(),
        scenario: scenario.into(),
        wall_s,
        steps,
        steps_per_s: steps as f64 / wall_s,
        real_time_factor: simulated_s / wall_s,
        repeats,
        newton: None,
    }
}

/// Settle and modal analysis of `scenario`.
fn statics(
    scenario: &Scenario,
    label: &str,
    repeats: usize,
    out: &mut Vec<BenchRow>,
) -> Result<(), BenchError> {
    let p = scenario.prepare()?;
    let (mut settle, mut linearize, mut eigen) = (Vec::new(), Vec::new(), Vec::new());
    let mut steps = 0;
    let mut simulated = 0.0;
    for _ in 0..repeats {
        let started = Instant::now();
        let (state, report) = starting_state(scenario, &p)?;
        settle.push(started.elapsed().as_secs_f64());
        if let Some(r) = report {
            steps = r.steps;
            simulated = r.t_settle;
        }
        let m = crate::modal::analyze(&p.mechanism, &state, &p.layout, &scenario.modal.options())
            .map_err(StudyError::from)?;
        linearize.push(m.linearize_time.as_secs_f64());
        eigen.push(m.eigen_time.as_secs_f64());
    }
    let n = 12 * p.mechanism.n_bodies();
    out.push(row(
        &format!("settle, {label}"),
        &scenario.name,
        settle,
        steps,
        simulated,
    ));
    out.push(row(
        &format!("linearize, {label} ({n} states)"),
        &scenario.name,
        linearize,
        0,
        0.0,
    ));
    out.push(row(
        &format!("eigen-solution, {label} ({n} states)"),
        &scenario.name,
        eigen,
        0,
        0.0,
    ));
    Ok(())
}

/// `repeats` logged runs of the ride `ride`.
fn timed_ride(ride: &Scenario, work: &str, repeats: usize) -> Result<BenchRow, BenchError> {
    let out_dir: PathBuf =
        std::env::temp_dir().join(format!("trackdyn-bench-{}", std::process::id()));
    let stop = AtomicBool::new(false);
    let (mut walls, mut steps, mut simulated, mut newton) = (Vec::new(), 0, 0.0, None);
    for _ in 0..repeats {
        let (summary, _) = run(ride, &out_dir, &stop)?;
        if summary.status != super::runner::Status::Completed {
            return Err(BenchError::Ride(ride.name.clone(), summary.message));
        }
        walls.push(summary.wall_s);
        steps = summary.steps;
        simulated = summary.t_end;
        newton = summary.integrator.as_ref().and_then(NewtonPerStep::of);
    }
    let _ = std::fs::remove_dir_all(&out_dir);
    Ok(BenchRow {
        newton,
        ..row(work, &ride.name, walls, steps, simulated)
    })
}

/// Runs the benchmark from the project folder `root` (its `scenarios/`); `quick`: one run
/// each, the half tank only; `ride_s`: the rides' simulated seconds, their modal instant
/// at the end (default: `smoke_short`'s).
pub fn bench(root: &Path, quick: bool, ride_s: Option<f64>) -> Result<Vec<BenchRow>, BenchError> {
    let repeats = if quick { 1 } else { 3 };
    let load = |name: &str| Scenario::load(&root.join("scenarios").join(name));
    let mut rows = Vec::new();
    let half = load("atv_default_constant_15kN.ron")?;
    statics(&half, "half tank", repeats, &mut rows)?;
    if !quick {
        let mut full = half.clone();
        full.name = "atv_default_constant_15kN (full vehicle)".into();
        if let super::Rig::Vehicle(rig) = &mut full.rig {
            rig.half_vehicle = false;
        }
        statics(&full, "full tank", repeats, &mut rows)?;
    }
    let mut ride = load("smoke_short.ron")?;
    if let Some(s) = ride_s {
        if !(s.is_finite() && s > 0.0) {
            return Err(BenchError::RideDuration(s));
        }
        ride.duration_s = s;
        ride.modal.instants_s = vec![s];
    }
    use crate::engine::integrator::StepSection;
    let mut explicit = ride.clone();
    explicit.step = StepSection::Explicit { dt_s: None };
    let mut implicit = ride;
    implicit.step = StepSection::default();
    let implicit_work = format!(
        "ride, implicit {:e} s (settle + ride, logged), half tank",
        crate::engine::integrator::generalized_alpha::default_dt_s()
    );
    for (ride, work) in [
        (
            &explicit,
            "ride, explicit (settle + ride, logged), half tank",
        ),
        (&implicit, implicit_work.as_str()),
    ] {
        rows.push(timed_ride(ride, work, repeats)?);
    }
    let two_threads = format!("{implicit_work}, two threads");
    let threaded =
        crate::engine::parallel::with_threads(2, || timed_ride(&implicit, &two_threads, repeats))
            .map_err(|e| BenchError::Threads(e.to_string()))?;
    rows.push(threaded?);
    Ok(rows)
}
