//! The ground the shoes stand on, as the contacts see it: a height field z(x, y) in the
//! world frame with its slope. The engine knows only this trait; `road/` implements it
//! (flat, sine, ISO 8608, profiles), analytically or by C1 interpolation of a grid, so the
//! contact forces stay smooth in the state for the integrator and the linearization.

use crate::engine::Vec3;

/// A ground surface, world frame (x forward along the road, y left, z up).
pub trait Surface: Send + Sync + std::fmt::Debug {
    /// Height [m] and gradient (∂z/∂x, ∂z/∂y) [m/m] at the world point (x, y); both must
    /// be continuous in (x, y).
    fn height_and_gradient(&self, x_m: f64, y_m: f64) -> (f64, [f64; 2]);

    /// No point of the surface lies higher than this [m]: points above it are not tested
    /// (half the shoes ride the upper run, far above the road). Default: no bound.
    fn ceiling_m(&self) -> f64 {
        f64::INFINITY
    }

    /// Unit upward normal at (x, y).
    fn normal(&self, x_m: f64, y_m: f64) -> Vec3 {
        let (_, [gx, gy]) = self.height_and_gradient(x_m, y_m);
        Vec3::new(-gx, -gy, 1.0).normalize()
    }
}

/// A level plane at a world height.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Level {
    pub height_m: f64,
}

impl Surface for Level {
    fn height_and_gradient(&self, _x_m: f64, _y_m: f64) -> (f64, [f64; 2]) {
        (self.height_m, [0.0, 0.0])
    }

    fn ceiling_m(&self) -> f64 {
        self.height_m
    }
}

/// A surface raised by a constant: a road's profile laid at a scenario's ground level.
#[derive(Debug, Clone)]
pub struct Raised {
    pub surface: std::sync::Arc<dyn Surface>,
    pub by_m: f64,
}

impl Surface for Raised {
    fn height_and_gradient(&self, x_m: f64, y_m: f64) -> (f64, [f64; 2]) {
        let (z, g) = self.surface.height_and_gradient(x_m, y_m);
        (z + self.by_m, g)
    }

    fn ceiling_m(&self) -> f64 {
        self.surface.ceiling_m() + self.by_m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug)]
    struct Incline(f64);

    impl Surface for Incline {
        fn height_and_gradient(&self, x_m: f64, _y_m: f64) -> (f64, [f64; 2]) {
            (self.0 * x_m, [self.0, 0.0])
        }
    }

    /// The normal of z = x·tanθ is (−sinθ, 0, cosθ) (tolerance 1e-15); a level plane's is +z.
    #[test]
    fn normal_from_gradient() {
        let theta = 0.2_f64;
        let n = Incline(theta.tan()).normal(3.0, -1.0);
        assert!((n - Vec3::new(-theta.sin(), 0.0, theta.cos())).norm() < 1e-15);
        assert_eq!(Level { height_m: 0.4 }.normal(1.0, 2.0), Vec3::z());
    }
}
