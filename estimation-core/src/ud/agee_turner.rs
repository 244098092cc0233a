//! The Agee–Turner rank-one update of UD factors: `Ū D̄ Ūᵀ = U D Uᵀ + c a aᵀ`, `c ≥ 0`.
//!
//! ## Algorithm
//! Agee & Turner (1972); Bierman 1977, §III.2 (Theorem 3.1). From the last column to the
//! first (0-based, `j = n−1, …, 1`), with `c_{n−1} = c`:
//!
//! $$ \bar d_j = d_j + c_j a_j^2,\quad \beta_j = c_j a_j / \bar d_j,\quad
//!    c_{j-1} = c_j d_j / \bar d_j, $$
//! $$ a_i \leftarrow a_i - a_j U_{ij},\quad \bar U_{ij} = U_{ij} + \beta_j a_i\quad (i<j), $$
//!
//! and finally `\bar d_0 = d_0 + c_0 a_0^2`. With `c ≥ 0` every `\bar d_j ≥ d_j ≥ 0`. It
//! serves where noise enters one direction at a time, e.g. diagonal process noise
//! `Q = Σ q_i e_i e_iᵀ` added to a propagated `Φ U D Uᵀ Φᵀ`, at `O(n²)` per component.

use crate::{EstimationError, Real, Result};
use nalgebra::{DefaultAllocator, Dim, OMatrix, OVector, allocator::Allocator};

/// Updates `(u, d)` in place to the factors of `U D Uᵀ + c a aᵀ`.
///
/// `c` must be non-negative and finite (a downdate `c < 0` can destroy definiteness and is
/// refused with [`EstimationError::InvalidParameter`]); `a` must be finite. On error nothing
/// is modified; so is a `u` or `a` of another size than `d`
/// ([`EstimationError::DimensionMismatch`]).
pub fn agee_turner_update<T: Real, N: Dim>(
    u: &mut OMatrix<T, N, N>,
    d: &mut OVector<T, N>,
    c: T,
    a: &OVector<T, N>,
) -> Result<()>
where
    DefaultAllocator: Allocator<N, N> + Allocator<N>,
{
    if !c.is_finite() || c < T::zero() {
        return Err(EstimationError::InvalidParameter {
            what: "rank-one weight c",
            reason: "must be finite and non-negative",
        });
    }
    crate::linalg::ensure_shape("factor U", u, d.nrows(), d.nrows())?;
    crate::linalg::ensure_shape("rank-one vector a", a, d.nrows(), 1)?;
    crate::linalg::ensure_finite("rank-one vector a", a)?;
    let n = d.nrows();
    if n == 0 {
        return Ok(());
    }
    let mut a = a.clone();
    let mut c = c;
    for j in (1..n).rev() {
        if c == T::zero() {
            return Ok(());
        }
        let s = a[j];
        let d_bar = d[j] + c * s * s;
        // d̄ = 0 only when d_j = 0 and c s² = 0: nothing to add in this column
        let beta = if d_bar > T::zero() {
            c * s / d_bar
        } else {
            T::zero()
        };
        if d_bar > T::zero() {
            c = c * d[j] / d_bar;
        }
        for i in 0..j {
            a[i] -= s * u[(i, j)];
            u[(i, j)] += beta * a[i];
        }
        d[j] = d_bar;
    }
    d[0] += c * a[0] * a[0];
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ud::UdFactors;
    use nalgebra::{Matrix3, Vector3};

    #[test]
    fn adds_a_rank_one_term() {
        let p = Matrix3::new(4.0, 1.0, 0.5, 1.0, 3.0, -0.2, 0.5, -0.2, 2.0);
        let a = Vector3::new(0.3, -1.0, 2.0);
        let f = UdFactors::factor(&p, "P").unwrap();
        let (mut u, mut d) = (f.u, f.d);
        agee_turner_update(&mut u, &mut d, 0.7, &a).unwrap();
        let rec = crate::ud::factor::reconstruct(&u, &d);
        assert!((rec - (p + a * a.transpose() * 0.7)).norm() < 1e-13);
    }

    #[test]
    fn operands_of_another_size_are_an_error_that_changes_nothing() {
        use nalgebra::{DMatrix, DVector};
        let mut u = DMatrix::<f64>::identity(3, 3);
        let mut d = DVector::from_element(3, 2.0);
        let (u0, d0) = (u.clone(), d.clone());
        let mut small_u = DMatrix::<f64>::identity(2, 2);
        let a = DVector::from_element(3, 1.0);
        assert!(matches!(
            agee_turner_update(&mut small_u, &mut d, 1.0, &a),
            Err(EstimationError::DimensionMismatch { .. })
        ));
        let short = DVector::from_element(2, 1.0);
        assert!(matches!(
            agee_turner_update(&mut u, &mut d, 1.0, &short),
            Err(EstimationError::DimensionMismatch { .. })
        ));
        assert_eq!((u, d), (u0, d0));
    }

    #[test]
    fn fills_a_zero_pivot() {
        // seed exercise M = v vᵀ has D = diag(0, 4); adding e₁ e₁ᵀ makes it definite
        let m = Matrix3::new(1.0, -2.0, 0.0, -2.0, 4.0, 0.0, 0.0, 0.0, 0.0);
        let f = UdFactors::factor(&m, "M").unwrap();
        let (mut u, mut d) = (f.u, f.d);
        agee_turner_update(&mut u, &mut d, 1.0, &Vector3::new(1.0, 0.0, 1.0)).unwrap();
        let rec = crate::ud::factor::reconstruct(&u, &d);
        let e = Vector3::new(1.0, 0.0, 1.0);
        assert!((rec - (m + e * e.transpose())).norm() < 1e-14);
    }
}
