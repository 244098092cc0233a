//! The error-state filter of the engine, chosen by configuration: any
//! [`FilterKind`] of the core (conventional, Joseph, De Vries, sequential, UD) at a fixed
//! state size. The one filter choice of the project: the core's [`FilterKind`] names the
//! filters of `nav lkf`, of the engine's `[filter] kind` and of `nav demo` alike.

use estimation_core::filter::{AnyFilter, Filter, FilterKind, Gate, UpdateReport};
use estimation_core::{EstimationError, Result};
use ins_models::error_model::{FSparsity, SparseStep};
use nalgebra::{Const, SMatrix, SVector};

/// `[filter] kind = "…"` in a configuration: a [`FilterKind`] by its name, with the list of
/// names in the error of an unknown one.
pub mod kind_by_name {
    use estimation_core::filter::FilterKind;
    use serde::{Deserialize, Deserializer, Serializer};

    /// Reads a filter name.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<FilterKind, D::Error> {
        let name = String::deserialize(d)?;
        name.parse().map_err(serde::de::Error::custom)
    }

    /// Writes a filter name.
    pub fn serialize<S: Serializer>(kind: &FilterKind, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(kind.name())
    }
}

/// An `N`-state error filter of one of the [`FilterKind`] kinds.
#[derive(Debug, Clone, PartialEq)]
pub struct ErrorFilter<const N: usize>(AnyFilter<f64, Const<N>>);

impl<const N: usize> ErrorFilter<N> {
    /// A filter with a zero error estimate and covariance `p0`.
    pub fn new(kind: FilterKind, p0: SMatrix<f64, N, N>) -> Result<Self> {
        AnyFilter::new(kind, SVector::<f64, N>::zeros(), p0).map(Self)
    }

    /// Which filter this is.
    pub fn kind(&self) -> FilterKind {
        self.0.kind()
    }

    /// The estimated error state.
    pub fn state(&self) -> &SVector<f64, N> {
        self.0.state()
    }

    /// The error covariance `P` (formed from `U D Uᵀ` for the UD filter).
    pub fn covariance(&self) -> SMatrix<f64, N, N> {
        self.0.covariance()
    }

    /// The standard deviations `√P_ii` (without forming `P` for the UD filter).
    pub fn standard_deviations(&self) -> SVector<f64, N> {
        let sd = |v: f64| v.max(0.0).sqrt();
        match &self.0 {
            AnyFilter::Kalman(f) => SVector::from_fn(|i, _| sd(f.covariance_ref()[(i, i)])),
            AnyFilter::Sequential(f) => SVector::from_fn(|i, _| sd(f.covariance_ref()[(i, i)])),
            AnyFilter::Ud(f) => {
                // P_ii = Σ_{j ≥ i} U_ij² D_j
                let (u, d) = (f.u(), f.d());
                SVector::from_fn(|i, _| sd((i..N).map(|j| u[(i, j)] * u[(i, j)] * d[j]).sum()))
            }
        }
    }

    /// Time update with `Φ = I + step`, `step` zero outside `pattern`: the filter's own
    /// propagation by the sparse product of [`FSparsity::propagate`] (the covariance forms;
    /// equal to the dense `Φ P Φᵀ + Q_d` to round-off), the dense Thornton step for UD. On
    /// an error nothing changes.
    pub fn propagate_sparse(
        &mut self,
        pattern: &FSparsity<N>,
        step: &SMatrix<f64, N, N>,
        qd: &SMatrix<f64, N, N>,
    ) -> Result<()> {
        self.0.propagate_by(&SparseStep { pattern, step, qd })
    }

    /// Measurement update with innovation `ν`, sensitivity `H`, noise `R` and a gate.
    pub fn correct<const M: usize>(
        &mut self,
        nu: &SVector<f64, M>,
        h: &SMatrix<f64, M, N>,
        r: &SMatrix<f64, M, M>,
        gate: Gate<f64>,
    ) -> Result<UpdateReport<f64, Const<M>>> {
        self.0.correct(nu, h, r, gate)
    }

    /// Resets the error estimate to zero after feedback (closed loop), keeping `P`.
    pub fn reset_state(&mut self) -> Result<()> {
        self.0.set_state(SVector::zeros())
    }
}

/// Checks that a configured covariance diagonal is usable (finite, non-negative).
pub fn check_variances<const N: usize>(
    what: &'static str,
    v: &SVector<f64, N>,
) -> std::result::Result<(), EstimationError> {
    match (0..N).find(|&i| !(v[i].is_finite() && v[i] >= 0.0)) {
        None => Ok(()),
        Some(index) => Err(EstimationError::NotPositiveDefinite {
            what,
            index,
            pivot: v[index],
        }),
    }
}
