//! Small dense kernels for the covariance filter's inner loops.
//!
//! Every kernel works on column-major slices (nalgebra's storage order) with the sizes passed
//! explicitly, and is `#[inline(always)]`: called from a `Const<N>` filter, the sizes are
//! compile-time constants after inlining, so LLVM unrolls and vectorizes the loops for the
//! exact size; called from a `Dyn` filter, the same code runs with run-time sizes.
//!
//! The loops are written in the one shape LLVM vectorizes well for column-major data:
//! `out[:, j] += a[:, k] · b` (a column axpy with a broadcast scalar), contiguous in the row
//! index. Multiply-adds use a fused multiply-add when the build target has one
//! (`-C target-cpu=native` on any x86-64 since Haswell), and a multiply then an add
//! otherwise (a software `fma` call would be far slower than either).
//!
//! Callers guarantee the slice lengths; the kernels index with `chunks_exact` and
//! sub-slices so that bounds checks vanish once the sizes are known.

use crate::Real;

/// `a · b + c`, fused when the target has an FMA instruction.
#[inline(always)]
pub fn mul_add<T: Real>(a: T, b: T, c: T) -> T {
    if cfg!(target_feature = "fma") {
        a.mul_add(b, c)
    } else {
        a * b + c
    }
}

/// `out[:, 0..cols] (+)= a · bᵀ`-style product: `out = c + a · op(b)` where column `j` of the
/// result is `c[:, j] + Σ_k a[:, k] · coef(j, k)`.
///
/// `a` is `rows × inner`, `out` is `rows × cols`; `coef(j, k)` supplies the `(k, j)` entry of
/// the right factor (so transposed or untransposed right factors share one loop).
#[inline(always)]
fn axpy_product<T: Real>(
    out: &mut [T],
    a: &[T],
    rows: usize,
    inner: usize,
    cols: usize,
    mut coef: impl FnMut(usize, usize) -> T,
) {
    debug_assert_eq!(a.len(), rows * inner);
    debug_assert_eq!(out.len(), rows * cols);
    if rows == 0 {
        return;
    }
    for (j, out_col) in out.chunks_exact_mut(rows).enumerate() {
        for (k, a_col) in a.chunks_exact(rows).enumerate() {
            let b = coef(j, k);
            for (o, &x) in out_col.iter_mut().zip(a_col) {
                *o = mul_add(x, b, *o);
            }
        }
    }
}

/// `out = a · b` for `a` (`r × k`) and `b` (`k × c`), all column-major.
#[inline(always)]
pub fn gemm_nn<T: Real>(out: &mut [T], a: &[T], b: &[T], r: usize, k: usize, c: usize) {
    debug_assert_eq!(b.len(), k * c);
    out.fill(T::zero());
    axpy_product(out, a, r, k, c, |j, l| b[l + j * k]);
}

/// `out += a · b` for `a` (`r × k`) and `b` (`k × c`), all column-major.
#[inline(always)]
pub fn gemm_nn_acc<T: Real>(out: &mut [T], a: &[T], b: &[T], r: usize, k: usize, c: usize) {
    debug_assert_eq!(b.len(), k * c);
    axpy_product(out, a, r, k, c, |j, l| b[l + j * k]);
}

/// `out = c0 + s · a · bᵀ` for `a` (`r × k`), `b` (`c × k`) and `c0` (`r × c`).
///
/// With `s = −1` this is the rank-`k` downdate `c0 − a bᵀ`; with `c0 = 0, s = 1` the
/// product `a bᵀ`.
#[inline(always)]
pub fn gemm_nt_acc<T: Real>(
    out: &mut [T],
    c0: Option<&[T]>,
    s: T,
    a: &[T],
    b: &[T],
    r: usize,
    k: usize,
    c: usize,
) {
    debug_assert_eq!(b.len(), c * k);
    match c0 {
        Some(c0) => out.copy_from_slice(c0),
        None => out.fill(T::zero()),
    }
    axpy_product(out, a, r, k, c, |j, l| s * b[j + l * c]);
}

/// `out = Φ P Φᵀ + Q` for `n × n` matrices, with `P` and `Q` symmetric; `tmp` (`n × n`) is
/// scratch for `Φ P`.
///
/// Only the lower triangle of the second product is computed, column by column from the
/// first row block (of `LANES` rows) that reaches the diagonal, and then mirrored, so the
/// result is exactly symmetric and the second product costs about two thirds of a full one.
#[inline(always)]
pub fn congruence_plus<T: Real>(
    out: &mut [T],
    tmp: &mut [T],
    phi: &[T],
    p: &[T],
    q: &[T],
    n: usize,
) {
    /// Rows per block: one 512-bit vector of f64.
    const LANES: usize = 8;
    debug_assert!(phi.len() == n * n && p.len() == n * n && q.len() == n * n);
    gemm_nn(tmp, phi, p, n, n, n);
    if n == 0 {
        return;
    }
    // out[i, j] = q[i, j] + Σ_k tmp[i, k] Φ[j, k]   for i ≥ start(j)
    for (j, out_col) in out.chunks_exact_mut(n).enumerate() {
        let start = j - j % LANES;
        let q_col = &q[j * n..(j + 1) * n];
        let out_part = &mut out_col[start..];
        out_part.copy_from_slice(&q_col[start..]);
        for (k, t_col) in tmp.chunks_exact(n).enumerate() {
            let b = phi[j + k * n];
            for (o, &x) in out_part.iter_mut().zip(&t_col[start..]) {
                *o = mul_add(x, b, *o);
            }
        }
    }
    mirror_lower(out, n);
}

/// Copies the strict lower triangle of the `n × n` matrix `a` onto its upper triangle.
#[inline(always)]
pub fn mirror_lower<T: Real>(a: &mut [T], n: usize) {
    for j in 0..n {
        for i in j + 1..n {
            a[j + i * n] = a[i + j * n];
        }
    }
}

/// `true` when every element is finite, without an early exit (so the loop vectorizes):
/// `x · 0` is `0` for finite `x` and NaN for NaN or ±∞.
#[inline(always)]
pub fn all_finite<T: Real>(a: &[T]) -> bool {
    let mut acc = T::zero();
    for &x in a {
        acc += x * T::zero();
    }
    acc == T::zero()
}

/// `out = P − g kᵀ − (g kᵀ)ᵀ` for `n × n` symmetric `P` and `n × m` `g`, `k`: element
/// `(i, j)` is `P_ij − [(g kᵀ)_ij + (g kᵀ)_ji]`.
///
/// Each `(g kᵀ)_ij + (g kᵀ)_ji = Σ_c (g_ic k_jc + k_ic g_jc)` is accumulated with rounded
/// products summed in an order that does not depend on which of `ij`, `ji` is computed, so
/// the result is exactly symmetric whenever `P` is (the De Vries property), with no mirroring.
#[inline(always)]
pub fn symmetric_rank2_downdate<T: Real>(
    out: &mut [T],
    p: &[T],
    g: &[T],
    k: &[T],
    n: usize,
    m: usize,
) {
    debug_assert!(p.len() == n * n && g.len() == n * m && k.len() == n * m);
    if n == 0 {
        return;
    }
    for (j, out_col) in out.chunks_exact_mut(n).enumerate() {
        for (o, &pv) in out_col.iter_mut().zip(&p[j * n..(j + 1) * n]) {
            *o = pv;
        }
        for c in 0..m {
            let (kj, gj) = (k[j + c * n], g[j + c * n]);
            let (g_col, k_col) = (&g[c * n..(c + 1) * n], &k[c * n..(c + 1) * n]);
            for ((o, &gi), &ki) in out_col.iter_mut().zip(g_col).zip(k_col) {
                // (g kᵀ)_ij + (g kᵀ)_ji, both products rounded, then one commutative sum
                let d = gi * kj + ki * gj;
                *o -= d;
            }
        }
    }
}

/// Replaces the `n × m` matrix `b` by `b (L Lᵀ)⁻¹` for the lower-triangular `m × m` Cholesky
/// factor `l` (so `P Hᵀ` becomes the gain `K = P Hᵀ S⁻¹`), by two triangular solves on whole
/// columns: `Y Lᵀ = B` (columns in increasing order), then `X L = Y` (decreasing order).
///
/// `l` must have a positive diagonal (as [`Cholesky`](super::Cholesky) guarantees).
#[inline(always)]
pub fn right_solve_cholesky<T: Real>(b: &mut [T], l: &[T], n: usize, m: usize) {
    debug_assert!(b.len() == n * m && l.len() == m * m);
    if n == 0 {
        return;
    }
    // Y[:, c] = (B[:, c] − Σ_{k<c} Y[:, k] L[c, k]) / L[c, c]
    for c in 0..m {
        let (done, rest) = b.split_at_mut(c * n);
        let col = &mut rest[..n];
        for (k, y_col) in done.chunks_exact(n).enumerate() {
            let coef = -l[c + k * m];
            for (o, &y) in col.iter_mut().zip(y_col) {
                *o = mul_add(y, coef, *o);
            }
        }
        let d = l[c + c * m];
        for o in col.iter_mut() {
            *o /= d;
        }
    }
    // X[:, c] = (Y[:, c] − Σ_{k>c} X[:, k] L[k, c]) / L[c, c]
    for c in (0..m).rev() {
        let (head, done) = b.split_at_mut((c + 1) * n);
        let col = &mut head[c * n..];
        for (j, x_col) in done.chunks_exact(n).enumerate() {
            let coef = -l[(c + 1 + j) + c * m];
            for (o, &x) in col.iter_mut().zip(x_col) {
                *o = mul_add(x, coef, *o);
            }
        }
        let d = l[c + c * m];
        for o in col.iter_mut() {
            *o /= d;
        }
    }
}
