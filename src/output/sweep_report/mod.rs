//! A sweep's comparison, built from its cases' files alone (`<case>.case.json`,
//! `.summary.json`, `.signatures.json`, `.mcap`), so that `trackdyn sweep` and
//! `trackdyn sweep-merge` of its shards write the same bytes: `sweep.json` (docs/src/reference/outputs.md),
//! `sweep.csv`, `sweep.md` and the SVG plots —
//! - `modes_<family>.svg`: frequency against the first parameter, one line per tracked
//!   mode of the family (vertical per span, lateral, torsion), as the study's figures
//!   2.16–2.19;
//! - `ride_rms.svg`: RMS and Wk-weighted RMS of the hull's vertical acceleration;
//! - `ride_psd.svg`: the acceleration PSDs of all cases over each other (chapter 5).

use super::plot::{PlotError, write_svg};
use crate::modal::ModeClass;
use crate::modal::track::{ModePoint, Track, TrackPoint, track};
use crate::scenario::overrides::SetValue;
use crate::scenario::sweep::{CaseFile, ChainFacts, Signatures, SweepSection};
use serde::Serialize;
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

mod effects;
mod figures;
mod tables;

pub use effects::{Cause, Effect, NO_EFFECT};

#[derive(Debug, thiserror::Error)]
pub enum SweepReportError {
    #[error("{}: {what}", path.display())]
    Read { path: PathBuf, what: String },
    #[error("{0}")]
    Mismatch(String),
    #[error(transparent)]
    Plot(#[from] PlotError),
    // The cause in the message, not chained: `error: {e:#}` would print it twice.
    #[error("{}: {error}", path.display())]
    Write {
        path: PathBuf,
        error: std::io::Error,
    },
}

/// `sweep.json`.
#[derive(Debug, Clone, Serialize)]
pub struct SweepReport {
    pub scenario: String,
    pub parameters: Vec<String>,
    /// `complete`, or `incomplete` when cases are missing (an interrupted sweep).
    pub status: &'static str,
    pub cases: Vec<CaseRow>,
    /// The cases of the sweep that have no files (not run, or interrupted).
    pub missing: Vec<MissingCase>,
    /// Every tracked mode, one point per case.
    pub tracks: Vec<Track>,
    /// What the swept parameter changed: its largest relative change of an output, and
    /// where it stays below [`NO_EFFECT`], the size of its cause against the tension.
    /// Empty for a sweep of several parameters or of fewer than two cases.
    pub effects: Vec<Effect>,
    #[serde(skip)]
    sweep: SweepSection,
    #[serde(skip)]
    chains: Vec<Option<ChainFacts>>,
}

/// A case of the sweep without files.
#[derive(Debug, Clone, Serialize)]
pub struct MissingCase {
    pub name: String,
    pub values: BTreeMap<String, SetValue>,
}

/// One case's row.
#[derive(Debug, Clone, Serialize)]
pub struct CaseRow {
    pub name: String,
    pub values: BTreeMap<String, SetValue>,
    pub status: String,
    pub summary: String,
    /// Span tensions at the end of the settle, from span 1 [N].
    pub span_tensions_n: Vec<f64>,
    pub tensioner_force_n: Option<f64>,
    /// The tracked modes of the case's first modal instant.
    pub modes: Vec<CaseMode>,
    pub ride: Option<Value>,
    /// Span tensions at the first modal instant [N] (a rig without a settle has no
    /// `span_tensions_n`), for the notes.
    #[serde(skip)]
    modal_tensions_n: Vec<f64>,
}

/// One tracked mode in one case (docs/src/reference/outputs.md).
#[derive(Debug, Clone, Serialize)]
pub struct CaseMode {
    pub track_id: String,
    pub class: ModeClass,
    pub span: Option<usize>,
    pub harmonic: Option<usize>,
    #[serde(flatten)]
    pub point: TrackPoint,
}

/// A case file and the folder it is in.
type FoundCase = (PathBuf, CaseFile);

/// Case files found in `dirs`, in case order; refused when they belong to different sweeps,
/// repeat a case or (with `complete`) miss one.
fn case_files(
    dirs: &[PathBuf],
    complete: bool,
) -> Result<(Vec<FoundCase>, Vec<MissingCase>), SweepReportError> {
    let mut found: Vec<(PathBuf, CaseFile)> = Vec::new();
    for dir in dirs {
        let entries = std::fs::read_dir(dir).map_err(|e| SweepReportError::Read {
            path: dir.clone(),
            what: e.to_string(),
        })?;
        let mut names: Vec<PathBuf> = entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.to_string_lossy().ends_with(".case.json"))
            .collect();
        names.sort();
        for path in names {
            let case: CaseFile = read_json(&path)?;
            found.push((dir.clone(), case));
        }
    }
    let Some((_, first)) = found.first() else {
        return Err(SweepReportError::Mismatch(format!(
            "no case files (*.case.json) in {}",
            dirs.iter()
                .map(|d| d.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        )));
    };
    let (scenario, sweep) = (first.scenario.clone(), first.sweep.clone());
    if let Some((dir, other)) = found
        .iter()
        .find(|(_, c)| c.scenario != scenario || c.sweep != sweep)
    {
        return Err(SweepReportError::Mismatch(format!(
            "{}: case `{}` belongs to another sweep (`{}`) than `{scenario}`'s (a folder holds one sweep's cases: give the sweep its own --out)",
            dir.display(),
            other.case.name,
            other.scenario
        )));
    }
    found.sort_by_key(|(_, c)| c.case.index);
    if let Some(w) = found
        .windows(2)
        .find(|w| w[0].1.case.index == w[1].1.case.index)
    {
        return Err(SweepReportError::Mismatch(format!(
            "case `{}` is in {} and in {}",
            w[0].1.case.name,
            w[0].0.display(),
            w[1].0.display()
        )));
    }
    let n = sweep.count();
    let missing: Vec<MissingCase> = sweep
        .cases()
        .into_iter()
        .filter(|c| !found.iter().any(|(_, f)| f.case.index == c.index))
        .map(|c| MissingCase {
            name: c.name,
            values: c.values.into_iter().collect(),
        })
        .collect();
    if complete && !missing.is_empty() {
        return Err(SweepReportError::Mismatch(format!(
            "{} of {n} cases missing: {} (every shard's folder must be given)",
            missing.len(),
            missing
                .iter()
                .map(|m| m.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        )));
    }
    Ok((found, missing))
}

/// Refuses a case whose files are not from one run: the summary, signatures and case
/// file carry the same run id, and the log beside them has the size and CRC-32 its
/// summary recorded (a rerun killed half-way, or files copied over from elsewhere).
fn check_belongs_together(
    dir: &Path,
    file: &CaseFile,
    summary: &Value,
    signatures: &Signatures,
) -> Result<(), SweepReportError> {
    if file.run_id.is_empty() {
        return Ok(()); // written before run ids
    }
    let name = &file.case.name;
    let stale = |what: String| {
        SweepReportError::Mismatch(format!(
            "{}: case `{name}`'s files are not from one run: {what} (run the case again, or the \
             sweep into a fresh --out)",
            dir.display()
        ))
    };
    let summary_id = summary["run_id"].as_str().unwrap_or_default();
    if summary_id != file.run_id || signatures.run_id != file.run_id {
        return Err(stale(format!(
            "run ids {} (case), {summary_id} (summary), {} (signatures)",
            file.run_id, signatures.run_id
        )));
    }
    let log = dir.join(format!("{name}.mcap"));
    let (bytes, crc) =
        crate::scenario::runner::file_crc32(&log).map_err(|e| SweepReportError::Read {
            path: log.clone(),
            what: e.to_string(),
        })?;
    let (want_bytes, want_crc) = (
        summary.pointer("/log/file_bytes").and_then(Value::as_u64),
        summary.pointer("/log/crc32").and_then(Value::as_str),
    );
    if want_bytes != Some(bytes) || want_crc != Some(crc.as_str()) {
        return Err(stale(format!(
            "{} has {bytes} bytes, CRC-32 {crc}; its summary recorded {} bytes, {}",
            log.display(),
            want_bytes.map_or("no".into(), |b| b.to_string()),
            want_crc.unwrap_or("none")
        )));
    }
    Ok(())
}

fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T, SweepReportError> {
    let text = std::fs::read_to_string(path).map_err(|e| SweepReportError::Read {
        path: path.to_owned(),
        what: e.to_string(),
    })?;
    serde_json::from_str(&text).map_err(|e| SweepReportError::Read {
        path: path.to_owned(),
        what: format!("not a trackdyn sweep file: {e}"),
    })
}

/// The modes of a summary's first modal instant, with their signatures.
fn mode_points(summary: &Value, signatures: &Signatures) -> Vec<ModePoint> {
    let Some(modes) = summary.pointer("/modal/0/modes").and_then(Value::as_array) else {
        return Vec::new();
    };
    let sigs = signatures.instants.first().map(|i| &i.modes);
    modes
        .iter()
        .filter_map(|m| {
            let index = m["index"].as_u64()? as usize;
            Some(ModePoint {
                index,
                freq_hz: m["freq_hz"].as_f64()?,
                class: serde_json::from_value(m["class"].clone()).ok()?,
                span: m["span"].as_u64().map(|v| v as usize),
                harmonic: m["harmonic"].as_u64().map(|v| v as usize),
                signature: sigs
                    .and_then(|s| s.get(index))
                    .map(|s| s.iter().map(|&v| f64::from(v)).collect())
                    .unwrap_or_default(),
            })
        })
        .collect()
}

/// Reads the cases in `dirs` and tracks their modes (`complete`: every case must be there).
pub fn build(dirs: &[PathBuf], complete: bool) -> Result<SweepReport, SweepReportError> {
    let (files, missing) = case_files(dirs, complete)?;
    let mut rows = Vec::new();
    let mut solutions = Vec::new();
    for (dir, file) in &files {
        let name = &file.case.name;
        let summary_name = format!("{name}.summary.json");
        let summary: Value = read_json(&dir.join(&summary_name))?;
        let signatures: Signatures = read_json(&dir.join(format!("{name}.signatures.json")))?;
        check_belongs_together(dir, file, &summary, &signatures)?;
        solutions.push(mode_points(&summary, &signatures));
        let spans = summary
            .pointer("/settle/spans")
            .and_then(Value::as_array)
            .map(|s| s.iter().filter_map(|s| s["tension_n"].as_f64()).collect())
            .unwrap_or_default();
        rows.push(CaseRow {
            name: name.clone(),
            values: file.case.values.iter().cloned().collect(),
            status: file.status.clone(),
            summary: summary_name,
            span_tensions_n: spans,
            tensioner_force_n: summary
                .pointer("/settle/tensioner_force_n")
                .and_then(Value::as_f64),
            modes: Vec::new(),
            ride: summary.get("ride").filter(|r| !r.is_null()).cloned(),
            modal_tensions_n: summary
                .pointer("/modal/0/spans")
                .and_then(Value::as_array)
                .map(|s| s.iter().filter_map(|s| s["tension_n"].as_f64()).collect())
                .unwrap_or_default(),
        });
    }
    let tracks = track(&solutions, files[0].1.sweep.max_harmonic);
    for (k, row) in rows.iter_mut().enumerate() {
        row.modes = tracks
            .iter()
            .filter_map(|t| {
                t.points[k].as_ref().map(|p| CaseMode {
                    track_id: t.track_id.clone(),
                    class: t.class,
                    span: t.span,
                    harmonic: t.harmonic,
                    point: p.clone(),
                })
            })
            .collect();
    }
    let (_, first) = &files[0];
    let mut report = SweepReport {
        scenario: first.scenario.clone(),
        parameters: first
            .sweep
            .parameters
            .iter()
            .map(|p| p.path.clone())
            .collect(),
        status: if missing.is_empty() {
            "complete"
        } else {
            "incomplete"
        },
        cases: rows,
        missing,
        tracks,
        effects: Vec::new(),
        sweep: first.sweep.clone(),
        chains: files.iter().map(|(_, f)| f.chain.clone()).collect(),
    };
    report.effects = report.effects();
    Ok(report)
}

impl SweepReport {
    fn spans(&self) -> usize {
        self.cases
            .iter()
            .map(|c| c.span_tensions_n.len())
            .max()
            .unwrap_or(0)
    }

    fn ride(&self, c: &CaseRow, key: &str) -> Option<f64> {
        c.ride
            .as_ref()
            .and_then(|r| r.get(key))
            .and_then(Value::as_f64)
    }

    const RIDE_KEYS: [&str; 3] = ["accel_z_rms", "accel_z_rms_weighted_wk", "mean_speed_mps"];

    fn has_tensioner(&self) -> bool {
        self.cases.iter().any(|c| c.tensioner_force_n.is_some())
    }

    fn has_rides(&self) -> bool {
        self.cases.iter().any(|c| c.ride.is_some())
    }

    /// Writes `sweep.json`, `sweep.csv`, `sweep.md` and the plots into `out`; returns the
    /// files written. `dirs` hold the cases' logs (for the PSD overlay).
    pub fn write(&self, out: &Path, dirs: &[PathBuf]) -> Result<Vec<PathBuf>, SweepReportError> {
        std::fs::create_dir_all(out).map_err(|error| SweepReportError::Write {
            path: out.to_owned(),
            error,
        })?;
        let mut written = Vec::new();
        let mut put = |name: &str, text: String| -> Result<(), SweepReportError> {
            let path = out.join(name);
            super::atomic::write_file(&path, text.as_bytes()).map_err(|e| {
                SweepReportError::Write {
                    path: e.path,
                    error: e.source,
                }
            })?;
            written.push(path);
            Ok(())
        };
        put(
            "sweep.json",
            serde_json::to_string_pretty(self).expect("serializes"),
        )?;
        put("sweep.csv", self.csv())?;
        put("sweep.md", self.markdown())?;
        let mut figures = self.mode_figures();
        figures.extend(self.ride_figure().map(|f| ("ride_rms".to_string(), f)));
        figures.extend(self.psd_figure(dirs).map(|f| ("ride_psd".to_string(), f)));
        for (name, fig) in figures {
            let path = out.join(format!("{name}.svg"));
            write_svg(&fig, &path)?;
            written.push(path);
        }
        Ok(written)
    }
}
