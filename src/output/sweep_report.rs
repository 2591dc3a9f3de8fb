//! A sweep's comparison, built from its cases' files alone (`<case>.case.json`,
//! `.summary.json`, `.signatures.json`, `.mcap`), so that `trackdyn sweep` and
//! `trackdyn sweep-merge` of its shards write the same bytes: `sweep.json` (docs/src/reference/outputs.md),
//! `sweep.csv`, `sweep.md` and the SVG plots —
//! - `modes_<family>.svg`: frequency against the first parameter, one line per tracked
//!   mode of the family (vertical per span, lateral, torsion), as the study's figures
//!   2.16–2.19;
//! - `ride_rms.svg`: RMS and Wk-weighted RMS of the hull's vertical acceleration;
//! - `ride_psd.svg`: the acceleration PSDs of all cases over each other (chapter 5).

use super::plot::{Figure, PlotError, Series, write_svg};
use super::ride_report::ride_report;
use crate::modal::ModeClass;
use crate::modal::track::{ModePoint, Track, TrackPoint, track};
use crate::scenario::overrides::SetValue;
use crate::scenario::sweep::{CaseFile, ChainFacts, Signatures, SweepSection, leaf};
use serde::Serialize;
use serde_json::Value;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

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

/// Below this relative change of every output a swept parameter has no effect worth a
/// plot: 0.1 %, about the last digit the tables print of a frequency (3 decimals of
/// 10–100 Hz) or a tension (0 decimals of 10 kN).
pub const NO_EFFECT: f64 = 1e-3;

/// A swept parameter's effect on the sweep's outputs (span tensions, tensioner force,
/// tracked frequencies, ride RMS).
#[derive(Debug, Clone, Serialize)]
pub struct Effect {
    pub parameter: String,
    /// (max − min) / mean |value| over the cases of the output that changed most
    /// (a fraction).
    pub largest_change: f64,
    /// That output's column (`span_1_tension_n`, `vertical_s1_h2_hz`, ...).
    pub largest_in: String,
    /// `largest_change < NO_EFFECT`.
    pub no_effect: bool,
    pub threshold: f64,
    /// The cause's size against the tension, where the model says what it is.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cause: Option<Cause>,
}

/// The size of a parameter's direct action against what opposes it, at the case where
/// the ratio is largest.
#[derive(Debug, Clone, Serialize)]
pub struct Cause {
    pub case: String,
    /// What acts (`pin torque k·θ₀`) and its value and unit.
    pub what: String,
    pub value: f64,
    pub unit: String,
    /// What opposes it (`tension moment T·p`), its value (same unit).
    pub against: String,
    pub against_value: f64,
    /// value / against_value.
    pub ratio: f64,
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

/// (max − min) / mean |v| of the finite values (0 for fewer than two or an all-zero set).
fn relative_change(values: &[f64]) -> f64 {
    let v: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    if v.len() < 2 {
        return 0.0;
    }
    let (lo, hi) = v
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    let mean = v.iter().map(|x| x.abs()).sum::<f64>() / v.len() as f64;
    if mean > 0.0 { (hi - lo) / mean } else { 0.0 }
}

/// The direct action of the chain parameter at `path` in one case against the tension's
/// moment over a link, `T·p` (the restoring moment per radian of bend that a link under
/// tension T has over its pitch p): a pin's free bend drives the torque k·θ₀, its
/// stiffness adds k, its damping c·ω at the lowest tracked frequency ω, all per radian.
/// `None` for parameters the notes do not know.
fn chain_cause(
    path: &str,
    chain: &ChainFacts,
    tension_n: f64,
    omega: Option<f64>,
) -> Option<(String, f64, String)> {
    let k = chain.pin_stiffness_nm_per_rad;
    match path {
        p if p.ends_with("link.unload_angle_deg") => Some((
            format!(
                "pin torque k·θ₀ = {k:.4} N·m/rad × {:.1}°",
                chain.unload_angle_deg
            ),
            k * chain.unload_angle_deg.to_radians(),
            "N·m".into(),
        )),
        p if p.ends_with("link.rot_stiffness_nm_per_rad.z") => {
            Some(("pin bending stiffness k".into(), k, "N·m/rad".into()))
        }
        p if p.ends_with("link.rot_damping_nms_per_rad.z") => omega.map(|w| {
            (
                format!(
                    "pin damping c·ω = {:.4e} N·m·s/rad × {w:.1} rad/s",
                    chain.pin_damping_nms_per_rad
                ),
                chain.pin_damping_nms_per_rad * w,
                "N·m/rad".into(),
            )
        }),
        _ => None,
    }
    .filter(|_| tension_n > 0.0)
}

fn num(v: Option<f64>, digits: usize) -> String {
    v.map_or(String::new(), |v| format!("{v:.digits$}"))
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

    /// Every output column of the CSV with its values over the cases: span tensions,
    /// tensioner force, tracked frequencies, ride metrics.
    fn outputs(&self) -> Vec<(String, Vec<f64>)> {
        let mut out = Vec::new();
        for i in 0..self.spans() {
            out.push((
                format!("span_{}_tension_n", i + 1),
                self.cases
                    .iter()
                    .map(|c| c.span_tensions_n.get(i).copied().unwrap_or(f64::NAN))
                    .collect(),
            ));
        }
        if self.has_tensioner() {
            out.push((
                "tensioner_force_n".into(),
                self.cases
                    .iter()
                    .map(|c| c.tensioner_force_n.unwrap_or(f64::NAN))
                    .collect(),
            ));
        }
        for t in &self.tracks {
            out.push((
                format!("{}_hz", t.track_id),
                t.points
                    .iter()
                    .map(|p| p.as_ref().map_or(f64::NAN, |p| p.freq_hz))
                    .collect(),
            ));
        }
        if self.has_rides() {
            for key in &Self::RIDE_KEYS[..2] {
                out.push((
                    key.to_string(),
                    self.cases
                        .iter()
                        .map(|c| self.ride(c, key).unwrap_or(f64::NAN))
                        .collect(),
                ));
            }
        }
        out
    }

    /// The swept parameter's effect (a sweep of one parameter over two or more cases).
    fn effects(&self) -> Vec<Effect> {
        let [p] = self.sweep.parameters.as_slice() else {
            return Vec::new();
        };
        if self.cases.len() < 2 {
            return Vec::new();
        }
        let (largest_in, largest_change) = self
            .outputs()
            .into_iter()
            .map(|(name, v)| (name, relative_change(&v)))
            .fold(
                (String::new(), 0.0),
                |best, x| if x.1 > best.1 { x } else { best },
            );
        let no_effect = largest_change < NO_EFFECT;
        // The lowest tracked frequency of a case, for a damper's c·ω.
        let omega = |k: usize| {
            self.tracks
                .iter()
                .filter_map(|t| t.points[k].as_ref().map(|p| p.freq_hz))
                .fold(None, |m: Option<f64>, f| Some(m.map_or(f, |m| m.min(f))))
                .map(|f| std::f64::consts::TAU * f)
        };
        let cause = self
            .cases
            .iter()
            .enumerate()
            .filter_map(|(k, c)| {
                let chain = self.chains.get(k)?.as_ref()?;
                // The upper run's mean span tension at the end of the settle (a rig's
                // without one: at its modal instant).
                let t = if c.span_tensions_n.is_empty() {
                    &c.modal_tensions_n
                } else {
                    &c.span_tensions_n
                };
                let tension = t.iter().sum::<f64>() / t.len().max(1) as f64;
                let (what, value, unit) = chain_cause(&p.path, chain, tension, omega(k))?;
                let against_value = tension * chain.pitch_m;
                Some(Cause {
                    case: c.name.clone(),
                    what,
                    value,
                    unit,
                    against: format!(
                        "tension moment T·p = {tension:.0} N × {} m (mean span tension)",
                        chain.pitch_m
                    ),
                    against_value,
                    ratio: value / against_value,
                })
            })
            .max_by(|a, b| a.ratio.abs().total_cmp(&b.ratio.abs()));
        vec![Effect {
            parameter: p.path.clone(),
            largest_change,
            largest_in,
            no_effect,
            threshold: NO_EFFECT,
            cause,
        }]
    }

    /// The notes under the tables: each swept parameter's effect in words.
    pub fn notes(&self) -> String {
        let mut out = String::new();
        for e in &self.effects {
            let head = if e.no_effect {
                format!(
                    "`{}` has no effect beyond {} %: the largest change of an output over the cases is {:.2e} % ({})",
                    e.parameter,
                    100.0 * e.threshold,
                    100.0 * e.largest_change,
                    e.largest_in
                )
            } else {
                format!(
                    "`{}` changes the outputs by up to {:.2} % ({})",
                    e.parameter,
                    100.0 * e.largest_change,
                    e.largest_in
                )
            };
            out += &head;
            if let Some(c) = &e.cause {
                let _ = write!(
                    out,
                    "; in case `{}` its {} = {:.4} {} against the {} = {:.1} {}: a ratio of {:.2e}",
                    c.case, c.what, c.value, c.unit, c.against, c.against_value, c.unit, c.ratio
                );
            }
            out += ".\n";
        }
        out
    }

    /// The table for a terminal: the case, its parameters and status, the span tensions,
    /// the tensioner force and ride metrics, then the tracked modes' frequencies (lowest
    /// harmonics first) as far as `max_width` characters allow; the columns left out are
    /// named under it (all of them are in `sweep.md` and `sweep.csv`).
    pub fn terminal_table(&self, max_width: usize) -> String {
        let mut cols: Vec<(String, Vec<String>)> = Vec::new();
        let col = |head: String, f: &dyn Fn(&CaseRow) -> String| -> (String, Vec<String>) {
            (head, self.cases.iter().map(f).collect())
        };
        cols.push(col("case".into(), &|c| c.name.clone()));
        for p in &self.parameters {
            cols.push(col(leaf(p).to_string(), &|c| c.values[p].to_string()));
        }
        cols.push(col("status".into(), &|c| c.status.clone()));
        for i in 0..self.spans() {
            cols.push(col(format!("span {} [N]", i + 1), &|c| {
                num(c.span_tensions_n.get(i).copied(), 0)
            }));
        }
        if self.has_tensioner() {
            cols.push(col("tensioner [N]".into(), &|c| {
                num(c.tensioner_force_n, 0)
            }));
        }
        if self.has_rides() {
            for (head, key) in [
                ("RMS [m/s²]", "accel_z_rms"),
                ("Wk RMS [m/s²]", "accel_z_rms_weighted_wk"),
            ] {
                cols.push(col(head.into(), &|c| num(self.ride(c, key), 4)));
            }
        }
        let width = |c: &(String, Vec<String>)| {
            c.1.iter()
                .chain([&c.0])
                .map(|s| s.chars().count())
                .max()
                .unwrap_or(0)
                + 2
        };
        let mut used: usize = cols.iter().map(width).sum();
        // Lowest harmonics first, then by family and span as the tracks are ordered.
        let mut order: Vec<usize> = (0..self.tracks.len()).collect();
        order.sort_by_key(|&i| (self.tracks[i].harmonic, i));
        let mut left_out = Vec::new();
        let mut shown = Vec::new();
        for i in order {
            let t = &self.tracks[i];
            let c = (
                format!("{} [Hz]", t.track_id),
                t.points
                    .iter()
                    .map(|p| {
                        p.as_ref()
                            .map_or(String::new(), |p| format!("{:.3}", p.freq_hz))
                    })
                    .collect(),
            );
            if used + width(&c) <= max_width {
                used += width(&c);
                shown.push((i, c));
            } else {
                left_out.push(t.track_id.clone());
            }
        }
        shown.sort_by_key(|(i, _)| *i);
        cols.extend(shown.into_iter().map(|(_, c)| c));
        let mut table = super::Table::new(cols.iter().map(|c| c.0.clone()));
        for k in 0..self.cases.len() {
            table.row(cols.iter().map(|c| c.1[k].clone()));
        }
        for m in &self.missing {
            let mut row = vec![m.name.clone()];
            row.extend(self.parameters.iter().map(|p| m.values[p].to_string()));
            row.push("missing".into());
            row.resize(cols.len(), String::new());
            table.row(row);
        }
        let mut out = format!("sweep of `{}`\n\n{table}", self.scenario);
        if !left_out.is_empty() {
            out += "\n";
            out += &wrap(
                &format!(
                    "{} more mode columns ({}) and every MAC: in sweep.md and sweep.csv \
                     (`--wide` prints sweep.md here)",
                    left_out.len(),
                    left_out.join(", ")
                ),
                max_width,
            );
        }
        if !self.missing.is_empty() {
            let _ = writeln!(
                out,
                "\nincomplete: {} of {} cases have no results (not run, or interrupted)",
                self.missing.len(),
                self.missing.len() + self.cases.len()
            );
        }
        for note in self.notes().lines() {
            out += "\n";
            out += &wrap(note, max_width);
        }
        out
    }

    /// `sweep.csv`: one row per case; per tracked mode its frequency and MAC columns.
    pub fn csv(&self) -> String {
        let mut head: Vec<String> = vec!["case".into()];
        head.extend(self.parameters.iter().cloned());
        head.push("status".into());
        head.extend((1..=self.spans()).map(|i| format!("span_{i}_tension_n")));
        if self.has_tensioner() {
            head.push("tensioner_force_n".into());
        }
        for t in &self.tracks {
            head.push(format!("{}_hz", t.track_id));
            head.push(format!("{}_mac", t.track_id));
        }
        if self.has_rides() {
            head.extend(Self::RIDE_KEYS.iter().map(|k| k.to_string()));
        }
        let mut out = head.join(",") + "\n";
        for (k, c) in self.cases.iter().enumerate() {
            let mut row: Vec<String> = vec![c.name.clone()];
            row.extend(self.parameters.iter().map(|p| c.values[p].to_string()));
            row.push(c.status.clone());
            row.extend((0..self.spans()).map(|i| num(c.span_tensions_n.get(i).copied(), 1)));
            if self.has_tensioner() {
                row.push(num(c.tensioner_force_n, 1));
            }
            for t in &self.tracks {
                let p = t.points[k].as_ref();
                row.push(num(p.map(|p| p.freq_hz), 4));
                row.push(num(p.and_then(|p| p.mac_to_previous), 4));
            }
            if self.has_rides() {
                row.extend(Self::RIDE_KEYS.iter().map(|key| num(self.ride(c, key), 5)));
            }
            out += &(row.join(",") + "\n");
        }
        for row in self.missing_rows(head.len()) {
            out += &(row.join(",") + "\n");
        }
        out
    }

    /// The rows of the cases without results, `width` cells each: their parameters and
    /// `missing`, the rest blank.
    fn missing_rows(&self, width: usize) -> impl Iterator<Item = Vec<String>> + '_ {
        self.missing.iter().map(move |m| {
            let mut row: Vec<String> = vec![m.name.clone()];
            row.extend(self.parameters.iter().map(|p| m.values[p].to_string()));
            row.push("missing".into());
            row.resize(width, String::new());
            row
        })
    }

    /// `sweep.md`: the table for people; a mode's cell is its frequency and the MAC to
    /// the previous case, marked where the track broke, was relabelled or crossed.
    pub fn markdown(&self) -> String {
        let mut head: Vec<String> = vec!["case".into()];
        head.extend(self.parameters.iter().map(|p| leaf(p).to_string()));
        head.push("status".into());
        head.extend((1..=self.spans()).map(|i| format!("span {i} [N]")));
        if self.has_tensioner() {
            head.push("tensioner [N]".into());
        }
        head.extend(
            self.tracks
                .iter()
                .map(|t| format!("{} [Hz] (MAC)", t.track_id)),
        );
        if self.has_rides() {
            head.extend(["RMS [m/s²]", "Wk RMS [m/s²]", "speed [m/s]"].map(String::from));
        }
        let mut out = format!("# Sweep of `{}`\n\n", self.scenario);
        out += &format!("| {} |\n", head.join(" | "));
        out += &format!("|{}\n", " --- |".repeat(head.len()));
        for (k, c) in self.cases.iter().enumerate() {
            let mut row: Vec<String> = vec![c.name.clone()];
            row.extend(self.parameters.iter().map(|p| c.values[p].to_string()));
            row.push(c.status.clone());
            row.extend((0..self.spans()).map(|i| num(c.span_tensions_n.get(i).copied(), 0)));
            if self.has_tensioner() {
                row.push(num(c.tensioner_force_n, 0));
            }
            for t in &self.tracks {
                row.push(t.points[k].as_ref().map_or(String::new(), cell));
            }
            if self.has_rides() {
                row.extend(Self::RIDE_KEYS.iter().map(|key| num(self.ride(c, key), 4)));
            }
            out += &format!("| {} |\n", row.join(" | "));
        }
        for row in self.missing_rows(head.len()) {
            out += &format!("| {} |\n", row.join(" | "));
        }
        if !self.missing.is_empty() {
            out += &format!(
                "\n**Incomplete**: {} of {} cases have no results (not run, or interrupted).\n",
                self.missing.len(),
                self.missing.len() + self.cases.len()
            );
        }
        out += "\nMAC: modal assurance criterion of the upper run's motion to the same track in the \
                previous case. † the MAC fell below 0.8 and the mode was taken by its label; \
                ‡ the shape was followed to a mode that carries another label; × the track crossed \
                another in frequency.\n";
        let notes = self.notes();
        if !notes.is_empty() {
            out += "\n## Notes\n\n";
            out += &notes;
        }
        out
    }

    /// The x values of the plots: the first parameter's numbers (scaled), else the case
    /// numbers; and its axis label.
    fn x_axis(&self) -> (Vec<f64>, String) {
        let p = &self.sweep.parameters[0];
        let scale = p.plot_scale.unwrap_or(1.0);
        let x: Option<Vec<f64>> = self
            .cases
            .iter()
            .map(|c| match &c.values[&p.path] {
                SetValue::Int(i) => Some(*i as f64 * scale),
                SetValue::Float(f) => Some(f * scale),
                _ => None,
            })
            .collect();
        match x {
            Some(x) => (x, p.label.clone().unwrap_or_else(|| p.path.clone())),
            None => (
                (0..self.cases.len()).map(|i| i as f64).collect(),
                "case".into(),
            ),
        }
    }

    /// The mode-frequency figures, one per family (and span), named by their file.
    pub fn mode_figures(&self) -> Vec<(String, Figure)> {
        let (x, x_label) = self.x_axis();
        let mut families: Vec<(String, String, Vec<&Track>)> = Vec::new();
        for t in &self.tracks {
            let (file, title) = match (t.class, t.span) {
                (ModeClass::VerticalBending, Some(s)) => (
                    format!("modes_vertical_s{s}"),
                    format!("Span {s}, vertical bending"),
                ),
                (c, _) => (
                    format!("modes_{}", c.label().replace(' ', "_")),
                    capital(c.label()),
                ),
            };
            match families.iter_mut().find(|f| f.0 == file) {
                Some(f) => f.2.push(t),
                None => families.push((file, title, vec![t])),
            }
        }
        families
            .into_iter()
            .map(|(file, title, tracks)| {
                let series = tracks
                    .iter()
                    .map(|t| Series {
                        label: t
                            .harmonic
                            .map_or(t.track_id.clone(), |h| format!("harmonic {h}")),
                        x: x.clone(),
                        y: t.points
                            .iter()
                            .map(|p| p.as_ref().map_or(f64::NAN, |p| p.freq_hz))
                            .collect(),
                        points: true,
                    })
                    .collect();
                let fig = Figure {
                    title: format!("{title}: frequency against {}", short(&x_label)),
                    x_label: x_label.clone(),
                    y_label: "frequency [Hz]".into(),
                    series,
                    ..Figure::default()
                };
                (file, fig)
            })
            .collect()
    }

    /// RMS and Wk-weighted RMS of the hull's vertical acceleration against the parameter.
    pub fn ride_figure(&self) -> Option<Figure> {
        if !self.has_rides() {
            return None;
        }
        let (x, x_label) = self.x_axis();
        let series = [
            ("RMS", "accel_z_rms"),
            ("Wk-weighted RMS (ISO 2631-1)", "accel_z_rms_weighted_wk"),
        ]
        .into_iter()
        .map(|(label, key)| Series {
            label: label.into(),
            x: x.clone(),
            y: self
                .cases
                .iter()
                .map(|c| self.ride(c, key).unwrap_or(f64::NAN))
                .collect(),
            points: true,
        })
        .collect();
        Some(Figure {
            title: format!("Hull vertical acceleration against {}", short(&x_label)),
            x_label,
            y_label: "acceleration RMS [m/s²]".into(),
            series,
            ..Figure::default()
        })
    }

    /// Every case's acceleration PSD over each other, from the cases' logs in `dirs`.
    pub fn psd_figure(&self, dirs: &[PathBuf]) -> Option<Figure> {
        if !self.has_rides() {
            return None;
        }
        let series = self
            .cases
            .iter()
            .filter_map(|c| {
                let log = dirs
                    .iter()
                    .map(|d| d.join(format!("{}.mcap", c.name)))
                    .find(|p| p.exists())?;
                let log = super::log_read::Log::open(&log).ok()?;
                // The study's 10 s segments (90 % overlap), shorter on a short ride.
                let steady_s = self.ride(c, "duration_s")?;
                let r = ride_report(&log, (0.25 * steady_s).min(10.0), 0.9).ok()?;
                Some(Series {
                    label: c.name.clone(),
                    x: r.accel_z_psd.freq_hz,
                    y: r.accel_z_psd.value,
                    points: false,
                })
            })
            .collect();
        Some(Figure {
            title: "Hull vertical acceleration PSD per case".into(),
            x_label: "frequency [Hz]".into(),
            y_label: "PSD [(m/s²)²/Hz]".into(),
            log_x: true,
            log_y: true,
            series,
            y_decades: Some(super::plot::SPECTRUM_DECADES),
            ..Figure::default()
        })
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

/// `text` broken at spaces into lines of at most `width` characters (a longer word
/// stays whole), each ending in a newline.
fn wrap(text: &str, width: usize) -> String {
    let mut out = String::new();
    let mut line = String::new();
    for word in text.split(' ') {
        if !line.is_empty() && line.chars().count() + 1 + word.chars().count() > width {
            out += &line;
            out += "\n";
            line.clear();
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line += word;
    }
    out + &line + "\n"
}

fn cell(p: &TrackPoint) -> String {
    let mut s = format!("{:.3}", p.freq_hz);
    if let Some(m) = p.mac_to_previous {
        let _ = write!(s, " ({m:.3})");
    }
    for (flag, mark) in [
        (p.broken, " †"),
        (p.relabelled, " ‡"),
        (!p.crossed.is_empty(), " ×"),
    ] {
        if flag {
            s.push_str(mark);
        }
    }
    s
}

fn capital(s: &str) -> String {
    let mut c = s.chars();
    c.next()
        .map_or(String::new(), |f| f.to_uppercase().chain(c).collect())
}

/// An axis label without its unit, for a title.
fn short(label: &str) -> &str {
    label.split(" [").next().unwrap_or(label).trim()
}
