//! Report types with the JSON shapes of docs/src/reference/outputs.md (`modal`, `analytic`).

use crate::modal::Mode;
use serde::Serialize;

/// `trackdyn modal` output.
#[derive(Debug, Clone, Serialize)]
pub struct ModalReport {
    pub scenario: String,
    pub instants: Vec<InstantReport>,
    /// The chain modes (harmonics 1–5) followed from instant to instant by MAC
    /// ([`crate::modal::track`]); empty with one instant.
    pub tracks: Vec<crate::modal::track::Track>,
}

/// Harmonics tracked through a run's modal instants.
pub const TRACKED_HARMONICS: usize = 5;

impl ModalReport {
    pub fn new(scenario: String, instants: Vec<InstantReport>) -> Self {
        let tracks = tracks_through(&instants);
        Self {
            scenario,
            instants,
            tracks,
        }
    }
}

/// The chain modes followed through `instants` (none with fewer than two).
pub fn tracks_through(instants: &[InstantReport]) -> Vec<crate::modal::track::Track> {
    if instants.len() < 2 {
        return Vec::new();
    }
    crate::modal::track::through_instants(
        instants.iter().map(|i| i.modes.as_slice()),
        TRACKED_HARMONICS,
    )
}

/// A tracked mode's absence at an instant, with the closest shape there: why the track
/// has no point (its mode there changed shape beyond [`crate::modal::track::BREAK_MAC`],
/// or the track starts later).
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct TrackGap {
    pub track_id: String,
    /// The instant without a point [s].
    pub t: f64,
    /// The nearest instant where the track has its mode, whose shape was compared [s].
    pub reference_t: f64,
    /// The mode at `t` whose upper-run motion is closest to it; `None` without modes.
    pub nearest: Option<NearestMode>,
}

/// A mode compared with a track's shape.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct NearestMode {
    pub mode_index: usize,
    pub freq_hz: f64,
    pub class: crate::modal::ModeClass,
    pub span: Option<usize>,
    pub harmonic: Option<usize>,
    /// MAC of its upper-run signature to the track's mode at `reference_t`.
    pub mac: f64,
}

/// Every instant where one of `tracks` (through `instants`) has no point, with the mode
/// there closest in shape to the track's mode at the nearest instant that has one.
pub fn track_gaps(
    instants: &[InstantReport],
    tracks: &[crate::modal::track::Track],
) -> Vec<TrackGap> {
    use crate::modal::classify::mac;
    let mut gaps = Vec::new();
    for track in tracks {
        let held: Vec<usize> = (0..instants.len())
            .filter(|&k| track.points.get(k).is_some_and(|p| p.is_some()))
            .collect();
        for k in (0..instants.len()).filter(|k| !held.contains(k)) {
            let Some(&r) = held.iter().min_by_key(|&&r| r.abs_diff(k)) else {
                continue;
            };
            let Some(reference) = track.points[r]
                .as_ref()
                .and_then(|p| instants[r].modes.iter().find(|m| m.index == p.mode_index))
            else {
                continue;
            };
            let nearest = instants[k]
                .modes
                .iter()
                .map(|m| (mac(&reference.signature, &m.signature), m))
                .max_by(|a, b| a.0.total_cmp(&b.0).then(b.1.index.cmp(&a.1.index)))
                .map(|(v, m)| NearestMode {
                    mode_index: m.index,
                    freq_hz: m.freq_hz,
                    class: m.class,
                    span: m.span,
                    harmonic: m.harmonic,
                    mac: v,
                });
            gaps.push(TrackGap {
                track_id: track.track_id.clone(),
                t: instants[k].t,
                reference_t: instants[r].t,
                nearest,
            });
        }
    }
    gaps
}

/// What a ride log carries of its modal instants' tracking (the attachment
/// `modal_tracks.json`): the tracks `modal` prints and where they have no point.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct TracksAttachment {
    pub tracks: Vec<crate::modal::track::Track>,
    pub gaps: Vec<TrackGap>,
}

/// Modes at one instant.
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
pub struct InstantReport {
    pub t: f64,
    pub n_states: usize,
    pub modes: Vec<Mode>,
    pub spans: Vec<SpanReport>,
    /// The eigenvectors came from the dense eigen-solution because the inverse iteration
    /// missed its residual on a mode: about twice the time, and 4n² doubles more memory.
    pub dense_eigenvectors: bool,
    /// How the ground entered the linearization.
    pub ground: GroundLinearization,
}

/// How the ground's contact entered a linearization.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GroundLinearization {
    /// No ground in the model (a rig).
    None,
    /// Stiction with its anchors released: each point's anchor follows it, so its stick
    /// spring holds nothing and the stick damper alone resists slip.
    Released,
    /// The regularized friction law (no stiction), linearized as it is.
    Regularized,
}

/// An upper-run span at the linearization state.
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
pub struct SpanReport {
    pub index: usize,
    pub from: String,
    pub to: String,
    pub shoes: usize,
    pub length_m: f64,
    /// Mean tension of the span's links [N].
    pub tension_n: f64,
}

/// `trackdyn analytic` output.
#[derive(Debug, Clone, Serialize)]
pub struct AnalyticReport {
    pub spans: Vec<AnalyticSpan>,
    /// The study's shaft formula `(i/2)·sqrt(k_t/(n²I))`.
    pub torsion_shaft_hz: Vec<f64>,
    /// Exact discrete torsion chain with the end rolls held (a straight rig: its end shoes
    /// on their anchors' roll springs).
    pub torsion_chain_hz: Vec<f64>,
    /// A vehicle's upper-run torsion reference at the instant: the loop on its contacts'
    /// roll springs, by harmonic (index h − 1; `None` where no loop mode has harmonic h).
    /// Empty for a rig and at the design position.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub torsion_on_wheels_hz: Vec<Option<f64>>,
    /// Pinned–pinned beam under tension, `EJ = k_t·l` (lateral bending continuum).
    pub beam_hz: Vec<f64>,
    pub beam_ej_n_m2: f64,
    /// Discrete lateral MDOF, bending branch.
    pub discrete_lateral_hz: Vec<f64>,
}

/// Vertical-bending models of one span.
#[derive(Debug, Clone, Serialize)]
pub struct AnalyticSpan {
    pub index: usize,
    pub shoes: usize,
    /// Shoes of its discrete vertical model (a vehicle span's effective length in shoes).
    pub model_shoes: usize,
    pub length_m: f64,
    pub tension_n: f64,
    /// Length the string model uses (see the rig's docs) [m].
    pub string_length_m: f64,
    pub string_density_kg_per_m: f64,
    pub string_hz: Vec<f64>,
    /// Discrete vertical MDOF, bending branch (the lowest `shoes − 1` modes).
    pub discrete_vertical_hz: Vec<f64>,
}

/// A road wheel's load and arm angle (the settle report and `/wheels`).
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct WheelReport {
    pub name: String,
    pub side: String,
    /// Vertical force of the track on the wheel [N].
    pub normal_force_n: f64,
    /// Arm angle below the horizontal [rad].
    pub arm_angle_rad: f64,
}
