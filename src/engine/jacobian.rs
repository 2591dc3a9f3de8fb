//! The Jacobian of the generalized forces, in 6×6 body blocks: the stiffness
//! `K = −∂Q/∂ξ` and damping `C = −∂Q/∂ν` each force element and contact adds between the
//! (at most two) bodies it joins.
//!
//! Per body the pose tangent `ξ = (δp, δθ)` is a world translation and a body-frame
//! rotation (`q ∘ exp(δθ)`, the integrator's update), the velocity `ν = (v, ω)` is the
//! world linear and body angular velocity, and the generalized force `Q = (F, τ)` is the
//! world force and the body-frame torque about the centre of mass — so the body's mass
//! matrix is the constant diagonal `diag(m, m, m, Ix, Iy, Iz)`.
//!
//! Every force element has analytic blocks — the bushings (every link and joint,
//! `force::bushing_blocks`), the tensioners, loads and drives (their `blocks`) — and so
//! do the shoe–wheel pairs (rim, teeth and guide, `contact::pair_blocks`) and the ground
//! points with stiction (`contact::ground_blocks`). Only ground points under the
//! regularized friction are central differences of the element's own `apply` with every
//! other body fixed and the contact history frozen (an element touches at most two
//! bodies, so that costs 48 evaluations of one element, not of `f`), which is also what
//! `tests/jacobian.rs` checks the analytic ones against. They shape the
//! Newton iteration only: the residual is always `f` itself. The gyroscopic term `ω × Iω` is left out of
//! the blocks (for the spinning wheels it is < 1 % of `M/(γ'h)` at 5e-4 s).

use super::contact::dispatch::{ContactElement, ContactModel};
use super::contact::ground_blocks::ground_point_blocks;
use super::contact::pair_blocks::{PairBlocks, pair_blocks};
use super::force::{Block12, Bushing, ForceElement, Wrenches};
use super::partition::Half;
use super::{BodyId, BodyState, Mechanism, State, Vec3, rotation};
use nalgebra::{SMatrix, Vector6};

mod split;

pub use split::{SavedBlocks, SplitBlocks};

pub type Block6 = SMatrix<f64, 6, 6>;

/// The loads of body `row` per unit motion of body `col`.
#[derive(Debug, Clone, PartialEq, serde::Deserialize, serde::Serialize)]
pub struct BlockEntry {
    pub row: usize,
    pub col: usize,
    /// `−∂Q_row/∂ξ_col`.
    pub stiffness: Block6,
    /// `−∂Q_row/∂ν_col`.
    pub damping: Block6,
}

/// Difference steps of the element blocks: small against the bushings' deflections
/// (2e-5 m under load), large against rounding of their 5e8 N/m stiffness.
const STEP_POSITION_M: f64 = 1e-7;
const STEP_ROTATION_RAD: f64 = 1e-7;
const STEP_VELOCITY_MPS: f64 = 1e-5;
const STEP_ANGULAR_VELOCITY_RADPS: f64 = 1e-5;

fn step_of(k: usize) -> f64 {
    [
        STEP_POSITION_M,
        STEP_ROTATION_RAD,
        STEP_VELOCITY_MPS,
        STEP_ANGULAR_VELOCITY_RADPS,
    ][k / 3]
}

/// `b` moved along tangent coordinate `k` (0–2 δp, 3–5 δθ, 6–8 v, 9–11 ω) by `h`.
fn perturb(b: &mut BodyState, k: usize, h: f64) {
    let mut e = Vec3::zeros();
    e[k % 3] = h;
    match k / 3 {
        0 => b.position_m += e,
        1 => b.orientation *= rotation::exp(&e),
        2 => b.velocity_mps += e,
        _ => b.angular_velocity_radps += e,
    }
}

/// Generalized force of body `i`: world force and body-frame torque.
fn generalized(state: &State, w: &Wrenches, i: usize) -> Vector6<f64> {
    let t = state.bodies[i].orientation.inverse() * w.torque_nm[i];
    let f = w.force_n[i];
    Vector6::new(f.x, f.y, f.z, t.x, t.y, t.z)
}

/// Scratch for the element differences and the contact elements' list.
#[derive(Debug, Clone)]
pub struct JacobianScratch {
    state: State,
    wrenches: Wrenches,
    contacts: Vec<(ContactElement, [Option<BodyId>; 2])>,
}

impl JacobianScratch {
    pub fn new(mech: &Mechanism) -> Self {
        Self {
            state: State::new(0.0, Vec::new()),
            wrenches: Wrenches::zeros(mech.n_bodies()),
            contacts: Vec::new(),
        }
    }
}

/// The blocks of one element (bodies `bodies`, loads by `apply`) at `state`, appended to
/// `out`. With `skip_unloaded`, an element that exerts nothing at `state` adds nothing
/// but zero blocks (a contact out of touch).
pub fn element_blocks(
    bodies: [Option<BodyId>; 2],
    state: &mut State,
    scratch: &mut Wrenches,
    apply: &mut dyn FnMut(&State, &mut Wrenches),
    skip_unloaded: bool,
    out: &mut Vec<BlockEntry>,
) {
    // The element's bodies, in order (one or two).
    let mut id_buf = [0; 2];
    let mut len = 0;
    for b in bodies.iter().flatten() {
        id_buf[len] = b.0;
        len += 1;
    }
    let ids = &id_buf[..len];
    let clear = |w: &mut Wrenches| {
        for &i in ids {
            w.force_n[i] = Vec3::zeros();
            w.torque_nm[i] = Vec3::zeros();
        }
    };
    if skip_unloaded {
        clear(scratch);
        apply(state, scratch);
        let loaded = ids
            .iter()
            .any(|&i| scratch.force_n[i] != Vec3::zeros() || scratch.torque_nm[i] != Vec3::zeros());
        if !loaded {
            // Zero blocks keep the pattern (and its symbolic analysis) while pairs hold.
            for &row in ids {
                for &col in ids {
                    out.push(BlockEntry {
                        row,
                        col,
                        stiffness: Block6::zeros(),
                        damping: Block6::zeros(),
                    });
                }
            }
            return;
        }
    }
    // d[r][s]: ∂Q_r / ∂(pose, velocity)_s, 6 × 12.
    let mut d = [[SMatrix::<f64, 6, 12>::zeros(); 2]; 2];
    for (s, &col) in ids.iter().enumerate() {
        let nominal = state.bodies[col];
        for k in 0..12 {
            let h = step_of(k);
            let mut q = [[Vector6::zeros(); 2]; 2];
            for (side, sign) in [1.0, -1.0].into_iter().enumerate() {
                perturb(&mut state.bodies[col], k, sign * h);
                clear(scratch);
                apply(state, scratch);
                for (r, &row) in ids.iter().enumerate() {
                    q[side][r] = generalized(state, scratch, row);
                }
                state.bodies[col] = nominal;
            }
            for r in 0..ids.len() {
                d[r][s].set_column(k, &((q[0][r] - q[1][r]) / (2.0 * h)));
            }
        }
    }
    for (r, &row) in ids.iter().enumerate() {
        for (s, &col) in ids.iter().enumerate() {
            out.push(BlockEntry {
                row,
                col,
                stiffness: -d[r][s].fixed_columns::<6>(0).into_owned(),
                damping: -d[r][s].fixed_columns::<6>(6).into_owned(),
            });
        }
    }
}

/// The 6 × 6 block `(r, s)` of a 12 × 12 map (by `copy_from`: nalgebra's `into_owned` of
/// a view copies element by element through an iterator, half of a pair's block time).
fn sub_block(m: &Block12, r: usize, s: usize) -> Block6 {
    let mut b = Block6::zeros();
    b.copy_from(&m.fixed_view::<6, 6>(6 * r, 6 * s));
    b
}

/// An element's 12 × 12 blocks `(K, C)` (rows and columns `(p₁, θ₁, p₂, θ₂)` for its
/// `bodies`) appended as the entries of its bodies, in the order of [`element_blocks`].
fn push_element_blocks(
    bodies: [Option<BodyId>; 2],
    (k, c): (Block12, Block12),
    out: &mut Vec<BlockEntry>,
) {
    let sides = || {
        bodies
            .iter()
            .enumerate()
            .filter_map(|(side, b)| b.map(|id| (side, id.0)))
    };
    for (r, row) in sides() {
        for (s, col) in sides() {
            out.push(BlockEntry {
                row,
                col,
                stiffness: sub_block(&k, r, s),
                damping: sub_block(&c, r, s),
            });
        }
    }
}

/// A bushing's blocks (analytic, `force::bushing_blocks`), appended in the order of
/// [`element_blocks`].
pub fn bushing_blocks(bushing: &Bushing, state: &State, out: &mut Vec<BlockEntry>) {
    let blocks = super::force::bushing_blocks::bushing_blocks(bushing, state);
    push_element_blocks(bushing.bodies(), blocks, out);
}

/// A pair's analytic blocks (`contact::pair_blocks`) as the four entries (wheel, wheel),
/// (wheel, shoe), (shoe, wheel), (shoe, shoe) — the order of [`element_blocks`] for the
/// bodies `[wheel, shoe]` — pushed also when zero (out of touch) so the pattern holds.
pub fn push_pair_blocks(blocks: &PairBlocks, out: &mut Vec<BlockEntry>) {
    let sides = [blocks.wheel.0, blocks.shoe.0];
    for (r, &row) in sides.iter().enumerate() {
        for (s, &col) in sides.iter().enumerate() {
            out.push(BlockEntry {
                row,
                col,
                stiffness: sub_block(&blocks.stiffness, r, s),
                damping: sub_block(&blocks.damping, r, s),
            });
        }
    }
}

/// Which contact elements a call assembles: the near pairs, or the ground points.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum ContactPart {
    Pairs,
    Ground,
}

impl ContactPart {
    const ALL: [Self; 2] = [Self::Pairs, Self::Ground];
}

/// The blocks of the contact elements of `part` that `of` takes by their bodies.
fn contact_blocks(
    model: &ContactModel,
    part: ContactPart,
    of: impl Fn([Option<BodyId>; 2]) -> bool,
    scratch: &mut JacobianScratch,
    out: &mut Vec<BlockEntry>,
) {
    let JacobianScratch {
        state,
        wrenches,
        contacts,
    } = scratch;
    contacts.clear();
    let taken = |(_, bodies): &(ContactElement, [Option<BodyId>; 2])| of(*bodies);
    match part {
        ContactPart::Pairs => contacts.extend(model.pair_elements(state).filter(taken)),
        ContactPart::Ground => contacts.extend(model.ground_elements().filter(taken)),
    }
    // The entry the last ground point's shoe sums into.
    let mut shoe_entry: Option<usize> = None;
    for &(element, bodies) in contacts.iter() {
        // Shoe–wheel pairs have analytic blocks, in the pattern of `element_blocks`.
        if let ContactElement::Pair(ci, cj) = element
            && let Some(blocks) = pair_blocks(model, state, (ci, cj))
        {
            debug_assert_eq!(bodies, [Some(blocks.wheel), Some(blocks.shoe)]);
            push_pair_blocks(&blocks, out);
            continue;
        }
        // Ground points with stiction have analytic blocks on their shoe's diagonal: a
        // shoe's points (listed one after the other) add up in one entry, and one out of
        // touch adds none (diagonal blocks are always in the pattern).
        if let ContactElement::GroundPoint {
            index,
            body,
            local_m,
        } = element
            && let Some(touching) = ground_point_blocks(model, state, index, body, &local_m)
        {
            let Some((stiffness, damping)) = touching else {
                continue;
            };
            match shoe_entry {
                Some(i) if out[i].row == body.0 => {
                    out[i].stiffness += stiffness;
                    out[i].damping += damping;
                }
                _ => {
                    shoe_entry = Some(out.len());
                    out.push(BlockEntry {
                        row: body.0,
                        col: body.0,
                        stiffness,
                        damping,
                    });
                }
            }
            continue;
        }
        element_blocks(
            bodies,
            state,
            wrenches,
            &mut |s, w| model.apply_element(s, element, w),
            true,
            out,
        );
    }
}

/// The force elements' blocks at `state` — bushings, tensioners, dead loads, drives — into
/// `out` (cleared first).
pub fn assemble_elements(mech: &Mechanism, state: &State, out: &mut Vec<BlockEntry>) {
    assemble_elements_of(mech, state, None, out);
}

/// [`assemble_elements`] for the elements of `half` of a step split by track
/// ([`TrackPartition::half_of`](super::partition::TrackPartition::half_of)); `None`: all.
fn assemble_elements_of(
    mech: &Mechanism,
    state: &State,
    half: Option<Half>,
    out: &mut Vec<BlockEntry>,
) {
    out.clear();
    let of = |bodies| half.is_none_or(|h| mech.partition.half_of(bodies) == h);
    for b in mech.bushings.iter().filter(|e| of(e.bodies())) {
        bushing_blocks(b, state, out);
    }
    for e in mech.loads.iter().filter(|e| of(e.bodies())) {
        push_element_blocks(e.bodies(), e.blocks(state), out);
    }
    for e in mech.tensioners.iter().filter(|e| of(e.bodies())) {
        push_element_blocks(e.bodies(), e.blocks(state), out);
    }
    for e in mech.drives.iter().filter(|e| of(e.bodies())) {
        push_element_blocks(e.bodies(), e.blocks(state), out);
    }
}

/// The contacts' blocks at `state` (its contact history frozen), appended to `out`: what
/// the wheels and the ground hold each body with (the pairs', then the ground's).
pub fn append_contacts(
    mech: &Mechanism,
    state: &State,
    scratch: &mut JacobianScratch,
    out: &mut Vec<BlockEntry>,
) {
    append_contacts_of(mech, state, None, &ContactPart::ALL, scratch, out);
}

/// [`append_contacts`] for the contact elements of `parts` in `half` of a step split by
/// track (`None`: all).
fn append_contacts_of(
    mech: &Mechanism,
    state: &State,
    half: Option<Half>,
    parts: &[ContactPart],
    scratch: &mut JacobianScratch,
    out: &mut Vec<BlockEntry>,
) {
    scratch.state.clone_from(state);
    if let Some(model) = &mech.contact {
        let of = |bodies| half.is_none_or(|h| mech.partition.half_of(bodies) == h);
        for &part in parts {
            contact_blocks(model, part, of, scratch, out);
        }
    }
}

/// The contacts' blocks alone at `state`, into `out` (cleared first).
pub fn assemble_contacts(
    mech: &Mechanism,
    state: &State,
    scratch: &mut JacobianScratch,
    out: &mut Vec<BlockEntry>,
) {
    out.clear();
    append_contacts(mech, state, scratch, out);
}

/// Every element's blocks at `state` (its contact history frozen), into `out` (cleared
/// first): the force elements', then the contacts'. Several entries may name the same
/// body pair; they add up.
pub fn assemble(
    mech: &Mechanism,
    state: &State,
    scratch: &mut JacobianScratch,
    out: &mut Vec<BlockEntry>,
) {
    assemble_elements(mech, state, out);
    append_contacts(mech, state, scratch, out);
}
