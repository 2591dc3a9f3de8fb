//! Complex eigen-solution of the state matrix with faer (nalgebra has no eigenvectors
//! for general matrices and is 4–8× slower): all eigenvalues densely,
//! then the right eigenvectors of the band asked for only ([`super::inverse_iteration`]),
//! with faer's dense vectors as the fallback.

use super::inverse_iteration::BodyBlocks;
use super::mirror::Mirror;
use nalgebra::Complex;

/// Eigenvalues `λ` (one per complex-conjugate pair, `Im λ > 0`, and the real ones) up to
/// a modulus, with their unit right eigenvectors.
#[derive(Debug)]
pub struct EigenSolution {
    pub values: Vec<Complex<f64>>,
    pub vectors: Vec<Vec<Complex<f64>>>,
    /// The largest `|λ|` of the whole spectrum (1 at least): the scale of "small".
    pub scale: f64,
    /// The vectors came from faer's dense eigen-solution: the inverse iteration was refused
    /// (not a state matrix's layout) or missed its residual.
    pub dense_vectors: bool,
}

#[derive(Debug, thiserror::Error)]
#[error("the eigen-solution did not converge ({0:?})")]
pub struct EigenError(faer::linalg::evd::EvdError);

/// The eigenvalues a solution is for, as moduli [1/s].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Band {
    /// The largest `|λ|` wanted (`None`: all).
    pub max_modulus: Option<f64>,
    /// `|λ|` up to this is a rigid-body motion, whose vector is not unique (see
    /// [`BodyBlocks::vectors`]).
    pub rigid_modulus: f64,
}

/// An eigenvalue whose imaginary part is below this fraction of `max|λ|` is real.
pub const REAL_FRACTION: f64 = 1e-12;

/// The eigenvalues of `a` in the `band` (`|λ| ≤ max_modulus`; all without a bound), one per
/// conjugate pair, and their vectors. faer runs sequentially (built without its rayon
/// feature) and the vectors' clusters in parallel without sharing a sum, so the result is
/// bit-identical whatever the machine's thread count.
///
/// Dense vectors cost 4 n² more doubles (the full tank's 2076 states: 138 MB beside `a`)
/// and ~60 % more time than the eigenvalues alone; the inverse iteration needs neither.
///
/// `a` is dropped once its blocks are taken (34.5 MB for the full tank), and `rebuild`
/// gives it again for the dense fallback only.
///
/// With a `mirror` of the state whose halves `a` splits into ([`Mirror::split`]), the
/// eigenvalues come from the two halves (the symmetric half's first): about ¼ of the
/// work. The vectors are the whole system's either way.
pub fn solve(
    a: faer::Mat<f64>,
    band: Band,
    mirror: Option<&Mirror>,
    rebuild: impl FnOnce() -> faer::Mat<f64>,
) -> Result<EigenSolution, EigenError> {
    let blocks = BodyBlocks::new(&a);
    let all = match mirror.and_then(|m| m.split(&a)) {
        Some((plus, minus)) => plus.eigenvalues().and_then(|mut values| {
            values.extend(minus.eigenvalues()?);
            Ok(values)
        }),
        None => a.eigenvalues(),
    };
    clear_upper_vector_state();
    let all = all.map_err(EigenError)?;
    let scale = all.iter().fold(1.0_f64, |m, l| m.max(l.norm()));
    let values: Vec<Complex<f64>> = all
        .into_iter()
        .filter(|&l| is_wanted(l, scale, band.max_modulus))
        .collect();
    let Some(blocks) = blocks else {
        return dense(&a, scale, band.max_modulus);
    };
    drop(a);
    match blocks.vectors(&values, scale, band.rigid_modulus) {
        Some(vectors) => Ok(EigenSolution {
            values,
            vectors,
            scale,
            dense_vectors: false,
        }),
        None => dense(&rebuild(), scale, band.max_modulus),
    }
}

/// faer's dense eigen-solution, its vectors picked as [`solve`] picks them.
fn dense(
    a: &faer::Mat<f64>,
    scale: f64,
    max_modulus: Option<f64>,
) -> Result<EigenSolution, EigenError> {
    let evd = a.eigen();
    clear_upper_vector_state();
    let evd = evd.map_err(EigenError)?;
    let all: Vec<Complex<f64>> = evd.S().column_vector().iter().copied().collect();
    let picked: Vec<usize> = (0..all.len())
        .filter(|&j| is_wanted(all[j], scale, max_modulus))
        .collect();
    Ok(EigenSolution {
        values: picked.iter().map(|&j| all[j]).collect(),
        vectors: picked
            .iter()
            .map(|&j| evd.U().col(j).iter().copied().collect())
            .collect(),
        scale,
        dense_vectors: true,
    })
}

fn is_wanted(l: Complex<f64>, scale: f64, max_modulus: Option<f64>) -> bool {
    (l.im > 0.0 || l.im.abs() <= REAL_FRACTION * scale) && max_modulus.is_none_or(|m| l.norm() <= m)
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

    /// The defining identity A·v = λ·v to within √n·ε of ‖A‖ (faer's own test criterion),
    /// on a matrix without the state layout: the dense fallback.
    #[test]
    fn eigenpairs_satisfy_definition() {
        let n = 24;
        let a = DMatrix::from_fn(n, n, |i, j| {
            ((i * 7 + j * 13) % 11) as f64 - 5.0 + if i == j { 3.0 } else { 0.0 }
        });
        let m = || faer::Mat::from_fn(n, n, |i, j| a[(i, j)]);
        let band = Band {
            max_modulus: None,
            rigid_modulus: 0.0,
        };
        let sol = solve(m(), band, None, m).unwrap();
        assert!(sol.dense_vectors);
        let ac = a.map(|x| Complex::new(x, 0.0));
        let tol = (n as f64).sqrt() * f64::EPSILON * a.norm() * 10.0;
        for (l, v) in sol.values.iter().zip(&sol.vectors) {
            let v = nalgebra::DVector::from_column_slice(v);
            let r = (&ac * &v - &v * *l).norm();
            assert!(r < tol * v.norm(), "residual {r} > {tol}");
        }
        // One per conjugate pair: n minus the pairs' second members (a pair within
        // REAL_FRACTION of the axis counts as two real eigenvalues).
        let pairs = sol
            .values
            .iter()
            .filter(|l| l.im > REAL_FRACTION * sol.scale)
            .count();
        assert_eq!(sol.values.len() + pairs, n);
    }
}
