//! The samples of a run: after each step the interrupt and divergence checks, then, on
//! the output rates' grids, `/tf` and the JSON signal channels, evaluated at the sampled
//! state with the mechanism that was integrated over the step (the settle's held
//! sprockets, the ride's drives).

use super::ride::Ride;
use super::settle::wheel_reports;
use super::study::{Prepared, span_report};
use crate::engine::energy::{Energy, Ledger};
use crate::engine::force::drive::relative_spin_radps;
use crate::engine::{Mechanism, State, Vec3, Workspace};
use crate::output::mcap_log::{Level, LogError, McapLog};
use crate::output::{scene, signals};
use crate::sim::{SimError, Stepped};
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// A run whose log would carry more message payload than this is warned about, with the
/// estimate, once its first simulated second shows the rate [bytes]: 4 GiB, beyond what a
/// viewer opens comfortably (`smoke_short` logs 1.2 MB of messages a simulated second,
/// 0.55 MB on disk).
const LOG_BUDGET_BYTES: f64 = 4.0 * (1u64 << 30) as f64;

/// One output sample of a ride.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
pub struct RideSample {
    pub t_s: f64,
    pub accel_z_mps2: f64,
    pub speed_mps: f64,
}

/// Where the logger stands: what a checkpoint keeps of it.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
pub struct Cursor {
    /// The next `/tf` and JSON signal sample times [s].
    pub next_pose_s: f64,
    pub next_signal_s: f64,
    /// Steps observed.
    pub steps: u64,
    /// Time of the last observed step's end [s]: the step's length for the ledger (the
    /// settle's relaxation grows its step) and the simulated time reached.
    pub t_s: f64,
    pub samples: u64,
    /// Time of the last sample written [s].
    pub last_sample_s: Option<f64>,
    pub ledger: Ledger,
    /// The hull's samples during a ride, for the ride metrics.
    pub ride_samples: Vec<RideSample>,
    /// The log-size check, a simulated second in: the run's start and end [s]; `None`
    /// once done.
    pub size_check: Option<(f64, f64)>,
}

impl Cursor {
    /// At the start of a run from `t0_s` to `t_end_s`.
    pub fn start(t0_s: f64, t_end_s: f64) -> Self {
        Self {
            next_pose_s: 0.0,
            next_signal_s: 0.0,
            steps: 0,
            t_s: t0_s,
            samples: 0,
            last_sample_s: None,
            ledger: Ledger::default(),
            ride_samples: Vec::new(),
            size_check: Some((t0_s, t_end_s)),
        }
    }
}

/// Writes the samples of a run.
pub struct Logger<'a> {
    pub p: &'a Prepared,
    pub log: McapLog,
    /// `/tf` and JSON signal sampling periods [s].
    pose_period_s: f64,
    signal_period_s: f64,
    pub cursor: Cursor,
    /// Wall time spent sampling.
    pub writer: Duration,
    stop: &'a AtomicBool,
    /// Where each sample is evaluated: one call of `f` at the sampled state. The
    /// integrator's workspace is not that: the explicit scheme's holds the evaluation
    /// before its step, generalized-α's its accelerations beside the forces of Newton's
    /// last iterate. (Always there: taken while a sample borrows the logger.)
    sample_ws: Option<Workspace>,
}

/// The first multiple of `period_s` after `t_s`: samples stay on the rate's grid however
/// long the steps before were. (Counting one period on from the last sample instead fell
/// behind during the settle's 8 ms steps, and the ride's first 3.5 s were then logged at
/// every 0.5 ms step, twice `signal_rate_hz`.)
fn next_sample_s(t_s: f64, period_s: f64) -> f64 {
    ((t_s / period_s).floor() + 1.0) * period_s
}

impl<'a> Logger<'a> {
    pub fn new(
        p: &'a Prepared,
        log: McapLog,
        (pose_period_s, signal_period_s): (f64, f64),
        cursor: Cursor,
        stop: &'a AtomicBool,
    ) -> Self {
        Self {
            p,
            log,
            pose_period_s,
            signal_period_s,
            cursor,
            writer: Duration::ZERO,
            stop,
            sample_ws: Some(Workspace::new(&p.mechanism)),
        }
    }

    /// After each step: the ledger, a sample if one is due, then the interrupt check (so
    /// an interrupted run's last step is observed whole, as a checkpoint needs it).
    /// `phase` names it in `/run`.
    pub fn observe(
        &mut self,
        step: &Stepped,
        phase: &str,
        ride: Option<&Ride>,
    ) -> Result<(), SimError> {
        let Stepped {
            mech, state, power, ..
        } = *step;
        let c = &mut self.cursor;
        c.steps += 1;
        c.ledger.record(power, step.h_s);
        c.t_s = state.t_s;
        // The clock is a sum of steps: over a long ride it drifts by 1e-10 s and more, so
        // the grid's comparisons allow a thousandth of the shorter period.
        let t = state.t_s + 1e-3 * self.signal_period_s.min(self.pose_period_s);
        let poses = t >= c.next_pose_s;
        if poses || t >= c.next_signal_s {
            if poses {
                c.next_pose_s = next_sample_s(t, self.pose_period_s);
            }
            c.next_signal_s = next_sample_s(t, self.signal_period_s);
            let started = Instant::now();
            let mut ws = self
                .sample_ws
                .take()
                .expect("the logger's sample workspace");
            crate::engine::evaluate(mech, state, &mut ws);
            let result = self.sample(mech, state, &ws, phase, ride, poses);
            self.sample_ws = Some(ws);
            result.map_err(|e| SimError::Log(e.to_string()))?;
            self.writer += started.elapsed();
        }
        self.check_size(state.t_s);
        if self.stop.load(Ordering::Relaxed) {
            return Err(SimError::Interrupted { t_s: state.t_s });
        }
        Ok(())
    }

    /// Warns once, a simulated second in, if the log is on its way past the budget.
    fn check_size(&mut self, t_s: f64) {
        let Some((start, end)) = self
            .cursor
            .size_check
            .filter(|&(start, _)| t_s >= start + 1.0)
        else {
            return;
        };
        self.cursor.size_check = None;
        let estimate = self.log.payload_so_far() as f64 / (t_s - start) * (end - start);
        if estimate > LOG_BUDGET_BYTES {
            let message = format!(
                "the log will hold about {:.1} GB of messages by the run's end at {end:.1} s \
                 (budget {:.1} GB): lower output.rate_hz or signal_rate_hz, or shorten the run",
                estimate / 1e9,
                LOG_BUDGET_BYTES / 1e9
            );
            eprintln!("warning: {message}");
            let _ = self.log.log(t_s, Level::Warning, &message);
        }
    }

    /// Every channel at `state`, `ws` evaluated there with `mech`.
    pub fn sample(
        &mut self,
        mech: &Mechanism,
        state: &State,
        ws: &Workspace,
        phase: &str,
        ride: Option<&Ride>,
        poses: bool,
    ) -> Result<(), LogError> {
        let t = state.t_s;
        self.cursor.samples += 1;
        self.cursor.last_sample_s = Some(t);
        if poses {
            self.log
                .write_typed("/tf", t, scene::frame_transforms(mech, state))?;
        }
        let energy = Energy::at(mech, state, &self.cursor.ledger);
        self.log.write_json(
            "/run",
            "trackdyn.Run",
            t,
            signals::Run::new(
                t,
                self.cursor.steps,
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
                // The hold's pin torque while parked (zero for a free sprocket), the
                // drive's on a ride (both about +y).
                torque_nm: ride.map_or_else(
                    || mech.bushings[s.sprocket_joint].response(state).torque_nm.z,
                    |r| r.mechanism.drives[k].torque_nm(state),
                ),
            })
            .collect();
        let speed = hull.velocity_mps.dot(&(hull.orientation * Vec3::x()));
        let target = ride.map_or(0.0, |r| r.target_mps(state));
        if ride.is_some() {
            self.cursor.ride_samples.push(RideSample {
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
