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
use crate::linalg::tiled::{FMA_STATIC, fmadd};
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
    let mut scratch = vec![T::zero(); 3 * d.nrows()];
    Ok(scalar_update(
        x.as_mut_slice(),
        u.as_mut_slice(),
        d.as_mut_slice(),
        h.as_slice(),
        r,
        nu,
        &mut scratch,
    ))
}

crate::linalg::dispatch::simd_dispatch! {
/// The body of [`bierman_update`] on slices (`u` column-major `n × n`; `r > 0` checked by
/// the caller; `scratch` at least `3n` long, overwritten), on the best SIMD target of the
/// CPU. Returns `α`.
pub(super) fn scalar_update<T: Real>(
    x: &mut [T],
    u: &mut [T],
    d: &mut [T],
    h: &[T],
    r: T,
    nu: T,
    scratch: &mut [T],
) -> T {
    // the build's arithmetic in every clone (the clones differ in vector width only)
    update_body::<T, FMA_STATIC>(x, u, d, h, r, nu, scratch)
}
}

/// [`scalar_update`] for one arithmetic (`FMA`: fused multiply-adds).
#[inline(always)]
fn update_body<T: Real, const FMA: bool>(
    x: &mut [T],
    u: &mut [T],
    d: &mut [T],
    h: &[T],
    r: T,
    nu: T,
    scratch: &mut [T],
) -> T {
    let n = d.len();
    // scratch: f, b, λ (every entry written before it is read)
    let (f, rest) = scratch.split_at_mut(n);
    let (b, rest) = rest.split_at_mut(n);
    let lambda = &mut rest[..n];
    // f = Uᵀ hᵀ (U unit upper triangular): f_j = h_j + U[0..j, j] · h[0..j]
    for (j, fj) in f.iter_mut().enumerate() {
        *fj = h[j] + kernels::dot(&u[j * n..j * n + j], &h[..j]);
    }
    // the scalar recursion first (α is a running sum; the divisions are independent of
    // one another and pipeline): D̄, λ and b_j = v_j
    let mut alpha = r;
    for j in 0..n {
        let vj = d[j] * f[j];
        let alpha_prev = alpha;
        alpha = fmadd::<T, FMA>(f[j], vj, alpha);
        d[j] *= alpha_prev / alpha;
        lambda[j] = -f[j] / alpha_prev;
        b[j] = vj;
    }
    // the columns: Ū[0..j, j] = U[0..j, j] + λ_j b[0..j];  b[0..j] += U[0..j, j] v_j (old U)
    for j in 1..n {
        let (lj, vj) = (lambda[j], b[j]);
        let column = &mut u[j * n..j * n + j];
        for (uij, bi) in column.iter_mut().zip(b[..j].iter_mut()) {
            let old = *uij;
            *uij = fmadd::<T, FMA>(*bi, lj, old);
            *bi = fmadd::<T, FMA>(old, vj, *bi);
        }
    }
    // K = b / α, x̂(+) = x̂(−) + K ν
    let scale = nu / alpha;
    for (xi, &bi) in x.iter_mut().zip(b.iter()) {
        *xi = fmadd::<T, FMA>(bi, scale, *xi);
    }
    alpha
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
