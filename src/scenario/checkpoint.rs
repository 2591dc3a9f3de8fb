//! A run's checkpoint (`trackdyn run --checkpoint-every`, `--resume`): everything the
//! rest of the run depends on, so that a resumed run takes the steps the uninterrupted
//! one would have and writes the same messages and summary — the state (velocities at
//! the positions' instant, whatever the scheme), the integrator's memory, the ride's
//! clock origin and tensioner locks, the logger's cursor and energy ledger, the settle
//! report and the modal instants already analysed, the main phase's clock, and how
//! many records of the log precede it. It is JSON (numbers read back bit for bit), versioned, and names the
//! inputs it belongs to by content hashes.

use super::logger::Cursor;
use super::ride::RideStart;
use super::settle::SettleReport;
use super::summary::Timings;
use super::target::TensionMatch;
use super::{Rig, Scenario};
use crate::engine::State;
use crate::engine::integrator::IntegratorMemory;
use crate::output::InstantReport;
use crate::sim::Clock;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The checkpoint file's layout; a file of another is refused.
pub const FORMAT: u32 = 2;

/// The inputs a checkpoint belongs to: a resume with any other is refused.
#[derive(Debug, Clone, PartialEq, Eq, Deserialize, Serialize)]
pub struct Inputs {
    pub trackdyn_version: String,
    pub scenario: String,
    /// CRC-32 of the scenario as loaded (its JSON, overrides applied, targets unsolved).
    pub scenario_hash: String,
    /// CRC-32 of the vehicle model (its JSON) and of the road file's bytes, if any.
    pub model_hash: Option<String>,
    pub road_hash: Option<String>,
}

impl Inputs {
    pub fn of(scenario: &Scenario) -> Self {
        let crc = |bytes: &[u8]| format!("{:08x}", crc32fast::hash(bytes));
        let (model_hash, road_hash) = match &scenario.rig {
            Rig::Vehicle(rig) => (
                serde_json::to_vec(&rig.model().1).ok().map(|j| crc(&j)),
                rig.road
                    .as_ref()
                    .and_then(|p| std::fs::read(p).ok())
                    .map(|b| crc(&b)),
            ),
            Rig::StraightChain(_) => (None, None),
        };
        Self {
            trackdyn_version: env!("CARGO_PKG_VERSION").to_string(),
            scenario: scenario.name.clone(),
            scenario_hash: crc(&serde_json::to_vec(scenario).unwrap_or_default()),
            model_hash,
            road_hash,
        }
    }

    /// What differs between the checkpoint's inputs (`self`) and the run's (`now`).
    fn differences(&self, now: &Self) -> Vec<String> {
        let mut out = Vec::new();
        let mut cmp = |what: &str, a: &dyn std::fmt::Debug, b: &dyn std::fmt::Debug, same: bool| {
            if !same {
                out.push(format!("{what}: {a:?} in the checkpoint, {b:?} now"));
            }
        };
        cmp(
            "trackdyn version",
            &self.trackdyn_version,
            &now.trackdyn_version,
            self.trackdyn_version == now.trackdyn_version,
        );
        cmp(
            "scenario",
            &self.scenario,
            &now.scenario,
            self.scenario == now.scenario,
        );
        cmp(
            "scenario content (hash)",
            &self.scenario_hash,
            &now.scenario_hash,
            self.scenario_hash == now.scenario_hash,
        );
        cmp(
            "model content (hash)",
            &self.model_hash,
            &now.model_hash,
            self.model_hash == now.model_hash,
        );
        cmp(
            "road file (hash)",
            &self.road_hash,
            &now.road_hash,
            self.road_hash == now.road_hash,
        );
        out
    }
}

/// A modal instant analysed before the checkpoint, with its modes' upper-run signatures
/// (which its JSON leaves out and the tracking of modes through the instants reads).
#[derive(Debug, Clone, Deserialize, Serialize)]
pub struct ModalDone {
    pub report: InstantReport,
    pub signatures: Vec<Vec<f64>>,
}

impl ModalDone {
    pub fn of(report: &InstantReport) -> Self {
        Self {
            report: report.clone(),
            signatures: report.modes.iter().map(|m| m.signature.clone()).collect(),
        }
    }

    pub fn into_report(self) -> InstantReport {
        let mut r = self.report;
        for (m, s) in r.modes.iter_mut().zip(self.signatures) {
            m.signature = s;
        }
        r
    }
}

#[derive(Debug, Clone, Deserialize, Serialize)]
pub struct Checkpoint {
    pub format: u32,
    pub inputs: Inputs,
    pub run_id: String,
    /// The tensioner force a target tension was solved for.
    pub tension_match: Option<TensionMatch>,
    pub settle: Option<SettleReport>,
    /// `None`: a parked run.
    pub ride: Option<RideStart>,
    pub state: State,
    pub integrator: IntegratorMemory,
    pub cursor: Cursor,
    pub modal: Vec<ModalDone>,
    /// Wall time spent before the checkpoint, per stage [s].
    pub timings: Timings,
    /// Records of the log written before it.
    pub log_records: u64,
    /// The clock of the run's main phase (after the settle): its start and the ticks
    /// taken.
    pub clock: Clock,
    /// Of the scenario's modal instants (sorted), how many were analysed before.
    pub instants_done: usize,
}

#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    #[error("cannot read the checkpoint {}: {source}", path.display())]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: not a trackdyn checkpoint: {reason}", path.display())]
    Malformed { path: PathBuf, reason: String },
    #[error(
        "{}: a checkpoint of format {found}, this trackdyn reads format {FORMAT}",
        path.display()
    )]
    Format { path: PathBuf, found: u32 },
    #[error("{}: the checkpoint belongs to other inputs: {}", path.display(), differences.join("; "))]
    Mismatch {
        path: PathBuf,
        differences: Vec<String>,
    },
    #[error("{}: {what}", path.display())]
    Unusable { path: PathBuf, what: String },
}

/// `<out>/<name>.checkpoint`.
pub fn path_in(out_dir: &Path, scenario: &Scenario) -> PathBuf {
    out_dir.join(format!("{}.checkpoint", scenario.name))
}

impl Checkpoint {
    /// Reads the checkpoint at `path` for `scenario`, refusing one of another format or
    /// of other inputs.
    pub fn read(path: &Path, scenario: &Scenario) -> Result<Self, CheckpointError> {
        let text = std::fs::read(path).map_err(|source| CheckpointError::Read {
            path: path.to_owned(),
            source,
        })?;
        let malformed = |reason: String| CheckpointError::Malformed {
            path: path.to_owned(),
            reason,
        };
        #[derive(Deserialize)]
        struct Head {
            format: u32,
        }
        let head: Head = serde_json::from_slice(&text).map_err(|e| malformed(e.to_string()))?;
        if head.format != FORMAT {
            return Err(CheckpointError::Format {
                path: path.to_owned(),
                found: head.format,
            });
        }
        let checkpoint: Self =
            serde_json::from_slice(&text).map_err(|e| malformed(e.to_string()))?;
        let differences = checkpoint.inputs.differences(&Inputs::of(scenario));
        if !differences.is_empty() {
            return Err(CheckpointError::Mismatch {
                path: path.to_owned(),
                differences,
            });
        }
        Ok(checkpoint)
    }

    pub fn to_json(&self) -> Vec<u8> {
        serde_json::to_vec(self).expect("a checkpoint of finite numbers serializes")
    }
}
