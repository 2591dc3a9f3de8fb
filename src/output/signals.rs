//! The JSON plot channels of CLI.md and their JSON Schemas: `/vehicle/hull`, `/drive`,
//! `/track/spans`, `/wheels`, `/run`. Every field a schema lists is required, so a
//! reader can rely on it (Foxglove's own schemas do the same).

use super::WheelReport;
use crate::engine::energy::Energy;
use crate::engine::{BodyState, Quat, Vec3};
use serde_json::{Value, json};

const DRAFT: &str = "https://json-schema.org/draft/2020-12/schema";

fn number() -> Value {
    json!({"type": "number"})
}

fn xyz() -> Value {
    json!({"type": "object", "properties": {"x": number(), "y": number(), "z": number()}, "required": ["x", "y", "z"]})
}

fn object(title: &str, properties: Value) -> Value {
    let required: Vec<String> = properties
        .as_object()
        .map(|o| o.keys().cloned().collect())
        .unwrap_or_default();
    json!({"$schema": DRAFT, "title": title, "type": "object", "properties": properties, "required": required})
}

fn array_of(items: Value) -> Value {
    json!({"type": "array", "items": items})
}

fn v(x: &Vec3) -> Value {
    json!({"x": x.x, "y": x.y, "z": x.z})
}

/// `/vehicle/hull`: the hull's centre of mass in the world frame.
pub fn hull_schema() -> Value {
    object(
        "trackdyn.Hull",
        json!({"t": number(), "position": xyz(), "roll_rad": number(), "pitch_rad": number(), "yaw_rad": number(),
               "velocity": xyz(), "acceleration": xyz()}),
    )
}

/// Roll, pitch and yaw of `q` [rad], ISO 8855's angles in the world frame (x forward, y
/// left, z up): the intrinsic z–y′–x″ sequence (yaw about z, pitch about the turned y,
/// roll about the twice-turned x), each right-handed, so pitch is positive nose down and
/// roll positive right side down. Every output that names these angles uses this.
pub fn attitude_rad(q: &Quat) -> (f64, f64, f64) {
    q.euler_angles()
}

pub fn hull(t_s: f64, b: &BodyState, acceleration: &Vec3) -> Value {
    let (roll, pitch, yaw) = attitude_rad(&b.orientation);
    json!({"t": t_s, "position": v(&b.position_m), "roll_rad": roll, "pitch_rad": pitch, "yaw_rad": yaw,
           "velocity": v(&b.velocity_mps), "acceleration": v(acceleration)})
}

/// One sprocket on `/drive`.
pub struct SprocketSignal {
    pub side: String,
    pub omega_radps: f64,
    pub torque_nm: f64,
}

pub fn drive_schema() -> Value {
    let sprocket = json!({"type": "object", "properties": {"side": {"type": "string"}, "omega_radps": number(), "torque_nm": number()},
                          "required": ["side", "omega_radps", "torque_nm"]});
    object(
        "trackdyn.Drive",
        json!({"t": number(), "target_speed_mps": number(), "speed_mps": number(), "sprockets": array_of(sprocket)}),
    )
}

pub fn drive(
    t_s: f64,
    target_speed_mps: f64,
    speed_mps: f64,
    sprockets: &[SprocketSignal],
) -> Value {
    let s: Vec<Value> = sprockets
        .iter()
        .map(|s| json!({"side": s.side, "omega_radps": s.omega_radps, "torque_nm": s.torque_nm}))
        .collect();
    json!({"t": t_s, "target_speed_mps": target_speed_mps, "speed_mps": speed_mps, "sprockets": s})
}

pub fn spans_schema() -> Value {
    let span = json!({"type": "object", "properties": {"index": {"type": "integer"}, "tension_n": number()}, "required": ["index", "tension_n"]});
    let side = json!({"type": "object", "properties": {"side": {"type": "string"}, "spans": array_of(span)}, "required": ["side", "spans"]});
    object(
        "trackdyn.TrackSpans",
        json!({"t": number(), "sides": array_of(side)}),
    )
}

/// `/track/spans` from (side, [(span index, mean tension)]).
pub fn spans(t_s: f64, sides: &[(String, Vec<(usize, f64)>)]) -> Value {
    let s: Vec<Value> = sides
        .iter()
        .map(|(side, spans)| {
            json!({"side": side, "spans": spans.iter().map(|(i, t)| json!({"index": i, "tension_n": t})).collect::<Vec<_>>()})
        })
        .collect();
    json!({"t": t_s, "sides": s})
}

pub fn wheels_schema() -> Value {
    let wheel = json!({"type": "object", "properties": {"name": {"type": "string"}, "side": {"type": "string"},
                       "normal_force_n": number(), "arm_angle_rad": number()},
                       "required": ["name", "side", "normal_force_n", "arm_angle_rad"]});
    object(
        "trackdyn.Wheels",
        json!({"t": number(), "wheels": array_of(wheel)}),
    )
}

pub fn wheels(t_s: f64, wheels: &[WheelReport]) -> Value {
    json!({"t": t_s, "wheels": wheels})
}

pub fn run_schema() -> Value {
    let energy = json!({"type": "object", "properties": {"kinetic_j": number(), "elastic_j": number(), "gravity_j": number(),
                        "load_j": number(), "contact_j": number(), "dissipated_j": number(), "external_work_j": number()},
                        "required": ["kinetic_j", "elastic_j", "gravity_j", "load_j", "contact_j", "dissipated_j", "external_work_j"]});
    object(
        "trackdyn.Run",
        json!({"t": number(), "step": {"type": "integer"}, "dt": number(), "phase": {"type": "string"}, "energy": energy}),
    )
}

/// `/run`: the energy terms, `contact_j` the elastic energy of the contact springs (not in
/// [`Energy`], which holds the force elements').
pub fn run(t_s: f64, step: u64, dt_s: f64, phase: &str, e: &Energy, contact_j: f64) -> Value {
    json!({"t": t_s, "step": step, "dt": dt_s, "phase": phase,
           "energy": {"kinetic_j": e.kinetic_j, "elastic_j": e.elastic_j, "gravity_j": e.gravity_j, "load_j": e.load_j,
                      "contact_j": contact_j, "dissipated_j": e.dissipated_j, "external_work_j": e.external_work_j}})
}

#[cfg(test)]
mod tests {
    use super::attitude_rad;
    use crate::engine::{Quat, Vec3};

    /// Nose down, right side down and a turn to the left are the positive angles.
    #[test]
    fn attitude_signs_follow_iso_8855() {
        let nose_down = Quat::from_axis_angle(&Vec3::y_axis(), 0.1);
        assert!((nose_down * Vec3::x()).z < 0.0);
        assert!((attitude_rad(&nose_down).1 - 0.1).abs() < 1e-12);
        let right_down = Quat::from_axis_angle(&Vec3::x_axis(), 0.2);
        assert!((right_down * -Vec3::y()).z < 0.0);
        assert!((attitude_rad(&right_down).0 - 0.2).abs() < 1e-12);
        let left_turn = Quat::from_axis_angle(&Vec3::z_axis(), 0.3);
        assert!((left_turn * Vec3::x()).y > 0.0);
        assert!((attitude_rad(&left_turn).2 - 0.3).abs() < 1e-12);
    }
}
