//! Linearization of `ẋ = f(t, x)` at a state by central differences on each body's
//! tangent space.
//!
//! Per body the 12 tangent coordinates are `(δp, δφ, δv, δω)`: world translation,
//! world rotation vector (`q = exp(δφ) q₀`), world linear velocity and body angular
//! velocity — no quaternion redundancy. Their rates are `δṗ = v`,
//! `δφ̇ = J_l⁻¹(δφ) R ω` and the Newton–Euler accelerations, so `A = ∂ξ̇/∂ξ` is exact up
//! to the difference error, also at states that move (spinning wheels, a driving hull).
//! The contact pairs are found once at the nominal state and frozen for the perturbations;
//! each pair's exact geometry and force law are still evaluated at the perturbed state.
//! Ground anchors are released (`contact::stick`): the ground damps, it does not spring.

use crate::engine::rotation::{self, left_jacobian_inv};
use crate::engine::{Mechanism, State, Vec3, Workspace, evaluate};

/// Tangent coordinates per body.
pub const STATES_PER_BODY: usize = 12;

/// Central-difference steps per kind of coordinate.
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct DifferenceSteps {
    pub position_m: f64,
    pub rotation_rad: f64,
    pub velocity_mps: f64,
    pub angular_velocity_radps: f64,
}

impl Default for DifferenceSteps {
    /// Small enough that the bushings' geometric nonlinearity is invisible (truncation
    /// ~h² relative), large enough that rounding stays below 1e-9 of the stiffest terms.
    fn default() -> Self {
        Self {
            position_m: 1e-6,
            rotation_rad: 1e-6,
            velocity_mps: 1e-5,
            angular_velocity_radps: 1e-5,
        }
    }
}

impl DifferenceSteps {
    fn for_coordinate(&self, k: usize) -> f64 {
        match k / 3 {
            0 => self.position_m,
            1 => self.rotation_rad,
            2 => self.velocity_mps,
            _ => self.angular_velocity_radps,
        }
    }
}

/// The state `x₀` moved by tangent coordinate `k` of body `body` by `h`.
fn perturbed(x0: &State, body: usize, k: usize, h: f64) -> (State, Vec3) {
    let mut x = x0.clone();
    let mut e = Vec3::zeros();
    e[k % 3] = h;
    let b = &mut x.bodies[body];
    let mut dphi = Vec3::zeros();
    match k / 3 {
        0 => b.position_m += e,
        1 => {
            b.orientation = rotation::exp(&e) * b.orientation;
            dphi = e;
        }
        2 => b.velocity_mps += e,
        _ => b.angular_velocity_radps += e,
    }
    (x, dphi)
}

/// Tangent-coordinate rates at a perturbed state; `dphi` is the rotation perturbation of
/// `body` (zero elsewhere).
fn tangent_rates(
    mech: &Mechanism,
    x: &State,
    body: usize,
    dphi: &Vec3,
    ws: &mut Workspace,
    out: &mut [f64],
) {
    evaluate(mech, x, ws);
    for (i, b) in x.bodies.iter().enumerate() {
        let o = &mut out[STATES_PER_BODY * i..STATES_PER_BODY * (i + 1)];
        let omega_world = b.angular_velocity_world();
        let phi_rate = if i == body {
            left_jacobian_inv(dphi) * omega_world
        } else {
            omega_world
        };
        o[0..3].copy_from_slice(b.velocity_mps.as_slice());
        o[3..6].copy_from_slice(phi_rate.as_slice());
        o[6..9].copy_from_slice(ws.linear_acc[i].as_slice());
        o[9..12].copy_from_slice(ws.angular_acc[i].as_slice());
    }
}

/// The state matrix `A` (12 states per body) at `x0`.
pub fn state_matrix(mech: &Mechanism, x0: &State, steps: &DifferenceSteps) -> faer::Mat<f64> {
    let n = STATES_PER_BODY * mech.n_bodies();
    let mut a = faer::Mat::zeros(n, n);
    let mut ws = Workspace::new(mech);
    // The contact pairs of the nominal state (found now if it has none), frozen for the
    // perturbations; ground anchors released (the ground's friction adds damping, no
    // stiffness: `contact::stick`).
    let mut nominal = x0.clone();
    crate::engine::dynamics::ensure_history(mech, &mut nominal, &mut ws);
    nominal.contact.anchoring = crate::engine::contact::stick::Anchoring::Released;
    let x0 = &nominal;
    let mut plus = vec![0.0; n];
    let mut minus = vec![0.0; n];
    for body in 0..mech.n_bodies() {
        for k in 0..STATES_PER_BODY {
            let h = steps.for_coordinate(k);
            let (xp, dp) = perturbed(x0, body, k, h);
            tangent_rates(mech, &xp, body, &dp, &mut ws, &mut plus);
            let (xm, dm) = perturbed(x0, body, k, -h);
            tangent_rates(mech, &xm, body, &dm, &mut ws, &mut minus);
            let col = STATES_PER_BODY * body + k;
            for r in 0..n {
                a[(r, col)] = (plus[r] - minus[r]) / (2.0 * h);
            }
        }
    }
    a
}
