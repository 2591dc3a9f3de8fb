//! `trackdyn run`: settle (a vehicle), then simulate `duration_s`, logging everything to
//! MCAP at the output rate; a summary JSON beside the log says how the run ended.
//!
//! Every exit path finishes the log: the normal end, a diverged state (the time and the
//! body), a panic inside the simulation (caught, status `failed`) and an interrupt (the
//! `stop` flag, set by SIGINT/SIGTERM: status `interrupted`). Nothing already computed is
//! lost: the log holds every sample up to the stop, the summary the settle report if the
//! settle finished.

use super::ride::Ride;
use super::run::SimError;
use super::settle::{SettleReport, check_finite, settle_observed, wheel_reports};
use super::study::{Prepared, modal_instant, span_report};
use super::{Rig, Scenario};
use crate::engine::energy::{Energy, Ledger};
use crate::engine::force::Power;
use crate::engine::force::drive::relative_spin_radps;
use crate::engine::integrator::IntegratorStats;
use crate::engine::{State, Vec3, Workspace};
use crate::input::InputError;
use crate::output::InstantReport;
use crate::output::atomic::{Pending, WriteError, partial_path};
use crate::output::mcap_log::{Level, LogError, McapLog};
use crate::output::ride_report::{
    MODAL_ATTACHMENT, MODAL_TRACKS_ATTACHMENT, RIDE_METADATA, ROAD_ATTACHMENT, accel_metrics,
};
use crate::output::{scene, signals};
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// How a run ended (docs/src/reference/outputs.md `status`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    Completed,
    Diverged,
    Interrupted,
    Failed,
}

/// The log's size and the writer's cost.
#[derive(Debug, Clone, Serialize)]
pub struct LogStats {
    pub file_bytes: u64,
    /// CRC-32 of the log file's bytes (hex): which log this summary describes.
    pub crc32: String,
    pub payload_bytes: u64,
    pub samples: u64,
    /// Wall time the simulation spent building messages and handing them to the writer
    /// thread [s].
    pub writer_wall_s: f64,
    pub bytes_per_simulated_s: f64,
}

/// `<name>.summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct RunSummary {
    pub scenario: String,
    /// The run's inputs (scenario and version) as an id, also in the log's
    /// `trackdyn.run` metadata: a summary and a log belong together when both match.
    pub run_id: String,
    pub status: Status,
    pub message: String,
    /// Simulated time reached, the settle included [s].
    pub t_end: f64,
    pub steps: u64,
    pub dt: f64,
    pub wall_s: f64,
    pub real_time_factor: f64,
    pub mcap: PathBuf,
    pub settle: Option<SettleReport>,
    pub modal: Vec<crate::output::InstantReport>,
    /// The chain modes followed through the modal instants (two or more) by MAC.
    pub modal_tracks: Vec<crate::modal::track::Track>,
    pub ride: Option<RideMetrics>,
    pub log: LogStats,
    /// The integrator of the settle and of the run after it (docs/src/reference/outputs.md `integrator`).
    pub integrator: Option<IntegratorStats>,
    pub settle_integrator: Option<IntegratorStats>,
    pub timings: Timings,
}

/// Wall time per stage [s] (docs/src/reference/outputs.md `timings`).
#[derive(Debug, Clone, Default, Serialize)]
pub struct Timings {
    pub settle_s: f64,
    /// The time loop after the settle, modal instants and the writer included.
    pub simulate_s: f64,
    pub modal_s: Vec<f64>,
    pub writer_s: f64,
}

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
}

/// Writes the samples of a run.
struct Logger<'a> {
    p: &'a Prepared,
    log: McapLog,
    /// `/tf` sampling: period and next time [s].
    pose_period_s: f64,
    next_pose_s: f64,
    /// JSON signal sampling: period and next time [s].
    signal_period_s: f64,
    next_signal_s: f64,
    steps: u64,
    /// Time of the last observed step's end [s]: the step's length for the ledger (the
    /// settle's relaxation grows its step) and the simulated time reached.
    t_s: f64,
    samples: u64,
    /// Time of the last sample written [s].
    last_sample_s: f64,
    writer: Duration,
    ledger: Ledger,
    stop: &'a AtomicBool,
    /// The hull's samples during a ride, for the ride metrics.
    ride_samples: Vec<RideSample>,
    /// Where samples are evaluated when the integrator's workspace is a step behind the
    /// state (the explicit scheme); `None` for the implicit one, whose workspace holds
    /// the accepted step's accelerations.
    sample_ws: Option<Workspace>,
    /// The log-size check, a simulated second in: the run's start and end [s]; `None`
    /// once done.
    size_check: Option<(f64, f64)>,
}

/// A run whose log would carry more message payload than this is warned about, with the
/// estimate, once its first simulated second shows the rate [bytes]: 4 GiB, beyond what a
/// viewer opens comfortably (`smoke_short` logs 1.2 MB of messages a simulated second,
/// 0.55 MB on disk).
const LOG_BUDGET_BYTES: f64 = 4.0 * (1u64 << 30) as f64;

/// One output sample of a ride.
#[derive(Debug, Clone, Copy)]
pub struct RideSample {
    pub t_s: f64,
    pub accel_z_mps2: f64,
    pub speed_mps: f64,
}

/// The first multiple of `period_s` after `t_s`: samples stay on the rate's grid however
/// long the steps before were. (Counting one period on from the last sample instead fell
/// behind during the settle's 8 ms steps, and the ride's first 3.5 s were then logged at
/// every 0.5 ms step, twice `signal_rate_hz`.)
fn next_sample_s(t_s: f64, period_s: f64) -> f64 {
    ((t_s / period_s).floor() + 1.0) * period_s
}

impl Logger<'_> {
    /// After each step: interrupt and divergence checks, then a sample if one is due.
    fn observe(
        &mut self,
        state: &State,
        ws: &Workspace,
        power: Power,
        phase: &str,
        ride: Option<&Ride>,
    ) -> Result<(), SimError> {
        self.steps += 1;
        self.ledger.record(power, state.t_s - self.t_s);
        self.t_s = state.t_s;
        if self.stop.load(Ordering::Relaxed) {
            return Err(SimError::Interrupted { t_s: state.t_s });
        }
        check_finite(&self.p.mechanism, state)?;
        // The clock is a sum of steps: over a long ride it drifts by 1e-10 s and more, so
        // the grid's comparisons allow a thousandth of the shorter period.
        let t = state.t_s + 1e-3 * self.signal_period_s.min(self.pose_period_s);
        let poses = t >= self.next_pose_s;
        if poses || t >= self.next_signal_s {
            if poses {
                self.next_pose_s = next_sample_s(t, self.pose_period_s);
            }
            self.next_signal_s = next_sample_s(t, self.signal_period_s);
            let started = Instant::now();
            // The explicit scheme's workspace holds the evaluation before its step: take
            // the sample's loads and accelerations at the sampled state itself.
            let mut own = self.sample_ws.take();
            if let Some(w) = own.as_mut() {
                let mech = ride.map_or(&self.p.mechanism, |r| &r.mechanism);
                crate::engine::evaluate(mech, state, w);
            }
            let result = self.sample(state, own.as_ref().unwrap_or(ws), phase, ride, poses);
            self.sample_ws = own;
            result.map_err(|e| SimError::Log(e.to_string()))?;
            self.writer += started.elapsed();
        }
        if let Some((start, end)) = self
            .size_check
            .filter(|&(start, _)| state.t_s >= start + 1.0)
        {
            self.size_check = None;
            let estimate = self.log.payload_so_far() as f64 / (state.t_s - start) * (end - start);
            if estimate > LOG_BUDGET_BYTES {
                let message = format!(
                    "the log will hold about {:.1} GB of messages by the run's end at {end:.1} s \
                     (budget {:.1} GB): lower output.rate_hz or signal_rate_hz, or shorten the run",
                    estimate / 1e9,
                    LOG_BUDGET_BYTES / 1e9
                );
                eprintln!("warning: {message}");
                let _ = self.log.log(state.t_s, Level::Warning, &message);
            }
        }
        Ok(())
    }

    fn sample(
        &mut self,
        state: &State,
        ws: &Workspace,
        phase: &str,
        ride: Option<&Ride>,
        poses: bool,
    ) -> Result<(), LogError> {
        let t = state.t_s;
        let mech = ride.map_or(&self.p.mechanism, |r| &r.mechanism);
        self.samples += 1;
        self.last_sample_s = t;
        if poses {
            self.log
                .write_typed("/tf", t, scene::frame_transforms(mech, state))?;
        }
        let energy = Energy::at(mech, state, &self.ledger);
        self.log.write_json(
            "/run",
            "trackdyn.Run",
            t,
            signals::Run::new(
                t,
                self.steps,
                self.p.dt_s,
                phase,
                &energy,
                ws.contact_totals.energy_j,
            ),
        )?;
        let Some(parts) = &self.p.vehicle else {
            return Ok(());
        };
        let hull = &state.bodies[parts.hull.0];
        let acceleration = ws.linear_acc[parts.hull.0];
        self.log.write_json(
            "/vehicle/hull",
            "trackdyn.Hull",
            t,
            signals::Hull::new(t, hull, &acceleration),
        )?;
        let sprockets: Vec<signals::SprocketSignal> = parts
            .sides
            .iter()
            .enumerate()
            .map(|(k, s)| signals::SprocketSignal {
                side: s.name.to_string(),
                // About the sprocket's own axle (its body y), as the drive measures it.
                omega_radps: ride.map_or_else(
                    || {
                        let axle = state.bodies[s.sprocket.0].orientation * Vec3::y();
                        relative_spin_radps(state, s.sprocket, parts.hull, &axle)
                    },
                    |r| r.mechanism.drives[k].relative_speed_radps(state),
                ),
                // The hold's pin torque while parked, the drive's on a ride (both about +y).
                torque_nm: ride.map_or_else(
                    || mech.bushings[s.sprocket_joint].response(state).torque_nm.z,
                    |r| r.mechanism.drives[k].torque_nm(state),
                ),
            })
            .collect();
        let speed = hull.velocity_mps.dot(&(hull.orientation * Vec3::x()));
        let target = ride.map_or(0.0, |r| r.target_mps(state));
        if ride.is_some() {
            self.ride_samples.push(RideSample {
                t_s: t,
                accel_z_mps2: acceleration.z,
                speed_mps: speed,
            });
        }
        self.log.write_json(
            "/drive",
            "trackdyn.Drive",
            t,
            signals::Drive {
                t,
                target_speed_mps: target,
                speed_mps: speed,
                sprockets,
            },
        )?;
        let sides = parts
            .sides
            .iter()
            .map(|s| signals::SideSpans {
                side: s.name.to_string(),
                spans: s
                    .layout
                    .vertical_spans
                    .iter()
                    .map(|sp| signals::SpanTension {
                        index: sp.index,
                        tension_n: span_report(mech, state, sp).tension_n,
                    })
                    .collect(),
            })
            .collect();
        self.log.write_json(
            "/track/spans",
            "trackdyn.TrackSpans",
            t,
            signals::TrackSpans { t, sides },
        )?;
        let wheels = parts
            .sides
            .iter()
            .flat_map(|s| wheel_reports(mech, state, ws, s))
            .collect();
        self.log.write_json(
            "/wheels",
            "trackdyn.Wheels",
            t,
            signals::Wheels { t, wheels },
        )
    }
}

/// Runs `scenario`, writing `out_dir/<name>.mcap` and `out_dir/<name>.summary.json`;
/// returns the summary and the last finite state (the one logged last on `/tf`).
pub fn run(
    scenario: &Scenario,
    out_dir: &Path,
    stop: &AtomicBool,
) -> Result<(RunSummary, Option<State>), RunError> {
    let (summary, last, mut outputs) = simulate(scenario, out_dir, stop)?;
    let path = out_dir.join(format!("{}.summary.json", scenario.name));
    let text = serde_json::to_string_pretty(&summary).expect("the summary serializes");
    outputs.write(&path, text.as_bytes())?;
    outputs.commit()?;
    Ok((summary, last))
}

/// [`run`] without the summary: the log is left complete under its partial name, in the
/// returned set, for the caller to add its files to and commit (`output::atomic`).
pub fn simulate(
    scenario: &Scenario,
    out_dir: &Path,
    stop: &AtomicBool,
) -> Result<(RunSummary, Option<State>, Pending), RunError> {
    let output = scenario.output.clone().ok_or_else(|| {
        InputError::invalid(
            &scenario.file,
            "output",
            "`trackdyn run` needs an output section, e.g. `output: (rate_hz: 100.0)`",
        )
    })?;
    let scenario = &super::target::resolve(scenario)?;
    let p = scenario.prepare()?;
    std::fs::create_dir_all(out_dir).map_err(|source| RunError::Summary {
        path: out_dir.to_owned(),
        source,
    })?;
    let mcap_path = out_dir.join(format!("{}.mcap", scenario.name));
    let partial = partial_path(&mcap_path);
    let run_id = run_id(scenario);
    let mut log = McapLog::create(&partial)?;
    log.metadata(
        RUN_METADATA,
        [
            ("run_id", run_id.clone()),
            ("scenario", scenario.name.clone()),
            ("version", env!("CARGO_PKG_VERSION").to_string()),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect(),
    )?;
    log.write_typed("/scene", 0.0, scene::scene(&p.mechanism, 0.0))?;
    if let Rig::Vehicle(rig) = &scenario.rig {
        let hull = p
            .vehicle
            .as_ref()
            .map_or(Vec3::zeros(), |v| p.initial.bodies[v.hull.0].position_m);
        match &rig.road_built {
            None => log.write_typed("/road", 0.0, scene::flat_road(rig.ground_z_m, &hull, 0.0))?,
            Some(road) => {
                // The road the vehicle can reach, as the contacts see it: a 400 km road
                // drawn whole took 5 GB and wrote 1.7 GB for a 2.5 s run.
                let (x0, x1) = reach_m(scenario, road.extent_m(), hull.x);
                let height = |x: f64, y: f64| rig.ground_z_m + road.height(x, y);
                let xs: Vec<f64> = (0..=((x1 - x0) / 0.1).ceil() as usize)
                    .map(|i| x0 + 0.1 * i as f64)
                    .collect();
                let half = road.half_track_width_m() + 1.0;
                log.write_typed("/road", 0.0, scene::road_mesh(&xs, half, 9, &height, 0.0))?;
                let dx = road.spacing_m().clamp(0.005, 0.05);
                let profile = road.profile(x0, x1, dx);
                let mut csv = String::from("x_m,z_left_m,z_right_m\n");
                for ((x, l), r) in profile
                    .x_m
                    .iter()
                    .zip(&profile.z_left_m)
                    .zip(&profile.z_right_m)
                {
                    csv.push_str(&format!("{x},{l},{r}\n"));
                }
                log.attach(0.0, ROAD_ATTACHMENT, "text/csv", csv.into_bytes())?;
            }
        }
    }
    log.log(
        0.0,
        Level::Info,
        &format!(
            "run of `{}` started: step {:.3e} s, output {} Hz",
            scenario.name, p.dt_s, output.rate_hz
        ),
    )?;
    let mut logger = Logger {
        p: &p,
        log,
        pose_period_s: 1.0 / output.rate_hz,
        next_pose_s: 0.0,
        signal_period_s: 1.0 / output.signal_rate_hz.unwrap_or(output.rate_hz),
        next_signal_s: 0.0,
        steps: 0,
        t_s: p.initial.t_s,
        samples: 0,
        last_sample_s: f64::NEG_INFINITY,
        writer: Duration::ZERO,
        ledger: Ledger::default(),
        stop,
        ride_samples: Vec::new(),
        sample_ws: matches!(
            p.step,
            crate::engine::integrator::StepSection::Explicit { .. }
        )
        .then(|| Workspace::new(&p.mechanism)),
        size_check: Some((
            p.initial.t_s,
            p.initial.t_s
                + scenario.settle.duration_s
                + scenario.settle.dynamics_s
                + scenario.duration_s,
        )),
    };
    let started = Instant::now();
    let mut settle: Option<SettleReport> = None;
    let mut t_end = 0.0;
    let mut last: Option<State> = None;
    let mut ride: Option<Ride> = None;
    let mut modal: Vec<InstantReport> = Vec::new();
    let mut timings = Timings::default();
    let mut stats: Option<IntegratorStats> = None;
    let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(
        || -> Result<(), SimError> {
            let mut state = if p.vehicle.is_some() {
                let (state, report) =
                    settle_observed(&scenario.name, &p, &scenario.settle, &mut |s, ws, power| {
                        logger.observe(s, ws, power, "settle", None)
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
                settle = Some(report);
                state
            } else {
                p.initial.clone()
            };
            t_end = state.t_s;
            timings.settle_s = started.elapsed().as_secs_f64();
            ride = scenario.ride(&p, &mut state);
            if let Some(r) = &ride {
                let teeth = p
                    .mechanism
                    .contact
                    .as_ref()
                    .and_then(|c| c.wheels.iter().find_map(|w| w.teeth.map(|t| t.count)));
                let pairs = [
                    ("scenario", scenario.name.clone()),
                    ("ride_start_s", r.t0_s.to_string()),
                    ("steady_from_s", r.steady_from_s().to_string()),
                    ("teeth", teeth.map_or(String::new(), |n| n.to_string())),
                ];
                logger
                    .log
                    .metadata(
                        RIDE_METADATA,
                        pairs.into_iter().map(|(k, v)| (k.to_string(), v)).collect(),
                    )
                    .map_err(|e| SimError::Log(e.to_string()))?;
            }
            let phase = if ride.is_some() { "ride" } else { "run" };
            let mut integ = p.integrator();
            let mut ws = Workspace::new(&p.mechanism);
            let (start, end) = (state.t_s, state.t_s + scenario.duration_s);
            let mut instants = scenario.modal.instants_s.clone();
            instants.sort_by(f64::total_cmp);
            let mut instants = instants.into_iter().peekable();
            let result = (|| {
                loop {
                    while let Some(t) = instants.next_if(|&t| start + t <= state.t_s + 0.5 * p.dt_s)
                    {
                        let mech = ride.as_ref().map_or(&p.mechanism, |r| &r.mechanism);
                        let modal_started = Instant::now();
                        let result = modal_instant(scenario, mech, &state, &p);
                        timings.modal_s.push(modal_started.elapsed().as_secs_f64());
                        match result {
                            Ok(mut report) => {
                                report.t = t;
                                modal.push(report);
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
                    if state.t_s + 0.5 * p.dt_s >= end {
                        break;
                    }
                    let power = match &mut ride {
                        Some(r) => r.step(integ.as_mut(), &mut state, &mut ws)?,
                        None => integ.step(&p.mechanism, &mut state, &mut ws)?,
                    };
                    t_end = state.t_s;
                    stats = Some(integ.stats());
                    logger.observe(&state, &ws, power, phase, ride.as_ref())?;
                    super::progress::report(phase, state.t_s - start, end - start);
                }
                Ok(())
            })();
            last = Some(state);
            result
        },
    ));
    let wall = started.elapsed().as_secs_f64();
    timings.simulate_s = wall - timings.settle_s;
    timings.writer_s = logger.writer.as_secs_f64();
    let t_reached = logger.t_s;
    let (status, message) = match outcome {
        Ok(Ok(())) => (
            Status::Completed,
            format!("completed {:.3} s of simulated time", t_end.max(t_reached)),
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
    };
    let level = if status == Status::Completed {
        Level::Info
    } else {
        Level::Error
    };
    // The final state closes every channel, unless it was just sampled or is not finite.
    if let Some(state) = last
        .as_ref()
        .filter(|s| s.is_finite() && s.t_s > logger.last_sample_s)
    {
        let mech = ride.as_ref().map_or(&p.mechanism, |r| &r.mechanism);
        let mut ws = Workspace::new(mech);
        crate::engine::evaluate(mech, state, &mut ws);
        logger.sample(state, &ws, "end", ride.as_ref(), true)?;
    }
    // The stop reason goes to /log even if sampling failed; then the log is finished.
    let (samples, writer_s) = (logger.samples, logger.writer.as_secs_f64());
    let logger_ride_samples = std::mem::take(&mut logger.ride_samples);
    let mut log = logger.log;
    if !modal.is_empty() {
        let json = serde_json::to_vec(&modal).expect("modal reports serialize");
        log.attach(t_reached, MODAL_ATTACHMENT, "application/json", json)?;
        // The tracking `modal` prints, for `ride-report` (the log carries no signatures).
        let tracks = crate::output::report::tracks_through(&modal);
        let attachment = crate::output::report::TracksAttachment {
            gaps: crate::output::report::track_gaps(&modal, &tracks),
            tracks,
        };
        let json = serde_json::to_vec(&attachment).expect("tracks serialize");
        log.attach(t_reached, MODAL_TRACKS_ATTACHMENT, "application/json", json)?;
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
        steps: logger.steps,
        dt: p.dt_s,
        wall_s: wall,
        real_time_factor: if wall > 0.0 { t_reached / wall } else { 0.0 },
        mcap: mcap_path,
        settle,
        modal_tracks: crate::output::report::tracks_through(&modal),
        modal,
        ride: ride
            .as_ref()
            .and_then(|r| ride_metrics(&logger_ride_samples, r.steady_from_s())),
        log: LogStats {
            file_bytes,
            crc32,
            payload_bytes: payload,
            samples,
            writer_wall_s: writer_s,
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

/// The stretch of road `[x0, x1]` (within the road's `extent`) a vehicle starting at
/// `hull_x` can reach in the run: 10 m behind it to 10 m past the farthest it can go at
/// twice the drive's top target speed (the drive overshoots a step in its target by
/// much less), the whole road's extent clipped to that.
fn reach_m(scenario: &Scenario, extent: (f64, f64), hull_x: f64) -> (f64, f64) {
    let top_mps = scenario.drive.as_ref().map_or(0.0, |d| {
        d.target_mps
            .iter()
            .map(|&(_, v)| v.abs())
            .fold(0.0, f64::max)
    });
    let ahead = 2.0 * top_mps * (scenario.duration_s + scenario.settle.dynamics_s);
    let (lo, hi) = (hull_x - ahead - 10.0, hull_x + ahead + 10.0);
    (
        extent.0.max(lo).min(hull_x - 10.0),
        extent.1.min(hi).max(hull_x + 10.0),
    )
}

/// The log's metadata record naming its run (`run_id`, `scenario`, `version`).
pub const RUN_METADATA: &str = "trackdyn.run";

/// An id of the run's inputs: the CRC-32 of the resolved scenario (its JSON) and the
/// program's version. The same inputs give the same log (runs are deterministic), so the
/// id names the log a summary was written with.
pub fn run_id(scenario: &Scenario) -> String {
    let mut h = crc32fast::Hasher::new();
    h.update(env!("CARGO_PKG_VERSION").as_bytes());
    h.update(&serde_json::to_vec(scenario).unwrap_or_default());
    format!("{:08x}", h.finalize())
}

/// The size [bytes] and CRC-32 (hex) of the file at `path`, read in pieces.
pub fn file_crc32(path: &Path) -> std::io::Result<(u64, String)> {
    use std::io::Read;
    let mut f = std::fs::File::open(path)?;
    let (mut h, mut buf, mut n) = (crc32fast::Hasher::new(), vec![0u8; 1 << 16], 0u64);
    loop {
        match f.read(&mut buf)? {
            0 => break,
            k => {
                h.update(&buf[..k]);
                n += k as u64;
            }
        }
    }
    Ok((n, format!("{:08x}", h.finalize())))
}

/// The `ride` block of the summary: the hull's vertical acceleration and speed after
/// the speed ramp (the window `trackdyn ride-report` analyses).
#[derive(Debug, Clone, Serialize)]
pub struct RideMetrics {
    /// Start of the window, log time [s].
    pub from_s: f64,
    pub duration_s: f64,
    pub samples: usize,
    /// RMS of the CG vertical acceleration, mean removed [m/s²].
    pub accel_z_rms: f64,
    /// ISO 2631-1 Wk-weighted RMS (`None` if the signal rate is below the weighting's).
    pub accel_z_rms_weighted_wk: Option<f64>,
    pub mean_speed_mps: f64,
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
