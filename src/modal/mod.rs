//! Modal analysis: linearize the nonlinear model at a state, solve the complex
//! eigenproblem, and report modes — natural frequency `|λ|/2π`, damped frequency
//! `|Im λ|/2π`, damping ratio `−Re λ/|λ|`, the mode shape, and its class.

pub mod classify;
pub mod eigen;
pub mod inverse_iteration;
pub mod linearize;
pub mod mirror;
pub mod track;

pub use classify::{ChainLayout, ClassifyOptions, Label, ModeClass, Span};
pub use linearize::{DifferenceSteps, STATES_PER_BODY, state_matrix, state_matrix_by_body};

use crate::engine::{Mechanism, State};
use nalgebra::Complex;
use std::f64::consts::TAU;
use std::time::{Duration, Instant};

/// One mode: a complex-conjugate pair (reported once, `Im λ ≥ 0`) or a real eigenvalue.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Mode {
    pub index: usize,
    pub freq_hz: f64,
    pub damped_freq_hz: f64,
    pub damping_ratio: f64,
    pub eig_re: f64,
    pub eig_im: f64,
    pub class: ModeClass,
    pub span: Option<usize>,
    pub harmonic: Option<usize>,
    /// The eigenvalue's real part is positive beyond the linearization's noise
    /// ([`UNSTABLE_RE_FRACTION`]): a motion that grows from this state.
    pub unstable: bool,
    /// A vertical-bending mode's frequency over the string model's at its span's own
    /// tension (set by the study that knows the spans' models).
    pub string_ratio: Option<f64>,
    /// A hull mode's dominant motion (bounce, pitch, ...).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hull_motion: Option<classify::HullMotion>,
    /// Right eigenvector, 12 tangent states per body (see [`linearize`]).
    #[serde(skip)]
    pub shape: Vec<Complex<f64>>,
    /// The upper run's motion, sampled for mode tracking ([`classify::run_signature`]).
    #[serde(skip)]
    pub signature: Vec<f64>,
}

/// Settings of a modal analysis.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ModalOptions {
    pub steps: DifferenceSteps,
    pub classify: ClassifyOptions,
    /// Drop modes above this natural frequency from the report [Hz].
    pub max_freq_hz: Option<f64>,
}

/// Modes at one state and the cost of getting them.
#[derive(Debug, Clone)]
pub struct ModalResult {
    pub n_states: usize,
    pub modes: Vec<Mode>,
    pub linearize_time: Duration,
    pub eigen_time: Duration,
    /// The vectors came from the dense eigen-solution ([`eigen::EigenSolution::dense_vectors`]).
    pub dense_vectors: bool,
}

/// A real part above this fraction of the largest |λ| counts as growth: the central
/// differences leave the rigid-body eigenvalues (double zeros) scattered by about the
/// square root of their error.
pub const UNSTABLE_RE_FRACTION: f64 = 1e-8;

/// Linearizes `mech` at `state`, solves and classifies.
pub fn analyze(
    mech: &Mechanism,
    state: &State,
    layout: &ChainLayout,
    opts: &ModalOptions,
) -> Result<ModalResult, eigen::EigenError> {
    let t0 = Instant::now();
    let a = state_matrix(mech, state, &opts.steps);
    let n_states = a.nrows();
    let t1 = Instant::now();
    let mirror = mirror::Mirror::of(mech, state);
    let band = eigen::Band {
        max_modulus: opts.max_freq_hz.map(|f| f * TAU),
        rigid_modulus: opts.classify.rigid_below_hz * TAU,
    };
    let sol = eigen::solve(a, band, mirror.as_ref(), || {
        state_matrix(mech, state, &opts.steps)
    })?;
    let t2 = Instant::now();

    let (scale, dense_vectors) = (sol.scale, sol.dense_vectors);
    let (values, shapes) = (sol.values, sol.vectors);
    let mut labels: Vec<Label> = values
        .iter()
        .zip(&shapes)
        .map(|(&l, shape)| {
            let label =
                classify::classify(mech, state, layout, &opts.classify, l.norm() / TAU, shape);
            // A real eigenvalue is an overdamped motion, not a chain vibration.
            let oscillates = l.im.abs() > eigen::REAL_FRACTION * scale;
            if oscillates || label.class == ModeClass::RigidBody {
                label
            } else {
                Label {
                    class: ModeClass::Other,
                    span: None,
                    harmonic: None,
                    score: 0.0,
                }
            }
        })
        .collect();
    classify::resolve_duplicates(&mut labels);
    let mut modes: Vec<Mode> = values
        .into_iter()
        .zip(shapes)
        .zip(&labels)
        .map(|((l, shape), label)| {
            // Vibrations in which the hull carries most of the motion are its own, whatever
            // the chain does with it (a moving track couples into the hull's bounce).
            let hull = layout
                .hull
                .filter(|_| {
                    label.class != ModeClass::RigidBody && l.im.abs() > eigen::REAL_FRACTION * scale
                })
                .map(|h| classify::hull_motion(mech, state, h, &shape))
                .filter(|&(share, _)| share >= opts.classify.hull_share);
            Mode {
                index: 0,
                freq_hz: l.norm() / TAU,
                damped_freq_hz: l.im.abs() / TAU,
                damping_ratio: if l.norm() > 0.0 {
                    -l.re / l.norm()
                } else {
                    0.0
                },
                eig_re: l.re,
                eig_im: l.im.abs(),
                unstable: l.re > UNSTABLE_RE_FRACTION * scale,
                string_ratio: None,
                class: if hull.is_some() {
                    ModeClass::Hull
                } else {
                    label.class
                },
                span: label.span,
                harmonic: label.harmonic,
                hull_motion: hull.map(|(_, m)| m),
                signature: classify::run_signature(mech, state, layout, &shape),
                shape,
            }
        })
        .collect();
    modes.sort_by(|a, b| {
        a.freq_hz
            .total_cmp(&b.freq_hz)
            .then(a.eig_re.total_cmp(&b.eig_re))
    });
    for (i, m) in modes.iter_mut().enumerate() {
        m.index = i;
    }
    Ok(ModalResult {
        n_states,
        modes,
        linearize_time: t1 - t0,
        eigen_time: t2 - t1,
        dense_vectors,
    })
}
