//! Pair finding: rapier's broad phase (its BVH, whose leaves are fattened by a
//! change-detection skin, so a pair it reported stays a candidate until the two leaves
//! part) on parentless colliders moved to the bodies' poses, then a separating-axis test
//! of each candidate ([`PairFinder::near`]): which shoe colliders are within the
//! prediction distance of which wheel colliders. The only file that touches rapier (and
//! its glam types); the contact forces are evaluated elsewhere on exact geometry.
//!
//! rapier's narrow phase is not used: driven without its physics pipeline it kept, at
//! every finding, each moved collider's contact-graph edges in a list only that pipeline
//! clears (100 MB over a 40 s full-tank ride), and its contact manifolds are more than a
//! yes/no needs.

use crate::engine::{BodyId, Pose, State, Vec3};
use rapier3d_f64::prelude::{
    ActiveCollisionTypes, BroadPhaseBvh, BroadPhasePairEvent, ColliderBuilder, ColliderHandle,
    ColliderPair, ColliderSet, CollisionPipeline, Group, IntegrationParameters, InteractionGroups,
    InteractionTestMode, IslandManager, NarrowPhase, RigidBodySet,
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

/// rapier's broad phase for one mechanism; scratch state, rebuilt from the collider
/// list, holding nothing the physics depends on but the current candidates.
pub struct PairFinder {
    broad: BroadPhaseBvh,
    /// Its prediction distance: the colliders' boxes are loosened by half of it each.
    params: IntegrationParameters,
    bodies: RigidBodySet,
    set: ColliderSet,
    handles: Vec<ColliderHandle>,
    /// Gaps up to this distance are reported as pairs [m].
    prediction_m: f64,
    /// The broad phase's (shoe collider, wheel collider) pairs, sorted: it reports only
    /// what changed.
    candidates: Vec<(usize, usize)>,
    events: Vec<BroadPhasePairEvent>,
    /// The colliders' poses at the last finding (world).
    poses: Vec<Pose>,
}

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

    fn with_set(mut set: ColliderSet, handles: Vec<ColliderHandle>, prediction_m: f64) -> Self {
        // rapier clears a collider's change flags only at the end of a step of one of its
        // pipelines. Until then each broad-phase update reads the flags a collider is built
        // with (its collision groups among them) as a change of its pair filter and
        // re-inserts its leaf: six allocations a finding and 2 % of a ride. One step of a
        // collision pipeline, with phases of its own, clears them.
        CollisionPipeline::new().step(
            prediction_m,
            &mut IslandManager::new(),
            &mut BroadPhaseBvh::new(),
            &mut NarrowPhase::new(),
            &mut RigidBodySet::new(),
            &mut set,
            &(),
            &(),
        );
        let params = IntegrationParameters {
            length_unit: 1.0,
            normalized_prediction_distance: prediction_m,
            ..IntegrationParameters::default()
        };
        Self {
            broad: BroadPhaseBvh::new(),
            params,
            bodies: RigidBodySet::new(),
            set,
            handles,
            prediction_m,
            candidates: Vec::new(),
            events: Vec::new(),
            poses: Vec::new(),
        }
    }

    /// A broad-phase pair as (shoe collider, wheel collider) indices.
    fn key(&self, colliders: &[Collider], pair: &ColliderPair) -> (usize, usize) {
        let i = self.set[pair.collider1].user_data as usize;
        let j = self.set[pair.collider2].user_data as usize;
        if colliders[i].side == Side::Shoe {
            (i, j)
        } else {
            (j, i)
        }
    }

    /// The pair's shoe cuboid and wheel cylinder are not separated by more than the
    /// prediction distance along any of eight axes: the world's three (so a pair found is
    /// one whose boxes, loosened as the broad phase loosens them, overlap: the list does
    /// not depend on which candidates the broad phase still holds), the cylinder's, the
    /// cuboid's three, and the direction from the cylinder's axis to the cuboid's centre.
    /// A separating-axis test on those axes, never far for a pair within the distance. On
    /// `ride_iso_e`, with the five axes other than the world's, it kept 28.2 of the broad
    /// phase's 48.1 candidates a finding where parry's exact (GJK) distance keeps 26.7,
    /// and the GJK queries cost twice what rapier's whole pipeline did (22 % of the
    /// ride's samples against 10 %; this test and the broad phase, 4.7 %).
    fn near(&self, colliders: &[Collider], (i, j): (usize, usize)) -> bool {
        let (box_pose, cyl_pose) = (self.poses[i], self.poses[j]);
        let (
            Shape::Cuboid { half_extents_m: h },
            Shape::Cylinder {
                radius_m,
                half_width_m,
            },
        ) = (colliders[i].shape, colliders[j].shape)
        else {
            return true;
        };
        let axis = cyl_pose.rotation * Vec3::y();
        let edges = [Vec3::x(), Vec3::y(), Vec3::z()].map(|e| box_pose.rotation * e);
        let d = box_pose.translation.vector - cyl_pose.translation.vector;
        let radial = d - axis * d.dot(&axis);
        let separated = |n: &Vec3| {
            let along = n.dot(&axis).abs();
            let cyl = half_width_m * along + radius_m * (1.0 - along * along).max(0.0).sqrt();
            let cuboid: f64 = edges.iter().zip(h).map(|(e, h)| h * n.dot(e).abs()).sum();
            d.dot(n).abs() - cyl - cuboid > self.prediction_m
        };
        let radial_norm = radial.norm();
        !(separated(&axis)
            || [Vec3::x(), Vec3::y(), Vec3::z()].iter().any(separated)
            || edges.iter().any(separated)
            || (radial_norm > 0.0 && separated(&(radial / radial_norm))))
    }

    /// Moves the colliders to `state` and returns the near (shoe collider, wheel collider)
    /// pairs as indices into the collider list, sorted. rapier allocates when its broad
    /// phase reports new pairs or rebalances its tree: 15 allocations in 394 steps of
    /// `smoke_short`'s ride with the pairs found at every step (its narrow phase made six
    /// at every finding).
    pub fn find(&mut self, colliders: &[Collider], state: &State, out: &mut Vec<(usize, usize)>) {
        self.poses.clear();
        for (c, h) in colliders.iter().zip(&self.handles) {
            let b = &state.bodies[c.body.0];
            let pose = Pose::from_parts(b.position_m.into(), b.orientation) * c.offset;
            self.set[*h].set_position(pose.into());
            self.poses.push(pose);
        }
        self.events.clear();
        self.broad.update(
            &self.params,
            &self.set,
            &self.bodies,
            &self.handles,
            &[],
            &mut self.events,
        );
        for k in 0..self.events.len() {
            let (pair, add) = match &self.events[k] {
                BroadPhasePairEvent::AddPair(p) => (self.key(colliders, p), true),
                BroadPhasePairEvent::DeletePair(p) => (self.key(colliders, p), false),
            };
            match (self.candidates.binary_search(&pair), add) {
                (Err(at), true) => self.candidates.insert(at, pair),
                (Ok(at), false) => {
                    self.candidates.remove(at);
                }
                _ => {}
            }
        }
        out.clear();
        out.extend(
            self.candidates
                .iter()
                .copied()
                .filter(|&p| self.near(colliders, p)),
        );
    }
}
