//! The track tensioner (ATV "tensioner force"): a force along the idler's slide between
//! the hull and the idler — constant, plus an optional spring and a damper.
//!
//! The slide axis is frame 1's x (on the hull); the stroke `s` is the idler marker's
//! position along it. The idler is pushed with `F = F₀ + k (s₀ − s) − c ṡ` along +x, the
//! hull gets `−F` and the torque `−d × F` that closes the moment balance (as in the
//! bushing; the slide bushing carries the cross-axis loads).

use super::{ForceElement, Power, Wrenches};
use crate::engine::{Marker, State, Vec3};

#[derive(Debug, Clone, PartialEq)]
pub struct Tensioner {
    pub name: String,
    /// Slide frame on the hull: x is the direction the idler is pushed.
    pub frame1: Marker,
    /// Idler centre.
    pub frame2: Marker,
    /// Constant push [N].
    pub force_n: f64,
    /// Spring rate about the stroke `free_stroke_m` [N/m] (0: a pure constant force).
    pub stiffness_n_per_m: f64,
    pub free_stroke_m: f64,
    pub damping_ns_per_m: f64,
}

/// Lever arms, separation, slide axis, stroke and stroke rate (world).
struct Geometry {
    arm1: Vec3,
    arm2: Vec3,
    d: Vec3,
    axis: Vec3,
    stroke: f64,
    rate: f64,
}

impl Tensioner {
    fn geometry(&self, state: &State) -> Geometry {
        let at = |m: &Marker| match m.body {
            None => (
                m.pose.translation.vector,
                Vec3::zeros(),
                Vec3::zeros(),
                m.pose.rotation,
                Vec3::zeros(),
            ),
            Some(id) => {
                let b = &state.bodies[id.0];
                let arm = b.orientation * m.offset_m();
                (
                    b.position_m + arm,
                    arm,
                    b.point_velocity(&m.offset_m()),
                    b.orientation * m.pose.rotation,
                    b.angular_velocity_world(),
                )
            }
        };
        let (p1, arm1, v1, r1, w1) = at(&self.frame1);
        let (p2, arm2, v2, _, _) = at(&self.frame2);
        let axis = r1 * Vec3::x();
        let d = p2 - p1;
        // ṡ = d/dt (d·axis) with the axis turning at ω₁.
        let rate = (v2 - v1).dot(&axis) + d.dot(&w1.cross(&axis));
        Geometry {
            arm1,
            arm2,
            d,
            axis,
            stroke: d.dot(&axis),
            rate,
        }
    }

    /// Stroke [m] and the force pushing the idler [N] at `state`.
    pub fn stroke_and_force(&self, state: &State) -> (f64, f64) {
        let g = self.geometry(state);
        (g.stroke, self.force_at(g.stroke, g.rate))
    }

    fn force_at(&self, stroke: f64, rate: f64) -> f64 {
        self.force_n + self.stiffness_n_per_m * (self.free_stroke_m - stroke)
            - self.damping_ns_per_m * rate
    }
}

impl ForceElement for Tensioner {
    fn apply(&self, state: &State, out: &mut Wrenches) -> Power {
        let g = self.geometry(state);
        let f = self.force_at(g.stroke, g.rate) * g.axis;
        if let Some(b2) = self.frame2.body {
            out.add_force_at(b2, f, g.arm2);
        }
        if let Some(b1) = self.frame1.body {
            out.add_force_at(b1, -f, g.arm1);
            out.add_torque(b1, -g.d.cross(&f));
        }
        Power {
            dissipated_w: self.damping_ns_per_m * g.rate * g.rate,
            external_w: 0.0,
            ..Power::default()
        }
    }

    /// `−F₀ s + ½ k (s − s₀)²`.
    fn potential_energy_j(&self, state: &State) -> f64 {
        let s = self.geometry(state).stroke;
        -self.force_n * s + 0.5 * self.stiffness_n_per_m * (s - self.free_stroke_m).powi(2)
    }

    fn bodies(&self) -> [Option<crate::engine::BodyId>; 2] {
        [self.frame1.body, self.frame2.body]
    }
}
