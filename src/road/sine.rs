//! A sinusoidal road: flat up to `start_m`, then z = w(s)·A·sin(2πs/λ) over `length_m`
//! (s = x − start), flat after. The weight w fades the sine in over the first `taper_m`
//! and out over the last (smoothstep 3u² − 2u³, u = s/taper), so height and slope are
//! continuous at both junctions (w = w' = 0 there): C1, and C1 inside too.

use crate::input::Checker;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// `Sine(amplitude_m: 0.04, wavelength_m: 0.1579, start_m: 10.0, length_m: 280.0)`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SineSpec {
    /// Half the peak-to-peak height [m].
    pub amplitude_m: f64,
    pub wavelength_m: f64,
    /// Length of the flat lead-in: the sine starts here [m].
    pub start_m: f64,
    /// Length of the sine [m]; the flat lead-out follows.
    pub length_m: f64,
    /// Fade-in and fade-out length [m] (default: one wavelength).
    #[serde(default)]
    pub taper_m: Option<f64>,
}

impl SineSpec {
    pub fn taper(&self) -> f64 {
        self.taper_m.unwrap_or(self.wavelength_m)
    }

    pub fn check(&self, c: &mut Checker, f: &str) {
        c.non_negative(&format!("{f}.amplitude_m"), self.amplitude_m);
        c.positive(&format!("{f}.wavelength_m"), self.wavelength_m);
        c.finite(&format!("{f}.start_m"), self.start_m);
        c.positive(&format!("{f}.length_m"), self.length_m);
        let t = self.taper();
        if !(t > 0.0 && t.is_finite()) {
            c.fail(
                format!("{f}.taper_m"),
                format!("must be a positive number, got {t}"),
            );
        } else if self.length_m.is_finite() && 2.0 * t > self.length_m {
            c.fail(
                format!("{f}.taper_m"),
                format!(
                    "fade-in and fade-out ({t} m each) do not fit in length_m = {}",
                    self.length_m
                ),
            );
        }
    }
}

/// Smoothstep weight and its derivative at u (clamped to [0, 1]).
fn smoothstep(u: f64) -> (f64, f64) {
    if u <= 0.0 {
        (0.0, 0.0)
    } else if u >= 1.0 {
        (1.0, 0.0)
    } else {
        (u * u * (3.0 - 2.0 * u), 6.0 * u * (1.0 - u))
    }
}

impl SineSpec {
    /// Height [m] and slope at x.
    pub fn eval(&self, x: f64) -> (f64, f64) {
        let s = x - self.start_m;
        if !(s > 0.0 && s < self.length_m) {
            return (0.0, 0.0);
        }
        let t = self.taper();
        let (wi, dwi) = smoothstep(s / t);
        let (wo, dwo) = smoothstep((self.length_m - s) / t);
        let w = wi * wo;
        let dw = dwi / t * wo - wi * dwo / t;
        let k = 2.0 * PI / self.wavelength_m;
        let (sin, cos) = (k * s).sin_cos();
        let a = self.amplitude_m;
        (w * a * sin, dw * a * sin + w * a * k * cos)
    }
}
