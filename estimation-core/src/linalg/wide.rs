//! Tiles of the covariance products on explicit 512-bit vectors, for `f64` in the AVX-512
//! clone of [`dispatch`](super::dispatch).
//!
//! The portable tile of [`tiled`](super::tiled) holds a tile column of 8 `f64` as an array
//! and leaves the vectors to LLVM. With `-C target-cpu=native` on a CPU whose tuning prefers
//! 256-bit vectors (Intel's server cores since Skylake-SP), LLVM splits every such column
//! into two 256-bit halves even in the AVX-512 clone: twice the instructions per
//! multiply-add, and the fused native build ends up slower per element than it could be.
//! Here a tile column is one `__m512d`, whatever the tuning.
//!
//! **Same bits as the portable tile.** Each lane does what the portable tile does to its
//! element, in the same order: the initial term, then one `x · b + acc` per inner index, in
//! increasing order, fused when `FMA` (`_mm512_fmadd_pd`, one rounding) and otherwise a
//! multiply then an add (`_mm512_mul_pd`, `_mm512_add_pd`, two roundings; Rust never
//! contracts them). `tiled_tests` checks the dispatched kernels against the untiled ones bit
//! for bit, and on an AVX-512 CPU that runs these tiles.

use super::same_type::{array, array_mut, value};
#[cfg(target_arch = "x86_64")]
use super::same_type::{slice, slice_mut};
#[cfg(target_arch = "x86_64")]
use super::tiled::TILE_ROWS;

/// A proof that the CPU supports AVX-512F: made only by [`Avx512::detect`], after the
/// run-time check. The explicit 512-bit kernels of the UD sweep (`linalg::wide_lanes`) take
/// one, so every intrinsic they reach runs on a CPU that has it (safe by construction).
#[cfg(target_arch = "x86_64")]
#[doc(hidden)]
#[derive(Clone, Copy, Debug)]
pub struct Avx512(());

#[cfg(target_arch = "x86_64")]
impl Avx512 {
    /// `Some` when the CPU supports AVX-512F (the check is cached by `std`).
    pub fn detect() -> Option<Self> {
        std::arch::is_x86_feature_detected!("avx512f").then_some(Self(()))
    }
}

/// No AVX-512 off x86-64: `Option<Avx512>` is always `None`.
#[cfg(not(target_arch = "x86_64"))]
#[doc(hidden)]
#[derive(Clone, Copy, Debug)]
pub enum Avx512 {}

#[cfg(not(target_arch = "x86_64"))]
impl Avx512 {
    /// Always `None`.
    pub fn detect() -> Option<Self> {
        None
    }
}

/// One tile of [`tiled`](super::tiled) on explicit 512-bit vectors when `T` is `f64`: rows
/// `i0 .. i0 + TILE_ROWS` of columns `j0 .. j0 + JB` of `out` (`rows` rows) become
/// `init + Σ_{k < inner} a[i, k] · coef(j, k)`, as [`portable_tile`](super::tiled::portable_tile) computes them. Returns
/// `false` and does nothing for any other type (`f32`, whose 8 rows are one 256-bit vector
/// already, or a user's scalar): the caller then runs the portable tile.
///
/// # Safety
/// The CPU supports AVX-512F (the caller is the AVX-512 clone of the dispatch); the tile
/// lies inside `out`, `init` and `a` (`a` holds `rows × inner` elements).
#[inline(always)]
#[allow(clippy::too_many_arguments)] // operands, sizes and the tile's corner
pub(crate) unsafe fn tile<T: crate::Real, const FMA: bool, const JB: usize>(
    out: &mut [T],
    init: Option<&[T]>,
    a: &[T],
    rows: usize,
    inner: usize,
    i0: usize,
    j0: usize,
    coef: &impl Fn(usize, usize) -> T,
) -> bool {
    #[cfg(target_arch = "x86_64")]
    if let (Some(out), Some(a)) = (slice_mut::<T, f64>(out), slice::<T, f64>(a)) {
        let init = match init {
            None => None,
            Some(c0) => match slice::<T, f64>(c0) {
                Some(c0) => Some(c0),
                None => return false,
            },
        };
        let coef = |j, k| value::<T, f64>(coef(j, k)).unwrap_or(f64::NAN);
        // SAFETY: the caller's contract (AVX-512F, the tile inside the operands)
        unsafe { x86::tile::<FMA, JB>(out, init, a, rows, inner, i0, j0, &coef) };
        return true;
    }
    let _ = (out, init, a, rows, inner, i0, j0, coef);
    false
}

/// One step of the UD sweep's modified Gram–Schmidt pass for a block of 8 rows, on
/// explicit 512-bit vectors (`linalg::wide_lanes`) when `T` is `f64`: `x = w + c · w[pl]`
/// stored into `w`, `a += x · (dk · x[tl])`, with the operations of the portable step in its
/// order (the same bits; fused when the build's arithmetic is). Returns `false` and does
/// nothing for any other type: the caller then runs its portable step.
#[inline(always)]
pub(crate) fn mgs_step<T: crate::Real>(
    wide: Avx512,
    w: &mut [T; 8],
    c: &[T; 8],
    lanes: (usize, usize),
    dk: T,
    a: &mut [T; 8],
) -> bool {
    match (
        array_mut::<T, f64, 8>(w),
        array::<T, f64, 8>(c),
        value::<T, f64>(dk),
        array_mut::<T, f64, 8>(a),
    ) {
        (Some(w), Some(c), Some(dk), Some(a)) => {
            wide.fused8(w, c, lanes, dk, a);
            true
        }
        _ => false,
    }
}

/// `a += x · b` for 8 lanes on explicit 512-bit vectors when `T` is `f64`, as
/// [`mgs_step`]: `false` (nothing done) for any other type.
#[inline(always)]
pub(crate) fn axpy8<T: crate::Real>(wide: Avx512, a: &mut [T; 8], x: &[T; 8], b: T) -> bool {
    match (
        array_mut::<T, f64, 8>(a),
        array::<T, f64, 8>(x),
        value::<T, f64>(b),
    ) {
        (Some(a), Some(x), Some(b)) => {
            wide.axpy8(a, x, b);
            true
        }
        _ => false,
    }
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::TILE_ROWS;
    use core::arch::x86_64::{
        __m512d, _mm512_add_pd, _mm512_fmadd_pd, _mm512_loadu_pd, _mm512_mul_pd, _mm512_set1_pd,
        _mm512_setzero_pd, _mm512_storeu_pd,
    };

    const _: () = assert!(TILE_ROWS == 8, "one __m512d per tile column");

    /// `x · b + acc`: fused when `FMA`, else a multiply then an add (the scalar `fmadd` of
    /// [`tiled`](crate::linalg::tiled), lane by lane).
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn fmadd<const FMA: bool>(x: __m512d, b: __m512d, acc: __m512d) -> __m512d {
        if FMA {
            _mm512_fmadd_pd(x, b, acc)
        } else {
            _mm512_add_pd(_mm512_mul_pd(x, b), acc)
        }
    }

    /// The body of [`tile`](super::tile) for `f64`.
    ///
    /// # Safety
    /// As [`tile`](super::tile).
    #[inline]
    #[target_feature(enable = "avx512f")]
    #[allow(clippy::too_many_arguments)] // operands, sizes and the tile's corner
    pub(super) unsafe fn tile<const FMA: bool, const JB: usize>(
        out: &mut [f64],
        init: Option<&[f64]>,
        a: &[f64],
        rows: usize,
        inner: usize,
        i0: usize,
        j0: usize,
        coef: &impl Fn(usize, usize) -> f64,
    ) {
        let mut acc = [_mm512_setzero_pd(); JB];
        if let Some(c0) = init {
            for (jj, col) in acc.iter_mut().enumerate() {
                let o = i0 + (j0 + jj) * rows;
                let src = &c0[o..o + TILE_ROWS];
                // SAFETY: `src` holds 8 elements (checked by the slice above)
                *col = unsafe { _mm512_loadu_pd(src.as_ptr()) };
            }
        }
        for k in 0..inner {
            // SAFETY: rows i0 .. i0 + 8 of column k < inner of `a` (rows × inner elements)
            let x = unsafe { _mm512_loadu_pd(a.as_ptr().add(i0 + k * rows)) };
            for (jj, col) in acc.iter_mut().enumerate() {
                *col = fmadd::<FMA>(x, _mm512_set1_pd(coef(j0 + jj, k)), *col);
            }
        }
        for (jj, col) in acc.iter().enumerate() {
            let o = i0 + (j0 + jj) * rows;
            let dst = &mut out[o..o + TILE_ROWS];
            // SAFETY: `dst` holds 8 elements (checked by the slice above)
            unsafe { _mm512_storeu_pd(dst.as_mut_ptr(), *col) };
        }
    }
}
