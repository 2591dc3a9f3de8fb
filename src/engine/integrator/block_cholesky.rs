//! Sparse Cholesky `S = LLᵀ` in 6×6 body blocks, for the iteration matrix's pattern (the
//! chain's cyclic band, wheels coupled to the shoes they touch, the hull arrow).
//!
//! The order is faer's approximate minimum degree on the bodies' graph; the structure of
//! `L` follows from its elimination tree, once per pattern. The numeric factorization is
//! left-looking by block columns and keeps each diagonal block's inverse factor, so a
//! solve is 6×6 products only. faer's scalar simplicial `LLᵀ` of the same matrix walks
//! every scalar row's reach (its `ereach`) and indexes each entry, and was most of a
//! ride's Jacobian refresh; here the work is fixed-size block products. Sequential, in a
//! fixed order: deterministic. No allocation once built. Checked against nalgebra's dense
//! Cholesky (below) and faer's sparse one on the tank's matrix (`tests/jacobian.rs`).

use crate::engine::jacobian::Block6;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::SymbolicSparseColMatRef;
use faer::sparse::linalg::amd;
use nalgebra::Vector6;

/// The matrix is not positive definite (a diagonal block's Cholesky failed).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NotPositiveDefinite;

/// Where an input block goes in the column it belongs to.
#[derive(Debug, Clone, Copy)]
struct Scatter {
    /// Index of the block in the caller's lower-triangle list.
    block: usize,
    /// Its row in elimination positions.
    row: usize,
    /// The stored block is `S[body(col), body(row)]`: it enters transposed.
    transpose: bool,
}

/// The structure of `L` for one pattern, and the buffers of its numeric factor.
#[derive(Debug)]
pub struct BlockCholesky {
    /// Body eliminated at each position.
    order: Vec<usize>,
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
    /// `L_jj⁻¹` (lower triangular) per position.
    diagonal_inverse: Vec<Block6>,
    below: Vec<Block6>,
    /// The column being factored, by row position; the solve's vector, by position.
    work: Vec<Block6>,
    vector: Vec<Vector6<f64>>,
}

impl BlockCholesky {
    /// The structure for `n` bodies whose off-diagonal blocks are at the body pairs
    /// `lower[s] = (i, j)`, `i > j` (each pair once).
    pub fn new(n: usize, lower: &[(usize, usize)]) -> Self {
        let order = minimum_degree_order(n, lower);
        let mut position = vec![0; n];
        for (p, &b) in order.iter().enumerate() {
            position[b] = p;
        }
        // The input's blocks below the diagonal, per column in elimination positions.
        let mut by_column: Vec<Vec<Scatter>> = vec![Vec::new(); n];
        for (block, &(i, j)) in lower.iter().enumerate() {
            let (pi, pj) = (position[i], position[j]);
            let (row, col) = (pi.max(pj), pi.min(pj));
            by_column[col].push(Scatter {
                block,
                row,
                transpose: pi < pj,
            });
        }
        // Column j's structure: its own rows and its children's in the elimination tree.
        let mut columns: Vec<Vec<usize>> = Vec::with_capacity(n);
        let mut children: Vec<Vec<usize>> = vec![Vec::new(); n];
        let mut mark = vec![usize::MAX; n];
        for j in 0..n {
            let mut rows = Vec::new();
            let own = by_column[j].iter().map(|s| s.row);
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
            scatter.extend_from_slice(column);
            scatter_start.push(scatter.len());
        }
        Self {
            order,
            below: vec![Block6::zeros(); rows.len()],
            col_start,
            rows,
            row_start,
            row_entries,
            scatter_start,
            scatter,
            diagonal_inverse: vec![Block6::zeros(); n],
            work: vec![Block6::zeros(); n],
            vector: vec![Vector6::zeros(); n],
        }
    }

    /// Blocks of `L` below the diagonal (the fill included).
    #[cfg(test)]
    pub fn len_below(&self) -> usize {
        self.rows.len()
    }

    /// Factors the symmetric matrix whose diagonal blocks are `diagonal[body]` and whose
    /// blocks below it are `lower[s]` at the pairs the structure was built for.
    pub fn factor(
        &mut self,
        diagonal: &[Block6],
        lower: &[Block6],
    ) -> Result<(), NotPositiveDefinite> {
        for j in 0..self.order.len() {
            let mut d = diagonal[self.order[j]];
            for s in &self.scatter[self.scatter_start[j]..self.scatter_start[j + 1]] {
                let a = &lower[s.block];
                self.work[s.row] = if s.transpose { a.transpose() } else { *a };
            }
            for &(k, idx) in &self.row_entries[self.row_start[j]..self.row_start[j + 1]] {
                let l_jk_t = self.below[idx].transpose();
                d -= self.below[idx] * l_jk_t;
                for below in idx + 1..self.col_start[k + 1] {
                    self.work[self.rows[below]] -= self.below[below] * l_jk_t;
                }
            }
            let l = d.cholesky().ok_or(NotPositiveDefinite)?.unpack();
            let inverse = l
                .solve_lower_triangular(&Block6::identity())
                .ok_or(NotPositiveDefinite)?;
            let inverse_t = inverse.transpose();
            for idx in self.col_start[j]..self.col_start[j + 1] {
                let r = self.rows[idx];
                self.below[idx] = self.work[r] * inverse_t;
                self.work[r] = Block6::zeros();
            }
            self.diagonal_inverse[j] = inverse;
        }
        Ok(())
    }

    /// Solves `S x = b` in place (`b` by body, 6 values each) with the last factor.
    pub fn solve_in_place(&mut self, b: &mut [f64]) {
        let n = self.order.len();
        for (v, &body) in self.vector.iter_mut().zip(&self.order) {
            *v = Vector6::from_column_slice(&b[6 * body..6 * body + 6]);
        }
        for j in 0..n {
            let y = self.diagonal_inverse[j] * self.vector[j];
            self.vector[j] = y;
            for idx in self.col_start[j]..self.col_start[j + 1] {
                self.vector[self.rows[idx]] -= self.below[idx] * y;
            }
        }
        for j in (0..n).rev() {
            let mut v = self.vector[j];
            for idx in self.col_start[j]..self.col_start[j + 1] {
                v -= self.below[idx].tr_mul(&self.vector[self.rows[idx]]);
            }
            self.vector[j] = self.diagonal_inverse[j].tr_mul(&v);
        }
        for (v, &body) in self.vector.iter().zip(&self.order) {
            b[6 * body..6 * body + 6].copy_from_slice(v.as_slice());
        }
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

    /// A closed chain of 40 bodies and a hub coupled to every 5th (a track and a hull):
    /// the factor solves the dense system (nalgebra's Cholesky) to 1e-12 relative, fill
    /// included, and an indefinite matrix is refused.
    #[test]
    fn solves_a_chain_with_a_hub_as_the_dense_cholesky() {
        let n = 41;
        let mut lower: Vec<(usize, usize)> = (0..40).map(|i| ((i + 1) % 40, i)).collect();
        lower[39] = (39, 0);
        lower.extend((0..40).step_by(5).map(|i| (40, i)));
        let off: Vec<Block6> = (0..lower.len()).map(|s| 0.3 * block(s)).collect();
        // A large diagonal (8 per body, 20 for the hub and its 8 neighbours) keeps it
        // positive definite; the dense Cholesky below confirms it.
        let diagonal: Vec<Block6> = (0..n)
            .map(|b| {
                let s = block(100 + b);
                0.5 * (s + s.transpose()) + Block6::identity() * if b == 40 { 20.0 } else { 8.0 }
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
        let mut chol = BlockCholesky::new(n, &lower);
        assert!(chol.len_below() > lower.len(), "the hub makes fill");
        chol.factor(&diagonal, &off).unwrap();
        let rhs = DVector::from_fn(6 * n, |i, _| (i as f64 * 0.37).sin());
        let expect = dense.cholesky().expect("SPD").solve(&rhs);
        let mut x: Vec<f64> = rhs.iter().copied().collect();
        chol.solve_in_place(&mut x);
        let err = (DVector::from_vec(x) - &expect).norm() / expect.norm();
        assert!(err < 1e-12, "{err}");

        let mut indefinite = diagonal.clone();
        indefinite[17] = -Block6::identity();
        assert_eq!(chol.factor(&indefinite, &off), Err(NotPositiveDefinite));
    }
}
