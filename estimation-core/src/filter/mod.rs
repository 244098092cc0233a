//! Filters: one [`Filter`] trait, interchangeable implementations.
//!
//! | type | covariance update | notes |
//! |---|---|---|
//! | [`Kalman<T, N, Conventional>`](Kalman) | `P(+) = (I − KH) P(−)` | the textbook form; loses symmetry and definiteness to round-off |
//! | [`Kalman<T, N, Joseph>`](Kalman) | `(I − KH) P (I − KH)ᵀ + K R Kᵀ` | valid for any gain; `O(n² m)` as `M − (M Hᵀ) Kᵀ + K R Kᵀ`, `M = P − K H P` |
//! | [`Kalman<T, N, JosephCongruence>`](Kalman) | the same, as the explicit congruence | `O(n³)`; kept for round-off comparison |
//! | [`Kalman<T, N, DeVries>`](Kalman) | `P − G Kᵀ − (G Kᵀ)ᵀ`, `G = PHᵀ − K D/2` | the seed's eqs. (1)–(3); valid for any gain, symmetric by construction |
//! | [`Kalman<T, N, CovarianceForm>`](Kalman) | chosen at run time | |
//! | [`Sequential<T, N, F>`](Sequential) | one scalar at a time, form `F` per scalar | never inverts or factors for the gain; correlated `R` decorrelated by its Cholesky factor |
//! | [`Consider<T, N>`](Consider) | Joseph form with the considered states' gain rows zero | Schmidt–Kalman: modelled, not estimated |
//! | [`AnyFilter<T, N>`](AnyFilter) | chosen at run time by [`FilterKind`] | what `nav lkf --filter` uses |
//!
//! [`Extended`] and [`Linearized`] drive any of them with nonlinear models (Jacobians at the
//! estimate, or along a caller-supplied nominal trajectory).
//!
//! A filter's state is plain data (the estimate `x` and covariance `P`). Every operation
//! validates its inputs first and commits only on success: an `Err` leaves the filter exactly
//! as it was.

mod any;
mod belief;
pub(crate) mod consider;
mod extended;
mod form;
mod gating;
mod kalman;
mod report;
mod sequential;
mod transition;
pub(crate) mod validate;

pub use any::{AnyFilter, FilterKind, UnknownFilterKind};
pub use consider::{Consider, ConsiderUpdate, Considered};
pub use extended::{Extended, Linearized};
pub use sequential::Sequential;

pub use belief::Gaussian;
pub use form::{Conventional, CovarianceForm, CovarianceUpdate, DeVries, Joseph, JosephCongruence};
pub use gating::{Gate, chi_square_quantile};
pub use kalman::Kalman;
pub use report::UpdateReport;
pub use transition::{Dense, Transition};

use crate::Real;
use crate::Result;
use crate::model::{LinearMeasurement, LinearProcess};
use nalgebra::{DefaultAllocator, Dim, OMatrix, OVector, allocator::Allocator};

/// A recursive Bayesian estimator of a Gaussian belief over an `N`-dimensional state.
///
/// The required methods are the two linear-algebraic steps every Kalman-type filter shares;
/// extended and linearized filters compute `Φ`, `H` and the innovation from their models and
/// call them. The provided methods run linear models directly.
pub trait Filter<T: Real, N: Dim>
where
    DefaultAllocator: Allocator<N, N> + Allocator<N>,
{
    /// The state estimate `x̂`.
    fn state(&self) -> &OVector<T, N>;

    /// The estimation error covariance `P` (computed for factored filters).
    fn covariance(&self) -> OMatrix<T, N, N>;

    /// Replaces the state estimate, keeping the covariance (closed-loop feedback resets the
    /// error state to zero after applying it).
    fn set_state(&mut self, x: OVector<T, N>) -> Result<()>;

    /// Time update: `x̂(−) = x_pred`, `P(−) = Φ P Φᵀ + Q`.
    fn propagate(
        &mut self,
        x_pred: OVector<T, N>,
        phi: &OMatrix<T, N, N>,
        q: &OMatrix<T, N, N>,
    ) -> Result<()>;

    /// Measurement update with innovation `ν = z − h(x̂)`, sensitivity `H` and noise `R`.
    ///
    /// Returns the report; a measurement rejected by the `gate` leaves the filter unchanged
    /// and is reported with `accepted == false`.
    fn correct<M: Dim>(
        &mut self,
        innovation: &OVector<T, M>,
        h: &OMatrix<T, M, N>,
        r: &OMatrix<T, M, M>,
        gate: Gate<T>,
    ) -> Result<UpdateReport<T, M>>
    where
        DefaultAllocator: Allocator<M> + Allocator<M, M> + Allocator<M, N> + Allocator<N, M>;

    /// Time update by a [`Transition`]: `x̂(−) = Φ x̂`, `P(−) = Φ P Φᵀ + Q` formed by the
    /// transition's own product where the filter propagates `P` (a sparse `Φ`'s kernels),
    /// from the dense `Φ` otherwise. Equal to [`propagate`](Self::propagate) with
    /// `t.state(x̂)`, `t.phi()`, `t.noise()` up to the round-off of the product.
    fn propagate_by<S: Transition<T, N>>(&mut self, t: &S) -> Result<()> {
        let x_pred = t.state(self.state());
        self.propagate(x_pred, &t.phi(), t.noise())
    }

    /// The belief `(x̂, P)` as plain data.
    fn belief(&self) -> Gaussian<T, N> {
        Gaussian {
            x: self.state().clone(),
            p: self.covariance(),
        }
    }

    /// Predict with a linear process: `x̂ = Φ x̂ + B u`, `P = Φ P Φᵀ + Q`.
    fn predict<U: Dim>(&mut self, process: &LinearProcess<T, N, U>, u: &OVector<T, U>) -> Result<()>
    where
        DefaultAllocator: Allocator<N, U> + Allocator<U>,
    {
        crate::linalg::ensure_shape("input u", u, process.b.ncols(), 1)?;
        crate::linalg::ensure_finite("input u", u)?;
        let x_pred = &process.phi * self.state() + &process.b * u;
        self.propagate(x_pred, &process.phi, &process.q)
    }

    /// Update with a linear measurement `z = H x + v`.
    fn update<M: Dim>(
        &mut self,
        z: &OVector<T, M>,
        measurement: &LinearMeasurement<T, M, N>,
        gate: Gate<T>,
    ) -> Result<UpdateReport<T, M>>
    where
        DefaultAllocator: Allocator<M> + Allocator<M, M> + Allocator<M, N> + Allocator<N, M>,
    {
        crate::linalg::ensure_shape("measurement z", z, measurement.h.nrows(), 1)?;
        crate::linalg::ensure_finite("measurement z", z)?;
        let nu = z - &measurement.h * self.state();
        self.correct(&nu, &measurement.h, &measurement.r, gate)
    }
}
