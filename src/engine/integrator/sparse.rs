//! The sparse symmetric solve of the Newton iteration: the symmetrized iteration matrix
//! `S = M + c·C + k·K`, summed from the element blocks into one 6×6 slot per body pair,
//! and its block Cholesky `LLᵀ` ([`super::block_cholesky`]).
//!
//! The pattern — the chain's cyclic block-tridiagonal band, the wheels coupled to the
//! shoes they touch, the hull arrow — is built, with its fill-reducing order and the
//! factor's structure, once per set of off-diagonal block positions (same elements, same
//! contact pairs; diagonal entries such as the ground points' come and go freely) and
//! redone only when contacts change it. In between a refresh only sums blocks
//! into their slots and factors into buffers it already holds: no sorting, no allocation.
//!
//! With two tracks the entries come in the step's two halves (`jacobian::SplitBlocks`:
//! the shared elements' and the left track's, the right track's), the slots are laid out
//! track by track in the factor's order, and each half is summed into its track's slots
//! beside the other ([`parallel::join`]); the shared bodies' slots (the hull's diagonal)
//! take the first half's sums, then the second's from a buffer of its own. Every sum in
//! a fixed order: the same bits on one thread or two.
//!
//! Measured on the settled tank (`benches/engine.rs`; half: 87 bodies, 522 unknowns):
//! summing and factoring 10.5 µs half and 20.9 µs full, a solve 0.97 / 1.96 µs (on a
//! day the machine ran 5× slower, the ground points summed per shoe out of the pattern
//! key took the half's 53.0 → 42.4 µs, the Jacobian blocks 278 → 234 µs). faer's
//! scalar simplicial `LLᵀ` of the same matrix, which this replaced, took 22.9 / 41.7 µs
//! and its solve 4.0 µs (half). A ride gained more than those differences: the half
//! tank's 40 s `ride_iso_e` 53.5 s → 42.9 s, on the same path (the hull's acceleration
//! agrees to 5e-9 m/s² through the settle and the ride's first 2.5 s). Before faer's
//! simplicial, triplets sorted per refresh cost 0.25 ms; faer's supernodal variant was
//! slower, its sparse LU of the full matrix took 0.65–1.4 ms and a dense LU 5–6 ms.
//! The symmetrization drops the unsymmetric part of the Jacobian (sliding friction's
//! `μ·N`, which follows the normal motion but not back); it changes the iteration count
//! only, never the residual.

use super::block_cholesky::{BlockCholesky, NotPositiveDefinite};
use crate::engine::jacobian::{Block6, BlockEntry};
use crate::engine::partition::TrackPartition;
use crate::engine::{Body, BodyId, parallel};
use std::collections::BTreeMap;

/// Why the iteration matrix could not be factored.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FactorError {
    #[error("the iteration matrix is not positive definite")]
    NotPositiveDefinite,
}

impl From<NotPositiveDefinite> for FactorError {
    fn from(_: NotPositiveDefinite) -> Self {
        Self::NotPositiveDefinite
    }
}

/// Where an off-diagonal block entry goes in the lower triangle.
#[derive(Debug, Clone, Copy)]
enum Placement {
    Below,
    /// Above the diagonal: it enters its mirror slot transposed.
    Above,
}

/// The block pattern of one set of off-diagonal block positions and its factor's
/// structure. Diagonal entries are not part of it: every body has its diagonal slot.
#[derive(Debug)]
struct Pattern {
    /// The bodies' parts it was ordered for.
    partition: TrackPartition,
    /// Per half, `(row, col)` of every off-diagonal block entry it was built for, in order.
    positions: [Vec<(usize, usize)>; 2],
    /// Per half, per off-diagonal entry, its slot (the factor's input slot of its body
    /// pair `i > j`).
    entry_slot: [Vec<(usize, Placement)>; 2],
    /// Each body's diagonal slot.
    diagonal_slot: Vec<usize>,
    cholesky: BlockCholesky,
}

fn off_diagonal(blocks: &[BlockEntry]) -> impl Iterator<Item = &BlockEntry> {
    blocks.iter().filter(|e| e.row != e.col)
}

impl Pattern {
    fn build(n_bodies: usize, partition: &TrackPartition, halves: [&[BlockEntry]; 2]) -> Self {
        // Each body pair below the diagonal once, numbered as it first appears.
        let mut below: BTreeMap<(usize, usize), usize> = BTreeMap::new();
        let mut entry_pair: [Vec<(usize, Placement)>; 2] = Default::default();
        for (blocks, pairs) in halves.iter().zip(&mut entry_pair) {
            for e in off_diagonal(blocks) {
                let placement = if e.row > e.col {
                    Placement::Below
                } else {
                    Placement::Above
                };
                let next = below.len();
                let pair = *below
                    .entry((e.row.max(e.col), e.row.min(e.col)))
                    .or_insert(next);
                pairs.push((pair, placement));
            }
        }
        let mut lower = vec![(0, 0); below.len()];
        for (&pair, &s) in &below {
            lower[s] = pair;
        }
        let parts: Vec<_> = (0..n_bodies)
            .map(|b| partition.part_of_body(BodyId(b)))
            .collect();
        let cholesky = BlockCholesky::new(n_bodies, &lower, &parts);
        let entry_slot = entry_pair.map(|pairs| {
            pairs
                .into_iter()
                .map(|(s, placement)| (cholesky.pair_slot(s), placement))
                .collect()
        });
        Self {
            partition: partition.clone(),
            positions: halves.map(|blocks| off_diagonal(blocks).map(|e| (e.row, e.col)).collect()),
            entry_slot,
            diagonal_slot: (0..n_bodies).map(|b| cholesky.diagonal_slot(b)).collect(),
            cholesky,
        }
    }

    fn holds(&self, partition: &TrackPartition, halves: [&[BlockEntry]; 2]) -> bool {
        self.partition == *partition
            && halves.iter().zip(&self.positions).all(|(blocks, built)| {
                let mut positions = built.iter();
                off_diagonal(blocks).all(|e| positions.next() == Some(&(e.row, e.col)))
                    && positions.next().is_none()
            })
    }
}

/// The slots one half of the sum writes: its track's own, and the shared bodies' (the
/// first half's the factor's input itself, the second's a buffer added to it after).
struct HalfSlots<'a> {
    own: &'a mut [Block6],
    own_start: usize,
    shared: &'a mut [Block6],
    shared_start: usize,
    /// The bodies' masses go on the shared diagonals too.
    masses_on_shared: bool,
}

impl HalfSlots<'_> {
    fn at(&mut self, slot: usize) -> &mut Block6 {
        if slot >= self.shared_start {
            &mut self.shared[slot - self.shared_start]
        } else {
            &mut self.own[slot - self.own_start]
        }
    }

    /// Sums `blocks` (`entry_slot` their off-diagonal slots) into the slots, zeroed
    /// first, with the bodies' masses on the diagonals it holds.
    fn sum(
        mut self,
        bodies: &[Body],
        pattern: &Pattern,
        (blocks, entry_slot): (&[BlockEntry], &[(usize, Placement)]),
        c: f64,
        k: f64,
    ) {
        self.own.fill(Block6::zeros());
        self.shared.fill(Block6::zeros());
        let own = self.own_start..self.own_start + self.own.len();
        for (body, &slot) in bodies.iter().zip(&pattern.diagonal_slot) {
            if own.contains(&slot) || (self.masses_on_shared && slot >= self.shared_start) {
                let d = self.at(slot);
                for (a, m) in body.mass_diagonal().into_iter().enumerate() {
                    d[(a, a)] = m;
                }
            }
        }
        let mut slots = entry_slot.iter();
        for e in blocks {
            let s = c * e.damping + k * e.stiffness;
            if e.row == e.col {
                *self.at(pattern.diagonal_slot[e.row]) += 0.5 * (s + s.transpose());
                continue;
            }
            let Some(&(slot, placement)) = slots.next() else {
                unreachable!("the pattern holds the entries")
            };
            match placement {
                Placement::Below => *self.at(slot) += 0.5 * s,
                Placement::Above => *self.at(slot) += 0.5 * s.transpose(),
            }
        }
    }
}

/// The factored iteration matrix, its pattern and the blocks a refresh sums into.
#[derive(Debug, Default)]
pub struct SparseCholesky {
    pattern: Option<Pattern>,
    /// The factor's input, one block per slot.
    slots: Vec<Block6>,
    /// The second half's sums into the shared bodies' slots.
    shared_from_second: Vec<Block6>,
    factored: bool,
    /// How often the pattern and its symbolic analysis were built.
    pub symbolic_analyses: u64,
}

impl SparseCholesky {
    /// Factors `½(S + Sᵀ)`, `S = M + c·C + k·K`: the bodies' mass matrices on the
    /// diagonal, each entry's `c·damping + k·stiffness` at body `(row, col)` (entries at
    /// the same pair add up), in one order for all bodies.
    pub fn factor(
        &mut self,
        bodies: &[Body],
        blocks: &[BlockEntry],
        c: f64,
        k: f64,
    ) -> Result<(), FactorError> {
        self.factor_halves(bodies, &TrackPartition::default(), [blocks, &[]], c, k)
    }

    /// [`Self::factor`] of the entries of a step's two halves (the first's, then the
    /// second's) in the order split by `partition`'s tracks: the halves are summed side by
    /// side, each into its track's slots, the second's share of the shared bodies' slots
    /// added after the first's, then factored (`block_cholesky`).
    pub fn factor_halves(
        &mut self,
        bodies: &[Body],
        partition: &TrackPartition,
        halves: [&[BlockEntry]; 2],
        c: f64,
        k: f64,
    ) -> Result<(), FactorError> {
        self.factored = false;
        if !self
            .pattern
            .as_ref()
            .is_some_and(|p| p.holds(partition, halves))
        {
            let pattern = Pattern::build(bodies.len(), partition, halves);
            let [_, _, shared] = pattern.cholesky.slot_ranges();
            self.slots.resize(shared.end, Block6::zeros());
            self.shared_from_second
                .resize(shared.len(), Block6::zeros());
            self.pattern = Some(pattern);
            self.symbolic_analyses += 1;
        }
        let Some(pattern) = &mut self.pattern else {
            unreachable!("built above")
        };
        let [left, right, shared] = pattern.cholesky.slot_ranges();
        let (left_slots, rest) = self.slots.split_at_mut(right.start);
        let (right_slots, shared_slots) = rest.split_at_mut(right.len());
        let first = HalfSlots {
            own: left_slots,
            own_start: left.start,
            shared: shared_slots,
            shared_start: shared.start,
            masses_on_shared: true,
        };
        let [first_entries, second_entries] = &pattern.entry_slot;
        let first_half = (halves[0], &first_entries[..]);
        if halves[1].is_empty() && right.is_empty() {
            first.sum(bodies, pattern, first_half, c, k);
        } else {
            let second = HalfSlots {
                own: right_slots,
                own_start: right.start,
                shared: &mut self.shared_from_second,
                shared_start: shared.start,
                masses_on_shared: false,
            };
            let second_half = (halves[1], &second_entries[..]);
            let pattern = &*pattern;
            parallel::join(
                || first.sum(bodies, pattern, first_half, c, k),
                || second.sum(bodies, pattern, second_half, c, k),
            );
            for (a, b) in self.slots[shared].iter_mut().zip(&self.shared_from_second) {
                *a += b;
            }
        }
        pattern.cholesky.factor(&self.slots)?;
        self.factored = true;
        Ok(())
    }

    /// Blocks of the last pattern's factor below its diagonal, the fill included.
    pub fn factor_blocks_below(&self) -> Option<usize> {
        self.pattern.as_ref().map(|p| p.cholesky.len_below())
    }

    /// Solves `S x = b` in place with the last factorization.
    pub fn solve_in_place(&mut self, b: &mut [f64]) {
        assert!(self.factored, "factor before solving");
        let Some(pattern) = &mut self.pattern else {
            unreachable!("factored")
        };
        pattern.cholesky.solve_in_place(b);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::Vec3;
    use nalgebra::{DMatrix, DVector};

    fn body() -> Body {
        Body {
            name: String::new(),
            mass_kg: 2.0,
            inertia_kg_m2: Vec3::new(0.5, 0.7, 0.9),
        }
    }

    /// A deterministic, unsymmetric 6×6 block.
    fn block(seed: usize, scale: f64) -> Block6 {
        Block6::from_fn(|a, b| scale * (((seed * 31 + a * 7 + b * 13) % 17) as f64 - 8.0) / 8.0)
    }

    /// A closed chain of bodies (the shape of a track), each coupled to the next by
    /// stiffness blocks either way round, and the dense symmetrized matrix it stands for.
    fn chain(n: usize, k_scale: f64) -> (Vec<BlockEntry>, DMatrix<f64>) {
        let mut blocks = Vec::new();
        for i in 0..n {
            let j = (i + 1) % n;
            for (row, col, seed) in [(i, j, 3 * i), (j, i, 3 * i + 1), (i, i, 3 * i + 2)] {
                blocks.push(BlockEntry {
                    row,
                    col,
                    stiffness: block(seed, k_scale),
                    damping: block(seed + 100, k_scale),
                });
            }
        }
        let (c, k) = (0.3, 0.5);
        let mut s = DMatrix::zeros(6 * n, 6 * n);
        for i in 0..n {
            let b = body();
            let i3 = b.inertia_kg_m2;
            for (a, m) in [b.mass_kg, b.mass_kg, b.mass_kg, i3.x, i3.y, i3.z]
                .into_iter()
                .enumerate()
            {
                s[(6 * i + a, 6 * i + a)] = m;
            }
        }
        for e in &blocks {
            let v = c * e.damping + k * e.stiffness;
            for a in 0..6 {
                for b in 0..6 {
                    s[(6 * e.row + a, 6 * e.col + b)] += v[(a, b)];
                }
            }
        }
        (blocks, 0.5 * (&s + s.transpose()))
    }

    /// The block-gathered factorization solves the dense symmetrized system (nalgebra's
    /// Cholesky) to 1e-12 relative; new values on the same positions reuse the pattern;
    /// an indefinite matrix is refused, not factored.
    #[test]
    fn solves_a_closed_chain_and_reuses_the_pattern() {
        let n = 12;
        let bodies: Vec<Body> = (0..n).map(|_| body()).collect();
        let mut chol = SparseCholesky::default();
        for scale in [0.05, 0.08] {
            let (blocks, dense) = chain(n, scale);
            chol.factor(&bodies, &blocks, 0.3, 0.5).unwrap();
            let rhs = DVector::from_fn(6 * n, |i, _| (i as f64 * 0.37).sin());
            let expect = dense.cholesky().expect("SPD").solve(&rhs);
            let mut x: Vec<f64> = rhs.iter().copied().collect();
            chol.solve_in_place(&mut x);
            let err = (DVector::from_vec(x) - &expect).norm() / expect.norm();
            assert!(err < 1e-12, "scale {scale}: {err}");
        }
        assert_eq!(chol.symbolic_analyses, 1);
        let (blocks, _) = chain(n, 20.0);
        assert_eq!(
            chol.factor(&bodies, &blocks, 0.3, 0.5),
            Err(FactorError::NotPositiveDefinite)
        );
    }

    /// Entries coupling each pair of `pairs` either way round, and a diagonal entry on
    /// its first body (seeds from `seed`).
    fn coupled(pairs: &[(usize, usize)], seed: usize, k_scale: f64) -> Vec<BlockEntry> {
        let mut blocks = Vec::new();
        for (p, &(i, j)) in pairs.iter().enumerate() {
            for (q, (row, col)) in [(i, j), (j, i), (i, i)].into_iter().enumerate() {
                let seed = seed + 3 * p + q;
                blocks.push(BlockEntry {
                    row,
                    col,
                    stiffness: block(seed, k_scale),
                    damping: block(seed + 100, k_scale),
                });
            }
        }
        blocks
    }

    /// The dense symmetrized `M + c·C + k·K` of `blocks` on `n` bodies.
    fn dense(n: usize, blocks: &[&[BlockEntry]], c: f64, k: f64) -> DMatrix<f64> {
        let mut s = DMatrix::zeros(6 * n, 6 * n);
        for i in 0..n {
            for (a, m) in body().mass_diagonal().into_iter().enumerate() {
                s[(6 * i + a, 6 * i + a)] = m;
            }
        }
        for e in blocks.iter().flat_map(|b| b.iter()) {
            let v = c * e.damping + k * e.stiffness;
            s.view_mut((6 * e.row, 6 * e.col), (6, 6))
                .zip_apply(&v, |a, b| *a += b);
        }
        0.5 * (&s + s.transpose())
    }

    /// Two closed chains of 10 bodies (the tracks: bodies 1–10 and 11–20) and a hub
    /// (body 0, the hull) coupled to two bodies of each, the entries in the halves of a
    /// step split by track: the factor split by track solves the dense system to 1e-12
    /// relative and as the unsplit one of all the entries in one list, gives the same
    /// bits on two threads as on one, and keeps its pattern for new values.
    #[test]
    fn the_halves_split_by_track_solve_as_one_list() {
        use crate::engine::partition::Part;
        let n = 21;
        let bodies: Vec<Body> = (0..n).map(|_| body()).collect();
        let mut partition = TrackPartition::default();
        let chain = |first: usize| -> Vec<(usize, usize)> {
            (0..10)
                .map(|k| (first + k, first + (k + 1) % 10))
                .chain([(0, first), (first + 4, 0)])
                .collect()
        };
        for b in 1..=10 {
            partition.mark(BodyId(b), Part::LeftTrack);
            partition.mark(BodyId(b + 10), Part::RightTrack);
        }
        let (c, k) = (0.3, 0.5);
        let rhs = DVector::from_fn(6 * n, |i, _| (i as f64 * 0.37).sin());
        let solve = |chol: &mut SparseCholesky, halves: [&[BlockEntry]; 2], split: bool| {
            if split {
                chol.factor_halves(&bodies, &partition, halves, c, k)
                    .unwrap();
            } else {
                chol.factor(&bodies, &halves.concat(), c, k).unwrap();
            }
            let mut x: Vec<f64> = rhs.iter().copied().collect();
            chol.solve_in_place(&mut x);
            DVector::from_vec(x)
        };
        let mut chol = SparseCholesky::default();
        for scale in [0.05, 0.08] {
            let halves = [coupled(&chain(1), 0, scale), coupled(&chain(11), 50, scale)];
            let halves = [&halves[0][..], &halves[1][..]];
            let x = solve(&mut chol, halves, true);
            let expect = dense(n, &halves, c, k).cholesky().expect("SPD").solve(&rhs);
            let err = (&x - &expect).norm() / expect.norm();
            assert!(err < 1e-12, "scale {scale}: {err}");
            let whole = solve(&mut SparseCholesky::default(), halves, false);
            assert!((&x - &whole).norm() < 1e-12 * whole.norm());
            let on_two =
                parallel::with_threads(2, || solve(&mut SparseCholesky::default(), halves, true))
                    .unwrap();
            assert!(on_two == x, "the bits differ on two threads");
        }
        assert_eq!(chol.symbolic_analyses, 1);
    }
}
