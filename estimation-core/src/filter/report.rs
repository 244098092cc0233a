//! What a measurement update did.

use crate::Real;
use nalgebra::{DefaultAllocator, Dim, OMatrix, OVector, allocator::Allocator};

/// The outcome of one measurement update.
#[derive(Debug, Clone, PartialEq)]
pub struct UpdateReport<T: Real, M: Dim>
where
    DefaultAllocator: Allocator<M, M> + Allocator<M>,
{
    /// The innovation `ν = z − h(x̂(−))`.
    pub innovation: OVector<T, M>,
    /// Its covariance `S = H P(−) Hᵀ + R`.
    pub innovation_covariance: OMatrix<T, M, M>,
    /// The normalized innovation squared `νᵀ S⁻¹ ν` (χ² with `m` degrees of freedom for a
    /// consistent filter).
    pub nis: T,
    /// The gate threshold on the NIS, if a gate was applied.
    pub threshold: Option<T>,
    /// Whether the measurement was used (false: rejected by the gate, filter unchanged).
    pub accepted: bool,
}

impl<T: Real, M: Dim> UpdateReport<T, M>
where
    DefaultAllocator: Allocator<M, M> + Allocator<M>,
{
    /// The gate decision every filter shares: the measurement is accepted when no gate was
    /// applied or when its NIS does not exceed the threshold.
    pub fn decide(
        innovation: &OVector<T, M>,
        innovation_covariance: OMatrix<T, M, M>,
        nis: T,
        threshold: Option<T>,
    ) -> Self {
        Self {
            innovation: innovation.clone(),
            innovation_covariance,
            nis,
            threshold,
            accepted: threshold.is_none_or(|t| nis <= t),
        }
    }
}
