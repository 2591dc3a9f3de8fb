//! Small rotation helpers shared by the integrator and the linearization.

use super::{Mat3, Quat, Vec3};

/// Skew-symmetric matrix `[v]×` with `[v]× w = v × w`.
pub fn skew(v: &Vec3) -> Mat3 {
    Mat3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// Exponential map: the rotation by the rotation vector `phi` [rad].
pub fn exp(phi: &Vec3) -> Quat {
    Quat::from_scaled_axis(*phi)
}

/// Inverse of the left Jacobian of SO(3), `J_l⁻¹(φ)`: maps the world angular velocity
/// to the rate of a world-frame rotation vector, `φ̇ = J_l⁻¹(φ) ω` for `R = exp(φ) R₀`.
pub fn left_jacobian_inv(phi: &Vec3) -> Mat3 {
    let theta = phi.norm();
    let k = skew(phi);
    // Series coefficient of [φ]×², 1/θ² − (1 + cos θ)/(2 θ sin θ) → 1/12 as θ → 0.
    let c = if theta < 1e-4 {
        1.0 / 12.0 + theta * theta / 720.0
    } else {
        1.0 / (theta * theta) - (1.0 + theta.cos()) / (2.0 * theta * theta.sin())
    };
    Mat3::identity() - 0.5 * k + c * k * k
}

#[cfg(test)]
mod tests {
    use super::*;

    /// φ̇ = J_l⁻¹(φ) ω checked against a finite difference of log(exp(ω dt) exp(φ)).
    #[test]
    fn left_jacobian_inverse_matches_finite_difference() {
        let phi = Vec3::new(0.3, -0.2, 0.5);
        let omega = Vec3::new(1.0, 2.0, -0.5);
        let dt = 1e-6;
        let r1 = exp(&(omega * dt)) * exp(&phi);
        let rate = (r1.scaled_axis() - phi) / dt;
        let expected = left_jacobian_inv(&phi) * omega;
        assert!((rate - expected).norm() < 1e-5, "{rate} vs {expected}");
    }
}
