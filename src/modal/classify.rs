//! Automatic classification of chain-span modes.
//!
//! A mode's displacement shape (translations and world rotation vectors per body) is
//! made real by the phase that maximizes its real part, then weighed by the bodies'
//! masses and inertias (kinetic-energy weights). A mode is a chain mode of a run when
//! most of that weight sits on the run's shoes, most of the run's on its free shoes
//! (not the end shoes on the supports), and the links stay closed (the pin gaps
//! are small against the pin motion — the kHz modes that load the stiff link axes fail
//! this). Its family is the dominant weight of the run: vertical bending (normal
//! translation + rotation about the pin axis, the X–Z plane), lateral bending (lateral
//! translation + rotation about the shoe normal, X–Y) or torsion (rotation about the run
//! axis). The harmonic is one more than the sign changes of the dominant component along
//! the span: the normal or lateral displacement of the pins between its shoes (as many
//! samples as the bending branch has modes), or the roll of the free shoes (the end
//! shoes' roll is held by the supports).

use crate::engine::{BodyId, Mat3, Mechanism, State, Vec3};
use nalgebra::Complex;

/// Mode families of docs/src/reference/outputs.md.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    PartialOrd,
    Ord,
    serde::Serialize,
    serde::Deserialize,
    schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum ModeClass {
    VerticalBending,
    LateralBending,
    Torsion,
    RigidBody,
    Hull,
    Other,
}

impl ModeClass {
    pub fn label(&self) -> &'static str {
        match self {
            Self::VerticalBending => "vertical bending",
            Self::LateralBending => "lateral bending",
            Self::Torsion => "torsion",
            Self::RigidBody => "rigid body",
            Self::Hull => "hull",
            Self::Other => "other",
        }
    }
}

/// An ordered run of shoes with the links between consecutive ones.
#[derive(Debug, Clone, PartialEq)]
pub struct Span {
    /// Span number from the sprocket (1, 2, ...).
    pub index: usize,
    pub from: String,
    pub to: String,
    pub shoes: Vec<BodyId>,
    /// Bushing indices of the links between `shoes[i]` and `shoes[i + 1]`.
    pub links: Vec<usize>,
    /// Columns: along the span, lateral (pin axis), normal (world axes).
    pub axes: Mat3,
    /// The wheels the span runs between (a vehicle's); `None` for a rig, whose span runs
    /// between its end shoes.
    pub ends: Option<[BodyId; 2]>,
}

/// The chain layout classification works on: the spans vertical bending is numbered
/// per, and the run that lateral bending and torsion belong to as a whole.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainLayout {
    pub vertical_spans: Vec<Span>,
    pub run: Span,
    /// Span number reported for lateral bending and torsion (`None`: the whole run).
    pub run_span: Option<usize>,
    /// The hull, whose own modes (bounce, pitch, ...) are named by [`hull_motion`].
    pub hull: Option<BodyId>,
    /// The full vehicle's other upper run. Its weight does not count against this run's
    /// share: the two tracks' twin modes (left and right in and out of phase) carry half
    /// their weight on each run, and a 50 % share test would label them by rounding.
    pub mirror_run: Vec<BodyId>,
}

/// The rigid motion of the hull that dominates a hull mode (world axes at the hull:
/// x forward, y left, z up).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HullMotion {
    Surge,
    Sway,
    Bounce,
    Roll,
    Pitch,
    Yaw,
}

/// The hull's share of a mode's kinetic weight and the motion carrying most of it.
pub fn hull_motion(
    mech: &Mechanism,
    state: &State,
    hull: BodyId,
    shape: &[Complex<f64>],
) -> (f64, HullMotion) {
    let disp = realize(shape, mech.n_bodies());
    let total: f64 = (0..mech.n_bodies())
        .map(|i| body_weight(mech, state, BodyId(i), &disp[i]))
        .sum();
    let w = axis_weights(mech, state, hull, &Mat3::identity(), &disp[hull.0]);
    let motions = [
        HullMotion::Surge,
        HullMotion::Sway,
        HullMotion::Bounce,
        HullMotion::Roll,
        HullMotion::Pitch,
        HullMotion::Yaw,
    ];
    let k = (0..6).fold(0, |b, k| if w[k] > w[b] { k } else { b });
    let share = if total > 0.0 {
        w.iter().sum::<f64>() / total
    } else {
        0.0
    };
    (share, motions[k])
}

/// Thresholds of the classification.
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct ClassifyOptions {
    /// Modes below this natural frequency are rigid-body modes [Hz].
    pub rigid_below_hz: f64,
    /// An unlabelled mode is a hull mode when the hull carries at least this share of its
    /// kinetic weight (the wheels and arms riding with it carry much of the rest).
    pub hull_share: f64,
    /// Least share of the mode's weight on the run's shoes.
    pub min_run_share: f64,
    /// Least share of the run's weight in the dominant family.
    pub min_family_share: f64,
    /// Largest pin-gap to pin-motion ratio (squared norms) of a chain mode.
    pub max_gap_ratio: f64,
}

impl Default for ClassifyOptions {
    fn default() -> Self {
        Self {
            rigid_below_hz: 0.01,
            min_run_share: 0.5,
            min_family_share: 0.6,
            max_gap_ratio: 0.05,
            hull_share: 0.3,
        }
    }
}

/// Classification of one mode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Label {
    pub class: ModeClass,
    pub span: Option<usize>,
    pub harmonic: Option<usize>,
    /// Share of the mode's whole weight that is in its family on the run (0 unlabelled):
    /// which of two modes carrying the same label is the purer one.
    pub score: f64,
}

/// Real displacement `(u, φ)` per body from a complex shape (12 states per body), turned
/// by the phase that maximizes the real part of the displacement states (the velocity
/// states are λ times larger and a quarter period out of phase, so they are left out).
fn realize(shape: &[Complex<f64>], n_bodies: usize) -> Vec<(Vec3, Vec3)> {
    let s: Complex<f64> = shape
        .chunks_exact(12)
        .flat_map(|b| &b[..6])
        .map(|v| v * v)
        .sum();
    let rot = Complex::from_polar(1.0, -0.5 * s.arg());
    (0..n_bodies)
        .map(|i| {
            let c = |k: usize| (shape[12 * i + k] * rot).re;
            (Vec3::new(c(0), c(1), c(2)), Vec3::new(c(3), c(4), c(5)))
        })
        .collect()
}

/// Kinetic weights of one body's displacement along the span axes: axial, lateral and
/// normal translation; roll, pin and normal rotation.
fn axis_weights(
    mech: &Mechanism,
    state: &State,
    id: BodyId,
    axes: &Mat3,
    (u, phi): &(Vec3, Vec3),
) -> [f64; 6] {
    let m = mech.bodies[id.0].mass_kg;
    let q = state.bodies[id.0].orientation;
    let inertia = mech.bodies[id.0].inertia_kg_m2;
    let mut w = [0.0; 6];
    for k in 0..3 {
        let e = axes.column(k).into_owned();
        let e_body = q.inverse() * e;
        let i_axis = e_body.dot(&inertia.component_mul(&e_body));
        w[k] = m * u.dot(&e).powi(2);
        w[3 + k] = i_axis * phi.dot(&e).powi(2);
    }
    w
}

fn body_weight(mech: &Mechanism, state: &State, id: BodyId, (u, phi): &(Vec3, Vec3)) -> f64 {
    let body = &mech.bodies[id.0];
    let phi_body = state.bodies[id.0].orientation.inverse() * phi;
    body.mass_kg * u.norm_squared() + phi_body.dot(&body.inertia_kg_m2.component_mul(&phi_body))
}

/// Motion of a span's pins: per link, the pin point's displacement as carried by each
/// of the two shoes, and the scale `|u|² + (ℓ|φ|)²` of both shoes' motion there.
struct PinMotion {
    on_first: Vec3,
    on_second: Vec3,
    scale: f64,
}

fn pin_motions(
    mech: &Mechanism,
    state: &State,
    span: &Span,
    disp: &[(Vec3, Vec3)],
) -> Vec<PinMotion> {
    let carried = |marker: &crate::engine::Marker| {
        let id = marker.body.expect("span links join two shoes");
        let (u, phi) = &disp[id.0];
        let arm = state.bodies[id.0].orientation * marker.offset_m();
        (
            u + phi.cross(&arm),
            u.norm_squared() + arm.norm_squared() * phi.norm_squared(),
        )
    };
    span.links
        .iter()
        .map(|&l| {
            let b = &mech.bushings[l];
            let ((on_first, s1), (on_second, s2)) = (carried(&b.frame1), carried(&b.frame2));
            PinMotion {
                on_first,
                on_second,
                scale: s1 + s2,
            }
        })
        .collect()
}

/// Σ|pin gap|² / Σ scale: small when the links stay closed.
fn gap_ratio(pins: &[PinMotion]) -> f64 {
    let gap: f64 = pins
        .iter()
        .map(|p| (p.on_second - p.on_first).norm_squared())
        .sum();
    let scale: f64 = pins.iter().map(|p| p.scale).sum();
    if scale > 0.0 {
        gap / scale
    } else {
        f64::INFINITY
    }
}

/// Component `axis` of the pins' mean displacement, along the span.
fn pin_component(pins: &[PinMotion], axis: &Vec3) -> Vec<f64> {
    pins.iter()
        .map(|p| 0.5 * (p.on_first + p.on_second).dot(axis))
        .collect()
}

/// Stations along the run at which [`run_signature`] samples a mode.
pub const SIGNATURE_STATIONS: usize = 40;

/// A mode's motion of the upper run, comparable between models whose runs hold different
/// numbers of shoes: at [`SIGNATURE_STATIONS`] evenly spaced points along the run, the six
/// axis components of the shoes' displacement (run axes), each as the signed square root
/// of its kinetic weight (so translations and rotations count in one unit, √kg·m), linearly
/// interpolated between shoes. The modal assurance criterion of two signatures is their
/// squared cosine.
pub fn run_signature(
    mech: &Mechanism,
    state: &State,
    layout: &ChainLayout,
    shape: &[Complex<f64>],
) -> Vec<f64> {
    let disp = realize(shape, mech.n_bodies());
    let run = &layout.run;
    let per_shoe: Vec<[f64; 6]> = run
        .shoes
        .iter()
        .map(|&id| {
            let (u, phi) = &disp[id.0];
            let w = axis_weights(mech, state, id, &run.axes, &disp[id.0]);
            std::array::from_fn(|k| {
                let e = run.axes.column(k % 3).into_owned();
                let along = if k < 3 { u.dot(&e) } else { phi.dot(&e) };
                along.signum() * w[k].sqrt()
            })
        })
        .collect();
    let n = per_shoe.len();
    if n == 0 {
        return Vec::new();
    }
    (0..SIGNATURE_STATIONS)
        .flat_map(|j| {
            let x = j as f64 / (SIGNATURE_STATIONS - 1) as f64 * (n - 1) as f64;
            let i = (x.floor() as usize).min(n.saturating_sub(2));
            let f = if n > 1 { x - i as f64 } else { 0.0 };
            let (a, b) = (per_shoe[i], per_shoe[(i + 1).min(n - 1)]);
            (0..6).map(move |k| a[k] + f * (b[k] - a[k]))
        })
        .collect()
}

/// The modal assurance criterion of two real mode signatures: 1 for the same shape
/// (whatever the scale and sign), 0 for orthogonal ones (Allemang, "The modal assurance
/// criterion — twenty years of use and abuse", 2003).
pub fn mac(a: &[f64], b: &[f64]) -> f64 {
    let dot = |x: &[f64], y: &[f64]| x.iter().zip(y).map(|(p, q)| p * q).sum::<f64>();
    let (ab, aa, bb) = (dot(a, b), dot(a, a), dot(b, b));
    if a.len() != b.len() || aa <= 0.0 || bb <= 0.0 {
        0.0
    } else {
        ab * ab / (aa * bb)
    }
}

/// Number of sign changes along `values`, ignoring entries below 1e-3 of the largest
/// (numerical zeros at nodes that fall on a shoe), plus one.
pub fn harmonic_from_signs(values: &[f64]) -> usize {
    let max = values.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let mut changes = 0;
    let mut last = 0.0;
    for &v in values.iter().filter(|v| v.abs() > 1e-3 * max) {
        if last != 0.0 && v.signum() != last {
            changes += 1;
        }
        last = v.signum();
    }
    changes + 1
}

/// Keeps each (family, span, harmonic) label on the purest of the modes that carry it
/// (highest score); the others become `Other`. Two modes cannot both be the third
/// lateral harmonic of the run: the impurer one is a coupled mode the shape test let by.
pub fn resolve_duplicates(labels: &mut [Label]) {
    for i in 0..labels.len() {
        let key = (labels[i].class, labels[i].span, labels[i].harmonic);
        if labels[i].harmonic.is_none() {
            continue;
        }
        let best = (0..labels.len())
            .filter(|&j| (labels[j].class, labels[j].span, labels[j].harmonic) == key)
            .max_by(|&a, &b| labels[a].score.total_cmp(&labels[b].score).then(b.cmp(&a)))
            .expect("i itself carries the key");
        if best != i {
            labels[i] = Label {
                class: ModeClass::Other,
                span: None,
                harmonic: None,
                score: 0.0,
            };
        }
    }
}

/// Classifies the mode of natural frequency `freq_hz` with complex shape `shape`.
pub fn classify(
    mech: &Mechanism,
    state: &State,
    layout: &ChainLayout,
    opts: &ClassifyOptions,
    freq_hz: f64,
    shape: &[Complex<f64>],
) -> Label {
    let unlabelled = |class| Label {
        class,
        span: None,
        harmonic: None,
        score: 0.0,
    };
    if freq_hz < opts.rigid_below_hz {
        return unlabelled(ModeClass::RigidBody);
    }
    let disp = realize(shape, mech.n_bodies());
    let total: f64 = (0..mech.n_bodies())
        .map(|i| body_weight(mech, state, BodyId(i), &disp[i]))
        .sum::<f64>()
        - layout
            .mirror_run
            .iter()
            .map(|&id| body_weight(mech, state, id, &disp[id.0]))
            .sum::<f64>();
    let run = &layout.run;
    let run_w: Vec<[f64; 6]> = run
        .shoes
        .iter()
        .map(|&id| axis_weights(mech, state, id, &run.axes, &disp[id.0]))
        .collect();
    let sum = |ks: &[usize]| {
        run_w
            .iter()
            .map(|w| ks.iter().map(|&k| w[k]).sum::<f64>())
            .sum::<f64>()
    };
    let run_total = sum(&[0, 1, 2, 3, 4, 5]);
    // The run's end shoes sit on its supports; a mode that lives there (a support's own
    // mode) is not a chain mode.
    let free_total: f64 = run_w[1..run_w.len().saturating_sub(1).max(1)]
        .iter()
        .map(|w| w.iter().sum::<f64>())
        .sum();
    let run_pins = pin_motions(mech, state, run, &disp);
    if total <= 0.0
        || run_total < opts.min_run_share * total
        || free_total < opts.min_run_share * run_total
        || gap_ratio(&run_pins) > opts.max_gap_ratio
    {
        return unlabelled(ModeClass::Other);
    }
    // (family, its weight, the component that counts the harmonic)
    let families = [
        (ModeClass::VerticalBending, sum(&[2, 4])),
        (ModeClass::LateralBending, sum(&[1, 5])),
        (ModeClass::Torsion, sum(&[3])),
    ];
    let (class, weight) =
        families.iter().copied().fold(
            (ModeClass::Other, 0.0),
            |a, b| if b.1 > a.1 { b } else { a },
        );
    if weight < opts.min_family_share * run_total {
        return unlabelled(ModeClass::Other);
    }
    let score = weight / total;
    match class {
        ModeClass::VerticalBending => {
            // The span that carries most of the vertical weight.
            let vertical = |s: &Span| -> f64 {
                s.shoes
                    .iter()
                    .map(|&id| axis_weights(mech, state, id, &s.axes, &disp[id.0]))
                    .map(|w| w[2] + w[4])
                    .sum()
            };
            let span = layout
                .vertical_spans
                .iter()
                .map(|s| (s, vertical(s)))
                .fold(None::<(&Span, f64)>, |best, (s, e)| match best {
                    Some((_, be)) if be >= e => best,
                    _ => Some((s, e)),
                })
                .map_or(run, |(s, _)| s);
            let normal = pin_component(
                &pin_motions(mech, state, span, &disp),
                &span.axes.column(2).into_owned(),
            );
            Label {
                class,
                span: Some(span.index),
                harmonic: Some(harmonic_from_signs(&normal)),
                score,
            }
        }
        ModeClass::LateralBending => {
            let lateral = pin_component(&run_pins, &run.axes.column(1).into_owned());
            Label {
                class,
                span: layout.run_span,
                harmonic: Some(harmonic_from_signs(&lateral)),
                score,
            }
        }
        _ => {
            // Roll of the free shoes (the end shoes' roll is held by the supports).
            let axis = run.axes.column(0).into_owned();
            let free = &run.shoes[1..run.shoes.len().saturating_sub(1).max(1)];
            let roll: Vec<f64> = free.iter().map(|id| disp[id.0].1.dot(&axis)).collect();
            Label {
                class,
                span: layout.run_span,
                harmonic: Some(harmonic_from_signs(&roll)),
                score,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::harmonic_from_signs;

    #[test]
    fn sign_changes_count_harmonics_and_skip_nodes() {
        // sin(2π i/3) at i = 1..11: nodes fall exactly on every third shoe.
        let v: Vec<f64> = (1..12)
            .map(|i| (2.0 * std::f64::consts::PI * i as f64 / 3.0).sin())
            .collect();
        assert_eq!(harmonic_from_signs(&v), 8);
        assert_eq!(harmonic_from_signs(&[0.0, 1.0, 2.0, 1.0, 1e-9]), 1);
        assert_eq!(harmonic_from_signs(&[0.0, 1.0, -1.0, 0.0]), 2);
    }
}
