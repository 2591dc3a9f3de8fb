//! Complex eigen-solution of the state matrix with faer (nalgebra has no eigenvectors
//! for general matrices and is 4–8× slower; ECOSYSTEM.md §9).

use nalgebra::Complex;

/// Eigenvalues `λ` and right eigenvectors of a real square matrix; the vectors stay in
/// faer's storage (for the full tank a copy would be 69 MB) and are read per mode.
#[derive(Debug)]
pub struct EigenSolution {
    pub values: Vec<Complex<f64>>,
    evd: faer::linalg::solvers::Eigen<f64>,
}

impl EigenSolution {
    /// The right eigenvector of `values[j]`.
    pub fn vector(&self, j: usize) -> Vec<Complex<f64>> {
        self.evd.U().col(j).iter().copied().collect()
    }
}

#[derive(Debug, thiserror::Error)]
#[error("the eigen-solution did not converge ({0:?})")]
pub struct EigenError(faer::linalg::evd::EvdError);

/// Solves `A v = λ v`, sequentially (faer is built without its rayon feature), so the
/// result is bit-identical whatever the machine's thread count.
pub fn solve(a: &faer::Mat<f64>) -> Result<EigenSolution, EigenError> {
    let evd = a.eigen();
    clear_upper_vector_state();
    let evd = evd.map_err(EigenError)?;
    let values = evd.S().column_vector().iter().copied().collect();
    Ok(EigenSolution { values, evd })
}

/// faer's dense kernels return with the upper halves of the vector registers in use, and
/// until a `vzeroupper` every legacy-SSE instruction after them pays the AVX–SSE
/// transition: glibc's `sin`, `atan2` and `pow` (SSE code) ran about 5× slower, so a settle
/// or a ride after a modal analysis took 1.55 s instead of 0.79 s (the 15 kN settle,
/// measured in one process; a ride with a modal instant at ride time 0 ran all of its
/// steps that way).
fn clear_upper_vector_state() {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx") {
        #[target_feature(enable = "avx")]
        fn zero_upper() {
            core::arch::x86_64::_mm256_zeroupper()
        }
        // SAFETY: AVX was detected just above.
        unsafe { zero_upper() }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    /// The defining identity A·V = V·Λ to within √n·ε of ‖A‖ (faer's own test criterion).
    #[test]
    fn eigenpairs_satisfy_definition() {
        let n = 24;
        let a = DMatrix::from_fn(n, n, |i, j| {
            ((i * 7 + j * 13) % 11) as f64 - 5.0 + if i == j { 3.0 } else { 0.0 }
        });
        let sol = solve(&faer::Mat::from_fn(n, n, |i, j| a[(i, j)])).unwrap();
        let ac = a.map(|x| Complex::new(x, 0.0));
        let vectors = DMatrix::from_fn(n, n, |i, j| sol.vector(j)[i]);
        let lam = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(sol.values.clone()));
        let r = &ac * &vectors - &vectors * lam;
        let tol = (n as f64).sqrt() * f64::EPSILON * a.norm() * 10.0;
        assert!(
            r.norm() < tol * vectors.norm(),
            "residual {} > {}",
            r.norm(),
            tol
        );
    }
}
