//! The equations of motion `ẋ = f(t, x)`: sum the force elements, then Newton–Euler per
//! body — `m a = F` in the world frame and `I ω̇ + ω × I ω = τ` in the body frame (the
//! gyroscopic term included).

use super::contact::dispatch::ContactTotals;
use super::contact::pairs::PairFinder;
use super::contact::stick::Anchoring;
use super::force::{ForceElement, Power, Wrenches};
use super::{Mechanism, State, Vec3};

/// Per-kind force buffers, their sum and the resulting accelerations. Preallocated per
/// mechanism; every field is overwritten by [`evaluate`].
#[derive(Debug, Clone)]
pub struct Workspace {
    pub gravity: Wrenches,
    pub bushings: Wrenches,
    pub loads: Wrenches,
    pub tensioners: Wrenches,
    pub drives: Wrenches,
    pub contacts: Wrenches,
    pub total: Wrenches,
    /// Contact pair finding (rapier); `None` when the mechanism has no contact model.
    pub pair_finder: Option<PairFinder>,
    /// Near (shoe collider, wheel collider) pairs of the last pair finding.
    pub pairs: Vec<(usize, usize)>,
    /// Where each ground sample point stuck (contact state, like the pairs).
    pub anchors: Vec<Option<Vec3>>,
    /// Whether the anchors follow the state (a simulation) or are released (the
    /// linearization; see `contact::stick`).
    pub anchoring: Anchoring,
    /// Find pairs again every `pair_interval` evaluations; cleared to freeze the contact
    /// set (the linearization perturbs the state with the pairs of the nominal state).
    pub refresh_pairs: bool,
    /// Evaluations since the pairs were last found.
    pub evaluations_since_pairs: usize,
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
            pair_finder: mech
                .contact
                .as_ref()
                .map(|c| PairFinder::new(&c.colliders, c.prediction_m)),
            pairs: Vec::new(),
            anchors: vec![None; mech.contact.as_ref().map_or(0, |c| c.ground_points())],
            anchoring: Anchoring::Evolve,
            refresh_pairs: true,
            evaluations_since_pairs: 0,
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
pub fn evaluate(mech: &Mechanism, state: &State, ws: &mut Workspace) {
    let mut power = Power::default();
    apply_all(
        std::slice::from_ref(&mech.gravity),
        state,
        &mut ws.gravity,
        &mut power,
    );
    apply_all(&mech.bushings, state, &mut ws.bushings, &mut power);
    apply_all(&mech.loads, state, &mut ws.loads, &mut power);
    apply_all(&mech.tensioners, state, &mut ws.tensioners, &mut power);
    apply_all(&mech.drives, state, &mut ws.drives, &mut power);
    if let (Some(model), Some(finder)) = (&mech.contact, &mut ws.pair_finder) {
        if ws.refresh_pairs
            && ws
                .evaluations_since_pairs
                .is_multiple_of(model.pair_interval.max(1))
        {
            finder.find(&model.colliders, state, &mut ws.pairs);
            ws.evaluations_since_pairs = 0;
        }
        ws.evaluations_since_pairs += 1;
        let (p, totals) = model.apply(
            state,
            &ws.pairs,
            &mut ws.anchors,
            ws.anchoring,
            &mut ws.contacts,
        );
        power += p;
        ws.contact_totals = totals;
    }
    ws.power = power;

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

/// `f(t, x)` as a pure function on the flat state layout of [`State::to_flat`]:
/// `(ṗ, q̇, v̇, ω̇)` per body with `q̇ = ½ q ⊗ (0, ω)`.
pub fn derivative(mech: &Mechanism, state: &State) -> Vec<f64> {
    let mut ws = Workspace::new(mech);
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
