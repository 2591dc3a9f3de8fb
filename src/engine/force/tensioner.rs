//! The track tensioner (ATV "tensioner force"): a force along the idler's slide between
//! the hull and the idler — constant, plus an optional spring and a damper.
//!
//! The slide axis is frame 1's x (on the hull); the stroke `s` is the idler marker's
//! position along it. The idler is pushed with `F = F₀ + k (s₀ − s) − c ṡ` along +x, the
//! hull gets `−F` and the torque `−d × F` that closes the moment balance (as in the
//! bushing; the slide bushing carries the cross-axis loads).
//!
//! **Blocks.** The hull takes `−F` as if at the idler's marker (arm `r₁ = p₂ − x₁`), so the
//! loads are the virtual work of `F` through the stroke: `Q = F·gᵀ` with `g = ∂s/∂ξ =
//! ∂ṡ/∂ν`, per body `(∂/∂δp, ∂/∂δθ)` = hull `(−e, R₁ᵀ(e × r₁))`, idler `(e, R₂ᵀ(a₂ × e))`
//! (`e` the slide axis, `a₂` the idler marker's arm). Then `C = c·gᵀg` and
//! `K = k·gᵀg + c·gᵀ(νᵀH) − F·H`, `H = ∂gᵀ/∂ξ` (the axis turning with the hull, the arms
//! with their bodies), all closed-form ([`Tensioner::blocks`]; `tests/jacobian.rs` checks
//! them against differences of [`ForceElement::apply`]).

use super::{Block12, ForceElement, Power, Wrenches};
use crate::engine::rotation::skew;
use crate::engine::{Marker, Mat3, State, Vec3};
use nalgebra::SMatrix;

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

    /// The stiffness and damping blocks `(K, C)` at `state`, rows and columns
    /// `(p₁, θ₁, p₂, θ₂)` (module doc); a ground marker's rows and columns are zero.
    pub fn blocks(&self, state: &State) -> (Block12, Block12) {
        let g = self.geometry(state);
        let force = self.force_at(g.stroke, g.rate);
        let e = g.axis;
        let rotation = |m: &Marker| {
            m.body.map(|id| {
                state.bodies[id.0]
                    .orientation
                    .to_rotation_matrix()
                    .into_inner()
            })
        };
        let (rot1, rot2) = (rotation(&self.frame1), rotation(&self.frame2));
        let r1 = g.arm1 + g.d;
        let (ex, ax2) = (skew(&e), skew(&g.arm2));
        // g and H = ∂gᵀ/∂ξ by blocks of three.
        let mut grad = SMatrix::<f64, 1, 12>::zeros();
        let mut hess = Block12::zeros();
        let mut put = |r: usize, c: usize, m: Mat3| hess.fixed_view_mut::<3, 3>(r, c).copy_from(&m);
        if let Some(rot1) = rot1 {
            let w1 = rot1.transpose() * e.cross(&r1);
            grad.fixed_view_mut::<1, 3>(0, 0)
                .copy_from(&(-e).transpose());
            grad.fixed_view_mut::<1, 3>(0, 3).copy_from(&w1.transpose());
            // δe = −[e]×R₁δθ₁; δr₁ = δp₂ − δp₁ − [a₂]×R₂δθ₂.
            put(0, 3, ex * rot1);
            put(3, 0, -rot1.transpose() * ex);
            put(3, 3, skew(&w1) + rot1.transpose() * skew(&r1) * ex * rot1);
            if let Some(rot2) = rot2 {
                put(3, 6, rot1.transpose() * ex);
                put(3, 9, -rot1.transpose() * ex * ax2 * rot2);
            }
        }
        if let Some(rot2) = rot2 {
            let w2 = rot2.transpose() * g.arm2.cross(&e);
            grad.fixed_view_mut::<1, 3>(0, 6).copy_from(&e.transpose());
            grad.fixed_view_mut::<1, 3>(0, 9).copy_from(&w2.transpose());
            put(9, 9, skew(&w2) + rot2.transpose() * ex * ax2 * rot2);
            if let Some(rot1) = rot1 {
                put(6, 3, -ex * rot1);
                put(9, 3, -rot2.transpose() * ax2 * ex * rot1);
            }
        }
        // ν in the same order; ∂ṡ/∂ξ = νᵀH.
        let mut nu = SMatrix::<f64, 12, 1>::zeros();
        for (side, m) in [&self.frame1, &self.frame2].into_iter().enumerate() {
            if let Some(id) = m.body {
                let b = &state.bodies[id.0];
                nu.fixed_view_mut::<3, 1>(6 * side, 0)
                    .copy_from(&b.velocity_mps);
                nu.fixed_view_mut::<3, 1>(6 * side + 3, 0)
                    .copy_from(&b.angular_velocity_radps);
            }
        }
        let (k, c) = (self.stiffness_n_per_m, self.damping_ns_per_m);
        let ggt = grad.transpose() * grad;
        let stiffness = k * ggt + c * grad.transpose() * (nu.transpose() * hess) - force * hess;
        (stiffness, c * ggt)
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
