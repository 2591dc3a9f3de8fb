//! Static equilibrium by Newton's method on the generalized forces at rest, `Q(x) = 0`,
//! with the implicit step's Jacobian blocks ([`crate::engine::jacobian`]) and faer's sparse LU.
//!
//! At rest (`ν = 0`) the residual is `Q = (F, τ)` per body, the world force and the
//! body-frame torque, and a correction `Δξ` of the poses (world translation, body
//! rotation `q ∘ exp(δθ)`) solves `(ε·M + K)·Δξ = Q`, `K = −∂Q/∂ξ`. The mass-proportional
//! `ε` [1/s²] regularizes what `K` leaves free at rest: a road wheel's spin, the vehicle's
//! travel over a frictional ground whose friction only acts on slip. Along those
//! directions `Q` vanishes at rest, so they take no correction. `K` is taken whole, not
//! symmetrized, and factored by sparse LU: its symmetric part is indefinite at the
//! settled tank (the contacts' follower normals and friction), so the Cholesky of the
//! implicit step refuses `ε·M + K` up to ε = 1e3. A correction whose residual is not
//! smaller is halved (a line search; ε grows tenfold when six halvings fail), and the
//! contact pairs are found again at every trial.
//!
//! The residual norm is the one the settle reports: the largest net force on a body [N].
//! Measured on `atv_default_constant_15kN` after its relaxation: 47 N → 0.10 N (4.0e-4 →
//! 8.7e-7 of the weight) in 30 corrections and 0.15 s; full corrections overshoot at the
//! ground's Hertzian points (`δ^e`, stiffness → 0 as a point touches), so most are
//! halved 2–4 times: the convergence is linear, not quadratic.

use super::jacobian::{self, BlockEntry, JacobianScratch};
use super::{Mechanism, State, Vec3, Workspace, dynamics, rotation};
use faer::linalg::solvers::Solve;

/// ε at the first iterate [1/s²]: (0.016 Hz)², far below the suspension's 1–2 Hz
/// (1 and 100 converge slower: 2.4e-6 and 3.2e-5 of the weight after 30 corrections).
const EPSILON_START: f64 = 1e-2;
/// The largest ε tried before giving up: (16 Hz)², where a correction is a small
/// gradient step.
const EPSILON_MAX: f64 = 1e4;
/// Halvings of a correction before ε grows instead.
const LINE_SEARCH: u32 = 6;

/// What the Newton iteration did.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StaticSolve {
    /// Accepted corrections.
    pub iterations: u32,
    /// The largest net force on a body before and after [N].
    pub residual_start_n: f64,
    pub residual_end_n: f64,
    /// The residual reached `target_n`.
    pub converged: bool,
}

/// The largest net force on a body at `state` (velocities zero), evaluated into `ws`.
fn residual_n(mech: &Mechanism, state: &State, ws: &mut Workspace) -> f64 {
    dynamics::evaluate(mech, state, ws);
    ws.total.force_n.iter().map(Vec3::norm).fold(0.0, f64::max)
}

/// `state` with its contact pairs found again for its poses.
fn refind_pairs(mech: &Mechanism, state: &mut State, ws: &mut Workspace) {
    state.contact.since_pairs_s = None;
    dynamics::ensure_history(mech, state, ws);
}

/// The LU factors of `ε·M + K`, `K` unsymmetric as the blocks give it.
fn tangent_lu(
    mech: &Mechanism,
    blocks: &[BlockEntry],
    epsilon: f64,
) -> Option<faer::sparse::linalg::solvers::Lu<usize, f64>> {
    use faer::sparse::{SparseColMat, Triplet};
    let mut triplets = Vec::with_capacity(36 * blocks.len() + 6 * mech.n_bodies());
    for (i, b) in mech.bodies.iter().enumerate() {
        for (a, m) in b.mass_diagonal().into_iter().enumerate() {
            triplets.push(Triplet::new(6 * i + a, 6 * i + a, epsilon * m));
        }
    }
    for e in blocks {
        for r in 0..6 {
            for c in 0..6 {
                triplets.push(Triplet::new(
                    6 * e.row + r,
                    6 * e.col + c,
                    e.stiffness[(r, c)],
                ));
            }
        }
    }
    let n = 6 * mech.n_bodies();
    let matrix = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &triplets).ok()?;
    matrix.sp_lu().ok()
}

/// `state` moved by `scale·Δξ` (6 per body, world translation then body rotation).
fn moved(state: &State, delta: &[f64], scale: f64) -> State {
    let mut s = state.clone();
    for (i, b) in s.bodies.iter_mut().enumerate() {
        let d = &delta[6 * i..6 * i + 6];
        b.position_m += scale * Vec3::new(d[0], d[1], d[2]);
        b.orientation *= rotation::exp(&(scale * Vec3::new(d[3], d[4], d[5])));
        b.orientation.renormalize();
    }
    s
}

/// Newton's iteration from `state` (its velocities are zeroed) until the largest net force
/// on a body is at most `target_n`, for at most `max_iterations` corrections. `state`
/// ends at the best iterate found; its contact history is synced for it (`ws` holds the
/// last trial's evaluation, not necessarily that state's).
pub fn solve(
    mech: &Mechanism,
    state: &mut State,
    ws: &mut Workspace,
    target_n: f64,
    max_iterations: u32,
) -> StaticSolve {
    for b in &mut state.bodies {
        b.velocity_mps = Vec3::zeros();
        b.angular_velocity_radps = Vec3::zeros();
    }
    refind_pairs(mech, state, ws);
    let start = residual_n(mech, state, ws);
    let mut report = StaticSolve {
        iterations: 0,
        residual_start_n: start,
        residual_end_n: start,
        converged: start <= target_n,
    };
    let mut scratch = JacobianScratch::new(mech);
    let mut blocks: Vec<BlockEntry> = Vec::new();
    let mut epsilon = EPSILON_START;
    let mut delta = Vec::with_capacity(6 * mech.n_bodies());
    while !report.converged && report.iterations < max_iterations && epsilon <= EPSILON_MAX {
        // Q at the current iterate (ws holds its evaluation).
        residual_n(mech, state, ws);
        delta.clear();
        for (i, b) in state.bodies.iter().enumerate() {
            let torque_body = b.orientation.inverse() * ws.total.torque_nm[i];
            delta.extend_from_slice(ws.total.force_n[i].as_slice());
            delta.extend_from_slice(torque_body.as_slice());
        }
        jacobian::assemble(mech, state, &mut scratch, &mut blocks);
        let Some(lu) = tangent_lu(mech, &blocks, epsilon) else {
            epsilon *= 10.0;
            continue;
        };
        let n = delta.len();
        lu.solve_in_place(faer::MatMut::from_column_major_slice_mut(&mut delta, n, 1));
        let mut accepted = None;
        let mut scale = 1.0;
        for _ in 0..=LINE_SEARCH {
            let mut trial = moved(state, &delta, scale);
            refind_pairs(mech, &mut trial, ws);
            let r = residual_n(mech, &trial, ws);
            if r < report.residual_end_n {
                accepted = Some((trial, r));
                break;
            }
            scale *= 0.5;
        }
        match accepted {
            Some((trial, r)) => {
                *state = trial;
                report.iterations += 1;
                report.residual_end_n = r;
                report.converged = r <= target_n;
                // Back toward Newton once a full step works.
                if scale == 1.0 {
                    epsilon = (epsilon * 0.1).max(EPSILON_START);
                }
            }
            None => epsilon *= 10.0,
        }
    }
    report
}
