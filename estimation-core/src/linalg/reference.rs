//! The dense steps of the covariance filters as the plain nalgebra expressions of their
//! equations: the reference that the fast kernels of `linalg::dispatch` must
//! match, and the path of every [`Real`] other than `f32` and `f64` (a double-double, say).
//!
//! Each function has the signature and the contract of its namesake in
//! [`steps`](super::steps); the results agree with the fast kernels to round-off (tested to
//! ≤ 1e-13 relative on every size the fast kernels' tests run).

use crate::Real;
use nalgebra::{DefaultAllocator, Dim, OMatrix, allocator::Allocator};

/// `(A + Aᵀ) / 2`: the exactly symmetric matrix nearest to `a`.
fn symmetric<T: Real, N: Dim>(a: OMatrix<T, N, N>) -> OMatrix<T, N, N>
where
    DefaultAllocator: Allocator<N, N>,
{
    let half = T::of(0.5);
    (&a + a.transpose()) * half
}

/// `Φ P Φᵀ + Q` (the covariance time update), symmetrized.
pub fn congruence_plus<T: Real, N: Dim>(
    phi: &OMatrix<T, N, N>,
    p: &OMatrix<T, N, N>,
    q: &OMatrix<T, N, N>,
) -> OMatrix<T, N, N>
where
    DefaultAllocator: Allocator<N, N>,
{
    symmetric(phi * p * phi.transpose() + q)
}

/// The seed's eq. (1) `F = P Hᵀ` and eq. (2) `D = H F + R` (the innovation covariance `S`).
pub fn innovation_terms<T: Real, N: Dim, M: Dim>(
    p: &OMatrix<T, N, N>,
    h: &OMatrix<T, M, N>,
    r: &OMatrix<T, M, M>,
) -> (OMatrix<T, N, M>, OMatrix<T, M, M>)
where
    DefaultAllocator: Allocator<N, N> + Allocator<M, N> + Allocator<N, M> + Allocator<M, M>,
{
    let pht = p * h.transpose();
    let s = h * &pht + r;
    (pht, s)
}

/// The Joseph update `P(+) = (I − K H) P (I − K H)ᵀ + K R Kᵀ` for any gain `K`, as the
/// textbook congruence (symmetrized). `pht` is not needed here; it is taken so that the
/// signature is that of the fast kernel.
pub fn joseph_update<T: Real, N: Dim, M: Dim>(
    p: &OMatrix<T, N, N>,
    k: &OMatrix<T, N, M>,
    h: &OMatrix<T, M, N>,
    r: &OMatrix<T, M, M>,
    _pht: &OMatrix<T, N, M>,
) -> OMatrix<T, N, N>
where
    DefaultAllocator: Allocator<N, N> + Allocator<N, M> + Allocator<M, N> + Allocator<M, M>,
{
    let (nd, _) = k.shape_generic();
    let a = OMatrix::<T, N, N>::identity_generic(nd, nd) - k * h;
    symmetric(&a * p * a.transpose() + k * r * k.transpose())
}

/// The gain `K = P Hᵀ S⁻¹` from `pht = P Hᵀ` and the lower Cholesky factor `l` of
/// `S = L Lᵀ`: `Kᵀ = L⁻ᵀ (L⁻¹ (P Hᵀ)ᵀ)`, two triangular solves. A zero on the diagonal of `l`
/// (outside the contract) gives a gain of NaN, which the filters' finiteness checks reject.
pub fn cholesky_gain<T: Real, N: Dim, M: Dim>(
    pht: &OMatrix<T, N, M>,
    l: &OMatrix<T, M, M>,
) -> OMatrix<T, N, M>
where
    DefaultAllocator: Allocator<N, M> + Allocator<M, M> + Allocator<M, N>,
{
    l.solve_lower_triangular(&pht.transpose())
        .and_then(|y| l.tr_solve_lower_triangular(&y))
        .map(|kt| kt.transpose())
        .unwrap_or_else(|| pht.map(|_| T::of(f64::NAN)))
}
