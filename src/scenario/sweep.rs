//! `trackdyn sweep`: one scenario run once per case of its `sweep` section, cases in
//! parallel (one rayon task each; a case itself stays single-threaded, so it gives the
//! same bytes as when run alone), shardable over machines.
//!
//! Each case writes, under the output folder:
//! - `<case>.mcap`, the run's log;
//! - `<case>.summary.json`, the run's summary without the wall-clock figures, so that it
//!   is the same for the same inputs, whatever ran beside it;
//! - `<case>.timings.json`, those figures (wall time, real-time factor, stages);
//! - `<case>.signatures.json`, the modes' upper-run signatures for mode tracking;
//! - `<case>.case.json`, the case's place in the sweep (for `sweep-merge`).
//!
//! The comparison table and plots are then built from those files alone
//! ([`crate::output::sweep_report`]), so a merged sharded sweep equals the unsharded one.

use super::Scenario;
use super::overrides::{Override, SetValue};
use super::progress::Progress;
use super::runner::{self, RunError, RunSummary, Status};
use crate::input::{Checker, InputError};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

/// Cases of one sweep, at most (each is a whole run).
pub const MAX_CASES: usize = 10_000;

/// The `sweep` section of a scenario file.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSection {
    pub parameters: Vec<Parameter>,
    /// `Zip`: case i takes every parameter's value i (lists of one length); `Grid`: every
    /// combination, the last parameter varying fastest.
    #[serde(default)]
    pub combine: Combine,
    /// Case names (file names of the case outputs), one per case; default: from the
    /// values (`tensioner_force_n-15000`).
    #[serde(default)]
    pub names: Vec<String>,
    /// Harmonics tracked through the cases, per family (the study reports 1–5).
    #[serde(default = "five")]
    pub max_harmonic: usize,
}

fn five() -> usize {
    5
}

/// One swept parameter.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Parameter {
    /// An override path ([`super::overrides`]).
    pub path: String,
    pub values: Vec<SetValue>,
    /// Axis label of the plots, with its unit (`tensioner force [kN]`); default: the path.
    #[serde(default)]
    pub label: Option<String>,
    /// Plots show the value times this (`1e-3` for N → kN); default 1.
    #[serde(default)]
    pub plot_scale: Option<f64>,
}

#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, Serialize)]
pub enum Combine {
    #[default]
    Zip,
    Grid,
}

/// One case of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Case {
    pub index: usize,
    pub name: String,
    /// (path, value) per parameter.
    pub values: Vec<(String, SetValue)>,
}

impl SweepSection {
    pub fn check(&self, c: &mut Checker) {
        if self.parameters.is_empty() {
            c.fail("sweep.parameters", "must name at least one parameter");
        }
        for (i, p) in self.parameters.iter().enumerate() {
            if p.values.is_empty() {
                c.fail(format!("sweep.parameters[{i}].values"), "must not be empty");
            }
            if let Some(s) = p.plot_scale {
                c.positive(&format!("sweep.parameters[{i}].plot_scale"), s);
            }
        }
        if self.combine == Combine::Zip
            && let Some(n) = self.parameters.first().map(|p| p.values.len())
        {
            for (i, p) in self.parameters.iter().enumerate() {
                if p.values.len() != n {
                    c.fail(
                        format!("sweep.parameters[{i}].values"),
                        format!(
                            "Zip needs lists of one length: parameter 0 has {n} values, this one {}",
                            p.values.len()
                        ),
                    );
                }
            }
        }
        if self.max_harmonic == 0 {
            c.fail("sweep.max_harmonic", "must be at least 1");
        }
        // A grid multiplies its lists: bound it before anything counts or lists the cases.
        let grid = self
            .parameters
            .iter()
            .try_fold(1usize, |n, p| n.checked_mul(p.values.len()));
        if self.combine == Combine::Grid && grid.is_none_or(|n| n > MAX_CASES) {
            c.fail(
                "sweep.combine",
                format!(
                    "a Grid of {} cases, at most {MAX_CASES}",
                    grid.map_or("more than usize::MAX".to_string(), |n| n.to_string())
                ),
            );
            return;
        }
        let n = self.count();
        if !self.names.is_empty() && self.names.len() != n {
            c.fail(
                "sweep.names",
                format!(
                    "must name every case: {n} cases, {} names",
                    self.names.len()
                ),
            );
        }
        for (i, name) in self.names.iter().enumerate() {
            if !file_safe(name) {
                c.fail(
                    format!("sweep.names[{i}]"),
                    format!("`{name}`: a case name is a file name: letters, digits, `-`, `_`, `.`"),
                );
            }
            if self.names[..i].contains(name) {
                c.fail(
                    format!("sweep.names[{i}]"),
                    format!("`{name}` names two cases"),
                );
            }
        }
    }

    /// How many cases the sweep has.
    pub fn count(&self) -> usize {
        match self.combine {
            Combine::Zip => self.parameters.first().map_or(0, |p| p.values.len()),
            Combine::Grid => self.parameters.iter().map(|p| p.values.len()).product(),
        }
    }

    /// The cases, in order.
    pub fn cases(&self) -> Vec<Case> {
        (0..self.count())
            .map(|index| {
                let mut rest = index;
                let mut values: Vec<(String, SetValue)> = Vec::new();
                for p in self.parameters.iter().rev() {
                    let k = match self.combine {
                        Combine::Zip => index,
                        Combine::Grid => {
                            let k = rest % p.values.len();
                            rest /= p.values.len();
                            k
                        }
                    };
                    values.push((p.path.clone(), p.values[k].clone()));
                }
                values.reverse();
                let name = self.names.get(index).cloned().unwrap_or_else(|| {
                    values
                        .iter()
                        .map(|(path, v)| format!("{}-{}", leaf(path), v))
                        .map(|s| s.replace(|c: char| !file_safe_char(c), "_"))
                        .collect::<Vec<_>>()
                        .join("__")
                });
                Case {
                    index,
                    name,
                    values,
                }
            })
            .collect()
    }
}

/// The last field name of a path (`rig.Vehicle.tensioner_force_n` → `tensioner_force_n`).
pub fn leaf(path: &str) -> &str {
    path.rsplit('.').next().unwrap_or(path)
}

fn file_safe_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.')
}

fn file_safe(name: &str) -> bool {
    !name.is_empty() && !name.starts_with('.') && name.chars().all(file_safe_char)
}

/// `--shard K/N`: the cases `K, K + N, K + 2N, ...` (K from 0, as a job array's index).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    pub k: usize,
    pub n: usize,
}

impl std::str::FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || format!("`{s}`: expected K/N with 0 ≤ K < N, e.g. 0/3");
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let (k, n): (usize, usize) = (
            k.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if n == 0 || k >= n {
            return Err(bad());
        }
        Ok(Self { k, n })
    }
}

impl Shard {
    pub const ALL: Shard = Shard { k: 0, n: 1 };

    pub fn holds(&self, case: usize) -> bool {
        case % self.n == self.k
    }
}

/// `<case>.case.json`: what `sweep-merge` needs to put a case back in its sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CaseFile {
    /// The swept scenario's name.
    pub scenario: String,
    pub sweep: SweepSection,
    pub case: Case,
    /// How the case ended (`completed`, ...).
    pub status: String,
    pub message: String,
    /// The run id of the case's summary and log (`RunSummary::run_id`): the case's files
    /// belong together when they all carry it. Empty in files from before it was written.
    #[serde(default)]
    pub run_id: String,
    /// The case's chain as built, for the sweep's notes on what a parameter changes (the
    /// size of a cause against the tension); absent in files from before it was written.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub chain: Option<ChainFacts>,
}

/// The link and shoe values of a case that its sweep's notes weigh against the tension.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChainFacts {
    /// Shoe pitch: the lever of a link's tension when the link bends [m].
    pub pitch_m: f64,
    /// Bending stiffness and damping of a link's pin (about its z axis).
    pub pin_stiffness_nm_per_rad: f64,
    pub pin_damping_nms_per_rad: f64,
    /// The pin's free bend (zero torque) [°].
    pub unload_angle_deg: f64,
}

impl ChainFacts {
    pub fn of(scenario: &Scenario) -> Self {
        let (shoe, link) = match &scenario.rig {
            super::Rig::StraightChain(c) => (&c.shoe, &c.link),
            super::Rig::Vehicle(v) => {
                let track = &v.model().1.track;
                (&track.shoe, &track.link)
            }
        };
        Self {
            pitch_m: shoe.pitch_m,
            pin_stiffness_nm_per_rad: link.rot_stiffness_nm_per_rad.z,
            pin_damping_nms_per_rad: link.rot_damping_nms_per_rad.z,
            unload_angle_deg: link.unload_angle_deg,
        }
    }
}

/// `<case>.signatures.json`: per modal instant, every mode's upper-run signature.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Signatures {
    pub instants: Vec<InstantSignatures>,
    /// As [`CaseFile::run_id`].
    #[serde(default)]
    pub run_id: String,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InstantSignatures {
    pub t: f64,
    /// Indexed like the instant's modes; single precision is plenty for a MAC.
    pub modes: Vec<Vec<f32>>,
}

/// A case's scenario: the file with the command line's overrides, then the case's values.
pub fn case_scenario(path: &Path, sets: &[Override], case: &Case) -> Result<Scenario, InputError> {
    let mut extra = sets.to_vec();
    extra.extend(case.values.iter().map(|(p, v)| Override {
        path: p.clone(),
        value: v.clone(),
        origin: format!("sweep case `{}`:", case.name),
    }));
    let mut s = Scenario::load_with(path, &extra)?;
    s.name = case.name.clone();
    s.sweep = None;
    Ok(s)
}

/// What happened to one case.
#[derive(Debug, Clone)]
pub struct CaseOutcome {
    pub case: Case,
    pub status: Status,
    pub message: String,
    pub wall_s: f64,
    pub real_time_factor: f64,
}

#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    #[error(transparent)]
    Input(#[from] InputError),
    #[error(transparent)]
    Run(#[from] RunError),
    #[error("{}: {source}", path.display())]
    Write {
        path: PathBuf,
        source: std::io::Error,
    },
}

impl From<crate::output::atomic::WriteError> for SweepError {
    fn from(e: crate::output::atomic::WriteError) -> Self {
        Self::Write {
            path: e.path,
            source: e.source,
        }
    }
}

/// Who hears of a sweep's cases as they run.
pub trait Observer: Sync {
    /// A case starts (on the thread that runs it): the sink of its progress reports.
    fn started(&self, case: &Case) -> Box<dyn Fn(Progress)>;
    /// A case ended; `total` cases run in this shard.
    fn finished(&self, outcome: &CaseOutcome, total: usize);
}

/// Runs the cases of `path`'s sweep that `shard` holds, `jobs` at a time, writing their
/// files under `out`. Every case's scenario is loaded (and so checked) before the first
/// one runs.
pub fn run(
    path: &Path,
    sets: &[Override],
    jobs: usize,
    shard: Shard,
    out: &Path,
    stop: &AtomicBool,
    observer: &dyn Observer,
) -> Result<(Scenario, Vec<CaseOutcome>), SweepError> {
    let base = Scenario::load_with(path, sets)?;
    let sweep = section(&base, path)?.clone();
    let cases: Vec<Case> = sweep
        .cases()
        .into_iter()
        .filter(|c| shard.holds(c.index))
        .collect();
    let scenarios = cases
        .iter()
        .map(|c| case_scenario(path, sets, c))
        .collect::<Result<Vec<_>, _>>()?;
    std::fs::create_dir_all(out).map_err(|source| SweepError::Write {
        path: out.to_owned(),
        source,
    })?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.max(1))
        .build()
        .expect("a thread pool of `jobs` threads");
    let total = cases.len();
    let outcomes = pool.install(|| {
        cases
            .par_iter()
            .zip(&scenarios)
            .map(
                |(case, scenario)| -> Result<Option<CaseOutcome>, SweepError> {
                    if stop.load(Ordering::Relaxed) {
                        return Ok(None);
                    }
                    let outcome = super::progress::with_sink(observer.started(case), || {
                        run_case(&base.name, &sweep, case, scenario, out, stop)
                    })?;
                    observer.finished(&outcome, total);
                    Ok(Some(outcome))
                },
            )
            .collect::<Result<Vec<_>, _>>()
    })?;
    Ok((base, outcomes.into_iter().flatten().collect()))
}

/// The sweep section of `scenario` (the file at `path`), or the error that says it needs one.
pub fn section<'a>(scenario: &'a Scenario, path: &Path) -> Result<&'a SweepSection, InputError> {
    scenario.sweep.as_ref().ok_or_else(|| {
        InputError::invalid(
            path,
            "sweep",
            "`trackdyn sweep` needs a sweep section: `sweep: (parameters: [(path: \"..\", values: [..])])`",
        )
    })
}

fn run_case(
    sweep_name: &str,
    sweep: &SweepSection,
    case: &Case,
    scenario: &Scenario,
    out: &Path,
    stop: &AtomicBool,
) -> Result<CaseOutcome, SweepError> {
    // The case's files replace an earlier run's together, `case.json` (what `sweep-merge`
    // looks for) last (`output::atomic`).
    let (summary, _, mut outputs) = runner::simulate(scenario, out, stop)?;
    let mut write = |suffix: &str, text: String| {
        outputs.write(
            &out.join(format!("{}.{suffix}", case.name)),
            text.as_bytes(),
        )
    };
    write("summary.json", pretty(&reproducible(&summary)))?;
    write(
        "timings.json",
        pretty(&serde_json::json!({
            "wall_s": summary.wall_s,
            "real_time_factor": summary.real_time_factor,
            "writer_wall_s": summary.log.writer_wall_s,
            "timings": summary.timings,
        })),
    )?;
    let signatures = Signatures {
        run_id: summary.run_id.clone(),
        instants: summary
            .modal
            .iter()
            .map(|i| InstantSignatures {
                t: i.t,
                modes: i
                    .modes
                    .iter()
                    .map(|m| m.signature.iter().map(|&v| v as f32).collect())
                    .collect(),
            })
            .collect(),
    };
    write(
        "signatures.json",
        serde_json::to_string(&signatures).expect("serializes"),
    )?;
    let status = serde_json::to_value(summary.status).expect("serializes");
    write(
        "case.json",
        pretty(&CaseFile {
            scenario: sweep_name.to_string(),
            sweep: sweep.clone(),
            case: case.clone(),
            status: status.as_str().unwrap_or_default().to_string(),
            message: summary.message.clone(),
            run_id: summary.run_id.clone(),
            chain: Some(ChainFacts::of(scenario)),
        }),
    )?;
    outputs.commit()?;
    Ok(CaseOutcome {
        case: case.clone(),
        status: summary.status,
        message: summary.message,
        wall_s: summary.wall_s,
        real_time_factor: summary.real_time_factor,
    })
}

fn pretty<T: Serialize>(v: &T) -> String {
    serde_json::to_string_pretty(v).expect("serializes")
}

/// The summary without what differs between two runs of the same inputs: the wall-clock
/// figures, and the log's folder (the file name stays).
pub fn reproducible(summary: &RunSummary) -> serde_json::Value {
    let mut v = serde_json::to_value(summary).expect("the summary serializes");
    if let Some(map) = v.as_object_mut() {
        for key in ["wall_s", "real_time_factor", "timings"] {
            map.remove(key);
        }
        if let Some(log) = map.get_mut("log").and_then(|l| l.as_object_mut()) {
            log.remove("writer_wall_s");
        }
        let file = summary
            .mcap
            .file_name()
            .map(|f| f.to_string_lossy().into_owned());
        map.insert("mcap".into(), serde_json::json!(file));
    }
    v
}
