//! `trackdyn ride-report`: the ride analysis of the study's chapter 5 from a run's log —
//! the hull CG's vertical acceleration over the steady part of the ride (after the speed
//! ramp): RMS in time and from its PSD, the ISO 2631-1 Wk-weighted RMS, crest factor,
//! MTVV and VDV, the PSD (Welch, 10 s Hann windows, 90 % overlap as the study), its peaks
//! and the tooth-meshing frequency; the road's PSD in time at the mean speed and the FRF
//! √(PSD_acc/PSD_road); the modal frequencies the run computed (hull bounce and pitch,
//! span modes) to draw over the FRF as the study's figure 5.24.
//!
//! The log carries what this needs: the metadata record `trackdyn.ride` (ride start,
//! steady-state start, teeth), the attachments `road_profile.csv` and `modal.json`.

use super::log_read::{Contents, Log, LogReadError, Series};
use super::log_stream::Damage;
use super::plot::{Figure, Marker, Series as PlotSeries, write_svg};
use crate::signal::{self, Detrend, Spectrum, Weighting, WelchOptions, iso2631};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Metadata record name and attachment names a ride log carries.
pub const RIDE_METADATA: &str = "trackdyn.ride";
pub const ROAD_ATTACHMENT: &str = "road_profile.csv";
pub const MODAL_ATTACHMENT: &str = "modal.json";

#[derive(Debug, thiserror::Error)]
pub enum RideReportError {
    #[error(transparent)]
    Read(#[from] LogReadError),
    #[error(
        "{0}: not a ride log (no `{RIDE_METADATA}` metadata: run a scenario with a `drive` section)"
    )]
    NotARide(String),
    #[error("{path}: {what}")]
    Bad { path: String, what: String },
}

/// A spectrum for JSON.
#[derive(Debug, Clone, Serialize)]
pub struct Curve {
    pub freq_hz: Vec<f64>,
    pub value: Vec<f64>,
}

impl Curve {
    /// The part of `s` from `f_lo` to `f_hi`.
    fn of(s: &Spectrum, f_lo: f64, f_hi: f64) -> Self {
        let (freq_hz, value) = s
            .freq_hz
            .iter()
            .zip(&s.density)
            .filter(|(f, _)| (f_lo..=f_hi).contains(*f))
            .map(|(f, v)| (*f, *v))
            .unzip();
        Self { freq_hz, value }
    }
}

/// A modal frequency of the run, for the FRF plot.
#[derive(Debug, Clone, Serialize)]
pub struct ModalLine {
    pub t: f64,
    pub label: String,
    pub freq_hz: f64,
    pub damping_ratio: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct RideReport {
    pub log: String,
    pub scenario: String,
    /// The analysed window (steady part of the ride), log time [s].
    pub from_s: f64,
    pub to_s: f64,
    pub mean_speed_mps: f64,
    pub sample_rate_hz: f64,
    /// RMS of the CG vertical acceleration (mean removed), in time and from ∫PSD [m/s²].
    pub accel_z_rms: f64,
    pub accel_z_rms_psd: f64,
    /// ISO 2631-1 Wk weighting of the same record.
    pub accel_z_weighted_wk: Option<iso2631::Metrics>,
    pub psd_segment_s: f64,
    pub psd_peaks: Vec<signal::welch::Peak>,
    /// n_teeth·Ω/2π at the mean sprocket speed [Hz].
    pub meshing_hz: Option<f64>,
    pub accel_z_psd: Curve,
    /// The road under the left track, in time at the mean speed [m²/Hz].
    pub road_psd_time: Option<Curve>,
    /// √(PSD_acc / PSD_road) [(m/s²)/m].
    pub frf: Option<Curve>,
    pub modal: Vec<ModalLine>,
    /// Where the log is damaged (cut short, corrupt): the report covers what comes before.
    /// Absent from the JSON of an intact log.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub damaged: Option<Damage>,
}

/// The RMS about its mean of the window `acc[from..]` (a CG vertical acceleration sampled
/// at `fs_hz`, m/s²) and its ISO 2631-1 Wk metrics (`None` below the weighting's rate); the
/// weighting runs over all of `acc` so its start-up transient is spent before the window.
pub fn accel_metrics(
    acc: &[f64],
    from: usize,
    fs_hz: f64,
) -> Result<(f64, Option<iso2631::Metrics>), signal::SignalError> {
    let window = &acc[from..];
    let mean = signal::mean(window)?;
    let centred: Vec<f64> = window.iter().map(|v| v - mean).collect();
    let weighted = iso2631::weight(acc, fs_hz, Weighting::Wk)
        .ok()
        .and_then(|w| iso2631::metrics(&w[from..], fs_hz).ok());
    Ok((signal::rms(&centred)?, weighted))
}

/// The left track of the `x_m,z_left_m,z_right_m` attachment, read as a road profile file.
fn road_profile(data: &[u8]) -> Option<(Vec<f64>, Vec<f64>)> {
    let text = std::str::from_utf8(data).ok()?;
    let p = crate::road::profile::parse_csv(text, Path::new(ROAD_ATTACHMENT)).ok()?;
    Some((p.x_m, p.left_m))
}

/// Welch options with segments of `segment_s` (shrunk to half the record if it is
/// shorter) and `overlap` of a segment.
fn options(
    segment_s: f64,
    overlap: f64,
    fs: f64,
    samples: usize,
) -> Result<WelchOptions, signal::SignalError> {
    let record_s = samples as f64 / fs;
    let segment_s = segment_s.min(0.5 * record_s).max(2.0 / fs);
    let mut o = WelchOptions::from_seconds(segment_s, overlap, fs)?;
    o.detrend = Detrend::Linear;
    Ok(o)
}

fn modal_lines(json: &[u8]) -> Vec<ModalLine> {
    let Ok(instants) = serde_json::from_slice::<Vec<serde_json::Value>>(json) else {
        return Vec::new();
    };
    let mut out = Vec::new();
    for inst in &instants {
        let t = inst["t"].as_f64().unwrap_or(0.0);
        // Per label the least damped mode: the hull's bounce, not the overdamped wheel hop
        // that the hull also dominates.
        let mut lines: std::collections::BTreeMap<String, ModalLine> = Default::default();
        for m in inst["modes"].as_array().into_iter().flatten() {
            let harmonic = m["harmonic"].as_u64().unwrap_or(0);
            let label = match (m["class"].as_str(), m["hull_motion"].as_str()) {
                (Some("hull"), Some(motion @ ("bounce" | "pitch"))) => motion.to_string(),
                // The first two harmonics of each span: the ones a ride excites.
                (Some("vertical_bending"), _) if harmonic <= 2 => {
                    format!("span {} h{harmonic}", m["span"])
                }
                _ => continue,
            };
            let line = ModalLine {
                t,
                label: label.clone(),
                freq_hz: m["freq_hz"].as_f64().unwrap_or(0.0),
                damping_ratio: m["damping_ratio"].as_f64().unwrap_or(0.0),
            };
            let keep = lines
                .get(&label)
                .is_none_or(|l| line.damping_ratio.abs() < l.damping_ratio.abs());
            if keep {
                lines.insert(label, line);
            }
        }
        let mut lines: Vec<ModalLine> = lines.into_values().collect();
        lines.sort_by(|a, b| a.freq_hz.total_cmp(&b.freq_hz));
        out.extend(lines);
    }
    out
}

/// The ride report of the log at `path` with PSD segments of `segment_s` and `overlap`.
pub fn ride_report(log: &Log, segment_s: f64, overlap: f64) -> Result<RideReport, RideReportError> {
    let name = log.path.display().to_string();
    let bad = |what: String| RideReportError::Bad {
        path: name.clone(),
        what,
    };
    // One pass over the log for all of it.
    let Contents {
        series: [acc_all, speed, omega, x],
        attachments: [road, modal],
        metadata: [meta],
    } = log.read(
        [
            ("/vehicle/hull", "acceleration.z"),
            ("/drive", "speed_mps"),
            ("/drive", "sprockets.0.omega_radps"),
            ("/vehicle/hull", "position.x"),
        ],
        [ROAD_ATTACHMENT, MODAL_ATTACHMENT],
        [RIDE_METADATA],
    )?;
    let meta = meta.ok_or_else(|| RideReportError::NotARide(name.clone()))?;
    let num = |k: &str| meta.get(k).and_then(|v| v.parse::<f64>().ok());
    let ride_start = num("ride_start_s").unwrap_or(0.0);
    let steady = num("steady_from_s").unwrap_or(ride_start);
    let acc_all = acc_all?.from(ride_start);
    let acc = acc_all.from(steady);
    if acc.values.len() < 16 {
        return Err(bad(format!(
            "only {} samples after the speed ramp (t ≥ {steady} s): the ride is too short to analyse",
            acc.values.len()
        )));
    }
    let fs = acc.rate_hz();
    let speed = speed?.from(steady);
    let mean_speed = signal::mean(&speed.values).map_err(|e| bad(e.to_string()))?;
    let omega = omega?.from(steady);
    let meshing_hz = num("teeth").and_then(|n| {
        signal::mean(&omega.values)
            .ok()
            .map(|w| n * w / std::f64::consts::TAU)
    });

    let k = acc_all.values.len() - acc.values.len();
    let (rms, weighted) = accel_metrics(&acc_all.values, k, fs).map_err(|e| bad(e.to_string()))?;
    let mean_acc = signal::mean(&acc.values).map_err(|e| bad(e.to_string()))?;
    let centred: Vec<f64> = acc.values.iter().map(|v| v - mean_acc).collect();
    let opts = options(segment_s, overlap, fs, centred.len()).map_err(|e| bad(e.to_string()))?;
    let psd = signal::welch(&centred, fs, &opts).map_err(|e| bad(e.to_string()))?;

    let x = x?.from(steady);
    let road = road.as_deref().and_then(road_profile);
    let road_psd =
        road.and_then(|(rx, rz)| road_time_psd(&rx, &rz, &x, mean_speed, segment_s, overlap));
    let f_max = 0.4 * fs;
    // Above the road's band (its n_max times the speed) the road PSD is numerical noise and
    // the ratio meaningless: the FRF stops where the road falls below 1e-6 of its peak.
    let frf = road_psd.as_ref().map(|r| {
        let peak = r.density.iter().cloned().fold(0.0, f64::max);
        let top = r
            .freq_hz
            .iter()
            .zip(&r.density)
            .filter(|(_, d)| **d >= 1e-6 * peak)
            .map(|(f, _)| *f)
            .fold(0.0, f64::max);
        let mut h = signal::frf(&psd, r);
        let keep = h.freq_hz.partition_point(|&f| f <= top);
        h.freq_hz.truncate(keep);
        h.density.truncate(keep);
        h
    });
    let modal = modal.as_deref().map(modal_lines).unwrap_or_default();
    Ok(RideReport {
        log: name,
        scenario: meta.get("scenario").cloned().unwrap_or_default(),
        from_s: acc.t_s[0],
        to_s: acc.t_s[acc.t_s.len() - 1],
        mean_speed_mps: mean_speed,
        sample_rate_hz: fs,
        accel_z_rms: rms,
        accel_z_rms_psd: psd.rms(),
        accel_z_weighted_wk: weighted,
        psd_segment_s: opts.segment_len as f64 / fs,
        psd_peaks: psd.peaks(0.5, 8),
        meshing_hz,
        accel_z_psd: Curve::of(&psd, 0.0, f_max),
        road_psd_time: road_psd.as_ref().map(|r| Curve::of(r, 0.0, f_max)),
        frf: frf.as_ref().map(|h| Curve::of(h, 0.0, f_max)),
        modal,
        damaged: log.damage().cloned(),
    })
}

/// The road's PSD in time at `speed_mps` over the stretch the track covered (`x`, the
/// hull's path, widened by the 2.5 m from the hull's CG to the track's ends): the spatial
/// Welch PSD G_d(n) (linear detrend) becomes G(f) = G_d(f/V)/V.
fn road_time_psd(
    rx: &[f64],
    rz: &[f64],
    x: &Series,
    speed_mps: f64,
    segment_s: f64,
    overlap: f64,
) -> Option<Spectrum> {
    let (x0, x1) = (x.values.first()? - 2.5, x.values.last()? + 2.5);
    let (z, xs): (Vec<f64>, Vec<f64>) = rx
        .iter()
        .zip(rz)
        .filter(|(xv, _)| (x0..=x1).contains(*xv))
        .map(|(xv, zv)| (*zv, *xv))
        .unzip();
    if z.len() < 16 || speed_mps <= 0.0 {
        return None;
    }
    let per_m = (z.len() - 1) as f64 / (xs[xs.len() - 1] - xs[0]);
    let opts = options(segment_s * speed_mps, overlap, per_m, z.len()).ok()?;
    let spatial = signal::welch(&z, per_m, &opts).ok()?;
    Some(Spectrum {
        freq_hz: spatial.freq_hz.iter().map(|n| n * speed_mps).collect(),
        density: spatial.density.iter().map(|g| g / speed_mps).collect(),
    })
}

/// Writes the report's SVG plots into `dir`: the acceleration PSD with its peaks' and the
/// meshing frequency, the road PSD in time, the FRF with the run's modal frequencies.
pub fn write_plots(r: &RideReport, dir: &Path) -> Result<Vec<PathBuf>, RideReportError> {
    let fail = |what: String| RideReportError::Bad {
        path: dir.display().to_string(),
        what,
    };
    std::fs::create_dir_all(dir).map_err(|e| fail(e.to_string()))?;
    let series = |label: &str, c: &Curve| PlotSeries {
        label: label.into(),
        x: c.freq_hz.clone(),
        y: c.value.clone(),
    };
    let band = Some((
        0.2,
        r.accel_z_psd
            .freq_hz
            .last()
            .copied()
            .unwrap_or(100.0)
            .min(100.0),
    ));
    let mut figures = vec![(
        "accel_z_psd.svg",
        Figure {
            title: format!(
                "{}: CG vertical acceleration PSD (Welch, {:.0} s segments)",
                r.scenario, r.psd_segment_s
            ),
            x_label: "frequency [Hz]".into(),
            y_label: "PSD [(m/s²)²/Hz]".into(),
            log_x: true,
            log_y: true,
            series: vec![series("a_z", &r.accel_z_psd)],
            markers: r
                .meshing_hz
                .map(|f| Marker {
                    x: f,
                    label: format!("meshing {f:.2} Hz"),
                })
                .into_iter()
                .collect(),
            x_range: band,
        },
    )];
    if let Some(road) = &r.road_psd_time {
        figures.push((
            "road_psd_time.svg",
            Figure {
                title: format!(
                    "road (left track) PSD in time at {:.2} m/s",
                    r.mean_speed_mps
                ),
                x_label: "frequency [Hz]".into(),
                y_label: "PSD [m²/Hz]".into(),
                log_x: true,
                log_y: true,
                series: vec![series("road", road)],
                markers: Vec::new(),
                x_range: band,
            },
        ));
    }
    if let Some(frf) = &r.frf {
        figures.push((
            "frf.svg",
            Figure {
                title: format!(
                    "{}: FRF √(PSD_acc / PSD_road) with the run's modes",
                    r.scenario
                ),
                x_label: "frequency [Hz]".into(),
                y_label: "|H| [(m/s²)/m]".into(),
                log_x: true,
                log_y: true,
                series: vec![series("FRF", frf)],
                markers: r
                    .modal
                    .iter()
                    .map(|m| Marker {
                        x: m.freq_hz,
                        label: format!("{}@{:.0}s", m.label.replace("span ", "S"), m.t),
                    })
                    .collect(),
                x_range: band,
            },
        ));
    }
    let mut written = Vec::new();
    for (name, fig) in figures {
        let path = dir.join(name);
        write_svg(&fig, &path).map_err(|e| fail(e.to_string()))?;
        written.push(path);
    }
    Ok(written)
}
