//! The iteration matrix's blocks assembled in the two halves of a step
//! ([`parallel::join`]), each half's entries in a list of its own. With two tracks
//! ([`TrackPartition::splits`](crate::engine::partition::TrackPartition::splits)) the
//! first half holds the shared elements' and the left track's blocks (force elements,
//! then pairs, then ground points), the second the right track's, and the factorization
//! sums and factors the halves side by side (`integrator::sparse`). With one track the
//! ground points' blocks are assembled beside the rest and appended to the first half;
//! the second stays empty. The same entries in the same order on one thread or two.

use super::{BlockEntry, ContactPart, JacobianScratch, append_contacts_of, assemble_elements_of};
use crate::engine::partition::Half;
use crate::engine::{Mechanism, State, parallel};

/// The two halves' entries and their scratch.
#[derive(Debug, Clone)]
pub struct SplitBlocks {
    halves: [Vec<BlockEntry>; 2],
    /// The entries at the head of each half that are the force elements' (of the last
    /// assembly).
    elements: Option<[usize; 2]>,
    scratch: [JacobianScratch; 2],
    /// One track: the ground points' blocks, assembled beside the rest.
    ground: Vec<BlockEntry>,
}

/// [`SplitBlocks`] without its scratch.
#[derive(Debug, Clone, PartialEq, serde::Deserialize, serde::Serialize)]
pub struct SavedBlocks {
    halves: [Vec<BlockEntry>; 2],
    elements: Option<[usize; 2]>,
}

/// The force elements' blocks of `half` into `out` (the first `kept` entries kept
/// instead: an earlier call's), then its contacts' of `parts`; returns the number of
/// the force elements' entries.
fn assemble_half(
    mech: &Mechanism,
    state: &State,
    half: Option<Half>,
    parts: &[ContactPart],
    kept: Option<usize>,
    scratch: &mut JacobianScratch,
    out: &mut Vec<BlockEntry>,
) -> usize {
    match kept {
        Some(n) => out.truncate(n),
        None => assemble_elements_of(mech, state, half, out),
    }
    let elements = out.len();
    append_contacts_of(mech, state, half, parts, scratch, out);
    elements
}

impl SplitBlocks {
    pub fn new(mech: &Mechanism) -> Self {
        Self {
            halves: [Vec::new(), Vec::new()],
            elements: None,
            scratch: [JacobianScratch::new(mech), JacobianScratch::new(mech)],
            ground: Vec::new(),
        }
    }

    /// The last assembly's entries per half and how many at each head are the force
    /// elements': what a checkpoint keeps of the iteration matrix (its factor is rebuilt
    /// from them, bit for bit).
    pub fn saved(&self) -> SavedBlocks {
        SavedBlocks {
            halves: self.halves.clone(),
            elements: self.elements,
        }
    }

    /// Blocks as [`Self::saved`] returned them, scratch fresh.
    pub fn restored(mech: &Mechanism, saved: SavedBlocks) -> Self {
        Self {
            halves: saved.halves,
            elements: saved.elements,
            ..Self::new(mech)
        }
    }

    /// The first half's entries and the second's.
    pub fn halves(&self) -> [&[BlockEntry]; 2] {
        [&self.halves[0], &self.halves[1]]
    }

    /// Assembles every element's blocks at `state` (its contact history frozen); with
    /// `contacts_only` the force elements' are the last assembly's, kept.
    pub fn assemble(&mut self, mech: &Mechanism, state: &State, contacts_only: bool) {
        let kept = self.elements.filter(|_| contacts_only);
        let [first, second] = &mut self.halves;
        let [first_scratch, second_scratch] = &mut self.scratch;
        let all = &ContactPart::ALL;
        self.elements = Some(if mech.partition.splits() {
            let kept = |h: usize| kept.map(|k| k[h]);
            let (a, b) = parallel::join(
                || {
                    let half = Some(Half::First);
                    assemble_half(mech, state, half, all, kept(0), first_scratch, first)
                },
                || {
                    let half = Some(Half::Second);
                    assemble_half(mech, state, half, all, kept(1), second_scratch, second)
                },
            );
            [a, b]
        } else {
            let ground = &mut self.ground;
            let pairs = &[ContactPart::Pairs];
            let (elements, _) = parallel::join(
                || {
                    assemble_half(
                        mech,
                        state,
                        None,
                        pairs,
                        kept.map(|k| k[0]),
                        first_scratch,
                        first,
                    )
                },
                || {
                    let only_ground = &[ContactPart::Ground];
                    assemble_half(
                        mech,
                        state,
                        None,
                        only_ground,
                        Some(0),
                        second_scratch,
                        ground,
                    )
                },
            );
            first.extend_from_slice(ground);
            second.clear();
            [elements, 0]
        });
    }
}
