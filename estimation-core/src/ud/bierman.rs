//! Bierman's scalar measurement update of the UD factors.
//!
//! ## Algorithm
//! For one scalar measurement `z = h x + v`, `v ~ N(0, r)`, `r > 0`, with `P(−) = U D Uᵀ`
//! (Bierman 1977, *Factorization Methods for Discrete Sequential Estimation*, §V.3;
//! Grewal & Andrews, *Kalman Filtering*, §6.5):
//!
//! $$ f = U^\top h^\top,\quad v_j = d_j f_j,\quad \alpha_0 = r,\quad
//!    \alpha_j = \alpha_{j-1} + f_j v_j, $$
//! $$ \bar d_j = d_j\,\alpha_{j-1}/\alpha_j,\quad \lambda_j = -f_j/\alpha_{j-1},\quad
//!    \bar U_{ij} = U_{ij} + b_i \lambda_j,\quad b_i \leftarrow b_i + U_{ij} v_j\ (i<j),
//!    \quad b_j = v_j, $$
//!
//! and the gain is `K = b / α_n`, where `α_n = h P(−) hᵀ + r` is the innovation variance.
//! No matrix is inverted: the only division is by the `α_j ≥ r > 0`. Because every
//! `\bar d_j` is a product of non-negative numbers, `D` stays non-negative whatever the
//! round-off: this is the property the covariance forms lack.

use crate::linalg::kernels;
use crate::{EstimationError, Real, Result};
use nalgebra::{DefaultAllocator, Dim, OMatrix, OVector, allocator::Allocator};

/// Applies one scalar update in place to the estimate `x` and the factors `(u, d)`.
///
/// `h` is the measurement row (as a column vector `hᵀ`), `r` the noise variance (must be
/// positive and finite) and `nu` the innovation `z − h x̂(−)`. Returns the innovation
/// variance `α = h P(−) hᵀ + r`. On error nothing is modified.
pub fn bierman_update<T: Real, N: Dim>(
    x: &mut OVector<T, N>,
    u: &mut OMatrix<T, N, N>,
    d: &mut OVector<T, N>,
    h: &OVector<T, N>,
    r: T,
    nu: T,
) -> Result<T>
where
    DefaultAllocator: Allocator<N, N> + Allocator<N>,
{
    if !r.is_finite() || r <= T::zero() {
        return Err(EstimationError::NotPositiveDefinite {
            what: "measurement noise variance r",
            index: 0,
            pivot: r.to_f64_lossless(),
        });
    }
    let n = d.nrows();
    // f = Uᵀ hᵀ (U unit upper triangular): f_j = h_j + U[0..j, j] · h[0..j]
    let mut f = h.clone();
    let (u_s, h_s) = (u.as_mut_slice(), h.as_slice());
    for (j, fj) in f.iter_mut().enumerate() {
        let column = &u_s[j * n..j * n + j];
        *fj = h_s[j] + kernels::dot(column, &h_s[..j]);
    }
    let mut b = f.clone();
    let (b_s, d_s) = (b.as_mut_slice(), d.as_mut_slice());
    let mut alpha = r;
    for j in 0..n {
        let fj = f[j];
        let vj = d_s[j] * fj;
        let alpha_prev = alpha;
        alpha += fj * vj;
        d_s[j] *= alpha_prev / alpha;
        let lambda = -fj / alpha_prev;
        // Ū[0..j, j] = U[0..j, j] + λ b[0..j];  b[0..j] += U[0..j, j] v_j (old U)
        let column = &mut u_s[j * n..j * n + j];
        for (uij, bi) in column.iter_mut().zip(b_s[..j].iter_mut()) {
            let old = *uij;
            *uij = kernels::mul_add(*bi, lambda, old);
            *bi = kernels::mul_add(old, vj, *bi);
        }
        b_s[j] = vj;
    }
    // K = b / α, x̂(+) = x̂(−) + K ν
    let scale = nu / alpha;
    for (xi, &bi) in x.iter_mut().zip(b_s.iter()) {
        *xi = kernels::mul_add(bi, scale, *xi);
    }
    Ok(alpha)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ud::UdFactors;
    use nalgebra::{Matrix3, Vector3};

    #[test]
    fn matches_the_scalar_kalman_update() {
        let p = Matrix3::new(4.0, 1.0, 0.5, 1.0, 3.0, -0.2, 0.5, -0.2, 2.0);
        let h = Vector3::new(1.0, -2.0, 0.5);
        let (r, nu) = (0.7f64, 0.3);
        let f = UdFactors::factor(&p, "P").unwrap();
        let (mut u, mut d, mut x) = (f.u, f.d, Vector3::new(1.0, 2.0, 3.0));
        let alpha = bierman_update(&mut x, &mut u, &mut d, &h, r, nu).unwrap();
        let s = (h.transpose() * p * h)[0] + r;
        let k = p * h / s;
        let p_plus = p - k * (p * h).transpose();
        assert!((alpha - s).abs() < 1e-14);
        assert!((x - (Vector3::new(1.0, 2.0, 3.0) + k * nu)).norm() < 1e-14);
        let rec = crate::ud::factor::reconstruct(&u, &d);
        assert!((rec - p_plus).norm() < 1e-14);
    }
}
