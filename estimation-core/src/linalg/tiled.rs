//! Register-tiled products with a separate initial term, `out = init + a · B`, for the
//! covariance filter's `O(n³)` and `O(n² m)` steps.
//!
//! Because the initial term is read from a different slice than the one written, the last
//! row block (and column block) of a product may **overlap** the previous one instead of
//! running a short tail: at `n = 21` the row blocks of height 8 start at 0, 8 and 13, so
//! every block is whole vectors (three 512-bit or six 256-bit vectors per column) and rows
//! 13–15 are computed twice, to the same bits (at `n = 9`, a half-height block covers rows
//! 5–8). Each element is accumulated in the same order
//! as in [`kernels`] (`init`, then one multiply-add per inner index, in
//! increasing order), so the result is bit-identical to those kernels for the same
//! arithmetic.
//!
//! The arithmetic is a const parameter `FMA`: fused multiply-adds (`true`) or a multiply
//! then an add (`false`). The runtime-dispatched entry points in
//! [`dispatch`](super::dispatch) pass the build's own choice, [`FMA_STATIC`], in every SIMD
//! clone (the clones differ in vector width, not in arithmetic).
//!
//! A product whose output has fewer rows than one block falls back to the kernels of
//! [`kernels`] (same arithmetic order), so small filters are unchanged.

use super::kernels;
use crate::Real;

/// Whether the build target has an FMA instruction (`-C target-cpu=native` on any x86-64
/// since Haswell): the arithmetic of the statically dispatched kernels.
pub const FMA_STATIC: bool = cfg!(target_feature = "fma");

/// Rows per tile: one 512-bit or two 256-bit vectors of `f64`.
pub const TILE_ROWS: usize = 8;

/// `a · b + c`, fused when `FMA`.
#[inline(always)]
pub fn fmadd<T: Real, const FMA: bool>(a: T, b: T, c: T) -> T {
    if FMA { a.mul_add(b, c) } else { a * b + c }
}

/// A column-major `rows × cols` operand read without a bounds check per element: the
/// coefficient closures of [`product`] read one element per multiply-add, and with the sizes
/// known only at run time (the kernels are compiled once per float type, not per size) the
/// checks cost more than the arithmetic. The extent is checked once, in [`Unchecked::new`].
#[derive(Clone, Copy)]
struct Unchecked<'a, T> {
    data: &'a [T],
    rows: usize,
}

impl<'a, T: Copy> Unchecked<'a, T> {
    /// Panics unless `data` holds `rows × cols` elements.
    #[inline(always)]
    fn new(data: &'a [T], rows: usize, cols: usize) -> Self {
        assert_eq!(data.len(), rows * cols, "operand of {rows} × {cols}");
        Self { data, rows }
    }

    /// The element `(i, j)`.
    ///
    /// # Safety
    /// `i < rows` and `j < cols` of [`Unchecked::new`].
    #[inline(always)]
    unsafe fn at(self, i: usize, j: usize) -> T {
        debug_assert!(i < self.rows && i + j * self.rows < self.data.len());
        // SAFETY: i + j · rows < rows · cols = data.len() by the caller's contract
        unsafe { *self.data.get_unchecked(i + j * self.rows) }
    }
}

/// The portable tile (arrays of `W` elements, vectorized by LLVM): rows `i0 .. i0 + W` of
/// columns `j0 .. j0 + JB` of `out` are `init + Σ_{k < inner} a[i, k] · coef(j, k)`,
/// accumulated in registers.
#[inline(always)]
#[allow(clippy::too_many_arguments)] // operands, sizes and the tile's corner
pub(crate) fn portable_tile<T: Real, const FMA: bool, const W: usize, const JB: usize>(
    out: &mut [T],
    init: Option<&[T]>,
    a: &[T],
    rows: usize,
    inner: usize,
    i0: usize,
    j0: usize,
    coef: &impl Fn(usize, usize) -> T,
) {
    let mut acc = [[T::zero(); W]; JB];
    if let Some(c0) = init {
        for (jj, acc_col) in acc.iter_mut().enumerate() {
            let o = i0 + (j0 + jj) * rows;
            acc_col.copy_from_slice(&c0[o..o + W]);
        }
    }
    for k in 0..inner {
        let o = i0 + k * rows;
        // SAFETY: `product` checked a.len() = rows · inner; k < inner, i0 + W ≤ rows
        let a_seg = unsafe { a.get_unchecked(o..o + W) };
        for (jj, acc_col) in acc.iter_mut().enumerate() {
            let b = coef(j0 + jj, k);
            for (s, &x) in acc_col.iter_mut().zip(a_seg) {
                *s = fmadd::<T, FMA>(x, b, *s);
            }
        }
    }
    for (jj, acc_col) in acc.iter().enumerate() {
        let o = i0 + (j0 + jj) * rows;
        out[o..o + W].copy_from_slice(acc_col);
    }
}

/// One tile: [`portable_tile`], or with `WIDE` (the AVX-512 clone) and whole-height tiles
/// of `f64` the explicit 512-bit vectors of [`wide::tile`](super::wide::tile), to the same
/// bits.
///
/// # Safety
/// As [`product`]: with `WIDE`, the CPU supports AVX-512F.
#[inline(always)]
#[allow(clippy::too_many_arguments)] // operands, sizes and the tile's corner
unsafe fn tile<T: Real, const FMA: bool, const WIDE: bool, const W: usize, const JB: usize>(
    out: &mut [T],
    init: Option<&[T]>,
    a: &[T],
    rows: usize,
    inner: usize,
    i0: usize,
    j0: usize,
    coef: &impl Fn(usize, usize) -> T,
) {
    // SAFETY: with `WIDE` the CPU supports AVX-512F (this function's contract); `product`
    // checked the operands' extents and keeps the tile inside them
    if WIDE
        && W == TILE_ROWS
        && unsafe { super::wide::tile::<T, FMA, JB>(out, init, a, rows, inner, i0, j0, coef) }
    {
        return;
    }
    portable_tile::<T, FMA, W, JB>(out, init, a, rows, inner, i0, j0, coef)
}

/// The columns `0 .. cols` of one row block of height `W`: tiles of `JB` columns, the last
/// one moved back to end at `cols` (overlapping its neighbour) when `cols ≥ JB`; narrower
/// outputs take tiles of 4 columns the same way (`4 ≤ cols < JB`), or one tile of 1–3
/// columns.
///
/// Every tile shape has **one** call site (the moved-back tile is the last iteration of the
/// loop, not a second call): the tiles are inlined, and each call site is a copy of the
/// unrolled tile in every SIMD clone of [`dispatch`](super::dispatch), so the number of
/// shapes is what the compile time of the crate grows with.
///
/// # Safety
/// As [`product`]: with `WIDE`, the CPU supports AVX-512F.
#[inline(always)]
#[allow(clippy::too_many_arguments)] // operands, sizes and the block's first row
unsafe fn row_block<T: Real, const FMA: bool, const WIDE: bool, const W: usize, const JB: usize>(
    out: &mut [T],
    init: Option<&[T]>,
    a: &[T],
    rows: usize,
    inner: usize,
    cols: usize,
    i0: usize,
    coef: &impl Fn(usize, usize) -> T,
) {
    if cols >= JB {
        for j in (0..cols).step_by(JB) {
            let j0 = j.min(cols - JB);
            unsafe { tile::<T, FMA, WIDE, W, JB>(out, init, a, rows, inner, i0, j0, coef) };
        }
        return;
    }
    if JB > NARROW && cols >= NARROW {
        for j in (0..cols).step_by(NARROW) {
            let j0 = j.min(cols - NARROW);
            unsafe { tile::<T, FMA, WIDE, W, NARROW>(out, init, a, rows, inner, i0, j0, coef) };
        }
        return;
    }
    match cols {
        1 => unsafe { tile::<T, FMA, WIDE, W, 1>(out, init, a, rows, inner, i0, 0, coef) },
        2 => unsafe { tile::<T, FMA, WIDE, W, 2>(out, init, a, rows, inner, i0, 0, coef) },
        3 => unsafe { tile::<T, FMA, WIDE, W, 3>(out, init, a, rows, inner, i0, 0, coef) },
        _ => {}
    }
}

/// Columns of the narrow tiles of [`row_block`] (outputs narrower than one tile of `JB`).
const NARROW: usize = 4;

/// `out[:, j] = init[:, j] + Σ_k a[:, k] · coef(j, k)` for `a` (`rows × inner`), `out` and
/// `init` (`rows × cols`, `None` for zero). With `lower_only`, the row block starting at row
/// `i0` stops at column `i0 + W` (every element on or below the diagonal is computed, the
/// rest of the upper triangle is left as it was or filled with its exact value).
///
/// Row blocks of [`TILE_ROWS`]; the rows left over after the whole blocks are one more block
/// moved back to end at `rows` when there are more than half a block of them, else one
/// half-height block moved back the same way (at `n = 9`: rows 0–7, then 5–8).
///
/// Requires `rows ≥ TILE_ROWS` (callers fall back to [`kernels`] below that) and
/// `JB ≤ 8`.
///
/// # Safety
/// With `WIDE`, the CPU supports AVX-512F (the contract of the public entry points).
#[inline(always)]
#[allow(clippy::too_many_arguments)] // a BLAS-style signature: operands and sizes
unsafe fn product<T: Real, const FMA: bool, const WIDE: bool, const JB: usize>(
    out: &mut [T],
    init: Option<&[T]>,
    a: &[T],
    rows: usize,
    inner: usize,
    cols: usize,
    lower_only: bool,
    coef: impl Fn(usize, usize) -> T,
) {
    const W: usize = TILE_ROWS;
    const HALF: usize = TILE_ROWS / 2;
    // the bounds every tile relies on (it reads `a` without a check per element)
    assert!(rows >= W && a.len() == rows * inner && out.len() == rows * cols);
    debug_assert!(init.is_none_or(|c| c.len() == rows * cols));
    let width = |i0: usize, w: usize| if lower_only { cols.min(i0 + w) } else { cols };
    let left_over = rows % W;
    let blocks = rows / W + usize::from(left_over > HALF);
    for b in 0..blocks {
        let i0 = (b * W).min(rows - W);
        unsafe {
            row_block::<T, FMA, WIDE, W, JB>(out, init, a, rows, inner, width(i0, W), i0, &coef)
        };
    }
    if left_over > 0 && left_over <= HALF {
        let i0 = rows - HALF;
        unsafe {
            row_block::<T, FMA, WIDE, HALF, JB>(
                out,
                init,
                a,
                rows,
                inner,
                width(i0, HALF),
                i0,
                &coef,
            )
        };
    }
}

/// `out = Φ P Φᵀ + Q` (`n × n`, `P` and `Q` symmetric; `tmp` is scratch for `Φ P`), as
/// [`kernels::congruence_plus`] but on overlapping whole-vector tiles of `JB` columns, with
/// the arithmetic `FMA`: one triangle of the second product, mirrored (exactly symmetric).
///
/// # Safety
/// With `WIDE` (the f64 tiles on 512-bit vectors of [`wide`](super::wide)) the CPU must
/// support AVX-512F: the dispatch sets it in its AVX-512 clones only. Without `WIDE` the
/// function is safe to call.
#[inline(always)]
pub unsafe fn congruence_plus<T: Real, const FMA: bool, const WIDE: bool, const JB: usize>(
    out: &mut [T],
    tmp: &mut [T],
    phi: &[T],
    p: &[T],
    q: &[T],
    n: usize,
) {
    if n < TILE_ROWS {
        // small matrices: the untiled kernels (same per-element order)
        return if FMA == FMA_STATIC {
            kernels::congruence_plus(out, tmp, phi, p, q, n)
        } else {
            small::congruence_plus::<T, FMA>(out, tmp, phi, p, q, n)
        };
    }
    let (p_at, phi_at) = (Unchecked::new(p, n, n), Unchecked::new(phi, n, n));
    // the closures read `p` and `phi` inside their bounds: `product` asks for coef(j, k)
    // only with j < cols = n, k < inner = n
    // SAFETY: AVX-512F with `WIDE` (this function's contract)
    unsafe { product::<T, FMA, WIDE, JB>(tmp, None, phi, n, n, n, false, |j, k| p_at.at(j, k)) };
    // SAFETY: AVX-512F with `WIDE` (this function's contract)
    unsafe {
        product::<T, FMA, WIDE, JB>(out, Some(q), tmp, n, n, n, true, |j, k| phi_at.at(j, k))
    };
    kernels::mirror_lower(out, n);
}

/// The `O(n² m)` Joseph update as [`kernels::joseph_stabilized`] (`M = P − K (P Hᵀ)ᵀ`,
/// `W = M Hᵀ − K R`, `out = M − W Kᵀ` on one triangle, mirrored) on overlapping tiles, with
/// the arithmetic `FMA`; `m_buf` (`n × n`), `kr` and `w_buf` (`n × m`) are scratch. Each
/// element sees the same operations in the same order as in the untiled kernel.
///
/// # Safety
/// With `WIDE` (the f64 tiles on 512-bit vectors of [`wide`](super::wide)) the CPU must
/// support AVX-512F: the dispatch sets it in its AVX-512 clones only. Without `WIDE` the
/// function is safe to call.
#[inline(always)]
#[allow(clippy::too_many_arguments)] // a BLAS-style signature: operands, scratch and sizes
pub unsafe fn joseph_stabilized<T: Real, const FMA: bool, const WIDE: bool, const JB: usize>(
    out: &mut [T],
    m_buf: &mut [T],
    kr: &mut [T],
    w_buf: &mut [T],
    p: &[T],
    k: &[T],
    pht: &[T],
    h: &[T],
    r: &[T],
    n: usize,
    m: usize,
) {
    if n < TILE_ROWS {
        return if FMA == FMA_STATIC {
            kernels::joseph_stabilized(out, m_buf, w_buf, p, k, pht, h, r, n, m)
        } else {
            small::joseph_stabilized::<T, FMA>(out, m_buf, w_buf, p, k, pht, h, r, n, m)
        };
    }
    let (pht_at, k_at) = (Unchecked::new(pht, n, m), Unchecked::new(k, n, m));
    let (h_at, r_at) = (Unchecked::new(h, m, n), Unchecked::new(r, m, m));
    // each closure reads its operand inside its bounds: `product` asks for coef(j, l)
    // only with j < cols and l < inner
    // M = P − K (P Hᵀ)ᵀ
    // SAFETY: AVX-512F with `WIDE` (this function's contract)
    unsafe {
        product::<T, FMA, WIDE, JB>(m_buf, Some(p), k, n, m, n, false, |j, l| -pht_at.at(j, l))
    };
    // W = (−K R) + M Hᵀ
    // SAFETY: AVX-512F with `WIDE` (this function's contract)
    unsafe { product::<T, FMA, WIDE, JB>(kr, None, k, n, m, m, false, |j, l| -r_at.at(l, j)) };
    // SAFETY: AVX-512F with `WIDE` (this function's contract)
    unsafe {
        product::<T, FMA, WIDE, JB>(w_buf, Some(kr), m_buf, n, n, m, false, |j, l| h_at.at(j, l))
    };
    // out = M − W Kᵀ, on and below the diagonal, then mirrored
    // SAFETY: AVX-512F with `WIDE` (this function's contract)
    unsafe {
        product::<T, FMA, WIDE, JB>(out, Some(m_buf), w_buf, n, m, n, true, |j, l| {
            -k_at.at(j, l)
        })
    };
    kernels::mirror_lower(out, n);
}

/// `out = init + a bᵀ` for `a` (`r × k`), `b` (`c × k`) (`init` `None` for zero): the
/// `P Hᵀ` of the gain, on overlapping tiles, with the arithmetic `FMA`.
///
/// # Safety
/// With `WIDE` (the f64 tiles on 512-bit vectors of [`wide`](super::wide)) the CPU must
/// support AVX-512F: the dispatch sets it in its AVX-512 clones only. Without `WIDE` the
/// function is safe to call.
#[inline(always)]
#[allow(clippy::too_many_arguments)] // a BLAS-style signature: operands and sizes
pub unsafe fn gemm_nt<T: Real, const FMA: bool, const WIDE: bool, const JB: usize>(
    out: &mut [T],
    init: Option<&[T]>,
    a: &[T],
    b: &[T],
    r: usize,
    k: usize,
    c: usize,
) {
    if r < TILE_ROWS {
        if FMA == FMA_STATIC {
            return kernels::gemm_nt_acc(out, init, T::one(), a, b, r, k, c);
        }
        small::copy_init(out, init);
        return small::axpy_product::<T, FMA>(out, a, r, k, c, |j, l| b[j + l * c]);
    }
    let b_at = Unchecked::new(b, c, k);
    // the closure reads `b` inside its bounds: `product` asks for coef(j, l) only with
    // j < c, l < k
    // SAFETY: AVX-512F with `WIDE` (this function's contract)
    unsafe { product::<T, FMA, WIDE, JB>(out, init, a, r, k, c, false, |j, l| b_at.at(j, l)) };
}

/// `out = init + a b` for `a` (`r × k`), `b` (`k × c`), with the arithmetic `FMA`.
///
/// # Safety
/// With `WIDE` (the f64 tiles on 512-bit vectors of [`wide`](super::wide)) the CPU must
/// support AVX-512F: the dispatch sets it in its AVX-512 clones only. Without `WIDE` the
/// function is safe to call.
#[inline(always)]
pub unsafe fn gemm_nn<T: Real, const FMA: bool, const WIDE: bool, const JB: usize>(
    out: &mut [T],
    init: Option<&[T]>,
    a: &[T],
    b: &[T],
    r: usize,
    k: usize,
    c: usize,
) {
    if r < TILE_ROWS {
        small::copy_init(out, init);
        return if FMA == FMA_STATIC {
            kernels::gemm_nn_acc(out, a, b, r, k, c)
        } else {
            small::axpy_product::<T, FMA>(out, a, r, k, c, |j, l| b[l + j * k])
        };
    }
    let b_at = Unchecked::new(b, k, c);
    // the closure reads `b` inside its bounds: `product` asks for coef(j, l) only with
    // j < c, l < k
    // SAFETY: AVX-512F with `WIDE` (this function's contract)
    unsafe { product::<T, FMA, WIDE, JB>(out, init, a, r, k, c, false, |j, l| b_at.at(l, j)) };
}

/// Most columns [`right_solve_cholesky`] holds in registers; wider right-hand sides use the
/// column-at-a-time loops.
pub const SOLVE_MAX_COLS: usize = 8;

/// `out = b (L Lᵀ)⁻¹` for the `n × m` matrix `b` and the lower-triangular `m × m` Cholesky
/// factor `l` (positive diagonal), out of place: the gain `K = P Hᵀ S⁻¹` from `P Hᵀ`.
///
/// The same two triangular solves as [`kernels::right_solve_cholesky`] (`Y Lᵀ = B` by
/// columns in increasing order, then `X L = Y` in decreasing order), with each element's
/// multiply-adds in the same order, on blocks of 8 rows held in registers for the whole
/// solve (rows are independent) instead of one pass over a column per term; the last block
/// is moved back to end at row `n` (it recomputes a few rows from `b`, to the same bits).
/// Each division by `L_cc` is a division, as in the untiled kernel, so the gain has the
/// same bits: the outcomes recorded on the ill-conditioned problem (whose f32 sequential rows
/// change with one rounding of the gain) do not depend on the kernel. More than
/// [`SOLVE_MAX_COLS`] columns take the column loops of the untiled kernel (with divisions).
#[inline(always)]
pub fn right_solve_cholesky<T: Real, const FMA: bool>(
    out: &mut [T],
    b: &[T],
    l: &[T],
    n: usize,
    m: usize,
) {
    debug_assert!(out.len() == n * m && b.len() == n * m && l.len() == m * m);
    if m > SOLVE_MAX_COLS {
        out.copy_from_slice(b);
        return small::right_solve_cholesky::<T, FMA>(out, l, n, m);
    }
    const W: usize = TILE_ROWS;
    if n < W {
        for i0 in 0..n {
            solve_rows::<T, FMA, 1>(out, b, l, n, m, i0);
        }
        return;
    }
    for i in (0..n).step_by(W) {
        solve_rows::<T, FMA, W>(out, b, l, n, m, i.min(n - W));
    }
}

/// Rows `i0 .. i0 + W` of [`right_solve_cholesky`] (`m ≤ SOLVE_MAX_COLS`).
#[inline(always)]
fn solve_rows<T: Real, const FMA: bool, const W: usize>(
    out: &mut [T],
    b: &[T],
    l: &[T],
    n: usize,
    m: usize,
    i0: usize,
) {
    let mut acc = [[T::zero(); W]; SOLVE_MAX_COLS];
    for (c, col) in acc.iter_mut().take(m).enumerate() {
        col.copy_from_slice(&b[i0 + c * n..i0 + c * n + W]);
    }
    // Each column is updated in a local copy (`col`), read from and written back to `acc`
    // by value: the loops then vectorize along the rows and keep the block in registers.
    // Y[:, c] = (B[:, c] − Σ_{k<c} Y[:, k] L[c, k]) / L[c, c]
    for c in 0..m {
        let mut col = acc[c];
        for k in 0..c {
            let (coef, y) = (-l[c + k * m], acc[k]);
            for (o, v) in col.iter_mut().zip(y) {
                *o = fmadd::<T, FMA>(v, coef, *o);
            }
        }
        let d = l[c + c * m];
        for o in col.iter_mut() {
            *o /= d;
        }
        acc[c] = col;
    }
    // X[:, c] = (Y[:, c] − Σ_{k>c} X[:, k] L[k, c]) / L[c, c]
    for c in (0..m).rev() {
        let mut col = acc[c];
        for k in c + 1..m {
            let (coef, x) = (-l[k + c * m], acc[k]);
            for (o, v) in col.iter_mut().zip(x) {
                *o = fmadd::<T, FMA>(v, coef, *o);
            }
        }
        let d = l[c + c * m];
        for o in col.iter_mut() {
            *o /= d;
        }
        acc[c] = col;
    }
    for (c, col) in acc.iter().take(m).enumerate() {
        out[i0 + c * n..i0 + c * n + W].copy_from_slice(col);
    }
}

/// Untiled loops for outputs of fewer than [`TILE_ROWS`] rows, in the untiled kernels'
/// per-element order, with the arithmetic `FMA`.
mod small {
    use super::{Real, fmadd, kernels};

    /// `out = init` (`None`: zero).
    #[inline(always)]
    pub(super) fn copy_init<T: Real>(out: &mut [T], init: Option<&[T]>) {
        match init {
            Some(c0) => out.copy_from_slice(c0),
            None => out.fill(T::zero()),
        }
    }

    /// `out[:, j] += Σ_k a[:, k] · coef(j, k)`, `k` increasing for each element.
    #[inline(always)]
    pub(super) fn axpy_product<T: Real, const FMA: bool>(
        out: &mut [T],
        a: &[T],
        rows: usize,
        inner: usize,
        cols: usize,
        coef: impl Fn(usize, usize) -> T,
    ) {
        for j in 0..cols {
            let o = &mut out[j * rows..(j + 1) * rows];
            for k in 0..inner {
                let b = coef(j, k);
                for (s, &x) in o.iter_mut().zip(&a[k * rows..(k + 1) * rows]) {
                    *s = fmadd::<T, FMA>(x, b, *s);
                }
            }
        }
    }

    /// [`super::congruence_plus`] for `n` below one tile.
    #[inline(always)]
    pub(super) fn congruence_plus<T: Real, const FMA: bool>(
        out: &mut [T],
        tmp: &mut [T],
        phi: &[T],
        p: &[T],
        q: &[T],
        n: usize,
    ) {
        tmp.fill(T::zero());
        axpy_product::<T, FMA>(tmp, phi, n, n, n, |j, k| p[k + j * n]);
        out.copy_from_slice(q);
        axpy_product::<T, FMA>(out, tmp, n, n, n, |j, k| phi[j + k * n]);
        kernels::mirror_lower(out, n);
    }

    /// [`super::joseph_stabilized`] for `n` below one tile.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)] // a BLAS-style signature
    pub(super) fn joseph_stabilized<T: Real, const FMA: bool>(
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
        m_buf.copy_from_slice(p);
        axpy_product::<T, FMA>(m_buf, k, n, m, n, |j, l| -pht[j + l * n]);
        w_buf.fill(T::zero());
        axpy_product::<T, FMA>(w_buf, k, n, m, m, |j, l| -r[l + j * m]);
        axpy_product::<T, FMA>(w_buf, m_buf, n, n, m, |j, l| h[j + l * m]);
        out.copy_from_slice(m_buf);
        axpy_product::<T, FMA>(out, w_buf, n, m, n, |j, l| -k[j + l * n]);
        kernels::mirror_lower(out, n);
    }

    /// [`kernels::right_solve_cholesky`] with the arithmetic `FMA`.
    #[inline(always)]
    pub(super) fn right_solve_cholesky<T: Real, const FMA: bool>(
        b: &mut [T],
        l: &[T],
        n: usize,
        m: usize,
    ) {
        if FMA == super::FMA_STATIC {
            return kernels::right_solve_cholesky(b, l, n, m);
        }
        for c in 0..m {
            let (done, rest) = b.split_at_mut(c * n);
            let col = &mut rest[..n];
            for (k, y_col) in done.chunks_exact(n).enumerate() {
                let coef = -l[c + k * m];
                for (o, &y) in col.iter_mut().zip(y_col) {
                    *o = fmadd::<T, FMA>(y, coef, *o);
                }
            }
            let d = l[c + c * m];
            for o in col.iter_mut() {
                *o /= d;
            }
        }
        for c in (0..m).rev() {
            let (head, done) = b.split_at_mut((c + 1) * n);
            let col = &mut head[c * n..];
            for (j, x_col) in done.chunks_exact(n).enumerate() {
                let coef = -l[(c + 1 + j) + c * m];
                for (o, &x) in col.iter_mut().zip(x_col) {
                    *o = fmadd::<T, FMA>(x, coef, *o);
                }
            }
            let d = l[c + c * m];
            for o in col.iter_mut() {
                *o /= d;
            }
        }
    }
}
