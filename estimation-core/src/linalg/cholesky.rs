//! Cholesky factorization `A = L Lᵀ` that reports the failing pivot.
//!
//! Used for every gain computation (`K = P Hᵀ S⁻¹` is a solve with the factor of `S`, never
//! an explicit inverse) and for the positive-definiteness health check.

use crate::{EstimationError, Real, Result};
use nalgebra::{DefaultAllocator, Dim, Matrix, OMatrix, RawStorageMut, allocator::Allocator};

/// The lower-triangular Cholesky factor of a symmetric positive definite matrix.
#[derive(Debug, Clone, PartialEq)]
pub struct Cholesky<T: Real, N: Dim>
where
    DefaultAllocator: Allocator<N, N>,
{
    l: OMatrix<T, N, N>,
}

impl<T: Real, N: Dim> Cholesky<T, N>
where
    DefaultAllocator: Allocator<N, N>,
{
    /// Factors `a` (only its lower triangle is read).
    ///
    /// Fails with [`EstimationError::NotPositiveDefinite`] naming the first pivot that is
    /// not positive (or not finite), with `what` naming the matrix in the message.
    pub fn new(a: &OMatrix<T, N, N>, what: &'static str) -> Result<Self> {
        let mut l = a.clone();
        let n = l.nrows();
        for j in 0..n {
            let mut d = l[(j, j)];
            for k in 0..j {
                d -= l[(j, k)] * l[(j, k)];
            }
            if !(d > T::zero() && d.is_finite()) {
                return Err(EstimationError::NotPositiveDefinite {
                    what,
                    index: j,
                    pivot: d.to_f64_lossless(),
                });
            }
            let djj = d.sqrt();
            l[(j, j)] = djj;
            let inv = T::one() / djj;
            for i in j + 1..n {
                let mut s = l[(i, j)];
                for k in 0..j {
                    s -= l[(i, k)] * l[(j, k)];
                }
                l[(i, j)] = s * inv;
            }
            for i in 0..j {
                l[(i, j)] = T::zero();
            }
        }
        Ok(Self { l })
    }

    /// The factor `L` (lower triangular, zeros above the diagonal).
    pub fn l(&self) -> &OMatrix<T, N, N> {
        &self.l
    }

    /// Solves `A X = B` in place (`B` becomes `X`).
    pub fn solve_mut<C: Dim, S: RawStorageMut<T, N, C>>(&self, b: &mut Matrix<T, N, C, S>) {
        self.solve_lower_mut(b);
        let n = self.l.nrows();
        for c in 0..b.ncols() {
            for i in (0..n).rev() {
                let mut s = b[(i, c)];
                for k in i + 1..n {
                    s -= self.l[(k, i)] * b[(k, c)];
                }
                b[(i, c)] = s / self.l[(i, i)];
            }
        }
    }

    /// Solves `L Y = B` in place (the whitening step: `Y = L⁻¹ B`).
    pub fn solve_lower_mut<C: Dim, S: RawStorageMut<T, N, C>>(&self, b: &mut Matrix<T, N, C, S>) {
        let n = self.l.nrows();
        for c in 0..b.ncols() {
            for i in 0..n {
                let mut s = b[(i, c)];
                for k in 0..i {
                    s -= self.l[(i, k)] * b[(k, c)];
                }
                b[(i, c)] = s / self.l[(i, i)];
            }
        }
    }

    /// `log det A = 2 Σ log L_ii`.
    pub fn ln_determinant(&self) -> T {
        let mut s = T::zero();
        for i in 0..self.l.nrows() {
            s += self.l[(i, i)].ln();
        }
        s + s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, Vector3};

    #[test]
    fn solves_and_reports_failing_pivot() {
        let a: Matrix3<f64> = Matrix3::new(4.0, 2.0, 0.4, 2.0, 5.0, 1.0, 0.4, 1.0, 3.0);
        let c = Cholesky::new(&a, "A").unwrap();
        assert!((c.l() * c.l().transpose() - a).norm() < 1e-14);
        let mut x = Vector3::new(1.0, 2.0, 3.0);
        c.solve_mut(&mut x);
        assert!((a * x - Vector3::new(1.0, 2.0, 3.0)).norm() < 1e-14);
        assert!((c.ln_determinant() - a.determinant().ln()).abs() < 1e-14);

        let bad = Matrix3::new(1.0, 2.0, 0.0, 2.0, 1.0, 0.0, 0.0, 0.0, 1.0);
        match Cholesky::new(&bad, "S") {
            Err(EstimationError::NotPositiveDefinite {
                what: "S",
                index: 1,
                pivot,
            }) => assert!(pivot < 0.0),
            other => panic!("unexpected {other:?}"),
        }
    }
}
