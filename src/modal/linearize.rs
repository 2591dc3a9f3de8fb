//! Linearization of `ẋ = f(t, x)` at a state by central differences on each body's
//! tangent space.
//!
//! Per body the 12 tangent coordinates are `(δp, δφ, δv, δω)`: world translation,
//! world rotation vector (`q = exp(δφ) q₀`), world linear velocity and body angular
//! velocity — no quaternion redundancy. Their rates are `δṗ = v`,
//! `δφ̇ = J_l⁻¹(δφ) R ω` and the Newton–Euler accelerations, so `A = ∂ξ̇/∂ξ` is exact up
//! to the difference error, also at states that move (spinning wheels, a driving hull).
//! The contact pairs are found once at the nominal state and frozen for the perturbations;
//! each pair's exact geometry and force law are still evaluated at the perturbed state.
//! Ground anchors are released (`contact::stick`): the ground damps, it does not spring.
//!
//! **Coloured differences.** Every element joins at most two bodies, so a body's state
//! moves the accelerations of its neighbours only. Bodies no body neighbours twice (a
//! distance-2 colouring of the element graph) are perturbed together: one pair of
//! evaluations per colour and coordinate instead of per body (half tank: 87 bodies in
//! [`colours`]' groups). Each neighbour's loads are summed from the same elements in the
//! same order as with its body perturbed alone, so `A` is bit-identical to the
//! body-by-body differences ([`state_matrix_by_body`], `tests/run_modal.rs`).

use crate::engine::force::ForceElement;
use crate::engine::rotation::{self, left_jacobian_inv};
use crate::engine::{Mechanism, State, Vec3, Workspace, evaluate};

/// Tangent coordinates per body.
pub const STATES_PER_BODY: usize = 12;

/// Central-difference steps per kind of coordinate.
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct DifferenceSteps {
    pub position_m: f64,
    pub rotation_rad: f64,
    pub velocity_mps: f64,
    pub angular_velocity_radps: f64,
}

impl Default for DifferenceSteps {
    /// Small enough that the bushings' geometric nonlinearity is invisible (truncation
    /// ~h² relative), large enough that rounding stays below 1e-9 of the stiffest terms.
    fn default() -> Self {
        Self {
            position_m: 1e-6,
            rotation_rad: 1e-6,
            velocity_mps: 1e-5,
            angular_velocity_radps: 1e-5,
        }
    }
}

impl DifferenceSteps {
    fn for_coordinate(&self, k: usize) -> f64 {
        match k / 3 {
            0 => self.position_m,
            1 => self.rotation_rad,
            2 => self.velocity_mps,
            _ => self.angular_velocity_radps,
        }
    }
}

/// `x` moved by tangent coordinate `k` of `body` by `h`; `dphi[body]` gets the rotation
/// perturbation (zero for the other coordinates).
fn perturb(x: &mut State, dphi: &mut [Vec3], body: usize, k: usize, h: f64) {
    let mut e = Vec3::zeros();
    e[k % 3] = h;
    let b = &mut x.bodies[body];
    match k / 3 {
        0 => b.position_m += e,
        1 => {
            b.orientation = rotation::exp(&e) * b.orientation;
            dphi[body] = e;
        }
        2 => b.velocity_mps += e,
        _ => b.angular_velocity_radps += e,
    }
}

/// Tangent-coordinate rates at a perturbed state; `dphi` holds each body's rotation
/// perturbation and `moved` says which bodies have one.
fn tangent_rates(
    mech: &Mechanism,
    x: &State,
    moved: &[bool],
    dphi: &[Vec3],
    ws: &mut Workspace,
    out: &mut [f64],
) {
    evaluate(mech, x, ws);
    for (i, b) in x.bodies.iter().enumerate() {
        let o = &mut out[STATES_PER_BODY * i..STATES_PER_BODY * (i + 1)];
        let omega_world = b.angular_velocity_world();
        let phi_rate = if moved[i] {
            left_jacobian_inv(&dphi[i]) * omega_world
        } else {
            omega_world
        };
        o[0..3].copy_from_slice(b.velocity_mps.as_slice());
        o[3..6].copy_from_slice(phi_rate.as_slice());
        o[6..9].copy_from_slice(ws.linear_acc[i].as_slice());
        o[9..12].copy_from_slice(ws.angular_acc[i].as_slice());
    }
}

/// Per body, the bodies whose accelerations its state moves (itself included, sorted):
/// the other body of every element it is in, with the contact pairs `x`'s history holds.
pub fn neighbours(mech: &Mechanism, x: &State) -> Vec<Vec<usize>> {
    let mut adj: Vec<Vec<usize>> = (0..mech.n_bodies()).map(|i| vec![i]).collect();
    let mut join = |bodies: [Option<crate::engine::BodyId>; 2]| {
        if let [Some(a), Some(b)] = bodies {
            adj[a.0].push(b.0);
            adj[b.0].push(a.0);
        }
    };
    mech.bushings.iter().for_each(|e| join(e.bodies()));
    mech.loads.iter().for_each(|e| join(e.bodies()));
    mech.tensioners.iter().for_each(|e| join(e.bodies()));
    mech.drives.iter().for_each(|e| join(e.bodies()));
    if let Some(model) = &mech.contact {
        let mut elements = Vec::new();
        model.elements_into(x, &mut elements);
        elements.into_iter().for_each(|(_, bodies)| join(bodies));
    }
    for a in &mut adj {
        a.sort_unstable();
        a.dedup();
    }
    adj
}

/// Groups of bodies no body neighbours twice, greedily in body order: perturbing a group
/// at once leaves every row to at most one of its bodies.
pub fn colours(adj: &[Vec<usize>]) -> Vec<Vec<usize>> {
    let mut colour = vec![usize::MAX; adj.len()];
    let mut groups: Vec<Vec<usize>> = Vec::new();
    let mut taken = Vec::new();
    for b in 0..adj.len() {
        taken.clear();
        taken.resize(groups.len(), false);
        for &r in &adj[b] {
            for &other in &adj[r] {
                if colour[other] != usize::MAX {
                    taken[colour[other]] = true;
                }
            }
        }
        let c = taken.iter().position(|&t| !t).unwrap_or(groups.len());
        if c == groups.len() {
            groups.push(Vec::new());
        }
        groups[c].push(b);
        colour[b] = c;
    }
    groups
}

/// `x0` with its contact pairs found (if it has none) and its ground anchors released: the
/// state every perturbation starts from.
fn nominal(mech: &Mechanism, x0: &State, ws: &mut Workspace) -> State {
    let mut nominal = x0.clone();
    crate::engine::dynamics::ensure_history(mech, &mut nominal, ws);
    nominal.contact.anchoring = crate::engine::contact::stick::Anchoring::Released;
    nominal
}

/// The state matrix `A` (12 states per body) at `x0`, by coloured central differences.
pub fn state_matrix(mech: &Mechanism, x0: &State, steps: &DifferenceSteps) -> faer::Mat<f64> {
    let mut ws = Workspace::new(mech);
    let x0 = nominal(mech, x0, &mut ws);
    let adj = neighbours(mech, &x0);
    differences(mech, &x0, steps, &colours(&adj), &adj, &mut ws)
}

/// [`state_matrix`] one body at a time: the reference its colouring must reproduce bit
/// for bit (and 5–8× slower).
pub fn state_matrix_by_body(
    mech: &Mechanism,
    x0: &State,
    steps: &DifferenceSteps,
) -> faer::Mat<f64> {
    let mut ws = Workspace::new(mech);
    let x0 = nominal(mech, x0, &mut ws);
    let n_bodies = mech.n_bodies();
    let every: Vec<usize> = (0..n_bodies).collect();
    let groups: Vec<Vec<usize>> = every.iter().map(|&b| vec![b]).collect();
    differences(mech, &x0, steps, &groups, &vec![every; n_bodies], &mut ws)
}

/// Central differences perturbing each group's bodies together; column `(b, k)` takes the
/// rows of the bodies `reach[b]`, the rest of `A` stays zero.
fn differences(
    mech: &Mechanism,
    x0: &State,
    steps: &DifferenceSteps,
    groups: &[Vec<usize>],
    reach: &[Vec<usize>],
    ws: &mut Workspace,
) -> faer::Mat<f64> {
    let n_bodies = mech.n_bodies();
    let n = STATES_PER_BODY * n_bodies;
    let mut a = faer::Mat::zeros(n, n);
    let mut x = x0.clone();
    let mut moved = vec![false; n_bodies];
    let mut dphi = vec![Vec3::zeros(); n_bodies];
    let mut plus = vec![0.0; n];
    let mut minus = vec![0.0; n];
    for group in groups {
        group.iter().for_each(|&b| moved[b] = true);
        for k in 0..STATES_PER_BODY {
            let h = steps.for_coordinate(k);
            for (sign, out) in [(1.0, &mut plus), (-1.0, &mut minus)] {
                x.clone_from(x0);
                group
                    .iter()
                    .for_each(|&b| perturb(&mut x, &mut dphi, b, k, sign * h));
                tangent_rates(mech, &x, &moved, &dphi, ws, out);
                group.iter().for_each(|&b| dphi[b] = Vec3::zeros());
            }
            for &b in group {
                let col = STATES_PER_BODY * b + k;
                for r in reach[b]
                    .iter()
                    .flat_map(|&r| STATES_PER_BODY * r..STATES_PER_BODY * (r + 1))
                {
                    a[(r, col)] = (plus[r] - minus[r]) / (2.0 * h);
                }
            }
        }
        group.iter().for_each(|&b| moved[b] = false);
    }
    a
}
