//! Continuous-time linear models and their Van Loan discretization.

use crate::linalg::{ensure_finite, ensure_shape, symmetrize};
use crate::{Real, Result};
use nalgebra::{DMatrix, DefaultAllocator, Dim, OMatrix, allocator::Allocator};

/// A continuous linear system `ẋ = F x + G w`, `E[w(t) w(τ)ᵀ] = Q_c δ(t − τ)`.
#[derive(Debug, Clone, PartialEq)]
pub struct ContinuousLinear<T: Real, N: Dim, W: Dim>
where
    DefaultAllocator: Allocator<N, N> + Allocator<N, W> + Allocator<W, W>,
{
    /// System dynamics matrix F.
    pub f: OMatrix<T, N, N>,
    /// Noise input matrix G.
    pub g: OMatrix<T, N, W>,
    /// White-noise power spectral density Q_c.
    pub qc: OMatrix<T, W, W>,
}

impl<T: Real, N: Dim, W: Dim> ContinuousLinear<T, N, W>
where
    DefaultAllocator: Allocator<N, N> + Allocator<N, W> + Allocator<W, W> + Allocator<W, N>,
{
    /// Discretizes over `dt` by Van Loan's method (Van Loan 1978):
    ///
    /// $$ \exp\left(\begin{bmatrix} -F & G Q_c G^\top \\ 0 & F^\top \end{bmatrix}\Delta t\right)
    ///    = \begin{bmatrix} \cdot & \Phi^{-1} Q_d \\ 0 & \Phi^\top \end{bmatrix} $$
    ///
    /// so `Φ = (lower-right block)ᵀ` and `Q_d = Φ · (upper-right block)`. The result is
    /// exact for a constant `F` over the step; `Q_d` is symmetrized.
    #[allow(clippy::type_complexity)]
    pub fn discretize(&self, dt: T) -> Result<(OMatrix<T, N, N>, OMatrix<T, N, N>)> {
        let n = self.f.nrows();
        ensure_shape("dynamics matrix F", &self.f, n, n)?;
        ensure_shape("noise input G", &self.g, n, self.qc.nrows())?;
        ensure_finite("dynamics matrix F", &self.f)?;
        ensure_finite("noise input G", &self.g)?;
        ensure_finite("noise density Q_c", &self.qc)?;
        if !dt.is_finite() || dt < T::zero() {
            return Err(crate::EstimationError::InvalidParameter {
                what: "time step",
                reason: "must be finite and non-negative",
            });
        }
        let gqg = &self.g * &self.qc * self.g.transpose();
        let mut a = DMatrix::<T>::zeros(2 * n, 2 * n);
        for i in 0..n {
            for j in 0..n {
                a[(i, j)] = -self.f[(i, j)] * dt;
                a[(i, n + j)] = gqg[(i, j)] * dt;
                a[(n + i, n + j)] = self.f[(j, i)] * dt;
            }
        }
        let e = a.exp();
        let (rows, _) = self.f.shape_generic();
        let mut phi = OMatrix::<T, N, N>::zeros_generic(rows, rows);
        let mut upper = OMatrix::<T, N, N>::zeros_generic(rows, rows);
        for i in 0..n {
            for j in 0..n {
                phi[(i, j)] = e[(n + j, n + i)];
                upper[(i, j)] = e[(i, n + j)];
            }
        }
        let mut qd = &phi * upper;
        symmetrize(&mut qd);
        Ok((phi, qd))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix1, Matrix2, Vector2};

    /// Closed form for a random walk in velocity (the double integrator):
    /// Φ = [[1, T], [0, 1]], Q_d = q [[T³/3, T²/2], [T²/2, T]].
    #[test]
    fn double_integrator_matches_closed_form() {
        let sys = ContinuousLinear {
            f: Matrix2::new(0.0, 1.0, 0.0, 0.0),
            g: Vector2::new(0.0, 1.0),
            qc: Matrix1::new(0.3),
        };
        let t = 0.7;
        let (phi, qd) = sys.discretize(t).unwrap();
        assert!((phi - Matrix2::new(1.0, t, 0.0, 1.0)).norm() < 1e-14);
        let q = 0.3;
        let exact = Matrix2::new(q * t * t * t / 3.0, q * t * t / 2.0, q * t * t / 2.0, q * t);
        assert!((qd - exact).norm() < 1e-14);
    }

    /// First-order Gauss–Markov: Φ = e^{−T/τ}, Q_d = σ²(1 − e^{−2T/τ}) with q = 2σ²/τ.
    #[test]
    fn gauss_markov_matches_closed_form() {
        let (tau, sigma, t): (f64, f64, f64) = (3.0, 0.2, 0.9);
        let sys = ContinuousLinear {
            f: Matrix1::new(-1.0 / tau),
            g: Matrix1::new(1.0),
            qc: Matrix1::new(2.0 * sigma * sigma / tau),
        };
        let (phi, qd) = sys.discretize(t).unwrap();
        assert!((phi[0] - (-t / tau).exp()).abs() < 1e-15);
        assert!((qd[0] - sigma * sigma * (1.0 - (-2.0 * t / tau).exp())).abs() < 1e-15);
    }
}
