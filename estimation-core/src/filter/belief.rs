//! The Gaussian belief as plain data.

use crate::Real;
use nalgebra::{DefaultAllocator, Dim, OMatrix, OVector, allocator::Allocator};

/// A Gaussian belief `N(x, P)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Gaussian<T: Real, N: Dim>
where
    DefaultAllocator: Allocator<N, N> + Allocator<N>,
{
    /// Mean.
    pub x: OVector<T, N>,
    /// Covariance.
    pub p: OMatrix<T, N, N>,
}
