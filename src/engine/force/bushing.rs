//! The 6-DOF bushing: per-axis translational and rotational stiffness and damping between
//! two body-fixed frames. It is the ATV "track segment link" between track shoes, and,
//! with very stiff locked axes and free ones left at zero, every compliant joint
//! (revolute, slide) of the vehicle.
//!
//! **Translation.** The deflection `d` is the origin of frame 2 relative to the origin of
//! frame 1, in frame-1 axes; the force on body 2 is `F = −(K d + C ḋ)` with `ḋ` the time
//! derivative of `d` in those rotating axes. Body 1 gets `−F` and the torque `−d × F`
//! that closes the moment balance; with it the element is exactly conservative (the
//! torque is the gradient of `½ dᵀK d` with respect to frame 1's rotation) and exactly
//! dissipative (power `ḋᵀ C ḋ`), whatever the anisotropy of `K`.
//!
//! **Rotation.** The relative rotation `q = q₁⁻¹ q₂` is split into a twist about the pin
//! axis (frame z) and a swing about an axis normal to it, `q = swing ⊗ twist`. The pin
//! angle `θ = 2·atan2(q_z, q_w)` is exact (shoes wrap through tens of degrees around the
//! sprocket); the two off-axis coordinates are the small-angle swing components
//! `s = 2·(swing_x, swing_y)`. The potential `½ Σ k_i (c_i − c0_i)²` of the coordinates
//! `c = (s_x, s_y, θ)`, with `c0 = (0, 0, unload angle)`, gives the torque `Jᵀ Q` through
//! the exact Jacobian `J = ∂c/∂δ` of the coordinates under a rotation `δ` of frame 2, so the
//! rotational part is conservative too.

use super::{ForceElement, Power, Wrenches};
use crate::engine::{Marker, Mat3, Quat, State, Vec3};
use nalgebra::{Matrix3x4, Matrix4x3, Quaternion};

/// Per-axis constitutive law of a bushing, in bushing-frame axes. For the track link
/// these are the ATV track-segment axes: x along the track, y normal to the shoe, z the
/// pin. A zero stiffness and damping leaves an axis free.
#[derive(Debug, Clone, PartialEq)]
pub struct BushingLaw {
    /// Translational stiffness along frame-1 x, y, z [N/m].
    pub stiffness_n_per_m: Vec3,
    /// Translational damping [N·s/m].
    pub damping_ns_per_m: Vec3,
    /// Rotational stiffness about x (off-axis), y (off-axis), z (pin) [N·m/rad].
    pub rot_stiffness_nm_per_rad: Vec3,
    /// Rotational damping [N·m·s/rad].
    pub rot_damping_nms_per_rad: Vec3,
    /// Pin rotation of frame 2 relative to frame 1 at zero pin torque [rad].
    pub unload_angle_rad: f64,
}

/// A bushing between `frame1` and `frame2` (either may be on the ground).
#[derive(Debug, Clone, PartialEq)]
pub struct Bushing {
    pub name: String,
    pub frame1: Marker,
    pub frame2: Marker,
    pub law: BushingLaw,
}

/// World kinematics of a marker.
pub(super) struct FrameMotion {
    pub origin: Vec3,
    pub rotation: Quat,
    /// From the body's centre of mass to the marker origin, world axes.
    pub arm: Vec3,
    pub velocity: Vec3,
    pub omega_world: Vec3,
}

fn frame_motion(marker: &Marker, state: &State) -> FrameMotion {
    match marker.body {
        None => FrameMotion {
            origin: marker.pose.translation.vector,
            rotation: marker.pose.rotation,
            arm: Vec3::zeros(),
            velocity: Vec3::zeros(),
            omega_world: Vec3::zeros(),
        },
        Some(id) => {
            let b = &state.bodies[id.0];
            let arm = b.orientation * marker.offset_m();
            let omega_world = b.angular_velocity_world();
            FrameMotion {
                origin: b.position_m + arm,
                rotation: b.orientation * marker.pose.rotation,
                arm,
                velocity: b.velocity_mps + omega_world.cross(&arm),
                omega_world,
            }
        }
    }
}

/// Pin-angle coordinates of a relative rotation and their Jacobian.
#[derive(Debug, Clone, PartialEq)]
pub struct RelativeRotation {
    /// `(s_x, s_y, θ)`: small-angle swing about x and y, exact twist about z [rad].
    pub coords: Vec3,
    /// `∂coords/∂δ` for the perturbation `q ⊗ exp(δ)`, δ in frame-2 axes.
    pub jacobian: Mat3,
}

/// Decomposes `q` (frame 2 relative to frame 1) as swing ⊗ twist about z.
pub fn relative_rotation(q: &Quaternion<f64>) -> RelativeRotation {
    // q and −q are the same rotation; the hemisphere w ≥ 0 keeps θ in (−π, π].
    let q = if q.w < 0.0 { -*q } else { *q };
    let (w, x, y, z) = (q.w, q.i, q.j, q.k);
    let r2 = w * w + z * z;
    let r = r2.sqrt();
    let r3 = r2 * r;
    let a = w * x - z * y; // r · swing_x
    let b = w * y + z * x; // r · swing_y
    let coords = Vec3::new(2.0 * a / r, 2.0 * b / r, 2.0 * z.atan2(w));
    // ∂coords/∂(w, x, y, z)
    let g = Matrix3x4::new(
        2.0 * (x / r - a * w / r3),
        2.0 * w / r,
        -2.0 * z / r,
        2.0 * (-y / r - a * z / r3),
        2.0 * (y / r - b * w / r3),
        2.0 * z / r,
        2.0 * w / r,
        2.0 * (x / r - b * z / r3),
        -2.0 * z / r2,
        0.0,
        0.0,
        2.0 * w / r2,
    );
    // ∂q/∂δ: q ⊗ (0, δ/2) for q ⊗ exp(δ).
    let xi = Matrix4x3::new(-x, -y, -z, w, -z, y, z, w, -x, -y, x, w) * 0.5;
    RelativeRotation {
        coords,
        jacobian: g * xi,
    }
}

/// The bushing's deflections and loads at a state, in bushing axes.
#[derive(Debug, Clone, PartialEq)]
pub struct BushingResponse {
    /// Translational deflection `d` in frame-1 axes [m].
    pub deflection_m: Vec3,
    /// Its rate `ḋ` in the rotating frame-1 axes [m/s].
    pub deflection_rate_mps: Vec3,
    /// Force on body 2, frame-1 axes [N] (its x component is the link tension).
    pub force_n: Vec3,
    /// Rotation coordinates `(s_x, s_y, θ)` [rad].
    pub rotation_rad: Vec3,
    /// Their rates [rad/s].
    pub rotation_rate_radps: Vec3,
    /// Generalized torques on the coordinates `−(K_r (c − c0) + C_r ċ)` [N·m].
    pub torque_nm: Vec3,
}

impl Bushing {
    pub fn response(&self, state: &State) -> BushingResponse {
        self.evaluate(state).0
    }

    pub(super) fn evaluate(&self, state: &State) -> (BushingResponse, [FrameMotion; 2], Mat3) {
        let law = &self.law;
        let f1 = frame_motion(&self.frame1, state);
        let f2 = frame_motion(&self.frame2, state);
        let r1_inv = f1.rotation.inverse();
        let d = r1_inv * (f2.origin - f1.origin);
        let omega1 = r1_inv * f1.omega_world;
        let d_rate = r1_inv * (f2.velocity - f1.velocity) - omega1.cross(&d);
        let force = -(law.stiffness_n_per_m.component_mul(&d)
            + law.damping_ns_per_m.component_mul(&d_rate));

        let rel = relative_rotation((r1_inv * f2.rotation).quaternion());
        let omega_rel2 = f2.rotation.inverse() * (f2.omega_world - f1.omega_world);
        let rate = rel.jacobian * omega_rel2;
        let err = rel.coords - Vec3::new(0.0, 0.0, law.unload_angle_rad);
        let torque = -(law.rot_stiffness_nm_per_rad.component_mul(&err)
            + law.rot_damping_nms_per_rad.component_mul(&rate));
        let response = BushingResponse {
            deflection_m: d,
            deflection_rate_mps: d_rate,
            force_n: force,
            rotation_rad: rel.coords,
            rotation_rate_radps: rate,
            torque_nm: torque,
        };
        (response, [f1, f2], rel.jacobian)
    }
}

impl ForceElement for Bushing {
    fn apply(&self, state: &State, out: &mut Wrenches) -> Power {
        let (r, [f1, f2], jac) = self.evaluate(state);
        let force_w = f1.rotation * r.force_n;
        let torque_w = f2.rotation * (jac.transpose() * r.torque_nm);
        if let Some(b2) = self.frame2.body {
            out.add_force_at(b2, force_w, f2.arm);
            out.add_torque(b2, torque_w);
        }
        if let Some(b1) = self.frame1.body {
            let d_w = f2.origin - f1.origin;
            out.add_force_at(b1, -force_w, f1.arm);
            out.add_torque(b1, -torque_w - d_w.cross(&force_w));
        }
        let law = &self.law;
        let dissipated_w = r
            .deflection_rate_mps
            .dot(&law.damping_ns_per_m.component_mul(&r.deflection_rate_mps))
            + r.rotation_rate_radps.dot(
                &law.rot_damping_nms_per_rad
                    .component_mul(&r.rotation_rate_radps),
            );
        Power {
            dissipated_w,
            external_w: 0.0,
            ..Power::default()
        }
    }

    fn potential_energy_j(&self, state: &State) -> f64 {
        let r = self.response(state);
        let err = r.rotation_rad - Vec3::new(0.0, 0.0, self.law.unload_angle_rad);
        0.5 * r
            .deflection_m
            .dot(&self.law.stiffness_n_per_m.component_mul(&r.deflection_m))
            + 0.5 * err.dot(&self.law.rot_stiffness_nm_per_rad.component_mul(&err))
    }

    fn bodies(&self) -> [Option<crate::engine::BodyId>; 2] {
        [self.frame1.body, self.frame2.body]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::{Body, BodyId, BodyState, Mechanism, Pose, Workspace, evaluate, rotation};

    fn quat(axis: Vec3, angle: f64) -> Quat {
        Quat::from_axis_angle(&nalgebra::Unit::new_normalize(axis), angle)
    }

    /// The twist about the pin is exact at wrap angles; a pure twist has no swing.
    #[test]
    fn pin_angle_is_exact_at_large_rotations() {
        for deg in [-150.0_f64, -40.0, 12.0, 32.7, 90.0, 170.0] {
            let c = relative_rotation(quat(Vec3::z(), deg.to_radians()).quaternion()).coords;
            assert!(
                (c.z - deg.to_radians()).abs() < 1e-14 && c.xy().norm() < 1e-14,
                "{deg}°: {c}"
            );
        }
        // A swing after a large twist keeps the twist and reads the swing as small angles.
        let q = quat(Vec3::x(), 1e-3) * quat(Vec3::z(), 0.6);
        let c = relative_rotation(q.quaternion()).coords;
        assert!(
            (c.z - 0.6).abs() < 1e-9 && (c.x - 1e-3).abs() < 1e-9 && c.y.abs() < 1e-9,
            "{c}"
        );
    }

    /// `J = ∂c/∂δ` against central differences of `c(q ⊗ exp(δ))`, to 1e-8.
    #[test]
    fn rotation_jacobian_matches_finite_differences() {
        let q = quat(Vec3::new(0.3, -0.5, 1.0), 0.9);
        let rel = relative_rotation(q.quaternion());
        let h = 1e-6;
        for k in 0..3 {
            let mut d = Vec3::zeros();
            d[k] = h;
            let cp = relative_rotation((q * rotation::exp(&d)).quaternion()).coords;
            let cm = relative_rotation((q * rotation::exp(&-d)).quaternion()).coords;
            let fd = (cp - cm) / (2.0 * h);
            assert!(
                (fd - rel.jacobian.column(k)).norm() < 1e-8,
                "column {k}: {fd} vs {}",
                rel.jacobian.column(k)
            );
        }
    }

    /// The element is conservative: its force and torque on body 2 are minus the gradient
    /// of its potential energy (translation, and rotation about the body's own axes), for
    /// an anisotropic law with an unload angle at a skewed state. Tolerance 1e-6 relative.
    #[test]
    fn loads_are_the_gradient_of_the_potential() {
        let body = |n: &str| Body {
            name: n.into(),
            mass_kg: 1.0,
            inertia_kg_m2: Vec3::repeat(1.0),
        };
        let mut mech = Mechanism::new(vec![body("a"), body("b")], Vec3::zeros());
        let pin = Quat::from_axis_angle(&Vec3::x_axis(), 0.5 * std::f64::consts::PI);
        let bushing = Bushing {
            name: "link".into(),
            frame1: Marker::on(
                BodyId(0),
                Pose::from_parts(Vec3::new(0.1, 0.0, 0.0).into(), pin),
            ),
            frame2: Marker::on(
                BodyId(1),
                Pose::from_parts(Vec3::new(-0.1, 0.0, 0.0).into(), pin),
            ),
            law: BushingLaw {
                stiffness_n_per_m: Vec3::new(1e5, 4e5, 2e5),
                damping_ns_per_m: Vec3::zeros(),
                rot_stiffness_nm_per_rad: Vec3::new(300.0, 500.0, 2.0),
                rot_damping_nms_per_rad: Vec3::zeros(),
                unload_angle_rad: 12f64.to_radians(),
            },
        };
        mech.bushings.push(bushing.clone());
        let state = State::new(
            0.0,
            vec![
                BodyState::at_rest(
                    Vec3::new(0.0, 0.0, 0.0),
                    quat(Vec3::new(1.0, 2.0, 0.5), 0.3),
                ),
                BodyState::at_rest(
                    Vec3::new(0.2, 0.003, -0.002),
                    quat(Vec3::new(0.2, 1.0, 0.1), 0.7),
                ),
            ],
        );
        let mut ws = Workspace::new(&mech);
        evaluate(&mech, &state, &mut ws);
        let (force, torque_body) = (
            ws.bushings.force_n[1],
            state.bodies[1].orientation.inverse() * ws.bushings.torque_nm[1],
        );
        let energy = |s: &State| bushing.potential_energy_j(s);
        let h = 1e-7;
        for k in 0..3 {
            let mut e = Vec3::zeros();
            e[k] = h;
            let shifted = |sign: f64| {
                let mut s = state.clone();
                s.bodies[1].position_m += sign * e;
                energy(&s)
            };
            let turned = |sign: f64| {
                let mut s = state.clone();
                s.bodies[1].orientation *= rotation::exp(&(sign * e));
                energy(&s)
            };
            let grad_p = (shifted(1.0) - shifted(-1.0)) / (2.0 * h);
            let grad_r = (turned(1.0) - turned(-1.0)) / (2.0 * h);
            assert!(
                (force[k] + grad_p).abs() < 1e-6 * force.norm(),
                "force {k}: {} vs {}",
                force[k],
                -grad_p
            );
            assert!(
                (torque_body[k] + grad_r).abs() < 1e-6 * torque_body.norm(),
                "torque {k}: {} vs {}",
                torque_body[k],
                -grad_r
            );
        }
    }
}
