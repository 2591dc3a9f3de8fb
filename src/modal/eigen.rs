//! Complex eigen-solution of the state matrix with faer (nalgebra has no eigenvectors
//! for general matrices and is 4–8× slower; ECOSYSTEM.md §9).

use nalgebra::{Complex, DMatrix};

/// Eigenvalues `λ` and right eigenvectors (columns) of a real square matrix.
#[derive(Debug, Clone)]
pub struct EigenSolution {
    pub values: Vec<Complex<f64>>,
    pub vectors: DMatrix<Complex<f64>>,
}

#[derive(Debug, thiserror::Error)]
#[error("the eigen-solution did not converge ({0:?})")]
pub struct EigenError(faer::linalg::evd::EvdError);

/// Solves `A v = λ v`, sequentially (faer is built without its rayon feature), so the
/// result is bit-identical whatever the machine's thread count.
pub fn solve(a: &DMatrix<f64>) -> Result<EigenSolution, EigenError> {
    let n = a.nrows();
    let m = faer::Mat::<f64>::from_fn(n, n, |i, j| a[(i, j)]);
    let evd = m.eigen().map_err(EigenError)?;
    let s = evd.S().column_vector();
    let u = evd.U();
    let values = (0..n).map(|i| s[i]).collect();
    let vectors = DMatrix::from_fn(n, n, |i, j| u[(i, j)]);
    Ok(EigenSolution { values, vectors })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The defining identity A·V = V·Λ to within √n·ε of ‖A‖ (faer's own test criterion).
    #[test]
    fn eigenpairs_satisfy_definition() {
        let n = 24;
        let a = DMatrix::from_fn(n, n, |i, j| {
            ((i * 7 + j * 13) % 11) as f64 - 5.0 + if i == j { 3.0 } else { 0.0 }
        });
        let sol = solve(&a).unwrap();
        let ac = a.map(|x| Complex::new(x, 0.0));
        let lam = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(sol.values.clone()));
        let r = &ac * &sol.vectors - &sol.vectors * lam;
        let tol = (n as f64).sqrt() * f64::EPSILON * a.norm() * 10.0;
        assert!(
            r.norm() < tol * sol.vectors.norm(),
            "residual {} > {}",
            r.norm(),
            tol
        );
    }
}
