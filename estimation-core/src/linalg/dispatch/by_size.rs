//! The dense kernels compiled **once per matrix size** (generic over the nalgebra
//! dimensions), so that in each SIMD clone the sizes of a `Const<N>` filter are constants:
//! loops over the measurement dimension unroll and no index is checked at run time. The
//! choice of optimized builds (no `debug_assertions`): about 1.5× faster than
//! [`by_type`](super::by_type) at n = 21, at the price of compiling the tiled code for every
//! size a program uses.

use crate::Real;
use crate::linalg::tiled::{self, FMA_STATIC};
use multiversion::target::match_target;
use nalgebra::{DefaultAllocator, Dim, OMatrix, allocator::Allocator};

simd_dispatch! {
/// `Φ P Φᵀ + Q` for symmetric `P`, `Q` (one triangle of the second product, mirrored:
/// exactly symmetric), on the best SIMD target of the CPU.
pub fn congruence_plus<T: Real, N: Dim>(
    phi: &OMatrix<T, N, N>,
    p: &OMatrix<T, N, N>,
    q: &OMatrix<T, N, N>,
) -> OMatrix<T, N, N>
where
    DefaultAllocator: Allocator<N, N>,
{
    let (nd, _) = p.shape_generic();
    let n = nd.value();
    let mut out = OMatrix::<T, N, N>::zeros_generic(nd, nd);
    let mut tmp = OMatrix::<T, N, N>::zeros_generic(nd, nd);
    let (o, t) = (out.as_mut_slice(), tmp.as_mut_slice());
    let (phi, p, q) = (phi.as_slice(), p.as_slice(), q.as_slice());
    // SAFETY: `WIDE` (`true`) only in the AVX-512 clone, which runs on AVX-512F CPUs
    match_target! {
        "x86_64+avx512f" => unsafe { tiled::congruence_plus::<T, FMA_STATIC, true, 8>(o, t, phi, p, q, n) },
        "x86_64+fma" => unsafe { tiled::congruence_plus::<T, FMA_STATIC, false, 4>(o, t, phi, p, q, n) },
        _ => unsafe { tiled::congruence_plus::<T, FMA_STATIC, false, 4>(o, t, phi, p, q, n) },
    }
    out
}
}

simd_dispatch! {
/// The seed's eq. (1) `F = P Hᵀ` and eq. (2) `D = H F + R` (the innovation covariance
/// `S`), on the best SIMD target of the CPU.
pub fn innovation_terms<T: Real, N: Dim, M: Dim>(
    p: &OMatrix<T, N, N>,
    h: &OMatrix<T, M, N>,
    r: &OMatrix<T, M, M>,
) -> (OMatrix<T, N, M>, OMatrix<T, M, M>)
where
    DefaultAllocator: Allocator<N, N> + Allocator<M, N> + Allocator<N, M> + Allocator<M, M>,
{
    let (nd, md) = (p.shape_generic().0, h.shape_generic().0);
    let (n, m) = (nd.value(), md.value());
    let mut pht = OMatrix::<T, N, M>::zeros_generic(nd, md);
    let mut s = OMatrix::<T, M, M>::zeros_generic(md, md);
    let (f, d) = (pht.as_mut_slice(), s.as_mut_slice());
    let (p, h, r) = (p.as_slice(), h.as_slice(), r.as_slice());
    macro_rules! terms {
        ($fma:expr, $wide:literal, $jb:literal) => {{
            // P Hᵀ: column j is Σ_k P[:, k] H[j, k]; then S = R + H (P Hᵀ)
            // SAFETY: `$wide` only in the AVX-512 clone (a CPU with AVX-512F)
            unsafe {
                tiled::gemm_nt::<T, { $fma }, $wide, $jb>(f, None, p, h, n, n, m);
                tiled::gemm_nn::<T, { $fma }, $wide, $jb>(d, Some(r), h, f, m, n, m);
            }
        }};
    }
    match_target! {
        "x86_64+avx512f" => terms!(FMA_STATIC, true, 8),
        "x86_64+fma" => terms!(FMA_STATIC, false, 4),
        _ => terms!(FMA_STATIC, false, 4),
    }
    (pht, s)
}
}

simd_dispatch! {
/// The `O(n² m)` Joseph update `P(+) = (I − K H) P (I − K H)ᵀ + K R Kᵀ` for any gain `K`
/// (as [`tiled::joseph_stabilized`]; `pht = P Hᵀ`), on the best SIMD target of the CPU.
pub fn joseph_update<T: Real, N: Dim, M: Dim>(
    p: &OMatrix<T, N, N>,
    k: &OMatrix<T, N, M>,
    h: &OMatrix<T, M, N>,
    r: &OMatrix<T, M, M>,
    pht: &OMatrix<T, N, M>,
) -> OMatrix<T, N, N>
where
    DefaultAllocator: Allocator<N, N> + Allocator<N, M> + Allocator<M, N> + Allocator<M, M>,
{
    let (nd, md) = k.shape_generic();
    let (n, m) = (nd.value(), md.value());
    let mut out = OMatrix::<T, N, N>::zeros_generic(nd, nd);
    let mut m_buf = OMatrix::<T, N, N>::zeros_generic(nd, nd);
    let mut kr = OMatrix::<T, N, M>::zeros_generic(nd, md);
    let mut w_buf = OMatrix::<T, N, M>::zeros_generic(nd, md);
    let (o, mb, krb, wb) = (
        out.as_mut_slice(),
        m_buf.as_mut_slice(),
        kr.as_mut_slice(),
        w_buf.as_mut_slice(),
    );
    let (p, k, pht, h, r) = (p.as_slice(), k.as_slice(), pht.as_slice(), h.as_slice(), r.as_slice());
    // SAFETY: `WIDE` (`true`) only in the AVX-512 clone, which runs on AVX-512F CPUs
    match_target! {
        "x86_64+avx512f" => unsafe { tiled::joseph_stabilized::<T, FMA_STATIC, true, 8>(o, mb, krb, wb, p, k, pht, h, r, n, m) },
        "x86_64+fma" => unsafe { tiled::joseph_stabilized::<T, FMA_STATIC, false, 4>(o, mb, krb, wb, p, k, pht, h, r, n, m) },
        _ => unsafe { tiled::joseph_stabilized::<T, FMA_STATIC, false, 4>(o, mb, krb, wb, p, k, pht, h, r, n, m) },
    }
    out
}
}

simd_dispatch! {
/// The gain `K = P Hᵀ S⁻¹` from `pht = P Hᵀ` and the Cholesky factor `l` of `S = L Lᵀ`, by
/// two triangular solves (no inverse; [`tiled::right_solve_cholesky`]), on the best SIMD
/// target of the CPU. `l` must have a positive diagonal.
pub fn cholesky_gain<T: Real, N: Dim, M: Dim>(
    pht: &OMatrix<T, N, M>,
    l: &OMatrix<T, M, M>,
) -> OMatrix<T, N, M>
where
    DefaultAllocator: Allocator<N, M> + Allocator<M, M>,
{
    let (nd, md) = pht.shape_generic();
    let (n, m) = (nd.value(), md.value());
    let mut k = OMatrix::<T, N, M>::zeros_generic(nd, md);
    let (o, b, l) = (k.as_mut_slice(), pht.as_slice(), l.as_slice());
    match_target! {
        "x86_64+avx512f" => tiled::right_solve_cholesky::<T, FMA_STATIC>(o, b, l, n, m),
        "x86_64+fma" => tiled::right_solve_cholesky::<T, FMA_STATIC>(o, b, l, n, m),
        _ => tiled::right_solve_cholesky::<T, FMA_STATIC>(o, b, l, n, m),
    }
    k
}
}
