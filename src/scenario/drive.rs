//! The velocity controller of the drive, with the semantics of the ATV velocity
//! controller the reference study used (docs/src/reference/study.md): a target speed profile, a PI
//! law on the speed error, the measured speed low-pass filtered, the engine torque capped
//! by a torque and a power limit, braking capped by the brake torque; the vehicle speed is
//! the sprocket's spin times an effective radius.
//!
//! The controller is sampled once per integration step and its torque held over the step
//! (zero-order hold), so `f(t, x)` stays a pure function of the state and the held torque:
//! the linearization freezes it like the contact set.

use crate::engine::ControllerState;
use crate::input::Checker;
use serde::{Deserialize, Serialize};

/// A scenario's drive: what speed to hold and how hard the drive may push.
/// Defaults are the study's controller (docs/src/reference/study.md, Adams units converted:
/// N·mm/(mm/s) = N·m/(m/s), N·mm/mm = N·m/m, 1e7 N·mm = 1e4 N·m).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct DriveSection {
    /// Target speed over ride time, `(t_s, speed_mps)` points: linear in between, the
    /// first speed before the first point, the last after the last.
    pub target_mps: Vec<(f64, f64)>,
    /// Proportional gain: torque per speed error [N·m/(m/s)].
    pub p_gain_nms_per_m: f64,
    /// Integral gain: torque per distance error [N·m/m].
    pub i_gain_nm_per_m: f64,
    /// Cutoff of the first-order filter on the measured speed [Hz].
    pub cutoff_hz: f64,
    /// Largest drive power per sprocket [W].
    pub max_power_w: f64,
    /// Largest drive torque per sprocket [N·m].
    pub max_torque_nm: f64,
    /// Largest braking torque per sprocket [N·m].
    pub max_brake_torque_nm: f64,
    /// Vehicle speed per sprocket spin [m/rad]: n_teeth·pitch/2π is the chain's mean
    /// speed (0.2668 m for 11 teeth of 152.4 mm); the study used 0.26633 m.
    pub effective_radius_m: f64,
}

impl Default for DriveSection {
    fn default() -> Self {
        Self {
            target_mps: vec![(0.0, 0.0), (5.0, 2.5)],
            p_gain_nms_per_m: 2.7e4,
            i_gain_nm_per_m: 20.0,
            cutoff_hz: 50.0,
            max_power_w: 5.0e5,
            max_torque_nm: 1.0e4,
            max_brake_torque_nm: 1.0e6,
            effective_radius_m: 0.26633,
        }
    }
}

impl DriveSection {
    pub fn check(&self, c: &mut Checker, field: &str) {
        if self.target_mps.is_empty() {
            c.fail(
                format!("{field}.target_mps"),
                "needs at least one (t_s, speed_mps) point",
            );
        }
        for (i, w) in self.target_mps.windows(2).enumerate() {
            if w[1].0.partial_cmp(&w[0].0) != Some(std::cmp::Ordering::Greater) {
                c.fail(
                    format!("{field}.target_mps[{}]", i + 1),
                    format!("times must increase, got {} after {}", w[1].0, w[0].0),
                );
            }
        }
        for (i, (t, v)) in self.target_mps.iter().enumerate() {
            c.finite(&format!("{field}.target_mps[{i}].t_s"), *t);
            c.finite(&format!("{field}.target_mps[{i}].speed_mps"), *v);
        }
        c.non_negative(&format!("{field}.p_gain_nms_per_m"), self.p_gain_nms_per_m);
        c.non_negative(&format!("{field}.i_gain_nm_per_m"), self.i_gain_nm_per_m);
        c.positive(&format!("{field}.cutoff_hz"), self.cutoff_hz);
        c.positive(&format!("{field}.max_power_w"), self.max_power_w);
        c.non_negative(&format!("{field}.max_torque_nm"), self.max_torque_nm);
        c.non_negative(
            &format!("{field}.max_brake_torque_nm"),
            self.max_brake_torque_nm,
        );
        c.positive(
            &format!("{field}.effective_radius_m"),
            self.effective_radius_m,
        );
    }

    /// Target speed at ride time `t_s` [m/s].
    pub fn target_at(&self, t_s: f64) -> f64 {
        let pts = &self.target_mps;
        match pts.iter().position(|&(t, _)| t > t_s) {
            Some(0) => pts[0].1,
            None => pts.last().map_or(0.0, |p| p.1),
            Some(k) => {
                let ((t0, v0), (t1, v1)) = (pts[k - 1], pts[k]);
                v0 + (v1 - v0) * (t_s - t0) / (t1 - t0)
            }
        }
    }
}

/// A drive's speed controller: its section; what it remembers between steps is in the
/// state (`engine::ControllerState`), so a `State` checkpoints the run with it.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedController {
    pub section: DriveSection,
}

impl SpeedController {
    pub fn new(section: DriveSection) -> Self {
        Self { section }
    }

    /// The memory of a controller at rest, measuring `speed_mps`.
    pub fn at_rest(speed_mps: f64) -> ControllerState {
        ControllerState {
            speed_mps,
            distance_error_m: 0.0,
        }
    }

    /// One sample of `dt_s` at ride time `t_s` with the sprocket spinning at `omega_radps`
    /// (forward positive): filters the speed, integrates the error (in `memory`) and
    /// returns the torque to hold over the next step [N·m].
    pub fn update(
        &self,
        memory: &mut ControllerState,
        t_s: f64,
        dt_s: f64,
        omega_radps: f64,
    ) -> f64 {
        let s = &self.section;
        let measured = omega_radps * s.effective_radius_m;
        // Exact discretization of the first-order low-pass over one step.
        let alpha = 1.0 - (-std::f64::consts::TAU * s.cutoff_hz * dt_s).exp();
        memory.speed_mps += alpha * (measured - memory.speed_mps);
        let error = s.target_at(t_s) - memory.speed_mps;
        let demand = s.p_gain_nms_per_m * error + s.i_gain_nm_per_m * memory.distance_error_m;
        let torque = self.limit(demand, omega_radps);
        // Conditional integration: no wind-up while the limit holds the torque.
        let saturated = torque != demand && error.signum() == demand.signum();
        if !saturated {
            memory.distance_error_m += error * dt_s;
        }
        torque
    }

    /// The demanded torque within the engine's torque and power and the brake's limits.
    fn limit(&self, demand_nm: f64, omega_radps: f64) -> f64 {
        let s = &self.section;
        if demand_nm >= 0.0 {
            let power_cap = s.max_power_w / omega_radps.abs().max(f64::MIN_POSITIVE);
            demand_nm.min(s.max_torque_nm).min(power_cap)
        } else {
            demand_nm.max(-s.max_brake_torque_nm)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The study's profile: 0 → 2.5 m/s over 0–5 s, held after, 0 before.
    #[test]
    fn target_profile_interpolates_and_holds() {
        let d = DriveSection::default();
        assert_eq!(d.target_at(-1.0), 0.0);
        assert!((d.target_at(2.0) - 1.0).abs() < 1e-15);
        assert_eq!(d.target_at(5.0), 2.5);
        assert_eq!(d.target_at(40.0), 2.5);
    }

    /// A sprocket-and-vehicle plant J_eq ω̇ = τ − τ_r (J_eq = m r², m = 12 t, r = 0.26633,
    /// τ_r = 400 N·m resistance) under the PI law: after the ramp the speed tracks the
    /// target, with the steady error of a P-dominated loop, τ_r/P = 1.5e-2 m/s, shrinking
    /// as the integral builds (tolerance: within that bound after 10 s).
    #[test]
    fn pi_law_tracks_a_ramp_on_an_inertia() {
        let d = DriveSection::default();
        let (r, m, tau_r, dt) = (d.effective_radius_m, 12_000.0, 400.0, 1e-3);
        let j = m * r * r;
        let c = SpeedController::new(d.clone());
        let mut memory = SpeedController::at_rest(0.0);
        let mut omega = 0.0_f64;
        for k in 0..20_000 {
            let t = k as f64 * dt;
            let tau = c.update(&mut memory, t, dt, omega);
            omega += dt * (tau - tau_r * omega.signum()) / j;
        }
        let speed = omega * r;
        let error = 2.5 - speed;
        assert!(
            error > 0.0 && error < tau_r / d.p_gain_nms_per_m,
            "error {error}"
        );
    }

    /// The caps: torque ≤ max torque at low speed, ≤ P_max/ω at speed, braking ≥ −brake
    /// cap; the integral stops growing while the torque is capped.
    #[test]
    fn torque_and_power_limits_hold() {
        let d = DriveSection {
            target_mps: vec![(0.0, 30.0)],
            ..DriveSection::default()
        };
        let c = SpeedController::new(d.clone());
        let mut memory = SpeedController::at_rest(0.0);
        assert_eq!(c.update(&mut memory, 0.0, 1e-3, 0.1), d.max_torque_nm);
        assert_eq!(memory.distance_error_m, 0.0);
        let omega = 100.0;
        let mut memory = SpeedController::at_rest(0.0);
        assert!((c.update(&mut memory, 0.0, 1e-3, omega) - d.max_power_w / omega).abs() < 1e-9);
        let brake = DriveSection {
            target_mps: vec![(0.0, 0.0)],
            max_brake_torque_nm: 500.0,
            ..d
        };
        let c = SpeedController::new(brake);
        let mut memory = SpeedController::at_rest(10.0);
        assert_eq!(c.update(&mut memory, 0.0, 1e-3, 10.0 / 0.26633), -500.0);
    }
}
