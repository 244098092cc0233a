//! Covariance health as reported by `nav lkf` and `nav demo`.
//!
//! All figures are computed in `f64` from the values the filter stores (an `f32` covariance
//! is widened exactly), so they describe the matrix the filter holds, not a recomputation in
//! the working precision. Eigenvalues are those of the symmetric part `(P + Pᵀ)/2`.

use estimation_core::Real;
use estimation_core::linalg::{Cholesky, max_asymmetry};
use nalgebra::DMatrix;
use serde::Serialize;

/// Health figures of one covariance matrix.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Health {
    /// `max |P_ij − P_ji|`.
    pub symmetry_error: f64,
    /// The smallest diagonal element (a variance; negative means the filter is broken).
    pub min_diagonal: f64,
    /// The smallest eigenvalue of the symmetric part.
    pub min_eigenvalue: f64,
    /// `λmax / λmin`, or `None` (JSON `null`) when `λmin ≤ 0`.
    pub condition_number: Option<f64>,
    /// Whether a Cholesky factorization of the symmetric part succeeds.
    pub positive_definite: bool,
}

/// Widens a matrix of the working precision to `f64`.
pub fn widen<T: Real>(m: &DMatrix<T>) -> DMatrix<f64> {
    m.map(|v| v.to_f64_lossless())
}

impl Health {
    /// The health of covariance `p`.
    pub fn of<T: Real>(p: &DMatrix<T>) -> Self {
        let p = widen(p);
        let (symmetry_error, _, _) = max_asymmetry(&p);
        let min_diagonal = p.diagonal().iter().copied().fold(f64::INFINITY, f64::min);
        let sym = (&p + p.transpose()) * 0.5;
        let eig = sym.clone().symmetric_eigenvalues();
        let min_eigenvalue = eig.iter().copied().fold(f64::INFINITY, f64::min);
        let max_eigenvalue = eig.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let condition_number = (min_eigenvalue > 0.0).then(|| max_eigenvalue / min_eigenvalue);
        let positive_definite = Cholesky::new(&sym, "covariance P").is_ok();
        Self {
            symmetry_error,
            min_diagonal,
            min_eigenvalue,
            condition_number,
            positive_definite,
        }
    }
}
