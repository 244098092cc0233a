//! The innovation covariance `S = H U D Uᵀ Hᵀ + R` from the UD factors (for the report).
//!
//! `F = H U` (`m × n`) is formed a column at a time, `F[:, j] = H[:, j] + Σ_{l<j} H[:, l]
//! U_lj` (`U` unit upper triangular), then `S = R + F D Fᵀ`. With `m ≤ 8` (the usual
//! measurement) a column of `F` is one vector of 8 lanes (the rows of `H` padded with
//! zeros), so both products are vector multiply-adds with a broadcast scalar, on the best
//! SIMD target of the CPU; a larger `m` runs the same sums with run-time lengths.

use crate::Real;
use crate::linalg::tiled::{FMA_STATIC, fmadd};

/// Lanes of one padded column of `F` (the `m ≤ LANES` fast path).
const LANES: usize = 8;

crate::linalg::dispatch::simd_dispatch! {
/// Writes `S = R + H U D Uᵀ Hᵀ` into `s` (`m × m`, column-major, exactly symmetric: the
/// upper triangle mirrored); `u` is `n × n`, `h` and `r` column-major.
fn dispatched<T: Real>(u: &[T], d: &[T], h: &[T], r: &[T], s: &mut [T], buf: &mut [T]) {
    // the build's arithmetic in every clone (the clones differ in vector width only)
    body::<T, FMA_STATIC>(u, d, h, r, s, buf)
}
}

/// Writes `S = R + H U D Uᵀ Hᵀ` into `s` (as the dispatched kernel), with `buf` as the
/// scratch (kept by the caller between calls; resized, zeroed, when the sizes change).
pub(super) fn innovation_covariance<T: Real>(
    u: &[T],
    d: &[T],
    h: &[T],
    r: &[T],
    s: &mut [T],
    buf: &mut Vec<T>,
) {
    let (n, m) = (d.len(), r.len().isqrt());
    let ld = if m <= LANES { LANES } else { m };
    let len = 2 * ld * n + ld;
    if buf.len() != len {
        buf.clear();
        buf.resize(len, T::zero());
    }
    dispatched(u, d, h, r, s, buf)
}

/// [`innovation_covariance`] for one arithmetic (`FMA`: fused multiply-adds).
#[inline(always)]
fn body<T: Real, const FMA: bool>(u: &[T], d: &[T], h: &[T], r: &[T], s: &mut [T], buf: &mut [T]) {
    let m = r.len().isqrt();
    if m <= LANES {
        products::<T, FMA, LANES>(u, d, h, r, s, m, buf);
    } else {
        products::<T, FMA, 0>(u, d, h, r, s, m, buf);
    }
}

/// The two products with the columns of `F` padded to `L` rows (`L = 0`: to `m`, a
/// run-time length).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn products<T: Real, const FMA: bool, const L: usize>(
    u: &[T],
    d: &[T],
    h: &[T],
    r: &[T],
    s: &mut [T],
    m: usize,
    buf: &mut [T],
) {
    let n = d.len();
    let ld = if L > 0 { L } else { m };
    // H padded to the stride ld (padding rows zero: written by no one), and F = H U:
    // F[:, j] = H[:, j] + Σ_{l<j} H[:, l] U_lj
    let (hp, rest) = buf.split_at_mut(ld * n);
    let (f, a) = rest.split_at_mut(ld * n);
    for (j, col) in hp.chunks_exact_mut(ld).enumerate() {
        col[..m].copy_from_slice(&h[j * m..(j + 1) * m]);
    }
    f.copy_from_slice(hp);
    if L > 0 {
        // the same sums, accumulated in registers (an array of L lanes), not through memory
        for (j, col) in f.chunks_exact_mut(L).enumerate() {
            let mut acc = [T::zero(); L];
            acc.copy_from_slice(col);
            for (src, &ulj) in hp.chunks_exact(L).zip(&u[j * n..j * n + j]) {
                for (o, &x) in acc.iter_mut().zip(src) {
                    *o = fmadd::<T, FMA>(x, ulj, *o);
                }
            }
            col.copy_from_slice(&acc);
        }
    } else {
        for (j, col) in f.chunks_exact_mut(ld).enumerate() {
            for (src, &ulj) in hp.chunks_exact(ld).zip(&u[j * n..j * n + j]) {
                for (o, &x) in col.iter_mut().zip(src) {
                    *o = fmadd::<T, FMA>(x, ulj, *o);
                }
            }
        }
    }
    // S = R + F D Fᵀ, column k: Σ_j F[:, j] (d_j F[k, j]); the upper triangle, mirrored
    for k in 0..m {
        if L > 0 {
            let mut acc = [T::zero(); L];
            for (col, &dj) in f.chunks_exact(L).zip(d) {
                let c = dj * col[k];
                for (o, &x) in acc.iter_mut().zip(col) {
                    *o = fmadd::<T, FMA>(x, c, *o);
                }
            }
            a.copy_from_slice(&acc);
        } else {
            a.fill(T::zero());
            for (col, &dj) in f.chunks_exact(ld).zip(d) {
                let c = dj * col[k];
                for (o, &x) in a.iter_mut().zip(col) {
                    *o = fmadd::<T, FMA>(x, c, *o);
                }
            }
        }
        for i in 0..=k {
            let v = r[i + k * m] + a[i];
            s[i + k * m] = v;
            s[k + i * m] = v;
        }
    }
}
