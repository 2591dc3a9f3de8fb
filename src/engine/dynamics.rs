//! The equations of motion `ẋ = f(t, x)`: sum the force elements, then Newton–Euler per
//! body — `m a = F` in the world frame and `I ω̇ + ω × I ω = τ` in the body frame (the
//! gyroscopic term included).
//!
//! [`evaluate`] is pure in the state: it reads the contact history the state carries and
//! writes only the workspace's buffers. [`sync_history`] advances that history (pair
//! finding, ground anchors) and is called by the integrators at step boundaries only.

use super::contact::dispatch::ContactTotals;
use super::contact::history::ContactHistory;
use super::contact::pairs::PairFinder;
use super::contact::slip_limit::SlipSample;
use super::force::{ForceElement, PointLoads, Power, Wrenches};
use super::partition::{Half, TrackPartition};
use super::{Mechanism, State, Vec3, parallel};

/// Per-kind force buffers, their sum and the resulting accelerations. Preallocated per
/// mechanism; every field is overwritten by [`evaluate`].
#[derive(Debug, Clone)]
pub struct Workspace {
    pub gravity: Wrenches,
    pub bushings: Wrenches,
    pub loads: Wrenches,
    pub tensioners: Wrenches,
    pub drives: Wrenches,
    /// The contacts' forces: the near pairs' (shoes on wheels), then the ground's.
    pub contacts: Wrenches,
    /// The ground's point forces on the shoes, evaluated beside the rest (one track).
    pub ground: PointLoads,
    /// Whether an evaluation records the shoe–wheel points in touch (`slips`), which
    /// only Newton's slip limit reads.
    pub record_slips: bool,
    /// The shoe–wheel points in touch (the first half's when split by track).
    pub slips: Vec<SlipSample>,
    /// The second half's kinds when a step is split by track (two tracks), added into
    /// the kinds above after it.
    pub second_track: Option<Box<TrackForces>>,
    pub total: Wrenches,
    /// Contact pair finding (rapier), run by [`ContactHistory::sync`] at step boundaries;
    /// `None` when the mechanism has no contact model.
    pub pair_finder: Option<PairFinder>,
    pub contact_totals: ContactTotals,
    /// Power dissipated and injected by the elements at the evaluated state.
    pub power: Power,
    /// Centre-of-mass accelerations, world frame [m/s²].
    pub linear_acc: Vec<Vec3>,
    /// Angular accelerations, body frame [rad/s²].
    pub angular_acc: Vec<Vec3>,
}

/// The second half's force buffers per kind when a step is split by track
/// ([`crate::engine::partition`]).
#[derive(Debug, Clone)]
pub struct TrackForces {
    pub bushings: Wrenches,
    pub loads: Wrenches,
    pub tensioners: Wrenches,
    pub drives: Wrenches,
    /// The near pairs', then the ground's.
    pub contacts: Wrenches,
    pub slips: Vec<SlipSample>,
}

impl TrackForces {
    fn zeros(n_bodies: usize) -> Self {
        Self {
            bushings: Wrenches::zeros(n_bodies),
            loads: Wrenches::zeros(n_bodies),
            tensioners: Wrenches::zeros(n_bodies),
            drives: Wrenches::zeros(n_bodies),
            contacts: Wrenches::zeros(n_bodies),
            slips: Vec::new(),
        }
    }

    fn kinds_mut(&mut self, record_slips: bool) -> KindsMut<'_> {
        KindsMut {
            bushings: &mut self.bushings,
            loads: &mut self.loads,
            tensioners: &mut self.tensioners,
            drives: &mut self.drives,
            contacts: &mut self.contacts,
            slips: record_slips.then_some(&mut self.slips),
        }
    }
}

/// The buffers one half of a step split by track writes: the workspace's own for the
/// first half, a [`TrackForces`] for the second.
struct KindsMut<'a> {
    bushings: &'a mut Wrenches,
    loads: &'a mut Wrenches,
    tensioners: &'a mut Wrenches,
    drives: &'a mut Wrenches,
    contacts: &'a mut Wrenches,
    slips: Option<&'a mut Vec<SlipSample>>,
}

impl Workspace {
    /// The shoe–wheel points in touch at the evaluated state, both halves' when split by
    /// track.
    pub fn slip_samples(&self) -> impl Iterator<Item = &SlipSample> {
        let second = self.second_track.as_deref().map(|t| t.slips.as_slice());
        self.slips.iter().chain(second.into_iter().flatten())
    }

    pub fn new(mech: &Mechanism) -> Self {
        let n = mech.n_bodies();
        Self {
            gravity: Wrenches::zeros(n),
            bushings: Wrenches::zeros(n),
            loads: Wrenches::zeros(n),
            tensioners: Wrenches::zeros(n),
            drives: Wrenches::zeros(n),
            contacts: Wrenches::zeros(n),
            ground: PointLoads::with_capacity(
                mech.contact.as_ref().map_or(0, |c| c.ground_points()),
            ),
            record_slips: false,
            slips: Vec::new(),
            second_track: mech
                .partition
                .splits()
                .then(|| Box::new(TrackForces::zeros(n))),
            pair_finder: mech
                .contact
                .as_ref()
                .map(|c| PairFinder::new(&c.colliders, c.prediction_m)),
            contact_totals: ContactTotals::default(),
            total: Wrenches::zeros(n),
            power: Power::default(),
            linear_acc: vec![Vec3::zeros(); n],
            angular_acc: vec![Vec3::zeros(); n],
        }
    }
}

fn apply_all<E: ForceElement>(
    elements: &[E],
    state: &State,
    out: &mut Wrenches,
    power: &mut Power,
) {
    out.clear();
    for e in elements {
        *power += e.apply(state, out);
    }
}

/// [`apply_all`] for the elements of `half` alone.
fn apply_half<E: ForceElement>(
    elements: &[E],
    partition: &TrackPartition,
    half: Half,
    state: &State,
    out: &mut Wrenches,
    power: &mut Power,
) {
    out.clear();
    for e in elements
        .iter()
        .filter(|e| partition.half_of(e.bodies()) == half)
    {
        *power += e.apply(state, out);
    }
}

/// The elements and contacts of `half` of a step split by track into `out`, each kind
/// in its buffer; the contacts' power and totals are returned after the elements'.
fn evaluate_half(
    mech: &Mechanism,
    state: &State,
    half: Half,
    out: KindsMut<'_>,
) -> (Power, ContactTotals) {
    let partition = &mech.partition;
    let mut power = Power::default();
    let p = &mut power;
    apply_half(&mech.bushings, partition, half, state, out.bushings, p);
    apply_half(&mech.loads, partition, half, state, out.loads, p);
    apply_half(&mech.tensioners, partition, half, state, out.tensioners, p);
    apply_half(&mech.drives, partition, half, state, out.drives, p);
    out.contacts.clear();
    let mut totals = ContactTotals::default();
    if let Some(model) = &mech.contact {
        let of = |bodies| partition.half_of(bodies) == half;
        let pairs = model.apply_pairs_of(state, of, out.contacts, out.slips);
        let ground = model.apply_ground_of(state, of, out.contacts);
        for (p, t) in [pairs, ground] {
            power += p;
            totals += t;
        }
    }
    (power, totals)
}

/// Evaluates every force element at `state` and the bodies' accelerations.
///
/// The step is split in two halves ([`parallel::join`]), fixed by the model. With two
/// tracks ([`TrackPartition::splits`]) each track's elements and contacts are one half
/// (the shared ones with the left track's), each in buffers of its own, and the second
/// half's are added into the first's kind by kind. With one track the ground's forces
/// are evaluated beside the rest as point loads, then added to the pairs' buffer in
/// order: the same forces as one buffer filled pair by pair, then point by point. Either
/// way, the same bits on one thread or two.
pub fn evaluate(mech: &Mechanism, state: &State, ws: &mut Workspace) {
    if ws.second_track.is_some() {
        evaluate_by_track(mech, state, ws);
    } else {
        evaluate_one_track(mech, state, ws);
    }

    ws.total.clear();
    ws.total.accumulate(&ws.gravity);
    ws.total.accumulate(&ws.bushings);
    ws.total.accumulate(&ws.loads);
    ws.total.accumulate(&ws.tensioners);
    ws.total.accumulate(&ws.drives);
    if mech.contact.is_some() {
        ws.total.accumulate(&ws.contacts);
    }

    for (i, (body, bs)) in mech.bodies.iter().zip(&state.bodies).enumerate() {
        ws.linear_acc[i] = ws.total.force_n[i] / body.mass_kg;
        let torque_body = bs.orientation.inverse() * ws.total.torque_nm[i];
        let w = bs.angular_velocity_radps;
        let inertia = body.inertia_kg_m2;
        let gyro = w.cross(&inertia.component_mul(&w));
        ws.angular_acc[i] = (torque_body - gyro).component_div(&inertia);
    }
}

/// [`evaluate`]'s forces for two tracks: the shared elements and the left track's beside
/// the right track's.
fn evaluate_by_track(mech: &Mechanism, state: &State, ws: &mut Workspace) {
    let Workspace {
        gravity,
        bushings,
        loads,
        tensioners,
        drives,
        contacts,
        record_slips,
        slips,
        second_track: Some(second),
        ..
    } = ws
    else {
        unreachable!("a workspace split by track")
    };
    let first = KindsMut {
        bushings,
        loads,
        tensioners,
        drives,
        contacts,
        slips: record_slips.then_some(slips),
    };
    let ((mut power, mut totals), (second_power, second_totals)) = parallel::join(
        || {
            let mut power = Power::default();
            apply_all(
                std::slice::from_ref(&mech.gravity),
                state,
                gravity,
                &mut power,
            );
            let (p, t) = evaluate_half(mech, state, Half::First, first);
            power += p;
            (power, t)
        },
        || evaluate_half(mech, state, Half::Second, second.kinds_mut(*record_slips)),
    );
    power += second_power;
    totals += second_totals;
    ws.bushings.accumulate(&second.bushings);
    ws.loads.accumulate(&second.loads);
    ws.tensioners.accumulate(&second.tensioners);
    ws.drives.accumulate(&second.drives);
    ws.contacts.accumulate(&second.contacts);
    ws.power = power;
    ws.contact_totals = totals;
}

/// [`evaluate`]'s forces for one track (or none): the ground's beside the rest.
fn evaluate_one_track(mech: &Mechanism, state: &State, ws: &mut Workspace) {
    let Workspace {
        gravity,
        bushings,
        loads,
        tensioners,
        drives,
        contacts,
        ground,
        record_slips,
        slips,
        ..
    } = ws;
    let mut elements = || {
        let mut power = Power::default();
        apply_all(
            std::slice::from_ref(&mech.gravity),
            state,
            gravity,
            &mut power,
        );
        apply_all(&mech.bushings, state, bushings, &mut power);
        apply_all(&mech.loads, state, loads, &mut power);
        apply_all(&mech.tensioners, state, tensioners, &mut power);
        apply_all(&mech.drives, state, drives, &mut power);
        let pairs = mech
            .contact
            .as_ref()
            .map(|m| m.apply_pairs(state, contacts, record_slips.then_some(slips)));
        (power, pairs)
    };
    let ((mut power, pairs), on_ground) = match mech.contact.as_ref().filter(|m| m.ground.is_some())
    {
        Some(model) => {
            let (a, b) = parallel::join(elements, || model.apply_ground(state, ground));
            (a, Some(b))
        }
        None => (elements(), None),
    };
    let mut totals = ContactTotals::default();
    for (p, t) in pairs.into_iter().chain(on_ground) {
        power += p;
        totals += t;
    }
    ws.power = power;
    ws.contact_totals = totals;
    if mech.contact.is_some() {
        ws.ground.add_into(&mut ws.contacts);
    }
}

/// Brings `state`'s contact history up to its poses, `dt_s` after the last sync (see
/// [`ContactHistory::sync`]); returns the stick springs' energy at the synced state [J].
pub fn sync_history(mech: &Mechanism, state: &mut State, ws: &mut Workspace, dt_s: f64) -> f64 {
    match (&mech.contact, &mut ws.pair_finder) {
        (Some(model), Some(finder)) => ContactHistory::sync(state, model, finder, dt_s),
        _ => 0.0,
    }
}

/// Finds the contact history of a state that has none yet (a built or edited state)
/// before its first evaluation.
pub fn ensure_history(mech: &Mechanism, state: &mut State, ws: &mut Workspace) {
    if !state.contact.is_synced() {
        sync_history(mech, state, ws, 0.0);
    }
}

/// `f(t, x)` as a pure function on the flat state layout of [`State::to_flat`]:
/// `(ṗ, q̇, v̇, ω̇)` per body with `q̇ = ½ q ⊗ (0, ω)`.
/// The contact history is synced on a copy first if the state has none.
pub fn derivative(mech: &Mechanism, state: &State) -> Vec<f64> {
    let mut ws = Workspace::new(mech);
    let mut synced = state.clone();
    ensure_history(mech, &mut synced, &mut ws);
    let state = &synced;
    evaluate(mech, state, &mut ws);
    let mut xdot = Vec::with_capacity(state.bodies.len() * super::state::FLAT_PER_BODY);
    for (i, b) in state.bodies.iter().enumerate() {
        let w = b.angular_velocity_radps;
        let qdot = b.orientation.quaternion() * nalgebra::Quaternion::new(0.0, w.x, w.y, w.z) * 0.5;
        xdot.extend_from_slice(b.velocity_mps.as_slice());
        xdot.extend_from_slice(&[qdot.w, qdot.i, qdot.j, qdot.k]);
        xdot.extend_from_slice(ws.linear_acc[i].as_slice());
        xdot.extend_from_slice(ws.angular_acc[i].as_slice());
    }
    xdot
}
