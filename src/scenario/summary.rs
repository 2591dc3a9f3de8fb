//! What `trackdyn run` writes beside its log: `<name>.summary.json`, how the run ended
//! and what it measured (docs/src/reference/outputs.md), and the ids that tie a summary
//! to its log.

use super::Scenario;
use super::settle::SettleReport;
use crate::engine::integrator::IntegratorStats;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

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
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Timings {
    pub settle_s: f64,
    /// The time loop after the settle, modal instants and the writer included.
    pub simulate_s: f64,
    pub modal_s: Vec<f64>,
    pub writer_s: f64,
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
