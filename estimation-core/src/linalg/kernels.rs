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

/// Rows per register block: two 256-bit (or one 512-bit) vectors of `f64`.
const ROW_BLOCK: usize = 8;
/// Output columns per register block.
const COL_BLOCK: usize = 4;

/// The register-blocked micro-kernel: rows `i0 .. i0 + W` of columns `j0 .. j0 + JB` of
/// `out` accumulate `Σ_k a[i, k] · coef(j, k)`, with the `W × JB` block held in local arrays
/// (registers) for the whole `k` loop: `JB · W` independent multiply-add chains, one load of
/// `a` per `k` shared by `JB` broadcasts.
#[inline(always)]
fn block<T: Real, const W: usize, const JB: usize>(
    out: &mut [T],
    a: &[T],
    rows: usize,
    inner: usize,
    i0: usize,
    j0: usize,
    coef: &mut impl FnMut(usize, usize) -> T,
) {
    let mut acc = [[T::zero(); W]; JB];
    for (jj, acc_col) in acc.iter_mut().enumerate() {
        let o = i0 + (j0 + jj) * rows;
        acc_col.copy_from_slice(&out[o..o + W]);
    }
    for k in 0..inner {
        let o = i0 + k * rows;
        let a_seg = &a[o..o + W];
        for (jj, acc_col) in acc.iter_mut().enumerate() {
            let b = coef(j0 + jj, k);
            for (s, &x) in acc_col.iter_mut().zip(a_seg) {
                *s = mul_add(x, b, *s);
            }
        }
    }
    for (jj, acc_col) in acc.iter().enumerate() {
        let o = i0 + (j0 + jj) * rows;
        out[o..o + W].copy_from_slice(acc_col);
    }
}

/// One row block of height `W` across output columns `0 .. cols`: blocks of 4 columns, the
/// last one widened to take the 1–3 remaining columns (4–7 columns in one block), so that
/// no block runs fewer than four independent multiply-add chains per row vector.
#[inline(always)]
fn row_block<T: Real, const W: usize>(
    out: &mut [T],
    a: &[T],
    rows: usize,
    inner: usize,
    cols: usize,
    i0: usize,
    coef: &mut impl FnMut(usize, usize) -> T,
) {
    let mut j0 = 0;
    while j0 + 2 * COL_BLOCK <= cols {
        block::<T, W, COL_BLOCK>(out, a, rows, inner, i0, j0, coef);
        j0 += COL_BLOCK;
    }
    match cols - j0 {
        7 => block::<T, W, 7>(out, a, rows, inner, i0, j0, coef),
        6 => block::<T, W, 6>(out, a, rows, inner, i0, j0, coef),
        5 => block::<T, W, 5>(out, a, rows, inner, i0, j0, coef),
        4 => block::<T, W, 4>(out, a, rows, inner, i0, j0, coef),
        3 => block::<T, W, 3>(out, a, rows, inner, i0, j0, coef),
        2 => block::<T, W, 2>(out, a, rows, inner, i0, j0, coef),
        1 => block::<T, W, 1>(out, a, rows, inner, i0, j0, coef),
        _ => {}
    }
}

/// `out[:, j] += Σ_k a[:, k] · coef(j, k)` for `a` (`rows × inner`) and `out`
/// (`rows × cols`): `coef(j, k)` supplies the `(k, j)` entry of the right factor (so
/// transposed and untransposed right factors share one kernel).
///
/// With `lower_only`, a row block starting at row `i0` stops at column `i0 + 8`: every
/// element on or below the diagonal is computed (and a few just above it), the rest of the
/// upper triangle is left untouched, for products known to be symmetric.
#[inline(always)]
fn axpy_product<T: Real>(
    out: &mut [T],
    a: &[T],
    rows: usize,
    inner: usize,
    cols: usize,
    lower_only: bool,
    mut coef: impl FnMut(usize, usize) -> T,
) {
    debug_assert_eq!(a.len(), rows * inner);
    debug_assert_eq!(out.len(), rows * cols);
    let width = |i0: usize, w: usize| if lower_only { cols.min(i0 + w) } else { cols };
    let mut i0 = 0;
    while i0 + ROW_BLOCK <= rows {
        row_block::<T, ROW_BLOCK>(out, a, rows, inner, width(i0, ROW_BLOCK), i0, &mut coef);
        i0 += ROW_BLOCK;
    }
    // the 1–7 remaining rows in one block (one vector plus a part, not 4 + 2 + 1 blocks
    // that each run the whole `k` loop)
    macro_rules! tail {
        ($w:literal) => {
            row_block::<T, $w>(out, a, rows, inner, width(i0, $w), i0, &mut coef)
        };
    }
    match rows - i0 {
        7 => tail!(7),
        6 => tail!(6),
        5 => tail!(5),
        4 => tail!(4),
        3 => tail!(3),
        2 => tail!(2),
        1 => tail!(1),
        _ => {}
    }
}

/// `out = a · b` for `a` (`r × k`) and `b` (`k × c`), all column-major.
#[inline(always)]
pub fn gemm_nn<T: Real>(out: &mut [T], a: &[T], b: &[T], r: usize, k: usize, c: usize) {
    debug_assert_eq!(b.len(), k * c);
    out.fill(T::zero());
    axpy_product(out, a, r, k, c, false, |j, l| b[l + j * k]);
}

/// `out += a · b` for `a` (`r × k`) and `b` (`k × c`), all column-major.
#[inline(always)]
pub fn gemm_nn_acc<T: Real>(out: &mut [T], a: &[T], b: &[T], r: usize, k: usize, c: usize) {
    debug_assert_eq!(b.len(), k * c);
    axpy_product(out, a, r, k, c, false, |j, l| b[l + j * k]);
}

/// `out = c0 + s · a · bᵀ` for `a` (`r × k`), `b` (`c × k`) and `c0` (`r × c`).
///
/// With `s = −1` this is the rank-`k` downdate `c0 − a bᵀ`; with `c0 = 0, s = 1` the
/// product `a bᵀ`.
#[inline(always)]
#[allow(clippy::too_many_arguments)] // a BLAS-style signature: operands, scale and sizes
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
    axpy_product(out, a, r, k, c, false, |j, l| s * b[j + l * c]);
}

/// `out = Φ P Φᵀ + Q` for `n × n` matrices, with `P` and `Q` symmetric; `tmp` (`n × n`) is
/// scratch for `Φ P`.
///
/// Only the lower triangle of the second product is computed (row blocks stop at the
/// diagonal block) and then mirrored, so the result is exactly symmetric and the second
/// product costs a little over half of a full one.
#[inline(always)]
pub fn congruence_plus<T: Real>(
    out: &mut [T],
    tmp: &mut [T],
    phi: &[T],
    p: &[T],
    q: &[T],
    n: usize,
) {
    debug_assert!(phi.len() == n * n && p.len() == n * n && q.len() == n * n);
    gemm_nn(tmp, phi, p, n, n, n);
    // out[i, j] = q[i, j] + Σ_k tmp[i, k] Φ[j, k], on and below the diagonal
    out.copy_from_slice(q);
    axpy_product(out, tmp, n, n, n, true, |j, k| phi[j + k * n]);
    mirror_lower(out, n);
}

/// The Joseph update in `O(n² m)`, without forming `I − K H` (the "stabilized" Joseph
/// mechanization; Bierman 1977, *Factorization Methods*, ch. II):
///
/// `M = P − K (P Hᵀ)ᵀ`, `W = M Hᵀ − K R`, `out = M − W Kᵀ`,
///
/// which is `(I − KH) P (I − KH)ᵀ + K R Kᵀ` expanded for any gain `K` (`n × m`):
/// `M (I − KH)ᵀ + K R Kᵀ = M − (M Hᵀ) Kᵀ + K R Kᵀ`. Only the lower triangle of the last
/// step is formed, then mirrored: the result is exactly symmetric. `pht = P Hᵀ` (`n × m`),
/// `h` (`m × n`), `r` (`m × m`, symmetric); `m_buf` (`n × n`) and `w_buf` (`n × m`) are
/// scratch.
#[inline(always)]
#[allow(clippy::too_many_arguments)] // a BLAS-style signature: operands, scratch and sizes
pub fn joseph_stabilized<T: Real>(
    out: &mut [T],
    m_buf: &mut [T],
    w_buf: &mut [T],
    p: &[T],
    k: &[T],
    pht: &[T],
    h: &[T],
    r: &[T],
    n: usize,
    m: usize,
) {
    debug_assert!(p.len() == n * n && out.len() == n * n && m_buf.len() == n * n);
    debug_assert!(k.len() == n * m && pht.len() == n * m && w_buf.len() == n * m);
    debug_assert!(h.len() == m * n && r.len() == m * m);
    // M = P − K (P Hᵀ)ᵀ   (H P = (P Hᵀ)ᵀ for the symmetric P)
    m_buf.copy_from_slice(p);
    axpy_product(m_buf, k, n, m, n, false, |j, l| -pht[j + l * n]);
    // W = M Hᵀ − K R
    w_buf.fill(T::zero());
    axpy_product(w_buf, k, n, m, m, false, |j, l| -r[l + j * m]);
    axpy_product(w_buf, m_buf, n, n, m, false, |j, l| h[j + l * m]);
    // out = M − W Kᵀ, on and below the diagonal, then mirrored
    out.copy_from_slice(m_buf);
    axpy_product(out, w_buf, n, m, n, true, |j, l| -k[j + l * n]);
    mirror_lower(out, n);
}

/// `out = a · u` for `n × n` matrices with `u` upper triangular (its entries below the
/// diagonal must be zero): a block of output columns `j0 .. j0 + 4` only runs the inner
/// index up to `j0 + 4`, a little over half the multiply-adds of a full product.
#[inline(always)]
pub fn gemm_upper_right<T: Real>(out: &mut [T], a: &[T], u: &[T], n: usize) {
    debug_assert!(out.len() == n * n && a.len() == n * n && u.len() == n * n);
    out.fill(T::zero());
    let mut coef = |j: usize, k: usize| u[k + j * n];
    let mut j0 = 0;
    while j0 < n {
        let jb = (n - j0).min(COL_BLOCK);
        let inner = (j0 + jb).min(n);
        let mut i0 = 0;
        macro_rules! blocks {
            ($w:literal) => {
                match jb {
                    4 => block::<T, $w, 4>(out, a, n, inner, i0, j0, &mut coef),
                    3 => block::<T, $w, 3>(out, a, n, inner, i0, j0, &mut coef),
                    2 => block::<T, $w, 2>(out, a, n, inner, i0, j0, &mut coef),
                    _ => block::<T, $w, 1>(out, a, n, inner, i0, j0, &mut coef),
                }
            };
        }
        while i0 + ROW_BLOCK <= n {
            blocks!(8);
            i0 += ROW_BLOCK;
        }
        if i0 + 4 <= n {
            blocks!(4);
            i0 += 4;
        }
        if i0 + 2 <= n {
            blocks!(2);
            i0 += 2;
        }
        if i0 < n {
            blocks!(1);
        }
        j0 += jb;
    }
}

/// `out[i] += Σ_k a[i, k] · w[k]` for the first `out.len()` rows of the column-major `a`
/// (`n` rows, `w.len()` columns): a matrix–vector product on a leading block of rows, the
/// inner step of the UD factorization and of Thornton's MWGS.
///
/// Blocks of 16, 8, 4, 2 and 1 rows are accumulated in local arrays (registers) across the
/// whole `k` loop, so there is no store-to-load chain through `out`.
#[inline(always)]
pub fn gemv_prefix<T: Real>(out: &mut [T], a: &[T], n: usize, w: &[T]) {
    let rows = out.len();
    debug_assert!(rows <= n && a.len() >= n * w.len());
    #[inline(always)]
    fn rows_block<T: Real, const W: usize>(out: &mut [T], a: &[T], n: usize, w: &[T], i0: usize) {
        let mut acc = [T::zero(); W];
        acc.copy_from_slice(&out[i0..i0 + W]);
        for (k, &wk) in w.iter().enumerate() {
            let col = &a[i0 + k * n..i0 + k * n + W];
            for (s, &x) in acc.iter_mut().zip(col) {
                *s = mul_add(x, wk, *s);
            }
        }
        out[i0..i0 + W].copy_from_slice(&acc);
    }
    let mut i0 = 0;
    while i0 + 16 <= rows {
        rows_block::<T, 16>(out, a, n, w, i0);
        i0 += 16;
    }
    if i0 + 8 <= rows {
        rows_block::<T, 8>(out, a, n, w, i0);
        i0 += 8;
    }
    if i0 + 4 <= rows {
        rows_block::<T, 4>(out, a, n, w, i0);
        i0 += 4;
    }
    if i0 + 2 <= rows {
        rows_block::<T, 2>(out, a, n, w, i0);
        i0 += 2;
    }
    if i0 < rows {
        rows_block::<T, 1>(out, a, n, w, i0);
    }
}

/// `Σ a_i b_i` over the common length, with eight independent partial sums (summed as a
/// tree at the end): no single chain of dependent additions, so the loop vectorizes.
#[inline(always)]
pub fn dot<T: Real>(a: &[T], b: &[T]) -> T {
    let mut acc = [T::zero(); 8];
    let (ca, cb) = (a.chunks_exact(8), b.chunks_exact(8));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for l in 0..8 {
            acc[l] = mul_add(x[l], y[l], acc[l]);
        }
    }
    for (l, (&x, &y)) in ra.iter().zip(rb).enumerate() {
        acc[l] = mul_add(x, y, acc[l]);
    }
    lane_sum(&acc)
}

/// The sum of eight lanes in the fixed order of [`dot`]:
/// `((a0 + a4) + (a1 + a5)) + ((a2 + a6) + (a3 + a7))` (kernels that sum in eight lanes and
/// must give `dot`'s bits reduce with it).
#[inline(always)]
pub fn lane_sum<T: Real>(acc: &[T; 8]) -> T {
    ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7]))
}

/// `y += s · x` over the common length.
#[inline(always)]
pub fn axpy<T: Real>(y: &mut [T], s: T, x: &[T]) {
    for (o, &v) in y.iter_mut().zip(x) {
        *o = mul_add(v, s, *o);
    }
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

/// `true` when every element is finite; no early exit and no floating-point chain, so the
/// scan vectorizes.
#[inline(always)]
pub fn all_finite<T: Real>(a: &[T]) -> bool {
    let mut ok = true;
    for &x in a {
        ok &= x.is_finite();
    }
    ok
}

/// `(max_ij |a_ij|, max_{i<j} |a_ij − a_ji|)` of the `n × n` matrix `a` (finite entries
/// assumed), the two numbers the symmetry check compares; the first with eight independent
/// running maxima so that it vectorizes.
#[inline(always)]
pub fn amax_and_asymmetry<T: Real>(a: &[T], n: usize) -> (T, T) {
    debug_assert_eq!(a.len(), n * n);
    let mut lanes = [T::zero(); 8];
    let mut chunks = a.chunks_exact(8);
    for c in &mut chunks {
        for (l, &x) in lanes.iter_mut().zip(c) {
            let v = x.abs();
            if v > *l {
                *l = v;
            }
        }
    }
    for (l, &x) in lanes.iter_mut().zip(chunks.remainder()) {
        let v = x.abs();
        if v > *l {
            *l = v;
        }
    }
    let amax = lanes
        .iter()
        .fold(T::zero(), |m, &v| if v > m { v } else { m });
    let mut asym = T::zero();
    for j in 0..n {
        let col = &a[j * n..j * n + j];
        for (i, &x) in col.iter().enumerate() {
            let d = (x - a[j + i * n]).abs();
            if d > asym {
                asym = d;
            }
        }
    }
    (amax, asym)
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
