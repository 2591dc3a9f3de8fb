//! Track shoe and link data (the ATV "track segment" and "track segment link").
//!
//! Shoe body axes: x along the track, y along the pin (lateral), z normal to the shoe.
//! Link axes (ATV's track-segment frame): x along the track, y normal to the shoe,
//! z = x × y the pin axis, which is the shoe's −y.

use crate::engine::force::BushingLaw;
use crate::engine::{Pose, Quat, Vec3};
use crate::input::Checker;
use serde::{Deserialize, Serialize};

/// Principal inertia of a shoe about its centre of mass [kg·m²].
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ShoeInertia {
    pub along_track: f64,
    pub pin: f64,
    pub normal: f64,
}

/// A track shoe.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ShoeSpec {
    /// Distance between the shoe's two pins [m].
    pub pitch_m: f64,
    pub mass_kg: f64,
    pub inertia_kg_m2: ShoeInertia,
}

/// Per-axis values in link axes: x along the track, y shoe normal, z pin.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct LinkAxes {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

impl LinkAxes {
    fn vec(&self) -> Vec3 {
        Vec3::new(self.x, self.y, self.z)
    }

    fn check(&self, c: &mut Checker, field: &str) {
        for (axis, v) in [("x", self.x), ("y", self.y), ("z", self.z)] {
            c.non_negative(&format!("{field}.{axis}"), v);
        }
    }
}

/// The compliant link between two neighbouring shoes, acting at their common pin.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct LinkSpec {
    pub stiffness_n_per_m: LinkAxes,
    pub damping_ns_per_m: LinkAxes,
    /// About x (torsion), y (lateral bending), z (pin: vertical bending) [N·m/rad].
    pub rot_stiffness_nm_per_rad: LinkAxes,
    pub rot_damping_nms_per_rad: LinkAxes,
    /// Relative pin rotation at zero pin torque.
    pub unload_angle_deg: f64,
}

impl ShoeSpec {
    /// Body-axis principal inertia (x along, y pin, z normal).
    pub fn inertia_body(&self) -> Vec3 {
        let i = &self.inertia_kg_m2;
        Vec3::new(i.along_track, i.pin, i.normal)
    }

    pub fn check(&self, c: &mut Checker, field: &str) {
        c.positive(&format!("{field}.pitch_m"), self.pitch_m);
        c.positive(&format!("{field}.mass_kg"), self.mass_kg);
        let i = &self.inertia_kg_m2;
        for (axis, v) in [
            ("along_track", i.along_track),
            ("pin", i.pin),
            ("normal", i.normal),
        ] {
            c.positive(&format!("{field}.inertia_kg_m2.{axis}"), v);
        }
    }

    /// Pose of the link frame at the shoe's front (`+1`) or rear (`−1`) pin, shoe axes.
    pub fn pin_frame(&self, end: f64) -> Pose {
        let link_axes = Quat::from_axis_angle(&Vec3::x_axis(), std::f64::consts::FRAC_PI_2);
        Pose::from_parts(
            Vec3::new(0.5 * end * self.pitch_m, 0.0, 0.0).into(),
            link_axes,
        )
    }
}

impl LinkSpec {
    pub fn law(&self) -> BushingLaw {
        BushingLaw {
            stiffness_n_per_m: self.stiffness_n_per_m.vec(),
            damping_ns_per_m: self.damping_ns_per_m.vec(),
            rot_stiffness_nm_per_rad: self.rot_stiffness_nm_per_rad.vec(),
            rot_damping_nms_per_rad: self.rot_damping_nms_per_rad.vec(),
            unload_angle_rad: self.unload_angle_deg.to_radians(),
        }
    }

    pub fn check(&self, c: &mut Checker, field: &str) {
        self.stiffness_n_per_m
            .check(c, &format!("{field}.stiffness_n_per_m"));
        if self.stiffness_n_per_m.x == 0.0 {
            c.fail(
                format!("{field}.stiffness_n_per_m.x"),
                "must be positive: a link needs axial stiffness to carry tension",
            );
        }
        self.damping_ns_per_m
            .check(c, &format!("{field}.damping_ns_per_m"));
        self.rot_stiffness_nm_per_rad
            .check(c, &format!("{field}.rot_stiffness_nm_per_rad"));
        self.rot_damping_nms_per_rad
            .check(c, &format!("{field}.rot_damping_nms_per_rad"));
        if !(self.unload_angle_deg.is_finite() && self.unload_angle_deg.abs() < 90.0) {
            c.fail(
                format!("{field}.unload_angle_deg"),
                format!("must lie within ±90°, got {}", self.unload_angle_deg),
            );
        }
    }
}
