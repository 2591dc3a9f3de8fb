//! Per-step evaluation of the contacts: for every near pair the pair finder returned,
//! the exact geometry of its kind, the normal law and friction of its kind, and the
//! wrenches on the two bodies. Shoes also meet the ground at sample points of their
//! ground faces (no pair finding: the road answers height and normal analytically).
//!
//! Every pair yields one point per feature (a face against a wheel, a pin against each
//! of the two nearest teeth, a sample point against the ground), so no point is found
//! twice and nothing needs merging.

use super::friction::FrictionLaw;
use super::geometry::{ContactPoint, normal_and_slip, point_surface};
use super::ground::Surface;
use super::guide::GuideLaw;
use super::law::{NormalLaw, step};
use super::pairs::Collider;
use super::slip_limit::SlipSample;
use super::stick::{Anchor, Anchoring, StickLaw, return_map};
use crate::engine::force::{LoadSink, PointLoads, Power, Wrenches};
use crate::engine::{BodyId, State, Vec3};
use std::sync::Arc;

/// Normal law and friction of a pair kind.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairLaw {
    pub normal: NormalLaw,
    pub friction: FrictionLaw,
}

/// The kinds of wheel a shoe can meet, each with its own law.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum WheelKind {
    RoadWheel,
    Sprocket,
    Idler,
    SupportRoll,
}

/// Sprocket teeth: circles centred on the pitch circle, between the pin seats.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Teeth {
    pub count: usize,
    pub pitch_radius_m: f64,
    pub tooth_radius_m: f64,
    /// Angle of the first pin seat about the axis, from body x towards body z [rad].
    pub seat_phase_rad: f64,
}

/// What a shoe offers to contacts, in its body frame.
#[derive(Debug, Clone, PartialEq)]
pub struct ShoeContact {
    pub body: BodyId,
    /// Ends of the face the wheels roll on, rear to front (along +x).
    pub wheel_face_m: [Vec3; 2],
    /// The shoe's front pin (the rear one belongs to the shoe ahead).
    pub pin_m: Vec3,
    pub pin_radius_m: f64,
    /// Width of the pad across the track [m].
    pub width_m: f64,
    /// The guide horn: the point (body frame, on the centre line at its mid-height) where
    /// it meets a rim's inner face, and its width [m].
    pub horn: Option<(Vec3, f64)>,
    /// Sample points of the ground face.
    pub ground_points_m: Vec<Vec3>,
    /// The farthest of them from the centre of mass [m]: a shoe whose centre is this much
    /// above the road's ceiling has none in touch.
    pub ground_reach_m: f64,
}

impl ShoeContact {
    /// None of the shoe's ground points can reach a road whose highest point is at
    /// `ceiling_m`.
    pub(super) fn clear_of(&self, state: &State, ceiling_m: f64) -> bool {
        state.bodies[self.body.0].position_m.z - self.ground_reach_m > ceiling_m
    }
}

/// A wheel's contact stations at most (two rims of four).
pub const MAX_STATIONS: usize = 8;

/// Where across its width a wheel meets a shoe's face: a plane at `offset_m` along the
/// wheel axis from its mid-plane, carrying `weight` of the pair's law (a wheel's weights
/// sum to 1, so a face pressed evenly feels the law itself).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Station {
    pub offset_m: f64,
    pub weight: f64,
}

/// A wheel a shoe can meet; its axis is the body's y.
#[derive(Debug, Clone, PartialEq)]
pub struct WheelContact {
    pub body: BodyId,
    pub kind: WheelKind,
    /// Radius of the surface the wheel faces roll on (the hub for a sprocket) [m].
    pub radius_m: f64,
    pub width_m: f64,
    /// Its contact stations across the rims (1 to [`MAX_STATIONS`]).
    pub stations: Vec<Station>,
    /// The gap between dual rims [m] (`None`: a single rim).
    pub gap_m: Option<f64>,
    pub teeth: Option<Teeth>,
}

impl PairLaw {
    /// The law carrying `weight` of the force at every depth and rate (a station's).
    pub fn scaled(&self, weight: f64) -> Self {
        let mut law = *self;
        law.normal.stiffness *= weight;
        law.normal.damping_ns_per_m *= weight;
        law
    }
}

/// The ground and the law of shoes against it.
#[derive(Debug, Clone)]
pub struct Ground {
    pub surface: Arc<dyn Surface>,
    pub law: PairLaw,
    /// Sample points stick to the ground elastically; `None`: the regularized friction.
    pub stick: Option<StickLaw>,
}

/// Who owns a collider.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Owner {
    Shoe(usize),
    Wheel(usize),
}

/// The contact model of a mechanism.
#[derive(Debug, Clone)]
pub struct ContactModel {
    pub shoes: Vec<ShoeContact>,
    pub wheels: Vec<WheelContact>,
    /// Colliders for pair finding and who owns each.
    pub colliders: Vec<Collider>,
    pub owners: Vec<Owner>,
    pub road_wheel: PairLaw,
    pub sprocket: PairLaw,
    pub idler: PairLaw,
    pub support_roll: PairLaw,
    pub ground: Option<Ground>,
    /// Lateral guidance of the shoes by the wheels they touch.
    pub guide: GuideLaw,
    /// Gaps up to this distance count as pairs [m].
    pub prediction_m: f64,
    /// Pairs are found again at the first step boundary this long after the last
    /// finding [s]; the prediction distance must cover the relative motion in between
    /// (10 mm in 2e-4 s is 50 m/s).
    pub pair_period_s: f64,
}

/// One contact element: a near pair of colliders, or a ground sample point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ContactElement {
    Pair(usize, usize),
    GroundPoint {
        /// Index in the anchor list.
        index: usize,
        body: BodyId,
        /// The point in the shoe's frame [m].
        local_m: Vec3,
    },
}

/// Totals of one evaluation, for statics and logs.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ContactTotals {
    /// Sum of the ground's vertical force on the shoes [N].
    pub ground_force_n: f64,
    pub points: usize,
    /// Elastic energy in the contact springs [J].
    pub energy_j: f64,
    /// The ground's stick springs' part of `energy_j` [J].
    pub stick_energy_j: f64,
}

impl std::ops::AddAssign for ContactTotals {
    fn add_assign(&mut self, o: Self) {
        self.ground_force_n += o.ground_force_n;
        self.points += o.points;
        self.energy_j += o.energy_j;
        self.stick_energy_j += o.stick_energy_j;
    }
}

pub(super) fn world_point(state: &State, body: BodyId, local: &Vec3) -> Vec3 {
    let b = &state.bodies[body.0];
    b.position_m + b.orientation * local
}

/// A sample point of a shoe's ground face at a state (world): where it is, its arm from
/// the shoe's centre of mass, and its velocity.
#[derive(Debug, Clone, Copy)]
pub(super) struct GroundSample {
    pub point_m: Vec3,
    pub arm_m: Vec3,
    pub velocity_mps: Vec3,
}

/// The samples of the shoe `body` at `state` at its face points `local` (body frame), in
/// their order: the shoe's rotation matrix and world angular velocity once for all of them.
pub(super) fn ground_samples<'a>(
    state: &'a State,
    body: BodyId,
    local: &'a [Vec3],
) -> impl Iterator<Item = GroundSample> + 'a {
    let b = &state.bodies[body.0];
    let rot = b.orientation.to_rotation_matrix();
    let omega = rot * b.angular_velocity_radps;
    local.iter().map(move |p| {
        let arm_m = rot * p;
        GroundSample {
            point_m: b.position_m + arm_m,
            arm_m,
            velocity_mps: b.velocity_mps + omega.cross(&arm_m),
        }
    })
}

fn material_velocity(state: &State, body: Option<BodyId>, point: &Vec3) -> Vec3 {
    body.map_or(Vec3::zeros(), |id| {
        let b = &state.bodies[id.0];
        b.velocity_mps + b.angular_velocity_world().cross(&(point - b.position_m))
    })
}

impl ContactModel {
    pub(super) fn law(&self, kind: WheelKind) -> &PairLaw {
        match kind {
            WheelKind::RoadWheel => &self.road_wheel,
            WheelKind::Sprocket => &self.sprocket,
            WheelKind::Idler => &self.idler,
            WheelKind::SupportRoll => &self.support_roll,
        }
    }

    /// The guide of `shoe` by `wheel`: its law and the point of the shoe (body frame) it
    /// acts at. A horn in a dual-rim wheel's gap meets the rims' inner faces: the clearance
    /// is the gap's play, the point the horn's; anything else is the lumped spring at the
    /// shoe's centre.
    pub(super) fn guide_of(&self, wheel: &WheelContact, shoe: &ShoeContact) -> (GuideLaw, Vec3) {
        match (shoe.horn, wheel.gap_m) {
            (Some((point, width)), Some(gap)) => (
                GuideLaw {
                    clearance_m: 0.5 * (gap - width),
                    ..self.guide
                },
                point,
            ),
            _ => (self.guide, Vec3::zeros()),
        }
    }

    /// The guide horn of `shoe` against the flanges of `wheel` (axis `axis`, world).
    fn apply_guide(
        &self,
        state: &State,
        wheel: &WheelContact,
        shoe: &ShoeContact,
        axis: &Vec3,
        engagement: f64,
        sink: &mut Sink<'_, impl LoadSink>,
    ) {
        let (law, local) = self.guide_of(wheel, shoe);
        let (w, s) = (&state.bodies[wheel.body.0], &state.bodies[shoe.body.0]);
        let point = world_point(state, shoe.body, &local);
        let offset = (point - w.position_m).dot(axis);
        let rate = (material_velocity(state, Some(shoe.body), &point)
            - material_velocity(state, Some(wheel.body), &point))
        .dot(axis);
        let lateral = law.force_n(offset, rate, engagement);
        let damping = lateral - law.force_n(offset, 0.0, engagement);
        let f = lateral * axis;
        sink.out.add_force_at(shoe.body, f, point - s.position_m);
        sink.out.add_force_at(wheel.body, -f, point - w.position_m);
        sink.power.dissipated_w -= damping * rate;
    }

    /// Number of ground sample points (the length of the anchor buffer).
    pub fn ground_points(&self) -> usize {
        self.shoes.iter().map(|s| s.ground_points_m.len()).sum()
    }

    /// The ground sample points in anchor order: (shoe body, point in the shoe frame).
    pub fn ground_point_list(&self) -> impl Iterator<Item = (BodyId, &Vec3)> {
        self.shoes
            .iter()
            .flat_map(|shoe| shoe.ground_points_m.iter().map(move |p| (shoe.body, p)))
    }

    /// The forces of the near pairs at `state` (its contact history read, not changed),
    /// into `out` (cleared first); `slips`, when given, gets each shoe–wheel point in
    /// touch, for Newton's slip limit.
    pub fn apply_pairs(
        &self,
        state: &State,
        out: &mut Wrenches,
        slips: Option<&mut Vec<SlipSample>>,
    ) -> (Power, ContactTotals) {
        out.clear();
        self.apply_pairs_of(state, |_| true, out, slips)
    }

    /// The forces of the near pairs `of` takes by their bodies (the wheel, then the
    /// shoe), added to `out` in the pairs' order; their points in touch into `slips`
    /// (cleared first), when given.
    pub fn apply_pairs_of(
        &self,
        state: &State,
        of: impl Fn([Option<BodyId>; 2]) -> bool,
        out: &mut impl LoadSink,
        slips: Option<&mut Vec<SlipSample>>,
    ) -> (Power, ContactTotals) {
        let mut sink = Sink::new(out);
        if let Some(s) = slips {
            s.clear();
            // At most every station and both teeth of every pair: grows only with the pairs.
            s.reserve(state.contact.pairs.len() * (MAX_STATIONS + 2));
            sink.slips = Some(s);
        }
        for &pair in &state.contact.pairs {
            if let (Owner::Shoe(s), Owner::Wheel(w)) = (self.owners[pair.0], self.owners[pair.1])
                && !of([Some(self.wheels[w].body), Some(self.shoes[s].body)])
            {
                continue;
            }
            self.apply_pair(state, pair, &mut sink);
        }
        (sink.power, sink.totals)
    }

    /// The forces of the ground on the shoes at `state` (its anchors read, not changed),
    /// into `out` (cleared first) point by point: added to the pairs' buffer they give the
    /// bits of one buffer for both.
    pub fn apply_ground(&self, state: &State, out: &mut PointLoads) -> (Power, ContactTotals) {
        out.clear();
        self.apply_ground_of(state, |_| true, out)
    }

    /// The forces of the ground on the shoes `of` takes by their points' bodies (the
    /// ground, then the shoe), added to `out` point by point.
    pub fn apply_ground_of(
        &self,
        state: &State,
        of: impl Fn([Option<BodyId>; 2]) -> bool,
        out: &mut impl LoadSink,
    ) -> (Power, ContactTotals) {
        let mut sink = Sink::new(out);
        if let Some(ground) = &self.ground {
            let ceiling = ground.surface.ceiling_m();
            let mut k = 0;
            for shoe in &self.shoes {
                let points = &shoe.ground_points_m;
                // The upper run (half the shoes, far above the road), or another's shoe.
                if !of([None, Some(shoe.body)]) || shoe.clear_of(state, ceiling) {
                    k += points.len();
                    continue;
                }
                for sample in ground_samples(state, shoe.body, points) {
                    let f =
                        self.apply_ground_point(state, ground, k, shoe.body, &sample, &mut sink);
                    sink.totals.ground_force_n += f.z;
                    k += 1;
                }
            }
        }
        (sink.power, sink.totals)
    }

    /// The near pair (shoe collider `ci`, wheel collider `cj`): the shoe's face on the
    /// wheel, its guide horn between the flanges and its pin on the teeth.
    fn apply_pair(&self, state: &State, pair: (usize, usize), sink: &mut Sink<'_, impl LoadSink>) {
        let Some((rim, teeth)) = super::pair_blocks::pair_points(self, state, pair) else {
            return;
        };
        let (Owner::Shoe(s), Owner::Wheel(w)) = (self.owners[pair.0], self.owners[pair.1]) else {
            return;
        };
        let (shoe, wheel) = (&self.shoes[s], &self.wheels[w]);
        let law = self.law(wheel.kind);
        for (cp, weight) in rim.iter().flatten() {
            sink.point(state, Some(wheel.body), shoe.body, cp, &law.scaled(*weight));
        }
        let deepest = super::pair_blocks::deepest(&rim);
        if let Some((cp, _)) = deepest.filter(|(cp, _)| cp.depth_m > 0.0) {
            let axis = state.bodies[wheel.body.0].orientation * Vec3::y();
            let engagement = step(cp.depth_m, 0.0, 0.0, law.normal.damping_ramp_m, 1.0);
            self.apply_guide(state, wheel, shoe, &axis, engagement, sink);
        }
        for cp in teeth.iter().flatten() {
            sink.point(state, Some(wheel.body), shoe.body, cp, law);
        }
    }

    /// Where a ground sample point at `w` (world) meets the road.
    pub(super) fn ground_contact(ground: &Ground, w: Vec3) -> ContactPoint {
        let ceiling = ground.surface.ceiling_m();
        if w.z > ceiling {
            // Clear of the highest point of the road: no contact, no road lookup.
            ContactPoint {
                point_m: w,
                normal: Vec3::z(),
                depth_m: ceiling - w.z,
            }
        } else {
            let (height, [gx, gy]) = ground.surface.height_and_gradient(w.x, w.y);
            point_surface(&w, height, &Vec3::new(-gx, -gy, 1.0).normalize())
        }
    }

    /// Ground sample point `k` (of the shoe `body`); returns the force on the shoe.
    fn apply_ground_point(
        &self,
        state: &State,
        ground: &Ground,
        k: usize,
        body: BodyId,
        sample: &GroundSample,
        sink: &mut Sink<'_, impl LoadSink>,
    ) -> Vec3 {
        let cp = Self::ground_contact(ground, sample.point_m);
        match &ground.stick {
            None => sink.point(state, None, body, &cp, &ground.law),
            Some(stick) => {
                sink.stuck_point(body, sample, &cp, &ground.law, stick, anchor_of(state, k))
            }
        }
    }

    /// The forces of one contact element alone (for its Jacobian blocks).
    pub fn apply_element(&self, state: &State, element: ContactElement, out: &mut Wrenches) {
        let mut sink = Sink::new(out);
        match element {
            ContactElement::Pair(ci, cj) => self.apply_pair(state, (ci, cj), &mut sink),
            ContactElement::GroundPoint {
                index,
                body,
                local_m,
            } => {
                let sample = ground_samples(state, body, std::slice::from_ref(&local_m)).next();
                if let (Some(ground), Some(sample)) = (&self.ground, sample) {
                    self.apply_ground_point(state, ground, index, body, &sample, &mut sink);
                }
            }
        }
    }

    /// The contact elements of `state`'s history with the bodies each touches (the wheel
    /// or `None` for the ground, then the shoe).
    pub fn elements(&self, state: &State) -> Vec<(ContactElement, [Option<BodyId>; 2])> {
        let mut out = Vec::new();
        self.elements_into(state, &mut out);
        out
    }

    /// [`Self::elements`] into `out` (cleared first), reusing its buffer: the near pairs,
    /// then the ground points.
    pub fn elements_into(
        &self,
        state: &State,
        out: &mut Vec<(ContactElement, [Option<BodyId>; 2])>,
    ) {
        out.clear();
        out.extend(self.pair_elements(state));
        out.extend(self.ground_elements());
    }

    /// The near pairs of `state`'s history as contact elements, in its order.
    pub fn pair_elements<'a>(
        &'a self,
        state: &'a State,
    ) -> impl Iterator<Item = (ContactElement, [Option<BodyId>; 2])> + 'a {
        state.contact.pairs.iter().filter_map(|&(ci, cj)| {
            match (self.owners[ci], self.owners[cj]) {
                (Owner::Shoe(s), Owner::Wheel(w)) => Some((
                    ContactElement::Pair(ci, cj),
                    [Some(self.wheels[w].body), Some(self.shoes[s].body)],
                )),
                _ => None,
            }
        })
    }

    /// The ground sample points as contact elements, in anchor order (none without a
    /// ground).
    pub fn ground_elements(
        &self,
    ) -> impl Iterator<Item = (ContactElement, [Option<BodyId>; 2])> + '_ {
        let points = self.ground.is_some().then(|| self.ground_point_list());
        points
            .into_iter()
            .flatten()
            .enumerate()
            .map(|(index, (body, p))| {
                (
                    ContactElement::GroundPoint {
                        index,
                        body,
                        local_m: *p,
                    },
                    [None, Some(body)],
                )
            })
    }
}

/// The anchor ground point `k` is held by at `state` (`None`: released or just touched
/// down, anchored where it is).
pub(super) fn anchor_of(state: &State, k: usize) -> Option<Anchor> {
    match state.contact.anchoring {
        Anchoring::Evolve => state.contact.anchors.get(k).copied().flatten(),
        Anchoring::Released => None,
    }
}

/// Where an evaluation's contact forces, power and totals go.
struct Sink<'a, L: LoadSink> {
    out: &'a mut L,
    power: Power,
    totals: ContactTotals,
    /// Where the wheels' points in touch are recorded, when they are.
    slips: Option<&'a mut Vec<SlipSample>>,
}

impl<'a, L: LoadSink> Sink<'a, L> {
    fn new(out: &'a mut L) -> Self {
        Self {
            out,
            power: Power::default(),
            totals: ContactTotals::default(),
            slips: None,
        }
    }

    /// Forces of the point `cp` between body 1 (the wheel, `None` for the ground) and
    /// body 2 (the shoe); returns the force on body 2.
    fn point(
        &mut self,
        state: &State,
        body1: Option<BodyId>,
        body2: BodyId,
        cp: &ContactPoint,
        law: &PairLaw,
    ) -> Vec3 {
        if cp.depth_m <= 0.0 {
            return Vec3::zeros();
        }
        let v_rel = material_velocity(state, Some(body2), &cp.point_m)
            - material_velocity(state, body1, &cp.point_m);
        let (approach, slip) = normal_and_slip(&cp.normal, &v_rel);
        let (normal, elastic, energy) = law.normal.force_elastic_energy(cp.depth_m, approach);
        let friction = law.friction.force_n(normal, &slip);
        let f = normal * cp.normal + friction;
        self.out
            .add_force_at(body2, f, cp.point_m - state.bodies[body2.0].position_m);
        if let (Some(slips), Some(wheel)) = (self.slips.as_deref_mut(), body1) {
            slips.push(SlipSample {
                wheel,
                shoe: body2,
                point_m: cp.point_m,
                normal: cp.normal,
                slip_mps: slip,
                stiction_mps: law.friction.stiction_velocity_mps,
            });
        }
        if let Some(b1) = body1 {
            self.out
                .add_force_at(b1, -f, cp.point_m - state.bodies[b1.0].position_m);
        }
        self.totals.points += 1;
        self.totals.energy_j += energy;
        self.power.dissipated_w += (normal - elastic) * approach - friction.dot(&slip);
        f
    }
}

impl<L: LoadSink> Sink<'_, L> {
    /// Forces of the ground point `cp` on the shoe `body` with elastic–plastic stiction
    /// to `anchor` (`None`: anchored where it is, the spring carrying nothing); returns
    /// the force on the shoe.
    ///
    /// The force acts at the shoe's `sample` point itself (world), whose motion stretches
    /// the spring: at the contact point (δ/2 below it, not a point of the shoe) the
    /// spring's work would differ from its energy's change by `spring·(ω × n)·δ/2`, which
    /// on `smoke_short`'s ride was 0.07 % of the drive work in the energy ledger.
    #[allow(clippy::too_many_arguments)]
    fn stuck_point(
        &mut self,
        body: BodyId,
        sample: &GroundSample,
        cp: &ContactPoint,
        law: &PairLaw,
        stick: &StickLaw,
        anchor: Option<Anchor>,
    ) -> Vec3 {
        if cp.depth_m <= 0.0 {
            return Vec3::zeros();
        }
        let foot = cp.point_m + cp.normal * (0.5 * cp.depth_m);
        let (approach, slip) = normal_and_slip(&cp.normal, &sample.velocity_mps);
        let (normal, elastic, normal_energy) =
            law.normal.force_elastic_energy(cp.depth_m, approach);
        // Anchored: capped at μ·N₀ of the step's start. Released or just touched down (no
        // anchor): anchored where it is and held to μs·N, the normal force now.
        let (a, cap) = anchor.map_or((foot, law.friction.static_coefficient * normal), |a| {
            (a.point_m, a.cap_n(&law.friction))
        });
        let friction = return_map(stick.trial_n(&a, &foot, &cp.normal, &slip), cap);
        let energy = stick.energy_j(&a, &foot, &cp.normal);
        let f = normal * cp.normal + friction;
        self.out.add_force_at(body, f, sample.arm_m);
        self.totals.points += 1;
        self.totals.energy_j += normal_energy + energy;
        self.totals.stick_energy_j += energy;
        // The tangential force's whole power counts here, the spring's included: the
        // integrator takes the springs' stored energy back exactly, as the change of
        // `stick_energy_j` between synced states (`Power::released_j`). Integrated
        // over a step, the spring's power `k·d·ḋ` misses `½k·|Δd|²` at each step of
        // a sliding point (1e7 N/m per point): smoke_short's ledger was +0.32 % of the
        // drive work at 2e-5 s and +0.15 % at 1e-5 s from it.
        self.power.dissipated_w += (normal - elastic) * approach - friction.dot(&slip);
        f
    }
}
