//! The nonlinear process model trait.

use crate::Scalar;
use nalgebra::{SMatrix, SVector};

/// A discrete-time process model `x_{k+1} = f(x_k, u_k, Δt) + w_k`, `w_k ~ N(0, Q_d)`.
///
/// $$ x_{k+1} = f(x_k, u_k, \Delta t) + w_k $$
///
/// `N` is the state dimension and `U` the input dimension (use 0 for no input). The
/// transition is generic over the scalar, so its Jacobian `Φ = ∂f/∂x` comes from num-dual
/// ([`crate::jacobian::process_jacobian`]) without being written by hand.
///
/// ## Requirements on the model
/// - `transition` must be a pure function of its arguments (the same inputs give the same
///   outputs for every scalar type).
/// - `process_noise` returns a symmetric positive semi-definite `Q_d` for the step.
pub trait Process<const N: usize, const U: usize> {
    /// `f(x, u, Δt)`.
    fn transition<S: Scalar>(
        &self,
        x: &SVector<S, N>,
        u: &SVector<f64, U>,
        dt: f64,
    ) -> SVector<S, N>;

    /// The discrete process noise covariance `Q_d` of a step of length `dt` taken from `x`.
    fn process_noise(
        &self,
        x: &SVector<f64, N>,
        u: &SVector<f64, U>,
        dt: f64,
    ) -> SMatrix<f64, N, N>;
}
