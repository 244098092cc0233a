//! Linear models as plain data.

use crate::linalg::{ensure_finite, ensure_shape};
use crate::{Real, Result};
use nalgebra::{DefaultAllocator, Dim, OMatrix, allocator::Allocator};

/// A linear discrete process `x_{k+1} = Φ x_k + B u_k + w_k`, `w_k ~ N(0, Q)`.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearProcess<T: Real, N: Dim, U: Dim>
where
    DefaultAllocator: Allocator<N, N> + Allocator<N, U>,
{
    /// State transition matrix Φ.
    pub phi: OMatrix<T, N, N>,
    /// Input matrix B.
    pub b: OMatrix<T, N, U>,
    /// Process noise covariance Q (discrete).
    pub q: OMatrix<T, N, N>,
}

impl<T: Real, N: Dim, U: Dim> LinearProcess<T, N, U>
where
    DefaultAllocator: Allocator<N, N> + Allocator<N, U>,
{
    /// Builds and validates a linear process (finite entries, matching shapes).
    pub fn new(phi: OMatrix<T, N, N>, b: OMatrix<T, N, U>, q: OMatrix<T, N, N>) -> Result<Self> {
        let n = phi.nrows();
        ensure_shape("transition matrix Φ", &phi, n, n)?;
        ensure_shape("process noise Q", &q, n, n)?;
        ensure_shape("input matrix B", &b, n, b.ncols())?;
        ensure_finite("transition matrix Φ", &phi)?;
        ensure_finite("process noise Q", &q)?;
        ensure_finite("input matrix B", &b)?;
        Ok(Self { phi, b, q })
    }
}

/// A linear measurement `z = H x + v`, `v ~ N(0, R)`.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearMeasurement<T: Real, M: Dim, N: Dim>
where
    DefaultAllocator: Allocator<M, N> + Allocator<M, M>,
{
    /// Measurement matrix H.
    pub h: OMatrix<T, M, N>,
    /// Measurement noise covariance R.
    pub r: OMatrix<T, M, M>,
}

impl<T: Real, M: Dim, N: Dim> LinearMeasurement<T, M, N>
where
    DefaultAllocator: Allocator<M, N> + Allocator<M, M>,
{
    /// Builds and validates a linear measurement (finite entries, matching shapes).
    pub fn new(h: OMatrix<T, M, N>, r: OMatrix<T, M, M>) -> Result<Self> {
        let m = h.nrows();
        ensure_shape("measurement noise R", &r, m, m)?;
        ensure_finite("measurement matrix H", &h)?;
        ensure_finite("measurement noise R", &r)?;
        Ok(Self { h, r })
    }
}
