//! What each swept parameter changed: the largest relative change of any output over the
//! cases, "no effect" below [`NO_EFFECT`], and for the chain's parameters the size of their
//! direct action against the tension's moment (the notes of `sweep.md` and stdout).

use super::SweepReport;
use crate::scenario::sweep::ChainFacts;
use serde::Serialize;
use std::fmt::Write as _;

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

impl SweepReport {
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
    pub(super) fn effects(&self) -> Vec<Effect> {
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
}
