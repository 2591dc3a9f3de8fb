//! Pair finding: rapier's collision pipeline (broad and narrow phase) on parentless
//! colliders moved to the bodies' poses, returning which shoe colliders are within the
//! prediction distance of which wheel colliders. The only file that touches rapier (and
//! its glam types); the contact forces are evaluated elsewhere on exact geometry.

use crate::engine::{BodyId, Pose, State};
use rapier3d_f64::prelude::{
    ActiveCollisionTypes, BroadPhaseBvh, ColliderBuilder, ColliderHandle, ColliderSet,
    CollisionPipeline, Group, InteractionGroups, InteractionTestMode, IslandManager, NarrowPhase,
    RigidBodySet,
};

/// Collider shapes, in the collider's own frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// Half extents along x, y, z [m].
    Cuboid { half_extents_m: [f64; 3] },
    /// Axis along the collider's y [m].
    Cylinder { radius_m: f64, half_width_m: f64 },
}

/// Which side of a pair a collider is on: shoes only meet wheels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    Shoe,
    Wheel,
}

/// A collider fixed to a body.
#[derive(Debug, Clone, PartialEq)]
pub struct Collider {
    pub body: BodyId,
    /// Pose of the collider in the body frame.
    pub offset: Pose,
    pub shape: Shape,
    pub side: Side,
}

/// rapier's collision world for one mechanism; scratch state, rebuilt from the collider
/// list, holding nothing the physics depends on but the current pairs.
pub struct PairFinder {
    pipeline: CollisionPipeline,
    islands: IslandManager,
    broad: BroadPhaseBvh,
    narrow: NarrowPhase,
    bodies: RigidBodySet,
    set: ColliderSet,
    handles: Vec<ColliderHandle>,
    /// Gaps up to this distance are reported as pairs [m].
    prediction_m: f64,
    /// Pair findings since rapier's phases were last built afresh ([`RESET_EVERY`]).
    finds: u32,
}

/// rapier 0.36's narrow phase records, at every step, each moved collider's contact-graph
/// edges in a list that only its physics pipeline clears (`force_event_flagged`), so with
/// the collision pipeline alone it grew without end: 2.4 MB per simulated second of the
/// full tank's ride, 100 MB over a 40 s ride. Building the phases afresh every this many
/// findings bounds it (a fresh finder finds the same pairs: the smoke ride's log is
/// byte-identical).
const RESET_EVERY: u32 = 1000;

impl std::fmt::Debug for PairFinder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PairFinder")
            .field("colliders", &self.handles.len())
            .field("prediction_m", &self.prediction_m)
            .finish()
    }
}

impl Clone for PairFinder {
    /// A fresh finder for the same colliders (rapier's caches are not worth copying).
    fn clone(&self) -> Self {
        Self::with_set(self.set.clone(), self.handles.clone(), self.prediction_m)
    }
}

impl PairFinder {
    pub fn new(colliders: &[Collider], prediction_m: f64) -> Self {
        let mut set = ColliderSet::new();
        let (shoes, wheels) = (Group::GROUP_1, Group::GROUP_2);
        let handles = colliders
            .iter()
            .enumerate()
            .map(|(i, c)| {
                let builder = match c.shape {
                    Shape::Cuboid {
                        half_extents_m: [x, y, z],
                    } => ColliderBuilder::cuboid(x, y, z),
                    Shape::Cylinder {
                        radius_m,
                        half_width_m,
                    } => ColliderBuilder::cylinder(half_width_m, radius_m),
                };
                let (member, filter) = match c.side {
                    Side::Shoe => (shoes, wheels),
                    Side::Wheel => (wheels, shoes),
                };
                set.insert(
                    builder
                        .active_collision_types(ActiveCollisionTypes::all())
                        .collision_groups(InteractionGroups::new(
                            member,
                            filter,
                            InteractionTestMode::And,
                        ))
                        .user_data(i as u128)
                        .build(),
                )
            })
            .collect();
        Self::with_set(set, handles, prediction_m)
    }

    fn with_set(set: ColliderSet, handles: Vec<ColliderHandle>, prediction_m: f64) -> Self {
        Self {
            pipeline: CollisionPipeline::new(),
            islands: IslandManager::new(),
            broad: BroadPhaseBvh::new(),
            narrow: NarrowPhase::new(),
            bodies: RigidBodySet::new(),
            set,
            handles,
            prediction_m,
            finds: 0,
        }
    }

    /// Moves the colliders to `state` and returns the near (shoe collider, wheel collider)
    /// pairs as indices into the collider list, sorted (rapier's own order depends on its
    /// internal storage).
    pub fn find(&mut self, colliders: &[Collider], state: &State, out: &mut Vec<(usize, usize)>) {
        self.finds += 1;
        if self.finds > RESET_EVERY {
            self.finds = 1;
            self.islands = IslandManager::new();
            self.broad = BroadPhaseBvh::new();
            self.narrow = NarrowPhase::new();
        }
        for (c, h) in colliders.iter().zip(&self.handles) {
            let b = &state.bodies[c.body.0];
            let pose = Pose::from_parts(b.position_m.into(), b.orientation) * c.offset;
            self.set[*h].set_position(pose.into());
        }
        self.pipeline.step(
            self.prediction_m,
            &mut self.islands,
            &mut self.broad,
            &mut self.narrow,
            &mut self.bodies,
            &mut self.set,
            &(),
            &(),
        );
        out.clear();
        for pair in self.narrow.contact_pairs() {
            let near = pair
                .manifolds()
                .iter()
                .any(|m| m.points.iter().any(|p| p.dist <= self.prediction_m));
            if !near {
                continue;
            }
            let i = self.set[pair.collider1].user_data as usize;
            let j = self.set[pair.collider2].user_data as usize;
            out.push(if colliders[i].side == Side::Shoe {
                (i, j)
            } else {
                (j, i)
            });
        }
        out.sort_unstable();
    }
}
