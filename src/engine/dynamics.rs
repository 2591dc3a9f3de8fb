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
    /// The ground's point forces on the shoes, evaluated beside the rest.
    pub ground: PointLoads,
    /// The shoe–wheel points in touch, for Newton's slip limit.
    pub slips: Vec<SlipSample>,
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

impl Workspace {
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
            pair_finder: mech
                .contact
                .as_ref()
                .map(|c| PairFinder::new(&c.colliders, c.prediction_m)),
            slips: Vec::new(),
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

/// Evaluates every force element at `state` and the bodies' accelerations.
///
/// The ground's forces are evaluated beside the rest ([`parallel::join`]) as point loads,
/// then added to the pairs' buffer in order: the same bits on one thread or two, and the
/// same forces as one buffer filled pair by pair, then point by point.
pub fn evaluate(mech: &Mechanism, state: &State, ws: &mut Workspace) {
    let Workspace {
        gravity,
        bushings,
        loads,
        tensioners,
        drives,
        contacts,
        ground,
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
            .map(|m| m.apply_pairs(state, contacts, slips));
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

    ws.total.clear();
    ws.total.accumulate(&ws.gravity);
    ws.total.accumulate(&ws.bushings);
    ws.total.accumulate(&ws.loads);
    ws.total.accumulate(&ws.tensioners);
    ws.total.accumulate(&ws.drives);
    if mech.contact.is_some() {
        ws.ground.add_into(&mut ws.contacts);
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
