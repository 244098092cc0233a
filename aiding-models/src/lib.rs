//! # aiding-models
//!
//! Aiding measurements of a closed-loop error-state INS, each written once, generic over the
//! [`Scalar`]: the predicted measurement is a function of the error state `δx` (position
//! `ΔR`, velocity `δv`, psi-angle attitude `ψ`, instrument errors, and any states the aid
//! appends), evaluated at `δx = 0` for the innovation and differentiated by num-dual for an
//! exact `H = ∂h/∂δx`. Conventions are those of
//! [`ins_models::error_model`]: local level ENU, body front-right-down, `δA = Â − A`,
//! `Ĉ_B^L = (I − [ψ×]) C_B^L`.
//!
//! | aid | file | measurement |
//! |---|---|---|
//! | [`GnssPosition`] | `gnss_position.rs` | antenna position, ENU metres from the INS position |
//! | [`GnssVelocity`] | `gnss_velocity.rs` | antenna velocity ENU, lever arm with `ω × l` |
//! | [`NonHolonomic`] | `nhc.rs` | lateral and vertical body velocity ≈ 0 (land vehicle) |
//! | [`ZeroVelocity`] | `zupt.rs` | velocity ≈ 0 (vehicle at rest) |
//!
//! A new aid is one file: a struct holding its linearization context, one
//! `impl Measurement<N, M>` (the predicted measurement) and one `impl Aid<M>` (its name, its
//! measured value and the error-state blocks it appends, e.g. a clock bias).
#![warn(missing_docs)]

mod gnss_position;
mod gnss_velocity;
mod index;
mod nhc;
mod zupt;

pub mod generated;

pub use gnss_position::GnssPosition;
pub use gnss_velocity::GnssVelocity;
pub use index::ErrorStateIndex;
pub use nhc::NonHolonomic;
pub use zupt::ZeroVelocity;

use estimation_core::jacobian::measurement_jacobian;
use estimation_core::model::Measurement;
use estimation_core::{Scalar, StateLayout};
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

/// An error-state block an aid appends to the state layout: name and component names.
pub type AppendedBlock = (&'static str, &'static [&'static str]);

/// What an aiding measurement adds to [`Measurement`]: its name, the measured value `z`, and
/// the error states it brings (appended after the INS blocks).
pub trait Aid<const M: usize> {
    /// Short name used in reports and innovation files (`gnss_position`, `nhc`, …).
    const NAME: &'static str;

    /// The measured value `z`, in the units and axes of the predicted measurement.
    fn measured(&self) -> SVector<f64, M>;

    /// Error-state blocks this aid appends to the layout (none by default).
    fn appended_states() -> &'static [AppendedBlock] {
        &[]
    }

    /// Appends this aid's blocks to `layout` (no-op for aids without states of their own).
    fn append_states(layout: &mut StateLayout) -> estimation_core::Result<()> {
        for (name, components) in Self::appended_states() {
            layout.push(name, components)?;
        }
        Ok(())
    }
}

/// The linearized measurement `ν = z − h(0)`, `H = ∂h/∂δx` at `δx = 0`, and `R`.
#[derive(Debug, Clone, PartialEq)]
pub struct Linearized<const N: usize, const M: usize> {
    /// Innovation `z − h(0)`.
    pub innovation: SVector<f64, M>,
    /// Sensitivity `H` (exact, num-dual).
    pub h: SMatrix<f64, M, N>,
    /// Measurement noise covariance `R`.
    pub r: SMatrix<f64, M, M>,
}

/// Linearizes an aid about the current (closed-loop, hence zero) error state.
pub fn linearize<A, const N: usize, const M: usize>(aid: &A) -> Linearized<N, M>
where
    A: Measurement<N, M> + Aid<M>,
{
    let (predicted, h) = measurement_jacobian(aid, &SVector::<f64, N>::zeros());
    Linearized {
        innovation: aid.residual(&aid.measured(), &predicted),
        h,
        r: aid.noise_covariance(),
    }
}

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

#[cfg(test)]
pub(crate) mod testing;
