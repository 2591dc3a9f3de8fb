//! Bodies and body-fixed frames (markers).

use super::{Pose, Vec3};

/// Index of a body in its [`Mechanism`](super::Mechanism).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct BodyId(pub usize);

/// A rigid body's constant properties: mass and principal inertia about the centre of
/// mass, in the body frame (whose origin is the centre of mass).
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    pub name: String,
    pub mass_kg: f64,
    /// Principal moments of inertia about the body axes x, y, z [kg·m²].
    pub inertia_kg_m2: Vec3,
}

impl Body {
    /// The diagonal of the body's mass matrix in the engine's coordinates (world
    /// translation, body rotation): `(m, m, m, Ix, Iy, Iz)`.
    pub fn mass_diagonal(&self) -> [f64; 6] {
        let (m, i) = (self.mass_kg, self.inertia_kg_m2);
        [m, m, m, i.x, i.y, i.z]
    }
}

/// A frame fixed to a body, or to the ground when `body` is `None`.
///
/// `pose` is the frame's pose in the body frame (for the ground: in the world frame).
#[derive(Debug, Clone, PartialEq)]
pub struct Marker {
    pub body: Option<BodyId>,
    pub pose: Pose,
}

impl Marker {
    pub fn on(body: BodyId, pose: Pose) -> Self {
        Self {
            body: Some(body),
            pose,
        }
    }

    pub fn ground(pose: Pose) -> Self {
        Self { body: None, pose }
    }

    /// Offset of the marker's origin from its body's centre of mass, in body axes [m].
    pub fn offset_m(&self) -> Vec3 {
        self.pose.translation.vector
    }
}
