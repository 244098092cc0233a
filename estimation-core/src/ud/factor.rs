//! The UD factorization `P = U D Uᵀ` (U unit upper triangular, D diagonal, non-negative).
//!
//! ## Algorithm
//! Grewal & Andrews' column-by-column recursion, as given in the seed (Day 3, Segment 1,
//! exercise 2), working from the last column to the first:
//!
//! $$ D_{jj} = P_{jj} - \sum_{k>j} U_{jk}^2 D_{kk}, \qquad
//!    U_{ij} = \Big(P_{ij} - \sum_{k>j} U_{ik} D_{kk} U_{jk}\Big) / D_{jj}, \quad i<j. $$
//!
//! A zero pivot `D_jj = 0` (to round-off: within `n ε P_jj` of zero) (a positive *semi*-definite `P`) leaves column `j` of `U` as the
//! unit vector `e_j` (the seed's loop would divide by zero there): in exact arithmetic the
//! numerators `P_ij − Σ…` vanish with the pivot, so any value is valid and zero keeps `U` unit
//! upper triangular. A negative pivot is reported with its index and value.

use crate::{EstimationError, Real, Result};
use nalgebra::{DefaultAllocator, Dim, OMatrix, OVector, allocator::Allocator};

/// The factors of `P = U D Uᵀ`: `u` unit upper triangular, `d` the diagonal of `D`.
#[derive(Debug, Clone, PartialEq)]
pub struct UdFactors<T: Real, N: Dim>
where
    DefaultAllocator: Allocator<N, N> + Allocator<N>,
{
    /// Unit upper triangular factor `U` (ones on the diagonal, zeros below).
    pub u: OMatrix<T, N, N>,
    /// The diagonal of `D` (non-negative).
    pub d: OVector<T, N>,
}

impl<T: Real, N: Dim> UdFactors<T, N>
where
    DefaultAllocator: Allocator<N, N> + Allocator<N>,
{
    /// Factors the symmetric matrix `p` (only its upper triangle is read).
    ///
    /// A pivot within `n ε P_jj` of zero is at the round-off level of the cancellation that
    /// forms it (`P_jj` itself is only known to `ε` relative): it counts as zero and is
    /// stored as an exact zero, with column `j` of `U` left as `e_j` (dividing by a pivot
    /// made of round-off would turn round-off into `O(1)` entries of `U D Uᵀ`). A pivot
    /// below `−n ε P_jj` fails with
    /// [`EstimationError::NotPositiveDefinite`] giving its index (0-based) and value, with
    /// `what` naming the matrix.
    pub fn factor(p: &OMatrix<T, N, N>, what: &'static str) -> Result<Self> {
        crate::linalg::ensure_shape(what, p, p.nrows(), p.nrows())?;
        crate::linalg::ensure_finite(what, p)?;
        let (n, _) = p.shape_generic();
        let m = p.nrows();
        let mut u = OMatrix::<T, N, N>::identity_generic(n, n);
        let mut d = OVector::<T, N>::zeros_generic(n, nalgebra::Const::<1>);
        let tol = T::of(m as f64) * T::default_epsilon();
        // scratch: the weights −d_k U_jk of the current column
        let mut w = OVector::<T, N>::zeros_generic(n, nalgebra::Const::<1>);
        for j in (0..m).rev() {
            // i == j: the pivot
            let mut pivot = p[(j, j)];
            for k in j + 1..m {
                pivot -= u[(j, k)] * u[(j, k)] * d[k];
            }
            let zero_level = tol * p[(j, j)].abs();
            if pivot < -zero_level || !pivot.is_finite() {
                return Err(EstimationError::NotPositiveDefinite {
                    what,
                    index: j,
                    pivot: pivot.to_f64_lossless(),
                });
            }
            if pivot <= zero_level {
                // zero pivot of a semi-definite matrix: D_jj = 0, column j of U stays e_j
                d[j] = T::zero();
                continue;
            }
            d[j] = pivot;
            // column j above the diagonal at once: c = P[0..j, j] − Σ_{k>j} U[0..j, k] d_k U_jk
            for k in j + 1..m {
                w[k] = -(d[k] * u[(j, k)]);
            }
            let (head, tail) = u.as_mut_slice().split_at_mut((j + 1) * m);
            let column = &mut head[j * m..j * m + j];
            column.copy_from_slice(&p.as_slice()[j * m..j * m + j]);
            crate::linalg::kernels::gemv_prefix(column, tail, m, &w.as_slice()[j + 1..]);
            for c in column.iter_mut() {
                *c /= pivot;
            }
        }
        Ok(Self { u, d })
    }

    /// Checked construction from given factors: `u` must be unit upper triangular (exactly)
    /// and `d` finite and non-negative.
    pub fn new(u: OMatrix<T, N, N>, d: OVector<T, N>) -> Result<Self> {
        let n = d.nrows();
        crate::linalg::ensure_shape("factor U", &u, n, n)?;
        crate::linalg::ensure_finite("factor U", &u)?;
        crate::linalg::ensure_finite("factor D", &d)?;
        for j in 0..n {
            for i in j..n {
                let expected = if i == j { T::one() } else { T::zero() };
                if u[(i, j)] != expected {
                    return Err(EstimationError::InvalidParameter {
                        what: "factor U",
                        reason: "must be unit upper triangular (ones on the diagonal, zeros below)",
                    });
                }
            }
            if d[j] < T::zero() {
                return Err(EstimationError::NotPositiveDefinite {
                    what: "factor D",
                    index: j,
                    pivot: d[j].to_f64_lossless(),
                });
            }
        }
        Ok(Self { u, d })
    }

    /// The reconstruction `P = U D Uᵀ` (symmetric by construction).
    #[must_use]
    pub fn reconstruct(&self) -> OMatrix<T, N, N> {
        reconstruct(&self.u, &self.d)
    }

    /// The state dimension.
    pub fn dim(&self) -> usize {
        self.d.nrows()
    }
}

/// `U D Uᵀ`, computed entry by entry over the upper triangle and mirrored (exactly symmetric).
pub(crate) fn reconstruct<T: Real, N: Dim>(
    u: &OMatrix<T, N, N>,
    d: &OVector<T, N>,
) -> OMatrix<T, N, N>
where
    DefaultAllocator: Allocator<N, N> + Allocator<N>,
{
    let (n, _) = u.shape_generic();
    let m = u.nrows();
    let mut p = OMatrix::<T, N, N>::zeros_generic(n, n);
    for j in 0..m {
        for i in 0..=j {
            // U is upper triangular: only k ≥ j contributes
            let mut s = T::zero();
            for k in j..m {
                s += u[(i, k)] * d[k] * u[(j, k)];
            }
            p[(i, j)] = s;
            p[(j, i)] = s;
        }
    }
    p
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix2, Matrix3, Vector2};

    #[test]
    fn seed_exercise_factors_with_a_zero_pivot() {
        // M = v vᵀ, v = [1, −2]ᵀ (seed, Day 3 Seg. 1, exercise 1)
        let v = Vector2::new(1.0, -2.0);
        let m = v * v.transpose();
        let f = UdFactors::factor(&m, "M").unwrap();
        assert_eq!(f.u, Matrix2::new(1.0, -0.5, 0.0, 1.0));
        assert_eq!(f.d, Vector2::new(0.0, 4.0));
        assert_eq!(f.reconstruct(), m);
    }

    #[test]
    fn negative_pivot_is_reported_with_index_and_value() {
        let p = Matrix3::new(1.0, 2.0, 0.0, 2.0, 1.0, 0.0, 0.0, 0.0, 1.0);
        match UdFactors::factor(&p, "P") {
            Err(EstimationError::NotPositiveDefinite {
                what: "P",
                index: 0,
                pivot,
            }) => assert!((pivot + 3.0).abs() < 1e-15),
            other => panic!("unexpected {other:?}"),
        }
    }
}
