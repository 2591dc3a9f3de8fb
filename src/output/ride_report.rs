//! `trackdyn ride-report`: the ride analysis of the study's chapter 5 from a run's log —
//! the hull CG's vertical acceleration over the steady part of the ride (after the speed
//! ramp): RMS in time and from its PSD, the ISO 2631-1 Wk-weighted RMS, crest factor,
//! MTVV and VDV, the PSD (Welch, 10 s Hann windows, 90 % overlap as the study), its peaks
//! and the tooth-meshing frequency; the road's PSD in time at the mean speed and the FRF
//! √(PSD_acc/PSD_road); the modal frequencies the run computed (hull bounce and pitch,
//! span modes) to draw over the FRF as the study's figure 5.24.
//!
//! The log carries what this needs: the metadata record `trackdyn.ride` (ride start,
//! steady-state start, teeth), the attachments `road_profile.csv`, `modal.json` and
//! `modal_tracks.json`.

use super::log_read::{Contents, Log, LogReadError, Series};
use super::log_stream::Damage;
use super::plot::{Figure, Marker, SPECTRUM_DECADES, Series as PlotSeries, write_svg};
use super::report::TracksAttachment;
use crate::signal::{self, Detrend, Spectrum, Weighting, WelchOptions, iso2631};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Metadata record name and attachment names a ride log carries.
pub const RIDE_METADATA: &str = "trackdyn.ride";
pub const ROAD_ATTACHMENT: &str = "road_profile.csv";
pub const MODAL_ATTACHMENT: &str = "modal.json";
/// The modal instants' tracks and gaps ([`TracksAttachment`]).
pub const MODAL_TRACKS_ATTACHMENT: &str = "modal_tracks.json";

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
    /// −Re λ/|λ|, a fraction (the tables print it in per cent).
    pub damping_ratio: f64,
    /// The mode's index at its instant.
    pub mode_index: usize,
    /// The track the mode was found by (`vertical_s1_h2`, as `modal` prints); `None` for
    /// the hull's bounce and pitch (named by the hull's motion) and in logs without tracks.
    pub track_id: Option<String>,
    /// The mode's own class at the instant, as `modal`'s JSON spells it
    /// (`vertical_bending`): a tracked mode can carry another label there (its shape
    /// followed by MAC, its label not).
    pub class: String,
}

/// A harmonic the report looks for (the first two of each span) that has no mode at an
/// instant, and why.
#[derive(Debug, Clone, Serialize)]
pub struct MissingLine {
    pub t: f64,
    pub label: String,
    pub reason: String,
}

/// Harmonics of each span the report shows: the ones a ride excites.
pub const RIDE_HARMONICS: usize = 2;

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
    /// The span harmonics with no mode at an instant, with the reason.
    pub modal_missing: Vec<MissingLine>,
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

/// A mode of the attachment `modal.json` (one instant's `modes[i]`) as a line.
fn line_of(t: f64, label: String, m: &serde_json::Value, track_id: Option<String>) -> ModalLine {
    ModalLine {
        t,
        label,
        freq_hz: m["freq_hz"].as_f64().unwrap_or(0.0),
        damping_ratio: m["damping_ratio"].as_f64().unwrap_or(0.0),
        mode_index: m["index"].as_u64().unwrap_or(0) as usize,
        track_id,
        class: m["class"].as_str().unwrap_or("other").to_string(),
    }
}

/// The hull's bounce and pitch at one instant: per motion the least damped hull mode (the
/// bounce, not the overdamped wheel hop that the hull also dominates).
fn hull_lines(t: f64, modes: &[serde_json::Value]) -> Vec<ModalLine> {
    let mut lines: std::collections::BTreeMap<String, ModalLine> = Default::default();
    for m in modes {
        let (Some("hull"), Some(motion @ ("bounce" | "pitch"))) =
            (m["class"].as_str(), m["hull_motion"].as_str())
        else {
            continue;
        };
        let line = line_of(t, motion.to_string(), m, None);
        if lines
            .get(motion)
            .is_none_or(|l| line.damping_ratio.abs() < l.damping_ratio.abs())
        {
            lines.insert(motion.to_string(), line);
        }
    }
    lines.into_values().collect()
}

/// Why the track `id` has no mode at `t`, from the run's gap record.
fn gap_reason(tracks: &TracksAttachment, id: &str, t: f64) -> String {
    let gap = tracks
        .gaps
        .iter()
        .find(|g| g.track_id == id && (g.t - t).abs() < 1e-9);
    let Some(gap) = gap else {
        return "no mode there".into();
    };
    let when = if gap.reference_t > gap.t {
        "the track starts later"
    } else {
        "the track broke off"
    };
    match &gap.nearest {
        Some(n) => format!(
            "not classified at this instant and no mode keeps its shape ({when}): the closest \
             to its mode at t = {} s is #{} ({:.3} Hz, {}) with MAC {:.2} < {}",
            gap.reference_t,
            n.mode_index,
            n.freq_hz,
            class_label(n.class, n.span, n.harmonic),
            n.mac,
            crate::modal::track::BREAK_MAC
        ),
        None => format!("no modes at this instant ({when})"),
    }
}

/// Where the string model puts harmonic `h` of `span` at one instant: the string's
/// fundamental from a classified vertical harmonic k of the span (its frequency over its
/// `string_ratio`, over k), times h; the lowest classified harmonic is the closest to a
/// string.
fn string_estimate_hz(modes: &[serde_json::Value], span: usize, h: usize) -> Option<f64> {
    modes
        .iter()
        .filter(|m| m["class"] == "vertical_bending" && m["span"] == span)
        .filter_map(|m| {
            let k = m["harmonic"].as_u64()? as f64;
            let fundamental = m["freq_hz"].as_f64()? / m["string_ratio"].as_f64()? / k;
            Some((k, fundamental))
        })
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, f1)| f1 * h as f64)
}

/// The modes within ±20 % of `f_hz`, each with its class (and `overdamped` for a real
/// eigenvalue): what stands where a missing harmonic is expected.
fn modes_near(modes: &[serde_json::Value], f_hz: f64) -> String {
    let near: Vec<String> = modes
        .iter()
        .filter(|m| {
            m["freq_hz"]
                .as_f64()
                .is_some_and(|f| (f / f_hz - 1.0).abs() <= 0.2)
        })
        .map(|m| {
            let class = m["class"].as_str().unwrap_or("other").replace('_', " ");
            let what = match m["hull_motion"].as_str() {
                Some(motion) => format!("hull {motion}"),
                None if m["damping_ratio"].as_f64().is_some_and(|z| z >= 1.0) => {
                    format!("{class}, overdamped")
                }
                None => class,
            };
            format!(
                "#{} {:.3} Hz ({what})",
                m["index"],
                m["freq_hz"].as_f64().unwrap_or(0.0)
            )
        })
        .collect();
    if near.is_empty() {
        "no mode within ±20 % of it".into()
    } else {
        format!("the modes within ±20 % of it: {}", near.join(", "))
    }
}

/// What stands where the string model expects harmonic `h` of `span` (empty without an
/// estimate).
fn expected_there(modes: &[serde_json::Value], span: usize, h: usize) -> String {
    string_estimate_hz(modes, span, h).map_or(String::new(), |f| {
        format!(
            "; the string model of the span puts it near {f:.3} Hz, {}",
            modes_near(modes, f)
        )
    })
}

fn class_label(class: crate::modal::ModeClass, span: Option<usize>, h: Option<usize>) -> String {
    match (span, h) {
        (Some(s), Some(h)) => format!("classified {} span {s} h{h}", class.label()),
        (None, Some(h)) => format!("classified {} h{h}", class.label()),
        _ => format!("classified {}", class.label()),
    }
}

/// The run's modal lines for the FRF: the hull's bounce and pitch, and the first
/// [`RIDE_HARMONICS`] vertical harmonics of each span found by the tracks `modal` follows
/// (by MAC of the upper run's motion, `modal::track`), each instant's lines by frequency;
/// and the harmonics absent at an instant, with why. A log without the tracks
/// (written before they were attached) falls back to the instants' labels.
fn modal_lines(json: &[u8], tracks: Option<&[u8]>) -> (Vec<ModalLine>, Vec<MissingLine>) {
    let Ok(instants) = serde_json::from_slice::<Vec<serde_json::Value>>(json) else {
        return Default::default();
    };
    let tracks: Option<TracksAttachment> = tracks.and_then(|t| serde_json::from_slice(t).ok());
    let spans = instants
        .iter()
        .filter_map(|i| i["spans"].as_array().map(Vec::len))
        .max()
        .unwrap_or(0);
    let (mut out, mut missing) = (Vec::new(), Vec::new());
    for (k, inst) in instants.iter().enumerate() {
        let t = inst["t"].as_f64().unwrap_or(0.0);
        let modes: &[serde_json::Value] = inst["modes"].as_array().map_or(&[], Vec::as_slice);
        let mut lines = hull_lines(t, modes);
        for span in 1..=spans {
            for h in 1..=RIDE_HARMONICS {
                let (id, label) = (
                    format!("vertical_s{span}_h{h}"),
                    format!("span {span} h{h}"),
                );
                let found = match &tracks {
                    Some(tr) => match tr.tracks.iter().find(|x| x.track_id == id) {
                        Some(track) => track
                            .points
                            .get(k)
                            .and_then(|p| p.as_ref())
                            .and_then(|p| modes.iter().find(|m| m["index"] == p.mode_index))
                            .ok_or_else(|| {
                                gap_reason(tr, &id, t) + &expected_there(modes, span, h)
                            }),
                        None => Err(format!(
                            "not classified at any instant (no mode's upper-run motion is this \
                             harmonic by the classifier's shares){}",
                            expected_there(modes, span, h)
                        )),
                    },
                    None => modes
                        .iter()
                        .find(|m| {
                            m["class"] == "vertical_bending"
                                && m["span"] == span
                                && m["harmonic"] == h
                        })
                        .ok_or_else(|| {
                            "not classified at this instant (the log has no mode tracks to \
                             follow it by shape: run the scenario again)"
                                .to_string()
                                + &expected_there(modes, span, h)
                        }),
                };
                match found {
                    Ok(m) => {
                        lines.push(line_of(t, label, m, Some(id).filter(|_| tracks.is_some())))
                    }
                    Err(reason) => missing.push(MissingLine { t, label, reason }),
                }
            }
        }
        lines.sort_by(|a, b| a.freq_hz.total_cmp(&b.freq_hz));
        out.extend(lines);
    }
    (out, missing)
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
        attachments: [road, modal, tracks],
        metadata: [meta],
    } = log.read(
        [
            ("/vehicle/hull", "acceleration.z"),
            ("/drive", "speed_mps"),
            ("/drive", "sprockets.0.omega_radps"),
            ("/vehicle/hull", "position.x"),
        ],
        [ROAD_ATTACHMENT, MODAL_ATTACHMENT, MODAL_TRACKS_ATTACHMENT],
        [RIDE_METADATA],
    )?;
    let meta = meta.ok_or_else(|| RideReportError::NotARide(name.clone()))?;
    let num = |k: &str| meta.get(k).and_then(|v| v.parse::<f64>().ok());
    let ride_start = num("ride_start_s").unwrap_or(0.0);
    let steady = num("steady_from_s").unwrap_or(ride_start);
    let acc_all = acc_all?.from(ride_start).uniform();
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
    let (modal, modal_missing) = modal
        .as_deref()
        .map(|m| modal_lines(m, tracks.as_deref()))
        .unwrap_or_default();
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
        modal_missing,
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
        points: false,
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
            y_decades: Some(SPECTRUM_DECADES),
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
                y_decades: Some(SPECTRUM_DECADES),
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
                y_decades: Some(SPECTRUM_DECADES),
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
