//! The dense kernels compiled **once per float type** (`f32`, `f64`) on column-major
//! slices with run-time sizes: the choice of the test profile (`debug_assertions`), where
//! compile time matters more than speed. A filter of a new size only instantiates the thin
//! matrix wrappers at the end of this file, never the tiled code and its SIMD clones.

// optimized builds call `by_size` instead
#![cfg_attr(not(debug_assertions), allow(dead_code))]

use crate::Real;
use nalgebra::{DefaultAllocator, Dim, OMatrix, allocator::Allocator};
/// The dense kernels of the covariance filter on column-major slices, compiled **once per
/// float type** in this crate (not generic over the matrix size, so a downstream crate or a
/// test that uses a new `Const<N>` only instantiates the thin matrix wrappers of this module,
/// never the tiled code and its three SIMD clones again). Implemented for `f32` and `f64`;
/// sealed (a supertrait of [`Real`]).
#[doc(hidden)]
pub trait DenseKernels: Copy + sealed::Sealed {
    /// `out = Φ P Φᵀ + Q` (`n × n`; `tmp` is `n × n` scratch).
    fn congruence_plus(
        out: &mut [Self],
        tmp: &mut [Self],
        phi: &[Self],
        p: &[Self],
        q: &[Self],
        n: usize,
    );
    /// `pht = P Hᵀ` (`n × m`) and `s = H P Hᵀ + R` (`m × m`).
    #[allow(clippy::too_many_arguments)] // operands, outputs and sizes
    fn innovation_terms(
        pht: &mut [Self],
        s: &mut [Self],
        p: &[Self],
        h: &[Self],
        r: &[Self],
        n: usize,
        m: usize,
    );
    /// The Joseph update into `out` (`n × n`); `m_buf` (`n × n`), `kr` and `w_buf`
    /// (`n × m`) are scratch.
    #[allow(clippy::too_many_arguments)] // operands, scratch and sizes
    fn joseph_update(
        out: &mut [Self],
        m_buf: &mut [Self],
        kr: &mut [Self],
        w_buf: &mut [Self],
        operands: JosephOperands<'_, Self>,
        n: usize,
        m: usize,
    );
    /// `out = b (L Lᵀ)⁻¹` (`n × m`) for the lower-triangular Cholesky factor `l` (`m × m`).
    fn cholesky_gain(out: &mut [Self], b: &[Self], l: &[Self], n: usize, m: usize);
}

/// The inputs of the Joseph update `P(+) = (I − K H) P (I − K H)ᵀ + K R Kᵀ` as column-major
/// slices (`pht = P Hᵀ`).
#[doc(hidden)]
#[derive(Clone, Copy, Debug)]
pub struct JosephOperands<'a, T> {
    /// `P` (`n × n`).
    pub p: &'a [T],
    /// The gain `K` (`n × m`).
    pub k: &'a [T],
    /// `P Hᵀ` (`n × m`).
    pub pht: &'a [T],
    /// `H` (`m × n`).
    pub h: &'a [T],
    /// `R` (`m × m`).
    pub r: &'a [T],
}

mod sealed {
    pub trait Sealed {}
    impl Sealed for f32 {}
    impl Sealed for f64 {}
}

/// The dispatched, non-generic kernels of one float type (a module per type).
macro_rules! dense_kernels {
    ($t:ty, $module:ident) => {
        mod $module {
            use crate::linalg::tiled::{self, FMA_STATIC};
            use super::JosephOperands;
            use multiversion::target::match_target;

            simd_dispatch! {
            #[inline(never)]
            pub(super) fn congruence_plus(
                o: &mut [$t], t: &mut [$t], phi: &[$t], p: &[$t], q: &[$t], n: usize,
            ) {
                // SAFETY: `WIDE` (`true`) only in the AVX-512 clone, which runs on AVX-512F CPUs
                match_target! {
                    "x86_64+avx512f" => unsafe { tiled::congruence_plus::<$t, FMA_STATIC, true, 8>(o, t, phi, p, q, n) },
                    "x86_64+fma" => unsafe { tiled::congruence_plus::<$t, FMA_STATIC, false, 4>(o, t, phi, p, q, n) },
                    _ => unsafe { tiled::congruence_plus::<$t, FMA_STATIC, false, 4>(o, t, phi, p, q, n) },
                }
            }
            }

            simd_dispatch! {
            #[inline(never)]
            pub(super) fn innovation_terms(
                f: &mut [$t], d: &mut [$t], p: &[$t], h: &[$t], r: &[$t], n: usize, m: usize,
            ) {
                // P Hᵀ: column j is Σ_k P[:, k] H[j, k]; then S = R + H (P Hᵀ)
                macro_rules! terms {
                    ($fma:expr, $wide:literal, $jb:literal) => {{
                        // SAFETY: `$wide` only in the AVX-512 clone (a CPU with AVX-512F)
                        unsafe {
                            tiled::gemm_nt::<$t, { $fma }, $wide, $jb>(f, None, p, h, n, n, m);
                            tiled::gemm_nn::<$t, { $fma }, $wide, $jb>(d, Some(r), h, f, m, n, m);
                        }
                    }};
                }
                match_target! {
                    "x86_64+avx512f" => terms!(FMA_STATIC, true, 8),
                    "x86_64+fma" => terms!(FMA_STATIC, false, 4),
                    _ => terms!(FMA_STATIC, false, 4),
                }
            }
            }

            simd_dispatch! {
            #[inline(never)]
            pub(super) fn joseph_update(
                o: &mut [$t], mb: &mut [$t], kr: &mut [$t], wb: &mut [$t],
                x: JosephOperands<'_, $t>, n: usize, m: usize,
            ) {
                let JosephOperands { p, k, pht, h, r } = x;
                // SAFETY: `WIDE` (`true`) only in the AVX-512 clone, which runs on AVX-512F CPUs
                match_target! {
                    "x86_64+avx512f" => unsafe { tiled::joseph_stabilized::<$t, FMA_STATIC, true, 8>(o, mb, kr, wb, p, k, pht, h, r, n, m) },
                    "x86_64+fma" => unsafe { tiled::joseph_stabilized::<$t, FMA_STATIC, false, 4>(o, mb, kr, wb, p, k, pht, h, r, n, m) },
                    _ => unsafe { tiled::joseph_stabilized::<$t, FMA_STATIC, false, 4>(o, mb, kr, wb, p, k, pht, h, r, n, m) },
                }
            }
            }

            simd_dispatch! {
            #[inline(never)]
            pub(super) fn cholesky_gain(o: &mut [$t], b: &[$t], l: &[$t], n: usize, m: usize) {
                match_target! {
                    "x86_64+fma" => tiled::right_solve_cholesky::<$t, FMA_STATIC>(o, b, l, n, m),
                    _ => tiled::right_solve_cholesky::<$t, FMA_STATIC>(o, b, l, n, m),
                }
            }
            }
        }

        impl DenseKernels for $t {
            #[inline]
            fn congruence_plus(out: &mut [Self], tmp: &mut [Self], phi: &[Self], p: &[Self], q: &[Self], n: usize) {
                $module::congruence_plus(out, tmp, phi, p, q, n)
            }
            #[inline]
            fn innovation_terms(pht: &mut [Self], s: &mut [Self], p: &[Self], h: &[Self], r: &[Self], n: usize, m: usize) {
                $module::innovation_terms(pht, s, p, h, r, n, m)
            }
            #[inline]
            fn joseph_update(
                out: &mut [Self],
                m_buf: &mut [Self],
                kr: &mut [Self],
                w_buf: &mut [Self],
                operands: JosephOperands<'_, Self>,
                n: usize,
                m: usize,
            ) {
                $module::joseph_update(out, m_buf, kr, w_buf, operands, n, m)
            }
            #[inline]
            fn cholesky_gain(out: &mut [Self], b: &[Self], l: &[Self], n: usize, m: usize) {
                $module::cholesky_gain(out, b, l, n, m)
            }
        }
    };
}

dense_kernels!(f64, kernels_f64);
dense_kernels!(f32, kernels_f32);

/// `Φ P Φᵀ + Q` for symmetric `P`, `Q` (one triangle of the second product, mirrored:
/// exactly symmetric), on the best SIMD target of the CPU.
pub fn congruence_plus<T: Real + DenseKernels, N: Dim>(
    phi: &OMatrix<T, N, N>,
    p: &OMatrix<T, N, N>,
    q: &OMatrix<T, N, N>,
) -> OMatrix<T, N, N>
where
    DefaultAllocator: Allocator<N, N>,
{
    let (nd, _) = p.shape_generic();
    let mut out = OMatrix::<T, N, N>::zeros_generic(nd, nd);
    let mut tmp = OMatrix::<T, N, N>::zeros_generic(nd, nd);
    T::congruence_plus(
        out.as_mut_slice(),
        tmp.as_mut_slice(),
        phi.as_slice(),
        p.as_slice(),
        q.as_slice(),
        nd.value(),
    );
    out
}

/// The seed's eq. (1) `F = P Hᵀ` and eq. (2) `D = H F + R` (the innovation covariance
/// `S`), on the best SIMD target of the CPU.
pub fn innovation_terms<T: Real + DenseKernels, N: Dim, M: Dim>(
    p: &OMatrix<T, N, N>,
    h: &OMatrix<T, M, N>,
    r: &OMatrix<T, M, M>,
) -> (OMatrix<T, N, M>, OMatrix<T, M, M>)
where
    DefaultAllocator: Allocator<N, N> + Allocator<M, N> + Allocator<N, M> + Allocator<M, M>,
{
    let (nd, md) = (p.shape_generic().0, h.shape_generic().0);
    let mut pht = OMatrix::<T, N, M>::zeros_generic(nd, md);
    let mut s = OMatrix::<T, M, M>::zeros_generic(md, md);
    T::innovation_terms(
        pht.as_mut_slice(),
        s.as_mut_slice(),
        p.as_slice(),
        h.as_slice(),
        r.as_slice(),
        nd.value(),
        md.value(),
    );
    (pht, s)
}

/// The `O(n² m)` Joseph update `P(+) = (I − K H) P (I − K H)ᵀ + K R Kᵀ` for any gain `K`
/// (as [`tiled::joseph_stabilized`](crate::linalg::tiled::joseph_stabilized); `pht = P Hᵀ`), on the best SIMD target of the CPU.
pub fn joseph_update<T: Real + DenseKernels, N: Dim, M: Dim>(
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
    let mut out = OMatrix::<T, N, N>::zeros_generic(nd, nd);
    let mut m_buf = OMatrix::<T, N, N>::zeros_generic(nd, nd);
    let mut kr = OMatrix::<T, N, M>::zeros_generic(nd, md);
    let mut w_buf = OMatrix::<T, N, M>::zeros_generic(nd, md);
    let operands = JosephOperands {
        p: p.as_slice(),
        k: k.as_slice(),
        pht: pht.as_slice(),
        h: h.as_slice(),
        r: r.as_slice(),
    };
    T::joseph_update(
        out.as_mut_slice(),
        m_buf.as_mut_slice(),
        kr.as_mut_slice(),
        w_buf.as_mut_slice(),
        operands,
        nd.value(),
        md.value(),
    );
    out
}

/// The gain `K = P Hᵀ S⁻¹` from `pht = P Hᵀ` and the Cholesky factor `l` of `S = L Lᵀ`, by
/// two triangular solves (no inverse; [`tiled::right_solve_cholesky`](crate::linalg::tiled::right_solve_cholesky)), on the best SIMD
/// target of the CPU. `l` must have a positive diagonal.
pub fn cholesky_gain<T: Real + DenseKernels, N: Dim, M: Dim>(
    pht: &OMatrix<T, N, M>,
    l: &OMatrix<T, M, M>,
) -> OMatrix<T, N, M>
where
    DefaultAllocator: Allocator<N, M> + Allocator<M, M>,
{
    let (nd, md) = pht.shape_generic();
    let mut k = OMatrix::<T, N, M>::zeros_generic(nd, md);
    T::cholesky_gain(
        k.as_mut_slice(),
        pht.as_slice(),
        l.as_slice(),
        nd.value(),
        md.value(),
    );
    k
}
