//! The psi-angle error state as the aids see it: the true attitude from the computed one,
//! 3-vector blocks of the state, and the measurement noise of independent components.

use estimation_core::Scalar;
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

/// The true body-to-level DCM in terms of the computed one and the psi-angle error:
/// `C_B^L = (I − [ψ×])⁻¹ Ĉ_B^L`, taken as the rotation `exp([ψ×]) Ĉ_B^L` (equal to first
/// order, and orthonormal for any ψ), from `Ĉ_B^L = (I − [ψ×]) C_B^L` (the psi-angle
/// definition, eqs. (18) and (27) of the notes).
pub fn true_attitude<S: Scalar>(c_b_l_computed: &Matrix3<f64>, psi: &Vector3<S>) -> Matrix3<S> {
    ins_models::attitude::rotation_matrix(psi) * c_b_l_computed.map(S::from_f64)
}

/// A 3-vector block of `x` starting at `i`.
pub(crate) fn block3<S: Scalar, const N: usize>(x: &SVector<S, N>, i: usize) -> Vector3<S> {
    Vector3::new(x[i], x[i + 1], x[i + 2])
}

/// `diag(σ²)` of a vector of standard deviations.
pub(crate) fn diagonal_variance<const M: usize>(sigma: &SVector<f64, M>) -> SMatrix<f64, M, M> {
    SMatrix::from_diagonal(&sigma.component_mul(sigma))
}
