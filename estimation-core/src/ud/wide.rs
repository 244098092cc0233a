//! The UD kernels' `a += x · b` over the lanes of one block ([`axpy_lanes`]): explicit
//! 512-bit vectors in the AVX-512 clone for `f64` ([`crate::linalg::wide::axpy8`]), the
//! portable loop otherwise.

use crate::Real;
use crate::linalg::tiled::{FMA_STATIC, fmadd};
pub(crate) use crate::linalg::wide::Avx512;

/// `a += x · b` over `L` lanes, for the UD kernels (the sweep's tile products, `Φ U`, the
/// report's `S`): for `f64` with `wide` (the AVX-512 clone, `L = 8`), one 512-bit
/// multiply-add through [`axpy8`](crate::linalg::wide::axpy8), else the portable loop (the
/// same operations: the same bits). Explicit, because LLVM's vectorization of the portable
/// loop depends on the surrounding code: a change elsewhere in the crate can turn it into
/// scalar multiply-adds in `S` and double its time.
#[inline(always)]
pub(super) fn axpy_lanes<T: Real, const FMA: bool, const L: usize>(
    a: &mut [T; L],
    x: &[T],
    b: T,
    wide: Option<Avx512>,
) {
    if let Some(wide) = wide.filter(|_| FMA == FMA_STATIC)
        && let (Ok(a8), Ok(x8)) = (<&mut [T; 8]>::try_from(&mut a[..]), <&[T; 8]>::try_from(x))
        && crate::linalg::wide::axpy8(wide, a8, x8, b)
    {
        return;
    }
    for (o, &xl) in a.iter_mut().zip(x) {
        *o = fmadd::<T, FMA>(xl, b, *o);
    }
}
