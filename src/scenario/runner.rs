//! `trackdyn run`: settle (a vehicle), then simulate `duration_s`, logging everything to
//! MCAP at the output rate; a summary JSON beside the log says how the run ended.
//!
//! Every exit path finishes the log: the normal end, a diverged state (the time and the
//! body), a panic inside the simulation (caught, status `failed`) and an interrupt (the
//! `stop` flag, set by SIGINT/SIGTERM: status `interrupted`). Nothing already computed is
//! lost: the log holds every sample up to the stop, the summary the settle report if the
//! settle finished.

use super::checkpoint::{self, Checkpoint, ModalDone};
use super::logger::{Cursor, Logger, RideSample};
use super::ride::Ride;
use super::settle::{SettleReport, settle_observed};
use super::study::{Prepared, modal_instant};
pub use super::summary::{
    LogStats, RUN_METADATA, RideMetrics, RunSummary, Status, Timings, file_crc32, run_id,
};
use super::target::TensionMatch;
use super::{Scenario, run_log};
use crate::engine::integrator::{Integrator, IntegratorStats};
use crate::engine::{Mechanism, State, Workspace};
use crate::input::InputError;
use crate::output::InstantReport;
use crate::output::atomic::{Pending, WriteError, partial_path};
use crate::output::mcap_log::{Level, LogError};
use crate::output::ride_report::accel_metrics;
use crate::sim::{Clock, Free, Phase, SimError, Stepper};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Input(#[from] InputError),
    #[error(transparent)]
    Log(#[from] LogError),
    /// The tensioner force for the target tension could not be found.
    #[error(transparent)]
    Target(#[from] SimError),
    #[error("cannot write {path}: {source}")]
    Summary {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error(transparent)]
    Write(#[from] WriteError),
    #[error(transparent)]
    Checkpoint(#[from] checkpoint::CheckpointError),
    #[error("cannot resume from {}: {what}", path.display())]
    Resume { path: PathBuf, what: String },
}

/// How `trackdyn run` checkpoints and resumes (`--checkpoint-every`, `--resume`).
#[derive(Debug, Clone, Default)]
pub struct Resumable {
    /// Write `<out>/<name>.checkpoint` when the run's main phase starts (after the
    /// settle), every this many seconds of simulated time from there, and at an
    /// interrupt [s].
    pub checkpoint_every_s: Option<f64>,
    /// Go on from this checkpoint instead of starting over.
    pub resume: Option<PathBuf>,
}

/// Runs `scenario`, writing `out_dir/<name>.mcap` and `out_dir/<name>.summary.json`;
/// returns the summary and the last finite state (the one logged last on `/tf`).
pub fn run(
    scenario: &Scenario,
    out_dir: &Path,
    stop: &AtomicBool,
) -> Result<(RunSummary, Option<State>), RunError> {
    run_resumable(scenario, out_dir, stop, &Resumable::default())
}

/// [`run`], checkpointed or resumed as `resumable` says. A completed run removes its
/// checkpoint.
pub fn run_resumable(
    scenario: &Scenario,
    out_dir: &Path,
    stop: &AtomicBool,
    resumable: &Resumable,
) -> Result<(RunSummary, Option<State>), RunError> {
    let (summary, last, mut outputs) = simulate_resumable(scenario, out_dir, stop, resumable)?;
    let path = out_dir.join(format!("{}.summary.json", scenario.name));
    let text = serde_json::to_string_pretty(&summary).expect("the summary serializes");
    outputs.write(&path, text.as_bytes())?;
    outputs.commit()?;
    if summary.status == Status::Completed {
        let _ = std::fs::remove_file(checkpoint::path_in(out_dir, scenario));
    }
    Ok((summary, last))
}

/// [`run`] without the summary: the log is left complete under its partial name, in the
/// returned set, for the caller to add its files to and commit (`output::atomic`).
pub fn simulate(
    scenario: &Scenario,
    out_dir: &Path,
    stop: &AtomicBool,
) -> Result<(RunSummary, Option<State>, Pending), RunError> {
    simulate_resumable(scenario, out_dir, stop, &Resumable::default())
}

/// Where the run's main phase (after the settle) starts: fresh from the settled state, or
/// from a checkpoint.
struct Start {
    state: State,
    integ: Box<dyn Integrator>,
    /// The main phase's clock: its start and the ticks taken.
    clock: Clock,
    /// Resumed from a checkpoint (taken at the clock's tick: not written again).
    resumed: bool,
    /// Of the scenario's modal instants (sorted), how many were analysed before.
    instants_done: usize,
}

/// What the run has produced so far, for its summary, whatever stops it.
#[derive(Default)]
struct Produced {
    settle: Option<SettleReport>,
    ride: Option<Ride>,
    modal: Vec<InstantReport>,
    timings: Timings,
    stats: Option<IntegratorStats>,
    /// The last state reached.
    last: Option<State>,
}

/// [`simulate`], checkpointed or resumed as `resumable` says.
pub fn simulate_resumable(
    scenario: &Scenario,
    out_dir: &Path,
    stop: &AtomicBool,
    resumable: &Resumable,
) -> Result<(RunSummary, Option<State>, Pending), RunError> {
    let output = scenario.output.clone().ok_or_else(|| {
        InputError::invalid(
            &scenario.file,
            "output",
            "`trackdyn run` needs an output section, e.g. `output: (rate_hz: 100.0)`",
        )
    })?;
    let inputs = checkpoint::Inputs::of(scenario);
    let resumed = match &resumable.resume {
        Some(path) => Some((path.clone(), Checkpoint::read(path, scenario)?)),
        None => None,
    };
    // A resumed run takes the tensioner force its first run solved for.
    let scenario = &match resumed.as_ref().and_then(|(_, c)| c.tension_match) {
        Some(m) => super::target::with_match(scenario, m),
        None => super::target::resolve(scenario)?,
    };
    let p = scenario.prepare()?;
    std::fs::create_dir_all(out_dir).map_err(|source| RunError::Summary {
        path: out_dir.to_owned(),
        source,
    })?;
    let mcap_path = out_dir.join(format!("{}.mcap", scenario.name));
    let partial = partial_path(&mcap_path);
    let run_id = run_id(scenario);
    let mut produced = Produced::default();
    let (log, cursor, start) = match resumed {
        None => {
            let log = run_log::create(scenario, &p, &partial, &run_id, output.rate_hz)?;
            let t_end_s = p.initial.t_s
                + scenario.settle.duration_s
                + scenario.settle.dynamics_s
                + scenario.duration_s;
            (log, Cursor::start(p.initial.t_s, t_end_s), None)
        }
        Some((path, c)) => {
            let refused = |what: String| RunError::Resume {
                path: path.clone(),
                what,
            };
            let log = run_log::resume(&mcap_path, &partial, c.log_records).map_err(refused)?;
            let cursor = c.cursor.clone();
            let start = resumed_start(scenario, &p, c, &mut produced).map_err(refused)?;
            (log, cursor, Some(start))
        }
    };
    let periods = (
        1.0 / output.rate_hz,
        1.0 / output.signal_rate_hz.unwrap_or(output.rate_hz),
    );
    let mut logger = Logger::new(&p, log, periods, cursor, stop);
    let checkpoints = resumable.checkpoint_every_s.map(|every_s| Checkpoints {
        every_s,
        path: checkpoint::path_in(out_dir, scenario),
        inputs,
        run_id: run_id.clone(),
        tension_match: p.tension_match,
    });
    // Wall time of the run's earlier part, before its checkpoint [s].
    let before_s = produced.timings.settle_s + produced.timings.simulate_s;
    let writer_before_s = produced.timings.writer_s;
    let started = Instant::now();
    let outcome =
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| -> Result<(), SimError> {
            let start = match start {
                Some(start) => start,
                None => fresh_start(scenario, &p, &mut logger, &mut produced, &started)?,
            };
            let wall = Wall {
                started,
                before_s,
                writer_before_s,
            };
            main_phase(
                scenario,
                &p,
                &mut logger,
                start,
                checkpoints.as_ref(),
                &wall,
                &mut produced,
            )
        }));
    let wall = before_s + started.elapsed().as_secs_f64();
    produced.timings.simulate_s = wall - produced.timings.settle_s;
    produced.timings.writer_s = writer_before_s + logger.writer.as_secs_f64();
    finish(
        scenario,
        &p,
        logger,
        produced,
        outcome,
        (mcap_path, partial, run_id),
        wall,
    )
}

/// The settle (a vehicle) and the ride's set-up, logged.
fn fresh_start(
    scenario: &Scenario,
    p: &Prepared,
    logger: &mut Logger,
    produced: &mut Produced,
    started: &Instant,
) -> Result<Start, SimError> {
    let mut state = if p.vehicle.is_some() {
        let (state, report) = settle_observed(&scenario.name, p, &scenario.settle, &mut |s| {
            logger.observe(s, "settle", None)
        })?;
        if !report.converged {
            let _ = logger.log.log(
                state.t_s,
                Level::Warning,
                &format!(
                    "the settle did not converge: residual {:.3e} of the weight (tolerance {:.1e})",
                    report.residual, report.residual_tolerance
                ),
            );
        }
        produced.settle = Some(report);
        state
    } else {
        p.initial.clone()
    };
    produced.timings.settle_s = started.elapsed().as_secs_f64();
    produced.ride = scenario.ride(p, &mut state);
    if let Some(r) = &produced.ride {
        run_log::ride_metadata(&mut logger.log, scenario, p, r)
            .map_err(|e| SimError::Log(e.to_string()))?;
    }
    let integ = p.integrator();
    Ok(Start {
        clock: Clock::starting(state.t_s, integ.dt_s()),
        state,
        integ,
        instants_done: 0,
        resumed: false,
    })
}

/// The main phase as the checkpoint `c` left it; the error says why `c` does not fit.
fn resumed_start(
    scenario: &Scenario,
    p: &Prepared,
    c: Checkpoint,
    produced: &mut Produced,
) -> Result<Start, String> {
    produced.settle = c.settle;
    produced.ride = match c.ride {
        Some(start) => Some(
            scenario
                .ride_from(p, start)
                .ok_or("it is of a ride, and the scenario has no drive")?,
        ),
        None => None,
    };
    produced.modal = c.modal.into_iter().map(ModalDone::into_report).collect();
    produced.timings = c.timings;
    let mech = produced
        .ride
        .as_ref()
        .map_or(&p.mechanism, |r| &r.mechanism);
    let mut state = c.state;
    if state.bodies.len() != mech.bodies.len() {
        return Err(format!(
            "its state has {} bodies, the model {}",
            state.bodies.len(),
            mech.bodies.len()
        ));
    }
    let mut integ = p.integrator();
    integ.restore(mech, &mut state, c.integrator)?;
    Ok(Start {
        state,
        integ,
        clock: c.clock,
        resumed: true,
        instants_done: c.instants_done,
    })
}

/// Wall-clock bookkeeping across a resume.
struct Wall {
    started: Instant,
    /// Wall time of the run before its checkpoint: all, and the writer's [s].
    before_s: f64,
    writer_before_s: f64,
}

/// The run after the settle: `duration_s` of the ride (or parked), the modal instants on
/// the way, checkpoints when asked. The stepper runs from one of these events to the
/// next; each falls on the tick nearest its time.
fn main_phase(
    scenario: &Scenario,
    p: &Prepared,
    logger: &mut Logger,
    start: Start,
    checkpoints: Option<&Checkpoints>,
    wall: &Wall,
    produced: &mut Produced,
) -> Result<(), SimError> {
    let Start {
        mut state,
        integ,
        clock,
        mut instants_done,
        resumed,
    } = start;
    let ride = produced.ride.take();
    let parked = Free {
        name: "run",
        mechanism: &p.mechanism,
    };
    let phase: &dyn Phase = ride.as_ref().map_or(&parked, |r| r);
    let mech = phase.mechanism();
    let end = clock.nearest(clock.t0_s + scenario.duration_s);
    let mut stepper = Stepper::resumed(integ, mech, clock, end);
    // A resumed run's integrator has stepped before.
    produced.stats = (stepper.integ.stats().steps > 0).then(|| stepper.integ.stats());
    let mut instants = scenario.modal.instants_s.clone();
    instants.sort_by(f64::total_cmp);
    let instant_tick = |t: f64| clock.nearest(clock.t0_s + t);
    let mut next_checkpoint = checkpoints.map(|c| c.first(&clock, resumed));
    let result = (|| loop {
        let now = stepper.clock.ticks;
        while let Some(&t) = instants
            .get(instants_done)
            .filter(|&&t| instant_tick(t) <= now)
        {
            instants_done += 1;
            let modal_started = Instant::now();
            let result = modal_instant(scenario, mech, &state, p);
            produced
                .timings
                .modal_s
                .push(modal_started.elapsed().as_secs_f64());
            match result {
                Ok(mut report) => {
                    report.t = t;
                    produced.modal.push(report);
                }
                Err(e) => {
                    let _ = logger.log.log(
                        state.t_s,
                        Level::Warning,
                        &format!("modal analysis at t = {t} s failed: {e}"),
                    );
                }
            }
        }
        if let (Some(c), Some(k)) = (checkpoints, next_checkpoint.as_mut())
            && c.tick(&clock, *k) <= now
        {
            c.write(
                logger,
                produced,
                &state,
                &RunAt::new(&stepper, mech, ride.as_ref(), instants_done),
                wall,
            )?;
            *k += 1;
        }
        if stepper.at_end() {
            return Ok(());
        }
        let next = [
            instants.get(instants_done).map(|&t| instant_tick(t)),
            checkpoints
                .zip(next_checkpoint)
                .map(|(c, k)| c.tick(&clock, k)),
        ]
        .into_iter()
        .flatten()
        .fold(end, u64::min);
        let stepped = stepper.advance(phase, &mut state, next, &mut |s| {
            logger.observe(s, s.phase, ride.as_ref())
        });
        produced.stats = Some(stepper.integ.stats());
        match stepped {
            Err(e @ SimError::Interrupted { .. }) => {
                if let Some(c) = checkpoints {
                    c.write(
                        logger,
                        produced,
                        &state,
                        &RunAt::new(&stepper, mech, ride.as_ref(), instants_done),
                        wall,
                    )?;
                }
                return Err(e);
            }
            other => other?,
        }
    })();
    produced.last = Some(state);
    produced.ride = ride;
    result
}

/// The run at a step boundary, as a checkpoint takes it (with its state).
struct RunAt<'a> {
    integ: &'a dyn Integrator,
    clock: Clock,
    mech: &'a Mechanism,
    ride: Option<&'a Ride>,
    instants_done: usize,
}

impl<'a> RunAt<'a> {
    fn new(
        stepper: &'a Stepper,
        mech: &'a Mechanism,
        ride: Option<&'a Ride>,
        instants_done: usize,
    ) -> Self {
        Self {
            integ: stepper.integ.as_ref(),
            clock: stepper.clock,
            mech,
            ride,
            instants_done,
        }
    }
}

/// Where and how often a run writes its checkpoint.
struct Checkpoints {
    every_s: f64,
    path: PathBuf,
    inputs: checkpoint::Inputs,
    run_id: String,
    tension_match: Option<TensionMatch>,
}

impl Checkpoints {
    /// Checkpoint `k`'s tick: the nearest `k` periods after the phase's start.
    fn tick(&self, clock: &Clock, k: u64) -> u64 {
        clock.nearest(clock.t0_s + k as f64 * self.every_s)
    }

    /// The first checkpoint to write from `clock` on: at a fresh phase's start, 0; after
    /// a resume, the first past the tick the checkpoint resumed from was taken at.
    fn first(&self, clock: &Clock, resumed: bool) -> u64 {
        let mut k = 0;
        while resumed && self.tick(clock, k) <= clock.ticks {
            k += 1;
        }
        k
    }

    /// Writes the checkpoint of the run `at`, atomically, once every log record before
    /// it is on the disk.
    fn write(
        &self,
        logger: &mut Logger,
        produced: &Produced,
        state: &State,
        at: &RunAt,
        wall: &Wall,
    ) -> Result<(), SimError> {
        let io = |e: &dyn std::fmt::Display| SimError::Checkpoint(e.to_string());
        logger.log.flush_to_disk().map_err(|e| io(&e))?;
        let mut ws = Workspace::new(at.mech);
        let wall_s = wall.before_s + wall.started.elapsed().as_secs_f64();
        let timings = Timings {
            simulate_s: wall_s - produced.timings.settle_s,
            writer_s: wall.writer_before_s + logger.writer.as_secs_f64(),
            ..produced.timings.clone()
        };
        let c = Checkpoint {
            format: checkpoint::FORMAT,
            inputs: self.inputs.clone(),
            run_id: self.run_id.clone(),
            tension_match: self.tension_match,
            settle: produced.settle.clone(),
            ride: at.ride.map(|r| r.start.clone()),
            state: at.integ.synchronized(at.mech, state, &mut ws),
            integrator: at.integ.memory(state),
            cursor: logger.cursor.clone(),
            modal: produced.modal.iter().map(ModalDone::of).collect(),
            timings,
            log_records: logger.log.records(),
            clock: at.clock,
            instants_done: at.instants_done,
        };
        crate::output::atomic::write_file(&self.path, &c.to_json()).map_err(|e| io(&e))
    }
}

/// The summary's status and message for how the simulation ended.
fn status_of(
    outcome: std::thread::Result<Result<(), SimError>>,
    t_reached: f64,
) -> (Status, String) {
    match outcome {
        Ok(Ok(())) => (
            Status::Completed,
            format!("completed {t_reached:.3} s of simulated time"),
        ),
        Ok(Err(e @ (SimError::Diverged { .. } | SimError::Step(_)))) => {
            (Status::Diverged, e.to_string())
        }
        Ok(Err(e @ SimError::Interrupted { .. })) => (Status::Interrupted, e.to_string()),
        Ok(Err(e)) => (Status::Failed, e.to_string()),
        Err(panic) => {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned());
            (
                Status::Failed,
                format!(
                    "the engine panicked: {}",
                    what.unwrap_or_else(|| "unknown cause".into())
                ),
            )
        }
    }
}

/// Closes the log (a last sample, the modal attachments, the stop reason) and builds the
/// summary.
fn finish(
    scenario: &Scenario,
    p: &Prepared,
    mut logger: Logger,
    produced: Produced,
    outcome: std::thread::Result<Result<(), SimError>>,
    (mcap_path, partial, run_id): (PathBuf, PathBuf, String),
    wall: f64,
) -> Result<(RunSummary, Option<State>, Pending), RunError> {
    let t_reached = logger.cursor.t_s;
    let (status, message) = status_of(outcome, t_reached);
    let level = if status == Status::Completed {
        Level::Info
    } else {
        Level::Error
    };
    let Produced {
        settle,
        ride,
        modal,
        timings,
        stats,
        last,
    } = produced;
    // The final state closes every channel, unless it was just sampled or is not finite.
    if let Some(state) = last
        .as_ref()
        .filter(|s| s.is_finite() && logger.cursor.last_sample_s.is_none_or(|t| s.t_s > t))
    {
        let mech = ride.as_ref().map_or(&p.mechanism, |r| &r.mechanism);
        let mut ws = Workspace::new(mech);
        crate::engine::evaluate(mech, state, &mut ws);
        logger.sample(mech, state, &ws, "end", ride.as_ref(), true)?;
    }
    // The stop reason goes to /log even if sampling failed; then the log is finished.
    let Logger {
        mut log, cursor, ..
    } = logger;
    if !modal.is_empty() {
        run_log::modal_attachments(&mut log, t_reached, &modal)?;
    }
    let _ = log.log(t_reached, level, &message);
    let payload = log.finish()?;
    let mut outputs = Pending::default();
    outputs.add_written(&mcap_path);
    let (file_bytes, crc32) = file_crc32(&partial).map_err(|source| RunError::Summary {
        path: partial.clone(),
        source,
    })?;
    let settle_integrator = settle.as_ref().map(|s| s.integrator.clone());
    let summary = RunSummary {
        scenario: scenario.name.clone(),
        run_id,
        status,
        message,
        t_end: t_reached,
        steps: cursor.steps,
        dt: p.dt_s,
        wall_s: wall,
        real_time_factor: if wall > 0.0 { t_reached / wall } else { 0.0 },
        mcap: mcap_path,
        settle,
        modal_tracks: crate::output::report::tracks_through(&modal),
        modal,
        ride: ride
            .as_ref()
            .and_then(|r| ride_metrics(&cursor.ride_samples, r.steady_from_s())),
        log: LogStats {
            file_bytes,
            crc32,
            payload_bytes: payload,
            samples: cursor.samples,
            writer_wall_s: timings.writer_s,
            bytes_per_simulated_s: if t_reached > 0.0 {
                file_bytes as f64 / t_reached
            } else {
                0.0
            },
        },
        integrator: stats,
        settle_integrator,
        timings,
    };
    Ok((summary, last.filter(State::is_finite), outputs))
}
/// The metrics of a ride's samples from `from_s` on; `None` without them.
fn ride_metrics(samples: &[RideSample], from_s: f64) -> Option<RideMetrics> {
    let k = samples.partition_point(|s| s.t_s < from_s);
    let window = &samples[k..];
    let n = window.len();
    if n < 2 {
        return None;
    }
    let acc: Vec<f64> = samples.iter().map(|s| s.accel_z_mps2).collect();
    let speed: Vec<f64> = window.iter().map(|s| s.speed_mps).collect();
    let duration_s = window[n - 1].t_s - window[0].t_s;
    let (accel_z_rms, weighted) = accel_metrics(&acc, k, (n - 1) as f64 / duration_s).ok()?;
    Some(RideMetrics {
        from_s: window[0].t_s,
        duration_s,
        samples: n,
        accel_z_rms,
        accel_z_rms_weighted_wk: weighted.map(|m| m.rms),
        mean_speed_mps: crate::signal::mean(&speed).ok()?,
    })
}
