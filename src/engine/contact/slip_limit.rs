//! A limit on Newton's corrections where the shoe–wheel friction is not convex: the
//! regularized law ([`super::friction`]) rises steeply to `μs` at the stiction velocity
//! `v_s`, falls to `μd` at `v_t` (Stribeck) and is flat beyond, so a full correction can
//! carry a point's slip across the stiction circle `|v| < v_s` to the other side, or turn
//! it by most of a half turn, where the matrix described neither. As in Drake's TAMSI
//! (Castro et al. 2019, "An Implicit Time-Stepping Scheme for Rigid Body Systems with
//! Compliant Contact and Coulomb Friction"), the correction is then shortened, per point:
//!
//! - a slip outside the circle whose straight path under the correction passes through it
//!   stops at the path's point closest to zero slip, inside the circle;
//! - a slip outside the circle that stays outside turns by at most [`MAX_TURN_RAD`];
//! - anything that starts or ends inside the circle is left whole: there the law is at its
//!   steepest (its slope at zero slip is `1.5·μs·N/v_s`), so TAMSI's cases for the weak
//!   gradients of a soft norm near zero do not arise.
//!
//! The step's factor is the least over the points in touch, at frozen geometry; the line
//! search then works within it.

use crate::engine::{BodyId, State, Vec3};

/// The largest turn of a sliding point's slip in one correction (TAMSI's default).
pub const MAX_TURN_RAD: f64 = std::f64::consts::FRAC_PI_3;

/// A change of slip below this fraction of `v_s` is too small to limit.
const NEGLIGIBLE: f64 = 1e-3;

/// A shoe–wheel point in touch at an evaluated state: where, its normal, the shoe's slip
/// on the wheel there and the law's stiction velocity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlipSample {
    pub wheel: BodyId,
    pub shoe: BodyId,
    pub point_m: Vec3,
    pub normal: Vec3,
    pub slip_mps: Vec3,
    pub stiction_mps: f64,
}

/// The fraction `α ∈ (0, 1]` of the slip change `dv` (tangential, like the slip `v`) a
/// point with stiction velocity `v_s` [m/s] may take (the module's rules).
pub fn point_limit(v: &Vec3, dv: &Vec3, v_s: f64) -> f64 {
    let dv_norm = dv.norm();
    let v_norm = v.norm();
    if dv_norm <= NEGLIGIBLE * v_s || v_norm <= v_s || (v + dv).norm() <= v_s {
        return 1.0;
    }
    // Both ends slide. The path's point closest to zero slip:
    let closest = -v.dot(dv) / (dv_norm * dv_norm);
    if closest > 0.0 && closest < 1.0 && (v + closest * dv).norm() < v_s {
        return closest;
    }
    // The turn, with dv split along v (a) and across it (b): tan θ(α) = α·b / (|v| + α·a),
    // rising with α along a line that misses zero.
    let along = v.dot(dv) / v_norm;
    let across = (dv - v * (along / v_norm)).norm();
    let turn = across.atan2(v_norm + along);
    if turn <= MAX_TURN_RAD {
        return 1.0;
    }
    let tan = MAX_TURN_RAD.tan();
    (v_norm * tan / (across - along * tan)).clamp(0.0, 1.0)
}

/// The velocity change of `body`'s material point at `point_m` (world) for the body
/// velocity changes `dnu` (six per body: linear world, angular body).
fn point_change(state: &State, dnu: &[f64], body: BodyId, point_m: &Vec3) -> Vec3 {
    let b = &state.bodies[body.0];
    let at = |k: usize| {
        Vec3::new(
            dnu[6 * body.0 + k],
            dnu[6 * body.0 + k + 1],
            dnu[6 * body.0 + k + 2],
        )
    };
    at(0) + (b.orientation * at(3)).cross(&(point_m - b.position_m))
}

/// The least [`point_limit`] over `samples` (taken at `state`) for the body velocity
/// changes `dnu`; 1 without samples.
pub fn correction_limit<'a>(
    samples: impl IntoIterator<Item = &'a SlipSample>,
    state: &State,
    dnu: &[f64],
) -> f64 {
    samples
        .into_iter()
        .map(|s| {
            let d = point_change(state, dnu, s.shoe, &s.point_m)
                - point_change(state, dnu, s.wheel, &s.point_m);
            let tangential = d - s.normal * d.dot(&s.normal);
            point_limit(&s.slip_mps, &tangential, s.stiction_mps)
        })
        .fold(1.0, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;

    const V_S: f64 = 0.01;

    fn turn(v: &Vec3, w: &Vec3) -> f64 {
        v.cross(w).norm().atan2(v.dot(w))
    }

    #[test]
    fn a_correction_inside_or_into_the_circle_is_whole() {
        let cases = [
            (Vec3::zeros(), Vec3::new(0.3, -0.1, 0.0)), // stiction to sliding
            (Vec3::new(0.004, 0.0, 0.0), Vec3::new(-0.006, 0.0, 0.0)), // within
            (Vec3::new(0.5, 0.0, 0.0), Vec3::new(-0.495, 0.003, 0.0)), // sliding into it
            (Vec3::new(0.5, 0.0, 0.0), Vec3::new(0.2, 0.1, 0.0)), // a 10° turn
            (Vec3::new(0.5, 0.0, 0.0), Vec3::new(0.0, 1e-6, 0.0)), // negligible
        ];
        for (v, dv) in cases {
            assert_eq!(point_limit(&v, &dv, V_S), 1.0, "{v:?} {dv:?}");
        }
    }

    #[test]
    fn a_slip_reversing_through_the_circle_stops_at_its_closest_point() {
        let v = Vec3::new(0.4, 0.002, 0.0);
        let dv = Vec3::new(-0.8, 0.0, 0.0);
        let alpha = point_limit(&v, &dv, V_S);
        let landed = v + alpha * dv;
        assert!((alpha - 0.5).abs() < 1e-15, "{alpha}");
        assert!(
            landed.norm() < V_S && landed.dot(&dv).abs() < 1e-15,
            "{landed:?}"
        );
    }

    #[test]
    fn a_sliding_slip_turns_by_at_most_the_limit() {
        let v = Vec3::new(0.3, 0.0, 0.0);
        for dv in [
            Vec3::new(0.0, 0.9, 0.0),
            Vec3::new(-0.5, 0.6, 0.0),
            Vec3::new(-0.6, 0.05, 0.0), // misses the circle (passes 0.05 from zero)
        ] {
            let alpha = point_limit(&v, &dv, V_S);
            assert!(alpha < 1.0);
            let turned = turn(&v, &(v + alpha * dv));
            assert!((turned - MAX_TURN_RAD).abs() < 1e-12, "{dv:?}: {turned}");
        }
    }

    #[test]
    fn the_step_takes_the_least_limit_over_the_points_on_the_right_bodies() {
        use crate::engine::{BodyState, Quat};
        let body = |x: f64| BodyState {
            position_m: Vec3::new(x, 0.0, 0.0),
            orientation: Quat::identity(),
            velocity_mps: Vec3::zeros(),
            angular_velocity_radps: Vec3::zeros(),
        };
        let state = State::new(0.0, vec![body(0.0), body(1.0)]);
        let sample = |slip: Vec3| SlipSample {
            wheel: BodyId(0),
            shoe: BodyId(1),
            point_m: Vec3::new(1.0, 0.0, 0.0),
            normal: Vec3::z(),
            slip_mps: slip,
            stiction_mps: V_S,
        };
        // The shoe sliding at +0.4 m/s along x, the correction reverses it by −0.8 m/s
        // (linear; the wheel's spin adds nothing at its axle) and lifts it (normal, ignored).
        let mut dnu = vec![0.0; 12];
        dnu[6] = -0.8;
        dnu[8] = 5.0;
        let samples = [
            sample(Vec3::new(0.4, 0.0, 0.0)),
            sample(Vec3::new(0.0, 0.3, 0.0)),
        ];
        assert!((correction_limit(&samples, &state, &dnu) - 0.5).abs() < 1e-15);
        // The same change on the wheel reverses the relative slip the other way: whole.
        dnu.swap(0, 6);
        assert_eq!(correction_limit(&samples[..1], &state, &dnu), 1.0);
        assert_eq!(correction_limit(&[], &state, &dnu), 1.0);
    }
}
