//! Sparse Cholesky `S = LLᵀ` in 6×6 body blocks, for the iteration matrix's pattern (the
//! chain's cyclic band, wheels coupled to the shoes they touch, the hull arrow).
//!
//! The order is faer's approximate minimum degree on the bodies' graph; the structure of
//! `L` follows from its elimination tree, once per pattern. The numeric factorization is
//! left-looking by block columns and keeps each diagonal block's inverse factor, so a
//! solve is 6×6 products only. faer's scalar simplicial `LLᵀ` of the same matrix walks
//! every scalar row's reach (its `ereach`) and indexes each entry, and was most of a
//! ride's Jacobian refresh; here the work is fixed-size block products. No allocation
//! once built. Checked against nalgebra's dense Cholesky (below) and faer's sparse one on
//! the tank's matrix (`tests/jacobian.rs`).
//!
//! **Two tracks.** Given the bodies' parts ([`Part`]), the order takes the left track's
//! bodies first, then the right track's, then the shared ones (the hull), each part in
//! the order faer's minimum degree gives the whole graph. No block joins the two tracks,
//! so a left column's structure holds left and shared rows only (its elimination subtree
//! is the left track's), and the same for the right: the two tracks' columns are factored
//! side by side ([`parallel::join`]), then the shared columns, which read both. The
//! solve's sweeps split the same way, each track's forward sweep summing its updates of
//! the shared rows in a buffer of its own. Every sum runs in an order fixed by the
//! pattern: the same bits on one thread or two. On the full tank's ride (`ride_iso_e_full`,
//! its 1259 patterns over the settle and 5 s of ride) `L` has 399–430 blocks below the
//! diagonal, median 416, against 396–425, median 413, in the unsplit order; ordering
//! each part by minimum degree on its own subgraph, without the hull, gave 440–522,
//! median 472. A pattern with a block between the tracks, or one track, is one part.

use crate::engine::jacobian::Block6;
use crate::engine::parallel;
use crate::engine::partition::Part;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::SymbolicSparseColMatRef;
use faer::sparse::linalg::amd;
use nalgebra::Vector6;
use std::ops::Range;

/// The matrix is not positive definite (a diagonal block's Cholesky failed).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NotPositiveDefinite;

/// Where an input block goes in the column it belongs to.
#[derive(Debug, Clone, Copy)]
struct Scatter {
    /// Its input slot.
    slot: usize,
    /// Its row in elimination positions.
    row: usize,
    /// The stored block is `S[body(col), body(row)]`: it enters transposed.
    transpose: bool,
}

/// The structure of `L` for one pattern and where its input blocks are.
#[derive(Debug)]
struct Structure {
    /// Body eliminated at each position.
    order: Vec<usize>,
    /// The left track's columns are positions `0..part_end[0]`, the right track's
    /// `part_end[0]..part_end[1]`, the shared ones the rest.
    part_end: [usize; 2],
    /// Column `j`'s blocks below the diagonal sit at `rows[col_start[j]..col_start[j+1]]`
    /// (positions after `j`, increasing), their values at the same indices of `below`.
    col_start: Vec<usize>,
    rows: Vec<usize>,
    /// Row `j`'s blocks left of the diagonal: `(k, index into rows)`, increasing `k`.
    row_start: Vec<usize>,
    row_entries: Vec<(usize, usize)>,
    /// Per column, the input blocks below its diagonal.
    scatter_start: Vec<usize>,
    scatter: Vec<Scatter>,
    /// The input slot of each position's diagonal block.
    diagonal_slot: Vec<usize>,
    /// The input slot of each body's diagonal block and of each block below it.
    body_slot: Vec<usize>,
    pair_slot: Vec<usize>,
    /// The input slots of the left track's columns end at `slot_end[0]`, the right
    /// track's at `slot_end[1]`, the shared ones' at `slot_end[2]`.
    slot_end: [usize; 3],
}

/// The structure of `L` for one pattern, and the buffers of its numeric factor.
#[derive(Debug)]
pub struct BlockCholesky {
    structure: Structure,
    /// `L_jj⁻¹` (lower triangular) per position.
    diagonal_inverse: Vec<Block6>,
    below: Vec<Block6>,
    /// The column being factored, by row position: one per track's side of a split.
    work: [Vec<Block6>; 2],
    /// The solve's vector, by position.
    vector: Vec<Vector6<f64>>,
    /// Each track's forward-sweep updates of the shared rows.
    shared_update: [Vec<Vector6<f64>>; 2],
}

impl BlockCholesky {
    /// The structure for `n` bodies whose off-diagonal blocks are at the body pairs
    /// `lower[s] = (i, j)`, `i > j` (each pair once), the bodies in `parts` (`parts[body]`;
    /// ordered as one part unless both tracks have bodies).
    pub fn new(n: usize, lower: &[(usize, usize)], parts: &[Part]) -> Self {
        let part = |b: usize| parts.get(b).copied().unwrap_or(Part::Shared);
        let between_tracks = lower.iter().any(|&(i, j)| {
            matches!(
                (part(i), part(j)),
                (Part::LeftTrack, Part::RightTrack) | (Part::RightTrack, Part::LeftTrack)
            )
        });
        let two_tracks = [Part::LeftTrack, Part::RightTrack]
            .iter()
            .all(|p| parts.contains(p));
        let whole = minimum_degree_order(n, lower);
        let (order, part_end) = if two_tracks && !between_tracks {
            let of = |p: Part| whole.iter().copied().filter(move |&b| part(b) == p);
            let left = of(Part::LeftTrack).count();
            let right = of(Part::RightTrack).count();
            let order = of(Part::LeftTrack)
                .chain(of(Part::RightTrack))
                .chain(of(Part::Shared))
                .collect();
            (order, [left, left + right])
        } else {
            (whole, [0, 0])
        };
        let mut position = vec![0; n];
        for (p, &b) in order.iter().enumerate() {
            position[b] = p;
        }
        // The input's blocks below the diagonal, per column in elimination positions.
        let mut by_column: Vec<Vec<(usize, Scatter)>> = vec![Vec::new(); n];
        for (s, &(i, j)) in lower.iter().enumerate() {
            let (pi, pj) = (position[i], position[j]);
            let (row, col) = (pi.max(pj), pi.min(pj));
            by_column[col].push((
                s,
                Scatter {
                    slot: 0,
                    row,
                    transpose: pi < pj,
                },
            ));
        }
        // Input slots in the order the columns read them: each one's diagonal, then its
        // blocks below; so each part's slots are one range.
        let (mut diagonal_slot, mut pair_slot) = (vec![0; n], vec![0; lower.len()]);
        let mut slot = 0;
        for (j, column) in by_column.iter_mut().enumerate() {
            diagonal_slot[j] = slot;
            slot += 1;
            for (s, scatter) in column.iter_mut() {
                scatter.slot = slot;
                pair_slot[*s] = slot;
                slot += 1;
            }
        }
        // A part's slots end where the next part's first column starts.
        let first_slot = |p: usize| diagonal_slot.get(p).copied().unwrap_or(slot);
        let slot_end = [first_slot(part_end[0]), first_slot(part_end[1]), slot];
        let body_slot = (0..n).map(|b| diagonal_slot[position[b]]).collect();
        // Column j's structure: its own rows and its children's in the elimination tree.
        let mut columns: Vec<Vec<usize>> = Vec::with_capacity(n);
        let mut children: Vec<Vec<usize>> = vec![Vec::new(); n];
        let mut mark = vec![usize::MAX; n];
        for j in 0..n {
            let mut rows = Vec::new();
            let own = by_column[j].iter().map(|(_, s)| s.row);
            let inherited = children[j].iter().flat_map(|&c| columns[c].iter().copied());
            for r in own.chain(inherited).filter(|&r| r > j) {
                if mark[r] != j {
                    mark[r] = j;
                    rows.push(r);
                }
            }
            rows.sort_unstable();
            if let Some(&parent) = rows.first() {
                children[parent].push(j);
            }
            columns.push(rows);
        }
        let mut col_start = vec![0];
        let mut rows = Vec::new();
        for column in &columns {
            rows.extend_from_slice(column);
            col_start.push(rows.len());
        }
        let mut row_lists: Vec<Vec<(usize, usize)>> = vec![Vec::new(); n];
        for k in 0..n {
            for idx in col_start[k]..col_start[k + 1] {
                row_lists[rows[idx]].push((k, idx));
            }
        }
        let mut row_start = vec![0];
        let mut row_entries = Vec::new();
        for list in &row_lists {
            row_entries.extend_from_slice(list);
            row_start.push(row_entries.len());
        }
        let mut scatter_start = vec![0];
        let mut scatter = Vec::new();
        for column in &by_column {
            scatter.extend(column.iter().map(|(_, s)| *s));
            scatter_start.push(scatter.len());
        }
        let n_shared = n - part_end[1];
        Self {
            below: vec![Block6::zeros(); rows.len()],
            structure: Structure {
                order,
                part_end,
                col_start,
                rows,
                row_start,
                row_entries,
                scatter_start,
                scatter,
                diagonal_slot,
                body_slot,
                pair_slot,
                slot_end,
            },
            diagonal_inverse: vec![Block6::zeros(); n],
            work: [vec![Block6::zeros(); n], vec![Block6::zeros(); n]],
            vector: vec![Vector6::zeros(); n],
            shared_update: [
                vec![Vector6::zeros(); n_shared],
                vec![Vector6::zeros(); n_shared],
            ],
        }
    }

    /// Blocks of `L` below the diagonal (the fill included).
    pub fn len_below(&self) -> usize {
        self.structure.rows.len()
    }

    /// The input slot of `body`'s diagonal block.
    pub fn diagonal_slot(&self, body: usize) -> usize {
        self.structure.body_slot[body]
    }

    /// The input slot of the block below the diagonal at `lower[s]`.
    pub fn pair_slot(&self, s: usize) -> usize {
        self.structure.pair_slot[s]
    }

    /// The input slots of the left track's, the right track's and the shared columns:
    /// three consecutive ranges from 0.
    pub fn slot_ranges(&self) -> [Range<usize>; 3] {
        let [a, b, c] = self.structure.slot_end;
        [0..a, a..b, b..c]
    }

    /// Factors the symmetric matrix whose blocks on and below the diagonal are
    /// `slots` (at [`Self::diagonal_slot`] and [`Self::pair_slot`]): the two tracks'
    /// columns side by side, then the shared ones.
    pub fn factor(&mut self, slots: &[Block6]) -> Result<(), NotPositiveDefinite> {
        let s = &self.structure;
        let n = s.order.len();
        let [left_end, right_end] = s.part_end;
        if right_end > 0 {
            let (below_left, rest) = self.below.split_at_mut(s.col_start[left_end]);
            let (inverse_left, inverse_rest) = self.diagonal_inverse.split_at_mut(left_end);
            let [work_left, work_right] = &mut self.work;
            let (left, right) = parallel::join(
                || {
                    let out = ColumnsOut {
                        below: below_left,
                        below_start: 0,
                        diagonal_inverse: inverse_left,
                        position_start: 0,
                    };
                    factor_columns(s, 0..left_end, slots, out, work_left)
                },
                || {
                    let out = ColumnsOut {
                        below: rest,
                        below_start: s.col_start[left_end],
                        diagonal_inverse: inverse_rest,
                        position_start: left_end,
                    };
                    factor_columns(s, left_end..right_end, slots, out, work_right)
                },
            );
            left?;
            right?;
        }
        let out = ColumnsOut {
            below: &mut self.below,
            below_start: 0,
            diagonal_inverse: &mut self.diagonal_inverse,
            position_start: 0,
        };
        factor_columns(s, right_end..n, slots, out, &mut self.work[0])
    }

    /// Solves `S x = b` in place (`b` by body, 6 values each) with the last factor.
    pub fn solve_in_place(&mut self, b: &mut [f64]) {
        let s = &self.structure;
        let n = s.order.len();
        let [left_end, right_end] = s.part_end;
        for (v, &body) in self.vector.iter_mut().zip(&s.order) {
            *v = Vector6::from_column_slice(&b[6 * body..6 * body + 6]);
        }
        let factor = (&self.below[..], &self.diagonal_inverse[..]);
        let (tracks, shared) = self.vector.split_at_mut(right_end);
        if right_end > 0 {
            let (left, right) = tracks.split_at_mut(left_end);
            let [update_left, update_right] = &mut self.shared_update;
            parallel::join(
                || forward(s, factor, 0..left_end, left, update_left),
                || forward(s, factor, left_end..right_end, right, update_right),
            );
            for (v, (l, r)) in shared
                .iter_mut()
                .zip(update_left.iter().zip(&*update_right))
            {
                *v += l;
                *v += r;
            }
        }
        forward(s, factor, right_end..n, shared, &mut []);
        backward(s, factor, right_end..n, shared, &[]);
        let shared = &*shared;
        if right_end > 0 {
            let (left, right) = tracks.split_at_mut(left_end);
            parallel::join(
                || backward(s, factor, 0..left_end, left, shared),
                || backward(s, factor, left_end..right_end, right, shared),
            );
        }
        for (v, &body) in self.vector.iter().zip(&s.order) {
            b[6 * body..6 * body + 6].copy_from_slice(v.as_slice());
        }
    }
}

/// Where [`factor_columns`] writes: `below[idx − below_start]` and
/// `diagonal_inverse[j − position_start]` for its columns `j`.
struct ColumnsOut<'a> {
    below: &'a mut [Block6],
    below_start: usize,
    diagonal_inverse: &'a mut [Block6],
    position_start: usize,
}

/// Factors `columns` (one part's, or all shared ones) left-looking: each reads the
/// columns before it in its row, which are its own part's or, for a shared column, any.
fn factor_columns(
    s: &Structure,
    columns: Range<usize>,
    slots: &[Block6],
    out: ColumnsOut<'_>,
    work: &mut [Block6],
) -> Result<(), NotPositiveDefinite> {
    let ColumnsOut {
        below,
        below_start,
        diagonal_inverse,
        position_start,
    } = out;
    for j in columns {
        let mut d = slots[s.diagonal_slot[j]];
        for sc in &s.scatter[s.scatter_start[j]..s.scatter_start[j + 1]] {
            let a = &slots[sc.slot];
            work[sc.row] = if sc.transpose { a.transpose() } else { *a };
        }
        for &(k, idx) in &s.row_entries[s.row_start[j]..s.row_start[j + 1]] {
            let l_jk = below[idx - below_start];
            let l_jk_t = l_jk.transpose();
            d -= l_jk * l_jk_t;
            for at in idx + 1..s.col_start[k + 1] {
                work[s.rows[at]] -= below[at - below_start] * l_jk_t;
            }
        }
        let l = d.cholesky().ok_or(NotPositiveDefinite)?.unpack();
        let inverse = l
            .solve_lower_triangular(&Block6::identity())
            .ok_or(NotPositiveDefinite)?;
        let inverse_t = inverse.transpose();
        for idx in s.col_start[j]..s.col_start[j + 1] {
            let r = s.rows[idx];
            below[idx - below_start] = work[r] * inverse_t;
            work[r] = Block6::zeros();
        }
        diagonal_inverse[j - position_start] = inverse;
    }
    Ok(())
}

/// The forward sweep `L y = b` over `columns`, whose entries `vector` holds (from the
/// first of them on); updates of rows past them (the shared rows, from `part_end[1]`)
/// are summed into `update` (zeroed first).
fn forward(
    s: &Structure,
    (below, diagonal_inverse): (&[Block6], &[Block6]),
    columns: Range<usize>,
    vector: &mut [Vector6<f64>],
    update: &mut [Vector6<f64>],
) {
    update.fill(Vector6::zeros());
    let (start, end) = (columns.start, columns.end);
    let shared_start = s.part_end[1];
    for j in columns {
        let y = diagonal_inverse[j] * vector[j - start];
        vector[j - start] = y;
        let column = s.col_start[j]..s.col_start[j + 1];
        for (&r, l) in s.rows[column.clone()].iter().zip(&below[column]) {
            let change = l * y;
            if r < end {
                vector[r - start] -= change;
            } else {
                update[r - shared_start] -= change;
            }
        }
    }
}

/// The backward sweep `Lᵀ x = y` over `columns`, whose entries `vector` holds (from the
/// first of them on); rows past them are read from `shared` (the shared rows, solved).
fn backward(
    s: &Structure,
    (below, diagonal_inverse): (&[Block6], &[Block6]),
    columns: Range<usize>,
    vector: &mut [Vector6<f64>],
    shared: &[Vector6<f64>],
) {
    let (start, end) = (columns.start, columns.end);
    let shared_start = s.part_end[1];
    for j in columns.rev() {
        let mut v = vector[j - start];
        let column = s.col_start[j]..s.col_start[j + 1];
        for (&r, l) in s.rows[column.clone()].iter().zip(&below[column]) {
            let x = if r < end {
                &vector[r - start]
            } else {
                &shared[r - shared_start]
            };
            v -= l.tr_mul(x);
        }
        vector[j - start] = diagonal_inverse[j].tr_mul(&v);
    }
}

/// faer's approximate minimum degree order of the bodies' graph: the body eliminated at
/// each position.
fn minimum_degree_order(n: usize, lower: &[(usize, usize)]) -> Vec<usize> {
    let mut adjacent: Vec<Vec<usize>> = vec![Vec::new(); n];
    for &(i, j) in lower {
        adjacent[i].push(j);
        adjacent[j].push(i);
    }
    let mut col_ptr = vec![0];
    let mut row_idx = Vec::new();
    for column in &mut adjacent {
        column.sort_unstable();
        column.dedup();
        row_idx.extend_from_slice(column);
        col_ptr.push(row_idx.len());
    }
    let graph = SymbolicSparseColMatRef::new_checked(n, n, &col_ptr, None, &row_idx);
    let (mut order, mut position) = (vec![0; n], vec![0; n]);
    let mut stack = MemBuffer::new(amd::order_scratch::<usize>(n, row_idx.len()));
    amd::order(
        &mut order,
        &mut position,
        graph,
        amd::Control::default(),
        MemStack::new(&mut stack),
    )
    .expect("a valid pattern: square, sorted, in range");
    order
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    /// A deterministic 6×6 block with entries in [−1, 1].
    fn block(seed: usize) -> Block6 {
        Block6::from_fn(|a, b| (((seed * 31 + a * 7 + b * 13) % 17) as f64 - 8.0) / 8.0)
    }

    /// A symmetric positive definite system on the pattern `lower` of `n` bodies: its
    /// diagonal blocks, its blocks below the diagonal and the dense matrix. A large
    /// diagonal (8 per body, 20 for `hub`) keeps it positive definite; the dense Cholesky
    /// confirms it.
    fn system(
        n: usize,
        lower: &[(usize, usize)],
        hub: usize,
    ) -> (Vec<Block6>, Vec<Block6>, DMatrix<f64>) {
        let off: Vec<Block6> = (0..lower.len()).map(|s| 0.3 * block(s)).collect();
        let diagonal: Vec<Block6> = (0..n)
            .map(|b| {
                let s = block(100 + b);
                0.5 * (s + s.transpose()) + Block6::identity() * if b == hub { 20.0 } else { 8.0 }
            })
            .collect();
        let mut dense = DMatrix::zeros(6 * n, 6 * n);
        for (b, d) in diagonal.iter().enumerate() {
            dense.view_mut((6 * b, 6 * b), (6, 6)).copy_from(d);
        }
        for (&(i, j), a) in lower.iter().zip(&off) {
            dense.view_mut((6 * i, 6 * j), (6, 6)).copy_from(a);
            dense
                .view_mut((6 * j, 6 * i), (6, 6))
                .copy_from(&a.transpose());
        }
        (diagonal, off, dense)
    }

    /// The blocks in the factor's input slots.
    fn slots(chol: &BlockCholesky, diagonal: &[Block6], off: &[Block6]) -> Vec<Block6> {
        let mut slots = vec![Block6::zeros(); chol.slot_ranges()[2].end];
        for (b, d) in diagonal.iter().enumerate() {
            slots[chol.diagonal_slot(b)] = *d;
        }
        for (s, a) in off.iter().enumerate() {
            slots[chol.pair_slot(s)] = *a;
        }
        slots
    }

    /// Factors and solves the system; returns the solution and its error against the
    /// dense Cholesky's, relative.
    fn solve(
        chol: &mut BlockCholesky,
        system: &(Vec<Block6>, Vec<Block6>, DMatrix<f64>),
    ) -> (Vec<f64>, f64) {
        let (diagonal, off, dense) = system;
        chol.factor(&slots(chol, diagonal, off)).unwrap();
        let rhs = DVector::from_fn(dense.nrows(), |i, _| (i as f64 * 0.37).sin());
        let expect = dense.clone().cholesky().expect("SPD").solve(&rhs);
        let mut x: Vec<f64> = rhs.iter().copied().collect();
        chol.solve_in_place(&mut x);
        let err = (DVector::from_column_slice(&x) - &expect).norm() / expect.norm();
        (x, err)
    }

    /// A closed chain of 40 bodies and a hub coupled to every 5th (a track and a hull):
    /// the factor solves the dense system (nalgebra's Cholesky) to 1e-12 relative, fill
    /// included, and an indefinite matrix is refused.
    #[test]
    fn solves_a_chain_with_a_hub_as_the_dense_cholesky() {
        let n = 41;
        let mut lower: Vec<(usize, usize)> = (0..40).map(|i| ((i + 1) % 40, i)).collect();
        lower[39] = (39, 0);
        lower.extend((0..40).step_by(5).map(|i| (40, i)));
        let system = system(n, &lower, 40);
        let mut chol = BlockCholesky::new(n, &lower, &[]);
        assert!(chol.len_below() > lower.len(), "the hub makes fill");
        let (_, err) = solve(&mut chol, &system);
        assert!(err < 1e-12, "{err}");

        let (mut diagonal, off, _) = system;
        diagonal[17] = -Block6::identity();
        let input = slots(&chol, &diagonal, &off);
        assert_eq!(chol.factor(&input), Err(NotPositiveDefinite));
    }

    /// Two closed chains of 30 bodies (the tracks, their bodies numbered alternately) and
    /// a hub coupled to every 5th of each (the hull), in the order split by track: the
    /// factor solves the dense system to 1e-12 relative and agrees with the unsplit
    /// order's (faer's minimum degree on the whole graph) to 1e-12, with as much fill;
    /// on two threads it gives the same bits as on one; refused when indefinite in a
    /// track's columns; a block between the tracks orders it as one part.
    #[test]
    fn the_order_split_by_track_solves_as_the_whole() {
        let (per_track, hub) = (30, 60);
        let n = 2 * per_track + 1;
        // Body of track t's k-th link.
        let body = |t: usize, k: usize| 2 * (k % per_track) + t;
        let mut lower = Vec::new();
        for t in 0..2 {
            for k in 0..per_track {
                let (a, b) = (body(t, k), body(t, k + 1));
                lower.push((a.max(b), a.min(b)));
            }
            lower.extend((0..per_track).step_by(5).map(|k| (hub, body(t, k))));
        }
        let mut parts = vec![Part::Shared; n];
        for k in 0..per_track {
            parts[body(0, k)] = Part::LeftTrack;
            parts[body(1, k)] = Part::RightTrack;
        }
        let system = system(n, &lower, hub);
        let mut split = BlockCholesky::new(n, &lower, &parts);
        assert_eq!(split.structure.part_end, [per_track, 2 * per_track]);
        let mut whole = BlockCholesky::new(n, &lower, &[]);
        let (x_split, err) = solve(&mut split, &system);
        assert!(err < 1e-12, "split: {err}");
        let (x_whole, _) = solve(&mut whole, &system);
        let norm = |v: &[f64]| v.iter().map(|a| a * a).sum::<f64>().sqrt();
        let diff: Vec<f64> = x_split.iter().zip(&x_whole).map(|(a, b)| a - b).collect();
        assert!(norm(&diff) < 1e-12 * norm(&x_whole), "{:e}", norm(&diff));
        eprintln!(
            "L blocks below the diagonal: split {}, whole {}",
            split.len_below(),
            whole.len_below()
        );
        assert!(split.len_below() <= whole.len_below() + whole.len_below() / 20);

        let on_two = parallel::with_threads(2, || {
            let mut chol = BlockCholesky::new(n, &lower, &parts);
            solve(&mut chol, &system).0
        })
        .unwrap();
        assert!(on_two == x_split, "the bits differ on two threads");

        let (mut diagonal, off, _) = system;
        diagonal[body(1, 7)] = -Block6::identity();
        let input = slots(&split, &diagonal, &off);
        assert_eq!(split.factor(&input), Err(NotPositiveDefinite));

        lower.push((body(1, 3), body(0, 3)));
        let joined = BlockCholesky::new(n, &lower, &parts);
        assert_eq!(joined.structure.part_end, [0, 0]);
    }
}
