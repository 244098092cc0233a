//! The nonlinear measurement model trait.

use crate::Scalar;
use nalgebra::{SMatrix, SVector};

/// A measurement model `z = h(x) + v`, `v ~ N(0, R)`.
///
/// $$ z_k = h(x_k) + v_k $$
///
/// `h` is generic over the scalar, so `H = ∂h/∂x` comes from num-dual
/// ([`crate::jacobian::measurement_jacobian`]). Measurements of angles override
/// [`residual`](Measurement::residual) to wrap the difference.
pub trait Measurement<const N: usize, const M: usize> {
    /// The predicted measurement `h(x)`.
    fn predict<S: Scalar>(&self, x: &SVector<S, N>) -> SVector<S, M>;

    /// The measurement noise covariance `R` (symmetric positive definite).
    fn noise_covariance(&self) -> SMatrix<f64, M, M>;

    /// The innovation `z − h(x)`; override to wrap angles into (−π, π].
    fn residual(&self, z: &SVector<f64, M>, predicted: &SVector<f64, M>) -> SVector<f64, M> {
        z - predicted
    }
}
