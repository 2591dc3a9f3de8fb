//! Mode-shape animations: each selected mode drawn as the mechanism oscillating about
//! its linearization state, one mode after the other, in slow motion (one cycle per
//! second of log time, three cycles each), on `/tf` with the geometry on `/scene` and a
//! `/modal` JSON channel naming the mode shown and the amplitude scale.
//!
//! The displacement `Re(c·v e^{iωt})` of the mode shape `v` (tangent coordinates: world
//! translation and rotation vector per body) is scaled so that the largest body motion,
//! `|u| + ARM_M·|φ|`, is `AMPLITUDE_M` (so a torsion mode turns shoes by at most
//! 0.2 rad), and applied on the tangent space as in the linearization.

use super::mcap_log::{LogError, McapLog};
use super::scene;
use crate::engine::rotation;
use crate::engine::{Mechanism, State, Vec3};
use crate::modal::{Mode, STATES_PER_BODY};
use nalgebra::Complex;
use std::path::Path;

/// Largest body translation of an animated mode [m].
pub const AMPLITUDE_M: f64 = 0.02;
/// Lever that weighs rotations against translations in the scale (half a shoe) [m].
const ARM_M: f64 = 0.1;
const CYCLES: usize = 3;
const FRAMES_PER_CYCLE: usize = 30;

/// `/modal`: the mode being shown.
#[derive(serde::Serialize, schemars::JsonSchema)]
#[schemars(title = "trackdyn.ModeShown")]
struct ModeShown {
    t: f64,
    index: usize,
    freq_hz: f64,
    damping_ratio: f64,
    class: crate::modal::ModeClass,
    #[schemars(required)]
    span: Option<usize>,
    #[schemars(required)]
    harmonic: Option<usize>,
    /// Shape scale: displacement per unit of the eigenvector.
    scale: f64,
    amplitude_m: f64,
    /// The slow-motion factor: one cycle per log second.
    slow_motion: f64,
}

/// The state displaced by `scale·Re(shape·e^{iθ})`.
fn displaced(state: &State, shape: &[Complex<f64>], scale: Complex<f64>) -> State {
    let mut s = state.clone();
    for (i, b) in s.bodies.iter_mut().enumerate() {
        let c = |k: usize| (shape[STATES_PER_BODY * i + k] * scale).re;
        b.position_m += Vec3::new(c(0), c(1), c(2));
        b.orientation = rotation::exp(&Vec3::new(c(3), c(4), c(5))) * b.orientation;
    }
    s
}

/// Writes the animation of `modes` about `state` to `path`.
pub fn write(
    path: &Path,
    mech: &Mechanism,
    state: &State,
    modes: &[&Mode],
) -> Result<(), LogError> {
    // Written under its partial name and renamed once complete (`output::atomic`).
    let mut log = McapLog::create(&super::atomic::partial_path(path))?;
    log.write_typed("/scene", 0.0, scene::scene(mech, 0.0))?;
    let mut t = 0.0;
    let dt = 1.0 / FRAMES_PER_CYCLE as f64;
    for m in modes {
        let largest = (0..mech.n_bodies())
            .map(|i| {
                let norm = |k0: usize| {
                    (k0..k0 + 3)
                        .map(|k| m.shape[STATES_PER_BODY * i + k].norm_sqr())
                        .sum::<f64>()
                        .sqrt()
                };
                norm(0) + ARM_M * norm(3)
            })
            .fold(0.0, f64::max);
        let scale = if largest > 0.0 {
            AMPLITUDE_M / largest
        } else {
            0.0
        };
        log.log(
            t,
            super::mcap_log::Level::Info,
            &format!("mode {}: {:.3} Hz, {}", m.index, m.freq_hz, m.class.label()),
        )?;
        for frame in 0..CYCLES * FRAMES_PER_CYCLE {
            let phase = std::f64::consts::TAU * frame as f64 / FRAMES_PER_CYCLE as f64;
            let mut s = displaced(state, &m.shape, Complex::from_polar(scale, phase));
            s.t_s = t;
            log.write_typed("/tf", t, scene::frame_transforms(mech, &s))?;
            let shown = ModeShown {
                t,
                index: m.index,
                freq_hz: m.freq_hz,
                damping_ratio: m.damping_ratio,
                class: m.class,
                span: m.span,
                harmonic: m.harmonic,
                scale,
                amplitude_m: AMPLITUDE_M,
                slow_motion: m.freq_hz,
            };
            log.write_json("/modal", "trackdyn.ModeShown", t, shown)?;
            t += dt;
        }
    }
    log.finish()?;
    let mut done = super::atomic::Pending::default();
    done.add_written(path);
    done.commit().map_err(LogError::Commit)
}
