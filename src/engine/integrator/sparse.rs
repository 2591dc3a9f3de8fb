//! The sparse symmetric solve of the Newton iteration: faer's Cholesky `LLᵀ` of the
//! symmetrized iteration matrix, whose symbolic analysis (fill-reducing order,
//! elimination tree) is kept while the block pattern holds — the chain's cyclic
//! block-tridiagonal band, the wheels coupled to the shoes they touch, the hull arrow —
//! and redone when contacts change it. Sequential (faer without rayon), so deterministic.
//!
//! Measured on the half tank (522 unknowns, 9324 stored entries of the lower triangle):
//! the numeric factorization takes 0.08–0.12 ms, faer's sparse LU of the full matrix
//! 0.65–1.4 ms and a dense LU 5–6 ms. The symmetrization costs Newton iterations where
//! the Jacobian is strongly unsymmetric (sliding friction `μ·N`, whose tangential force
//! follows the normal motion but not back): on a ride, LU with a fresh Jacobian per
//! iterate converged quadratically where the symmetrized matrix contracted at 0.05–0.3.

use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::{Llt, SymbolicLlt};
use faer::sparse::{Argsort, Pair, SparseColMat, SymbolicSparseColMat, Triplet};
use faer::{MatMut, Side};

/// Why the iteration matrix could not be factored.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FactorError {
    #[error("the iteration matrix is not positive definite")]
    NotPositiveDefinite,
    #[error("the sparse factorization failed: {0}")]
    Faer(String),
}

/// A factored symmetric positive definite matrix and the symbolic analysis of its pattern.
#[derive(Debug, Default)]
pub struct SparseCholesky {
    /// The entry positions the pattern was built from; while they repeat (same elements,
    /// same contact pairs) the pattern, its value order and the symbolic analysis are
    /// reused and only the values are gathered.
    positions: Vec<(usize, usize)>,
    pattern: Option<(SymbolicSparseColMat<usize>, Argsort<usize>)>,
    symbolic: Option<SymbolicLlt<usize>>,
    factor: Option<Llt<usize, f64>>,
    values: Vec<f64>,
    /// How often the symbolic analysis was redone.
    pub symbolic_analyses: u64,
}

impl SparseCholesky {
    /// Factors the `n × n` matrix whose lower triangle is given by `lower` (row ≥ col;
    /// duplicates summed).
    pub fn factor(
        &mut self,
        n: usize,
        lower: &[Triplet<usize, usize, f64>],
    ) -> Result<(), FactorError> {
        self.factor = None;
        let faer_error = |e: &dyn std::fmt::Debug| FactorError::Faer(format!("{e:?}"));
        let same = self.pattern.is_some()
            && self.positions.len() == lower.len()
            && self
                .positions
                .iter()
                .zip(lower)
                .all(|(p, t)| *p == (t.row, t.col));
        if !same {
            self.positions = lower.iter().map(|t| (t.row, t.col)).collect();
            let pairs: Vec<Pair<usize, usize>> =
                lower.iter().map(|t| Pair::new(t.row, t.col)).collect();
            let (sym, argsort) = SymbolicSparseColMat::try_new_from_indices(n, n, &pairs)
                .map_err(|e| faer_error(&e))?;
            self.symbolic =
                Some(SymbolicLlt::try_new(sym.as_ref(), Side::Lower).map_err(|e| faer_error(&e))?);
            self.pattern = Some((sym, argsort));
            self.symbolic_analyses += 1;
        }
        let (sym, argsort) = self.pattern.as_ref().expect("built above");
        self.values.clear();
        self.values.extend(lower.iter().map(|t| t.val));
        let a = SparseColMat::new_from_argsort(sym.clone(), argsort, &self.values)
            .map_err(|e| faer_error(&e))?;
        let symbolic = self.symbolic.clone().expect("analysed above");
        let llt = Llt::try_new_with_symbolic(symbolic, a.as_ref(), Side::Lower)
            .map_err(|_| FactorError::NotPositiveDefinite)?;
        self.factor = Some(llt);
        Ok(())
    }

    /// Solves `A x = b` in place with the last factorization.
    pub fn solve_in_place(&self, b: &mut [f64]) {
        let n = b.len();
        let llt = self.factor.as_ref().expect("factor before solving");
        llt.solve_in_place(MatMut::from_column_major_slice_mut(b, n, 1));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A cyclic tridiagonal SPD matrix (the shape of a closed chain) solved against a
    /// known solution to 1e-12 relative; the same pattern with new values reuses the
    /// symbolic analysis.
    #[test]
    fn solves_a_cyclic_chain_and_reuses_the_analysis() {
        let n = 50;
        let build = |d: f64| {
            let mut t = Vec::new();
            for i in 0..n {
                t.push(Triplet::new(i, i, d));
                let j = (i + 1) % n;
                let (r, c) = if j > i { (j, i) } else { (i, j) };
                t.push(Triplet::new(r, c, -1.0));
            }
            t
        };
        let mut chol = SparseCholesky::default();
        for d in [4.0, 3.0] {
            chol.factor(n, &build(d)).unwrap();
            let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
            let mut b: Vec<f64> = (0..n)
                .map(|i| d * x[i] - x[(i + 1) % n] - x[(i + n - 1) % n])
                .collect();
            chol.solve_in_place(&mut b);
            let err = b
                .iter()
                .zip(&x)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(err < 1e-12, "d = {d}: {err}");
        }
        assert_eq!(chol.symbolic_analyses, 1);
        // Indefinite: refused, not factored.
        assert_eq!(
            chol.factor(n, &build(1.0)),
            Err(FactorError::NotPositiveDefinite)
        );
    }
}
