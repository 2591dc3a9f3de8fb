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
use faer::sparse::{SparseColMat, Triplet};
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
    /// The pattern the symbolic analysis is for: column pointers and row indices (lower).
    pattern: (Vec<usize>, Vec<usize>),
    symbolic: Option<SymbolicLlt<usize>>,
    factor: Option<Llt<usize, f64>>,
    lu: Option<faer::sparse::linalg::solvers::Lu<usize, f64>>,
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
        let a = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, lower)
            .map_err(|e| FactorError::Faer(format!("{e:?}")))?;
        let sym = a.symbolic();
        let same = self.symbolic.is_some()
            && self.pattern.0 == sym.col_ptr()
            && self.pattern.1 == sym.row_idx();
        if !same {
            self.symbolic = Some(
                SymbolicLlt::try_new(sym, Side::Lower)
                    .map_err(|e| FactorError::Faer(format!("{e:?}")))?,
            );
            self.pattern = (sym.col_ptr().to_vec(), sym.row_idx().to_vec());
            self.symbolic_analyses += 1;
        }
        let symbolic = self.symbolic.clone().expect("analysed above");
        let llt = Llt::try_new_with_symbolic(symbolic, a.as_ref(), Side::Lower)
            .map_err(|_| FactorError::NotPositiveDefinite)?;
        self.factor = Some(llt);
        Ok(())
    }

    /// Solves `A x = b` in place with the last factorization.
    pub fn solve_in_place(&self, b: &mut [f64]) {
        let n = b.len();
        if let Some(lu) = &self.lu {
            lu.solve_in_place(MatMut::from_column_major_slice_mut(b, n, 1));
            return;
        }
        let llt = self.factor.as_ref().expect("factor before solving");
        llt.solve_in_place(MatMut::from_column_major_slice_mut(b, n, 1));
    }

    /// Experiment: LU of the full matrix.
    pub fn factor_lu(
        &mut self,
        n: usize,
        full: &[Triplet<usize, usize, f64>],
    ) -> Result<(), FactorError> {
        let a = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, full)
            .map_err(|e| FactorError::Faer(format!("{e:?}")))?;
        let sym = faer::sparse::linalg::solvers::SymbolicLu::try_new(a.symbolic())
            .map_err(|e| FactorError::Faer(format!("{e:?}")))?;
        self.lu = Some(
            faer::sparse::linalg::solvers::Lu::try_new_with_symbolic(sym, a.as_ref())
                .map_err(|e| FactorError::Faer(format!("{e:?}")))?,
        );
        self.factor = None;
        Ok(())
    }

    pub fn is_factored(&self) -> bool {
        self.factor.is_some()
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
