//! The innovation covariance `S = H U D Uᵀ Hᵀ + R` from the UD factors (for the report).
//!
//! `F = H U` (`m × n`) is formed a column at a time, `F[:, j] = H[:, j] + Σ_{l<j} H[:, l]
//! U_lj` (`U` unit upper triangular), then `S = R + F D Fᵀ`. With `m ≤ 8` (the usual
//! measurement) a column of `F` is one vector of 8 lanes (the rows of `H` padded with
//! zeros), so both products are vector multiply-adds with a broadcast scalar, on the best
//! SIMD target of the CPU, two columns of `F` and four of `S` at a time (independent
//! chains: one column alone is a chain of `n` dependent multiply-adds); a larger `m` runs
//! the same sums with run-time lengths. Every element's sum is in the same order either way.

use super::columns::pad_columns;
use super::wide::{Avx512, axpy_lanes};
use crate::Real;
use crate::linalg::tiled::{FMA_STATIC, fmadd};

/// Lanes of one padded column of `F` (the `m ≤ LANES` fast path).
const LANES: usize = 8;

crate::linalg::dispatch::simd_dispatch! {
/// Writes `S = R + H U D Uᵀ Hᵀ` into `s` (`m × m`, column-major, exactly symmetric: the
/// upper triangle mirrored); `u` is `n × n`, `h` and `r` column-major.
#[allow(clippy::too_many_arguments)] // the operands and the scratch
fn dispatched<T: Real>(u: &[T], d: &[T], h: &[T], r: &[T], s: &mut [T], buf: &mut [T], h_kept: bool) {
    // the build's arithmetic in every clone (the clones differ in vector width only); the
    // AVX-512 clone sums f64 columns of 8 lanes in explicit 512-bit vectors (same bits)
    let wide = multiversion::target::match_target! {
        "x86_64+avx512f" => Avx512::detect(),
        _ => None,
    };
    body::<T, FMA_STATIC>(u, d, h, r, s, buf, h_kept, wide)
}
}

/// Writes `S = R + H U D Uᵀ Hᵀ` into `s` (as the dispatched kernel), with `buf` as the
/// scratch (kept by the caller between calls; resized, zeroed, when the sizes change).
/// `same_h`: the caller knows that `h` is the `H` of the previous call with this `buf`
/// (then its padded copy there is reused).
pub(super) fn innovation_covariance<T: Real>(
    u: &[T],
    d: &[T],
    h: &[T],
    r: &[T],
    s: &mut [T],
    buf: &mut Vec<T>,
    same_h: bool,
) {
    let (n, m) = (d.len(), r.len().isqrt());
    let ld = if m <= LANES { LANES } else { m };
    let len = 2 * ld * n + ld;
    let mut h_kept = same_h;
    if buf.len() != len {
        buf.clear();
        buf.resize(len, T::zero());
        h_kept = false;
    }
    dispatched(u, d, h, r, s, buf, h_kept)
}

/// [`innovation_covariance`] for one arithmetic (`FMA`: fused multiply-adds).
#[inline(always)]
#[allow(clippy::too_many_arguments)] // the operands and the scratch
fn body<T: Real, const FMA: bool>(
    u: &[T],
    d: &[T],
    h: &[T],
    r: &[T],
    s: &mut [T],
    buf: &mut [T],
    h_kept: bool,
    wide: Option<Avx512>,
) {
    let m = r.len().isqrt();
    if m <= LANES {
        products::<T, FMA, LANES>(u, d, h, r, s, m, buf, h_kept, wide);
    } else {
        products::<T, FMA, 0>(u, d, h, r, s, m, buf, h_kept, wide);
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
    h_kept: bool,
    wide: Option<Avx512>,
) {
    let n = d.len();
    let ld = if L > 0 { L } else { m };
    // H padded to the stride ld (padding rows zero: written by no one), and F = H U:
    // F[:, j] = H[:, j] + Σ_{l<j} H[:, l] U_lj
    let (hp, rest) = buf.split_at_mut(ld * n);
    let (f, a) = rest.split_at_mut(ld * n);
    if !h_kept {
        pad_columns(hp, h, m, ld);
    }
    if L > 0 {
        // the same sums, accumulated in registers (an array of L lanes), not through memory,
        // two columns at a time (two independent chains sharing the loads of H)
        for (jp, cols) in f.chunks_mut(2 * L).enumerate() {
            let j = 2 * jp;
            let mut acc = [[T::zero(); L]; 2];
            for (a, col) in acc.iter_mut().zip(hp[j * L..].chunks_exact(L)) {
                a.copy_from_slice(col);
            }
            let next = (j + 1 < n).then(|| &u[(j + 1) * n..(j + 1) * n + j + 1]);
            for (l, src) in hp.chunks_exact(L).take(j).enumerate() {
                axpy_lanes::<T, FMA, L>(&mut acc[0], src, u[l + j * n], wide);
                if let Some(un) = next {
                    axpy_lanes::<T, FMA, L>(&mut acc[1], src, un[l], wide);
                }
            }
            if let Some(un) = next {
                // the last term of column j + 1: H[:, j] U_{j, j+1}
                axpy_lanes::<T, FMA, L>(&mut acc[1], &hp[j * L..(j + 1) * L], un[j], wide);
            }
            for (a, col) in acc.iter().zip(cols.chunks_exact_mut(L)) {
                col.copy_from_slice(a);
            }
        }
    } else {
        f.copy_from_slice(hp);
        for (j, col) in f.chunks_exact_mut(ld).enumerate() {
            for (src, &ulj) in hp.chunks_exact(ld).zip(&u[j * n..j * n + j]) {
                for (o, &x) in col.iter_mut().zip(src) {
                    *o = fmadd::<T, FMA>(x, ulj, *o);
                }
            }
        }
    }
    // S = R + F D Fᵀ, column k: Σ_j F[:, j] (d_j F[k, j]); the upper triangle, mirrored
    if L > 0 {
        // KB columns of S at a time: KB independent chains sharing the loads of F
        const KB: usize = 4;
        for k0 in (0..m).step_by(KB) {
            let mut acc = [[T::zero(); L]; KB];
            for (col, &dj) in f.chunks_exact(L).zip(d) {
                for (kk, a) in acc.iter_mut().enumerate() {
                    // k0 + kk < L: m ≤ L and L a multiple of KB (padding rows of F are zero)
                    axpy_lanes::<T, FMA, L>(a, col, dj * col[(k0 + kk) % L], wide);
                }
            }
            for (kk, a) in acc.iter().enumerate().take(m - k0) {
                let k = k0 + kk;
                for i in 0..=k {
                    let v = r[i + k * m] + a[i];
                    s[i + k * m] = v;
                    s[k + i * m] = v;
                }
            }
        }
        return;
    }
    for k in 0..m {
        a.fill(T::zero());
        for (col, &dj) in f.chunks_exact(ld).zip(d) {
            let c = dj * col[k];
            for (o, &x) in a.iter_mut().zip(col) {
                *o = fmadd::<T, FMA>(x, c, *o);
            }
        }
        for i in 0..=k {
            let v = r[i + k * m] + a[i];
            s[i + k * m] = v;
            s[k + i * m] = v;
        }
    }
}
