//! The JSON plot channels of docs/src/reference/outputs.md: `/vehicle/hull`, `/drive`, `/track/spans`, `/wheels`,
//! `/run`. Each message is a struct; its JSON Schema is generated from the same struct
//! ([`schema`]), so the two cannot drift. Every field is required (no `Option`s), so a
//! reader can rely on it (Foxglove's own schemas do the same); subschemas are inlined
//! (no `$ref`) for viewers that do not resolve references.

use super::WheelReport;
use crate::engine::energy::Energy;
use crate::engine::{BodyState, Quat, Vec3};
use schemars::JsonSchema;
use serde::Serialize;

/// The JSON Schema (draft 2020-12) of message type `T`.
pub fn schema<T: JsonSchema>() -> serde_json::Value {
    let generator = schemars::generate::SchemaSettings::draft2020_12()
        .with(|s| s.inline_subschemas = true)
        .into_generator();
    generator.into_root_schema_for::<T>().to_value()
}

/// Roll, pitch and yaw of `q` [rad], ISO 8855's angles in the world frame (x forward, y
/// left, z up): the intrinsic z–y′–x″ sequence (yaw about z, pitch about the turned y,
/// roll about the twice-turned x), each right-handed, so pitch is positive nose down and
/// roll positive right side down. Every output that names these angles uses this.
pub fn attitude_rad(q: &Quat) -> (f64, f64, f64) {
    q.euler_angles()
}

/// A vector in the world frame.
#[derive(Debug, Clone, Copy, Serialize, JsonSchema)]
pub struct Xyz {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

impl From<&Vec3> for Xyz {
    fn from(v: &Vec3) -> Self {
        Self {
            x: v.x,
            y: v.y,
            z: v.z,
        }
    }
}

/// `/vehicle/hull`: the hull's centre of mass in the world frame.
#[derive(Debug, Clone, Serialize, JsonSchema)]
#[schemars(title = "trackdyn.Hull")]
pub struct Hull {
    /// Simulated time [s].
    pub t: f64,
    /// [m]
    pub position: Xyz,
    /// ISO 8855 angles ([`attitude_rad`]) [rad].
    pub roll_rad: f64,
    pub pitch_rad: f64,
    pub yaw_rad: f64,
    /// [m/s]
    pub velocity: Xyz,
    /// [m/s²]
    pub acceleration: Xyz,
}

impl Hull {
    pub fn new(t_s: f64, b: &BodyState, acceleration: &Vec3) -> Self {
        let (roll_rad, pitch_rad, yaw_rad) = attitude_rad(&b.orientation);
        Self {
            t: t_s,
            position: (&b.position_m).into(),
            roll_rad,
            pitch_rad,
            yaw_rad,
            velocity: (&b.velocity_mps).into(),
            acceleration: acceleration.into(),
        }
    }
}

/// One sprocket on `/drive`.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct SprocketSignal {
    pub side: String,
    /// Spin relative to the hull about the sprocket's axle [rad/s].
    pub omega_radps: f64,
    /// Drive (or parking hold) torque about the axle [N·m].
    pub torque_nm: f64,
}

/// `/drive`: the speed controller's target, the hull's speed and the sprockets.
#[derive(Debug, Clone, Serialize, JsonSchema)]
#[schemars(title = "trackdyn.Drive")]
pub struct Drive {
    pub t: f64,
    pub target_speed_mps: f64,
    /// The hull's velocity along its forward axis [m/s].
    pub speed_mps: f64,
    pub sprockets: Vec<SprocketSignal>,
}

/// One span's mean tension.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct SpanTension {
    pub index: usize,
    pub tension_n: f64,
}

/// One side's spans.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct SideSpans {
    pub side: String,
    pub spans: Vec<SpanTension>,
}

/// `/track/spans`: the upper run's span tensions per side.
#[derive(Debug, Clone, Serialize, JsonSchema)]
#[schemars(title = "trackdyn.TrackSpans")]
pub struct TrackSpans {
    pub t: f64,
    pub sides: Vec<SideSpans>,
}

/// `/wheels`: road-wheel loads and arm angles.
#[derive(Debug, Clone, Serialize, JsonSchema)]
#[schemars(title = "trackdyn.Wheels")]
pub struct Wheels {
    pub t: f64,
    pub wheels: Vec<WheelReport>,
}

/// The energy terms on `/run` [J].
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct EnergyTerms {
    pub kinetic_j: f64,
    pub elastic_j: f64,
    pub gravity_j: f64,
    pub load_j: f64,
    /// Elastic energy of the contact springs (not in [`Energy`], which holds the force
    /// elements').
    pub contact_j: f64,
    pub dissipated_j: f64,
    pub external_work_j: f64,
}

/// `/run`: the step and the energy ledger.
#[derive(Debug, Clone, Serialize, JsonSchema)]
#[schemars(title = "trackdyn.Run")]
pub struct Run {
    pub t: f64,
    pub step: u64,
    pub dt: f64,
    /// `settle`, `run`, `ride`, `end`.
    pub phase: String,
    pub energy: EnergyTerms,
}

impl Run {
    pub fn new(t_s: f64, step: u64, dt_s: f64, phase: &str, e: &Energy, contact_j: f64) -> Self {
        Self {
            t: t_s,
            step,
            dt: dt_s,
            phase: phase.to_string(),
            energy: EnergyTerms {
                kinetic_j: e.kinetic_j,
                elastic_j: e.elastic_j,
                gravity_j: e.gravity_j,
                load_j: e.load_j,
                contact_j,
                dissipated_j: e.dissipated_j,
                external_work_j: e.external_work_j,
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every key a message has, at every level, is a required property of its schema, and
    /// the schema names no other.
    fn keys_match(message: &impl Serialize, schema: &serde_json::Value, at: &str) {
        let message = serde_json::to_value(message).unwrap();
        fn walk(m: &serde_json::Value, s: &serde_json::Value, at: &str) {
            match m {
                serde_json::Value::Object(map) => {
                    let mut keys: Vec<&String> = map.keys().collect();
                    let mut required: Vec<&str> = s["required"]
                        .as_array()
                        .unwrap_or_else(|| panic!("{at}: no required list in {s}"))
                        .iter()
                        .map(|k| k.as_str().unwrap())
                        .collect();
                    keys.sort();
                    required.sort();
                    assert_eq!(keys, required, "{at}");
                    for (k, v) in map {
                        walk(v, &s["properties"][k], &format!("{at}.{k}"));
                    }
                }
                serde_json::Value::Array(items) => {
                    for v in items {
                        walk(v, &s["items"], &format!("{at}[]"));
                    }
                }
                _ => assert!(s.get("type").is_some(), "{at}: untyped {s}"),
            }
        }
        walk(&message, schema, at);
    }

    #[test]
    fn schemas_describe_the_messages() {
        let b = BodyState::at_rest(Vec3::new(1.0, 2.0, 3.0), Quat::identity());
        keys_match(
            &Hull::new(1.0, &b, &Vec3::zeros()),
            &schema::<Hull>(),
            "Hull",
        );
        let sprocket = SprocketSignal {
            side: "left".into(),
            omega_radps: 1.0,
            torque_nm: 2.0,
        };
        let drive = Drive {
            t: 0.0,
            target_speed_mps: 1.0,
            speed_mps: 1.0,
            sprockets: vec![sprocket],
        };
        keys_match(&drive, &schema::<Drive>(), "Drive");
        let spans = TrackSpans {
            t: 0.0,
            sides: vec![SideSpans {
                side: "left".into(),
                spans: vec![SpanTension {
                    index: 1,
                    tension_n: 1e4,
                }],
            }],
        };
        keys_match(&spans, &schema::<TrackSpans>(), "TrackSpans");
        let wheels = Wheels {
            t: 0.0,
            wheels: vec![WheelReport {
                name: "road_wheel_1".into(),
                side: "left".into(),
                normal_force_n: 1.0,
                arm_angle_rad: 0.5,
            }],
        };
        keys_match(&wheels, &schema::<Wheels>(), "Wheels");
        let run = Run::new(0.0, 1, 1e-3, "run", &Energy::default(), 0.0);
        keys_match(&run, &schema::<Run>(), "Run");
        assert_eq!(schema::<Run>()["title"], "trackdyn.Run");
    }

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
