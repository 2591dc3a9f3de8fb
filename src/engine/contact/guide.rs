//! Lateral guidance: the shoes' guide horns run between the two halves of the road
//! wheels, idler and support rolls (and the sprocket's discs), which hold the track
//! laterally. Modelled as a linear spring-damper on the lateral offset of the shoe's
//! centre from the wheel's mid-plane, beyond a clearance, while the wheel presses on the
//! shoe (faded in over the normal law's damping ramp so the force stays continuous).
//! Without it nothing in the track plane's contacts resists a lateral drift of the chain.

use serde::{Deserialize, Serialize};

/// Guide horn against a wheel's flanges.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct GuideLaw {
    /// Lateral play before the horn touches a flange [m].
    pub clearance_m: f64,
    pub stiffness_n_per_m: f64,
    pub damping_ns_per_m: f64,
}

impl GuideLaw {
    /// Lateral force on the shoe [N] (along the wheel axis) for its offset `offset_m` from
    /// the wheel's mid-plane and the offset's rate, scaled by `engagement` in [0, 1].
    pub fn force_n(&self, offset_m: f64, rate_mps: f64, engagement: f64) -> f64 {
        let excess = offset_m.signum() * (offset_m.abs() - self.clearance_m).max(0.0);
        let damping = if excess != 0.0 {
            self.damping_ns_per_m * rate_mps
        } else {
            0.0
        };
        -engagement * (self.stiffness_n_per_m * excess + damping)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// No force inside the clearance; linear beyond it; opposite to the offset.
    #[test]
    fn guide_is_a_spring_beyond_the_clearance() {
        let g = GuideLaw {
            clearance_m: 0.002,
            stiffness_n_per_m: 2e5,
            damping_ns_per_m: 0.0,
        };
        assert_eq!(g.force_n(0.001, 0.0, 1.0), 0.0);
        assert!((g.force_n(0.003, 0.0, 1.0) + 200.0).abs() < 1e-9);
        assert!((g.force_n(-0.003, 0.0, 0.5) - 100.0).abs() < 1e-9);
    }
}
