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
//! Sequential, so deterministic.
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
use crate::engine::Body;
use crate::engine::jacobian::{Block6, BlockEntry};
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
    /// `(row, col)` of every off-diagonal block entry it was built for, in order.
    positions: Vec<(usize, usize)>,
    /// Per off-diagonal entry, its slot (one 6×6 block per body pair `i > j` after the
    /// bodies' diagonal slots `0..n`).
    entry_slot: Vec<(usize, Placement)>,
    n_slots: usize,
    cholesky: BlockCholesky,
}

fn off_diagonal(blocks: &[BlockEntry]) -> impl Iterator<Item = &BlockEntry> {
    blocks.iter().filter(|e| e.row != e.col)
}

impl Pattern {
    fn build(n_bodies: usize, blocks: &[BlockEntry]) -> Self {
        let mut below: BTreeMap<(usize, usize), usize> = BTreeMap::new();
        let mut entry_slot = Vec::with_capacity(blocks.len());
        for e in off_diagonal(blocks) {
            let placement = if e.row > e.col {
                Placement::Below
            } else {
                Placement::Above
            };
            let next = n_bodies + below.len();
            let slot = *below
                .entry((e.row.max(e.col), e.row.min(e.col)))
                .or_insert(next);
            entry_slot.push((slot, placement));
        }
        let mut lower = vec![(0, 0); below.len()];
        for (&pair, &slot) in &below {
            lower[slot - n_bodies] = pair;
        }
        Self {
            positions: off_diagonal(blocks).map(|e| (e.row, e.col)).collect(),
            entry_slot,
            n_slots: n_bodies + below.len(),
            cholesky: BlockCholesky::new(n_bodies, &lower),
        }
    }

    fn holds(&self, blocks: &[BlockEntry]) -> bool {
        let mut positions = self.positions.iter();
        off_diagonal(blocks).all(|e| positions.next() == Some(&(e.row, e.col)))
            && positions.next().is_none()
    }
}

/// The factored iteration matrix, its pattern and the blocks a refresh sums into.
#[derive(Debug, Default)]
pub struct SparseCholesky {
    pattern: Option<Pattern>,
    slots: Vec<Block6>,
    factored: bool,
    /// How often the pattern and its symbolic analysis were built.
    pub symbolic_analyses: u64,
}

impl SparseCholesky {
    /// Factors `½(S + Sᵀ)`, `S = M + c·C + k·K`: the bodies' mass matrices on the
    /// diagonal, each entry's `c·damping + k·stiffness` at body `(row, col)` (entries at
    /// the same pair add up).
    pub fn factor(
        &mut self,
        bodies: &[Body],
        blocks: &[BlockEntry],
        c: f64,
        k: f64,
    ) -> Result<(), FactorError> {
        self.factored = false;
        if !self.pattern.as_ref().is_some_and(|p| p.holds(blocks)) {
            let pattern = Pattern::build(bodies.len(), blocks);
            self.slots.resize(pattern.n_slots, Block6::zeros());
            self.pattern = Some(pattern);
            self.symbolic_analyses += 1;
        }
        let Some(pattern) = &mut self.pattern else {
            unreachable!("built above")
        };
        self.slots.fill(Block6::zeros());
        for (slot, body) in self.slots.iter_mut().zip(bodies) {
            for (a, m) in body.mass_diagonal().into_iter().enumerate() {
                slot[(a, a)] = m;
            }
        }
        let mut slots = pattern.entry_slot.iter();
        for e in blocks {
            let s = c * e.damping + k * e.stiffness;
            if e.row == e.col {
                self.slots[e.row] += 0.5 * (s + s.transpose());
                continue;
            }
            let Some(&(slot, placement)) = slots.next() else {
                unreachable!("the pattern holds the entries")
            };
            match placement {
                Placement::Below => self.slots[slot] += 0.5 * s,
                Placement::Above => self.slots[slot] += 0.5 * s.transpose(),
            }
        }
        let (diagonal, lower) = self.slots.split_at(bodies.len());
        pattern.cholesky.factor(diagonal, lower)?;
        self.factored = true;
        Ok(())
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
}
