//! The fused column-major MWGS sweep behind [`thornton_update`](super::thornton_update).
//!
//! ## Layout
//! `W = [G U_q  Φ U]` (`n × L`, `L = p + n`) is stored **column-major** with the row stride
//! `ldr` = `n` rounded up to a multiple of [`LANES`]: `W[i + k·ldr]`, padding rows zero. A
//! column of `Φ U` is written straight into its column of `W` (no scatter into rows).
//!
//! ## One pass per pivot
//! The sweep takes the pivots `j = n−1, …, 0`. For pivot `j` it needs the weighted inner
//! products `a_i = Σ_k W_ik D̃_k W_jk` for `i ≤ j` (`a_j = σ_j = D̄_j`, `Ū_ij = a_i / σ_j`),
//! then the modified Gram–Schmidt step `W_ik ← W_ik − Ū_ij W_jk` (`i < j`). Both are
//! vector operations **along `i`** (a column of `W`), with no horizontal reduction:
//! `a[0..=j] += W[0..=j, k] · (D̃_k W_jk)` is a gemv with a broadcast scalar per column.
//!
//! The pass over column `k` for pivot `j` updates `W[0..j, k]` and, in the same pass,
//! accumulates the inner products of the **next** pivot `j−1` from the updated values:
//!
//! $$ x_{ik} = W_{ik} - \bar U_{ij} W_{jk},\qquad
//!    a'_i \mathrel{+}= x_{ik}\,\big(\tilde D_k\, x_{j-1,k}\big) \quad (i < j). $$
//!
//! *Why this is MGS exactly.* In the textbook order (Bierman 1977 §VI.3) the inner products
//! of pivot `j−1` are taken on the rows after every step of pivots `n−1, …, j`, i.e. on
//! `x_{·k}`; pivot `j−1` reads nothing else, and no later step of pivot `j` changes `x`
//! (each entry `W_ik`, `i < j`, is updated once by pivot `j`). So `a'` holds the same sums
//! as the textbook's, of the same terms; only the order of the additions differs (two
//! partial sums over `k`), i.e. the result agrees to round-off. The first pivot's products
//! come from a pass with zero coefficients (`x = W` exactly: `W + 0 · y = W` for finite `y`).
//!
//! *Skipped columns.* A column `k` with `W_jk = 0` and `W_{j−1,k} = 0` changes nothing in
//! the pass (the update subtracts `Ū_ij · 0`, the product adds `x · 0`): the pass starts at
//! the first column where either row may be non-zero. That column is tracked as a bound per
//! row: set from the structure when `G` is known to be upper triangular (the filter's
//! `G = U_q`: row `i` starts at column `i`), else found once by a scan of the initial `W`;
//! after pivot `j` it is lowered for the rows `i < j` to
//! `min(first_i, first_j)` (the zeros `w_i` and `w_j` share survive `w_i − c w_j`). With `G U_q` upper triangular (the
//! factored `Q`), row `i` of that block is zero left of column `i` and stays so
//! (`w_i − c w_j`, `j > i`, has zeros where both rows do), so pivot `j` skips the first
//! `j − 1` columns.
//!
//! Rows `≥ j` of a pass are left as they are by a zero coefficient (`x − 0 · y = x`), so the
//! vector blocks run over whole `LANES`-row chunks. In the AVX-512 clone the `f64` blocks
//! use explicit 512-bit vectors ([`wide`](super::wide), the same operations and bits).
//!
//! The scratch (`W`, the padded `Φ`, the per-pass vectors) is a [`SweepWork`] the filter
//! keeps between steps: a time update allocates nothing.

use super::wide::Avx512;
use crate::Real;
use crate::linalg::tiled::{FMA_STATIC, fmadd};
use std::any::Any;

/// Rows per vector block (one 512-bit or two 256-bit vectors of `f64`).
pub(super) const LANES: usize = 8;

/// The scratch of one sweep, kept between calls (by the filter) so that a time update does
/// not allocate: `buf` holds `W`, the padded `Φ` and the per-pass vectors, `first` the
/// bounds on the first non-zero column of each row. Resized (zeroed) when the sizes change.
pub(super) struct SweepWork<T> {
    buf: Vec<T>,
    first: Vec<usize>,
}

impl<T> Default for SweepWork<T> {
    fn default() -> Self {
        Self {
            buf: Vec::new(),
            first: Vec::new(),
        }
    }
}

impl<T> std::fmt::Debug for SweepWork<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SweepWork")
            .field("len", &self.buf.len())
            .finish_non_exhaustive()
    }
}

impl<T: Real> SweepWork<T> {
    /// The UD factors of `Φ U D Uᵀ Φᵀ + G diag(q) Gᵀ` into `u_out` (strict upper triangle
    /// written, zero above a zero pivot; the rest must already be the identity's) and
    /// `d_out`, as [`thornton_sweep`]. `g_upper`: `G` is known to be upper triangular
    /// (`p = n`, the factor `U_q` of a full `Q`), so row `i` of its block starts at column `i`
    /// and the first non-zero columns need no scan.
    #[allow(clippy::too_many_arguments)] // the operands of one time update and its outputs
    pub(super) fn sweep(
        &mut self,
        phi: &[T],
        u: &[T],
        d: &[T],
        g: &[T],
        q: &[T],
        g_upper: bool,
        u_out: &mut [T],
        d_out: &mut [T],
    ) {
        let (n, p) = (d.len(), q.len());
        let len = scratch_len(n, p);
        if self.buf.len() != len {
            self.buf.clear();
            self.buf.resize(len, T::zero());
        }
        self.first.resize(n, 0);
        thornton_sweep(
            phi,
            u,
            d,
            g,
            q,
            g_upper && p == n,
            u_out,
            d_out,
            &mut self.buf,
            &mut self.first,
        );
    }
}

/// The length of the sweep's scratch for `n` states and `p` noise columns.
fn scratch_len(n: usize, p: usize) -> usize {
    let ldr = n.div_ceil(LANES) * LANES;
    let cols = p + n;
    ldr * cols + ldr * n + 2 * ldr + 3 * cols
}

crate::linalg::dispatch::simd_dispatch! {
/// Writes the UD factors of `Φ U D Uᵀ Φᵀ + G diag(q) Gᵀ` into `u_out` (strict upper
/// triangle; the rest must already be the identity's) and `d_out`, on the best SIMD target
/// of the CPU. All matrices column-major: `phi`, `u` (`n × n`), `g` (`n × p`); `buf` of
/// [`scratch_len`] (zeroed when made; the values of its padding rows never reach a state
/// row: every operation is per row), `first` of `n`; `g_upper` as in
/// [`SweepWork::sweep`].
#[allow(clippy::too_many_arguments)] // the operands, the outputs and the scratch
fn thornton_sweep<T: Real>(
    phi: &[T],
    u: &[T],
    d: &[T],
    g: &[T],
    q: &[T],
    g_upper: bool,
    u_out: &mut [T],
    d_out: &mut [T],
    buf: &mut [T],
    first: &mut [usize],
) {
    // the build's arithmetic in every clone (the clones differ in vector width only); the
    // AVX-512 clone updates f64 blocks with explicit 512-bit vectors (same bits)
    let wide = multiversion::target::match_target! {
        "x86_64+avx512f" => Avx512::detect(),
        _ => None,
    };
    run::<T, FMA_STATIC>(phi, u, d, g, q, g_upper, u_out, d_out, buf, first, wide)
}
}

/// The body of [`thornton_sweep`] for one arithmetic (`FMA`: fused multiply-adds).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn run<T: Real, const FMA: bool>(
    phi: &[T],
    u: &[T],
    d: &[T],
    g: &[T],
    q: &[T],
    g_upper: bool,
    u_out: &mut [T],
    d_out: &mut [T],
    buf: &mut [T],
    first: &mut [usize],
    wide: Option<Avx512>,
) {
    let (n, p) = (d.len(), q.len());
    if n == 0 {
        return;
    }
    let ldr = n.div_ceil(LANES) * LANES;
    let cols = p + n;
    // W, then Φ padded to the stride ldr, then the per-pass vectors (the caller's scratch)
    let (w, rest) = buf.split_at_mut(ldr * cols);
    let (phi_p, rest) = rest.split_at_mut(ldr * n);
    let (acc, rest) = rest.split_at_mut(ldr);
    let (coef, rest) = rest.split_at_mut(ldr);
    let (weights, rest) = rest.split_at_mut(cols);
    let (piv, s) = rest.split_at_mut(cols);
    weights[..p].copy_from_slice(q);
    weights[p..].copy_from_slice(d);
    // W = [G  Φ U]
    for (dst, src) in w.chunks_exact_mut(ldr).zip(g.chunks_exact(n)) {
        dst[..n].copy_from_slice(src);
    }
    for (dst, src) in phi_p.chunks_exact_mut(ldr).zip(phi.chunks_exact(n)) {
        dst[..n].copy_from_slice(src);
    }
    phi_times_upper::<T, FMA>(&mut w[p * ldr..], phi_p, u, n, ldr, wide);
    // a lower bound on the first non-zero column of each row (the Gram–Schmidt step
    // w_i ← w_i − c w_j keeps it a bound when lowered to min(first_i, first_j)): from the
    // structure of an upper triangular G (row i zero left of column i), else scanned
    if g_upper {
        for (i, f) in first.iter_mut().enumerate() {
            *f = i;
        }
    } else {
        for (i, f) in first.iter_mut().enumerate() {
            *f = (0..cols)
                .find(|&k| w[i + k * ldr] != T::zero())
                .unwrap_or(cols);
        }
    }
    // the first pivot's inner products: a pass with zero coefficients (x = W)
    pass::<T, FMA>(
        w,
        ldr,
        weights,
        coef,
        piv,
        s,
        acc,
        n,
        n - 1,
        n - 1,
        first[n - 1],
        wide,
    );
    for j in (0..n).rev() {
        let sigma = acc[j];
        coef.fill(T::zero());
        let column = &mut u_out[j * n..j * n + j];
        // (a non-finite σ from overflow passes on to D̄ and is caught by the caller)
        if sigma.is_finite() && sigma <= T::zero() {
            // zero weighted norm: D̄_j = 0, column j of Ū stays e_j, no update
            d_out[j] = T::zero();
            column.fill(T::zero());
        } else {
            d_out[j] = sigma;
            for ((o, c), &a) in column.iter_mut().zip(coef.iter_mut()).zip(&acc[..j]) {
                let uij = a / sigma;
                *o = uij;
                *c = -uij;
            }
        }
        if j == 0 {
            break;
        }
        let lo = first[j].min(first[j - 1]);
        pass::<T, FMA>(w, ldr, weights, coef, piv, s, acc, j, j, j - 1, lo, wide);
        let fj = first[j];
        for f in &mut first[..j] {
            *f = (*f).min(fj);
        }
    }
}

/// One pass over the columns of `W`: rows `0..rows` get `x = W + coef · W[pivot, ·]`
/// (`coef` is `−Ū_{·,pivot}`, zero from row `pivot` on; all zero for the first pass, whose
/// `pivot` is then any row), and `acc[0..rows] = Σ_k x_{·k} D̃_k x_{target,k}` (the next
/// pivot's inner products), over the columns from `lo` on (the pivot and target rows must
/// be zero before it).
#[inline(always)]
#[allow(clippy::too_many_arguments)] // the sweep's workspace, passed apart to borrow apart
fn pass<T: Real, const FMA: bool>(
    w: &mut [T],
    ldr: usize,
    weights: &[T],
    coef: &[T],
    piv: &mut [T],
    s: &mut [T],
    acc: &mut [T],
    rows: usize,
    pivot: usize,
    target: usize,
    lo: usize,
    wide: Option<Avx512>,
) {
    // the pivot row and the target row's new values (scalar, strided), from the first
    // column where either may be non-zero (`lo`: before it both rows are zero)
    let c_t = coef[target];
    let w = &mut w[lo * ldr..];
    let (piv, s) = (&mut piv[lo..], &mut s[lo..]);
    debug_assert!(pivot < ldr && target < ldr);
    for (((col, pk), sk), &dk) in w
        .chunks_exact(ldr)
        .zip(piv.iter_mut())
        .zip(s.iter_mut())
        .zip(&weights[lo..])
    {
        *pk = col[pivot];
        *sk = dk * fmadd::<T, FMA>(c_t, *pk, col[target]);
    }
    // blocks of up to three vectors of rows share the loads of the pivot row and of s
    let blocks = rows.div_ceil(LANES);
    let mut b = 0;
    while b < blocks {
        match blocks - b {
            1 => tile::<T, FMA, LANES>(w, ldr, coef, piv, s, acc, b * LANES, wide),
            2 => tile::<T, FMA, { 2 * LANES }>(w, ldr, coef, piv, s, acc, b * LANES, wide),
            _ => tile::<T, FMA, { 3 * LANES }>(w, ldr, coef, piv, s, acc, b * LANES, wide),
        }
        b += 3;
    }
}

/// Rows `i0 .. i0 + R` of one pass (see [`pass`]), with two accumulators of `R` rows held
/// in registers across the columns (two partial sums over `k`).
#[inline(always)]
#[allow(clippy::too_many_arguments)] // the sweep's workspace, passed apart to borrow apart
fn tile<T: Real, const FMA: bool, const R: usize>(
    w: &mut [T],
    ldr: usize,
    coef: &[T],
    piv: &[T],
    s: &[T],
    acc: &mut [T],
    i0: usize,
    wide: Option<Avx512>,
) {
    let mut c = [T::zero(); R];
    c.copy_from_slice(&coef[i0..i0 + R]);
    let mut a0 = [T::zero(); R];
    let mut a1 = [T::zero(); R];
    let mut columns = w.chunks_exact_mut(ldr).zip(piv.iter().zip(s));
    while let Some((col, (&pk, &sk))) = columns.next() {
        update::<T, FMA, R>(&mut col[i0..i0 + R], &c, pk, sk, &mut a0, wide);
        let Some((col, (&pk, &sk))) = columns.next() else {
            break;
        };
        update::<T, FMA, R>(&mut col[i0..i0 + R], &c, pk, sk, &mut a1, wide);
    }
    for ((out, &x), &y) in acc[i0..i0 + R].iter_mut().zip(&a0).zip(&a1) {
        *out = x + y;
    }
}

/// One block of one column: `x = col + c · pk` (stored), `a += x · sk`; for `f64` with
/// `wide` (the AVX-512 clone), in explicit 512-bit vectors with the same operations.
#[inline(always)]
fn update<T: Real, const FMA: bool, const R: usize>(
    col: &mut [T],
    c: &[T; R],
    pk: T,
    sk: T,
    a: &mut [T; R],
    wide: Option<Avx512>,
) {
    if let Some(wide) = wide.filter(|_| FMA == FMA_STATIC && R.is_multiple_of(8)) {
        let colf = <&mut [T; R]>::try_from(&mut *col)
            .ok()
            .and_then(|x| (x as &mut dyn Any).downcast_mut::<[f64; R]>());
        let cf = (c as &dyn Any).downcast_ref::<[f64; R]>();
        let pf = (&pk as &dyn Any).downcast_ref::<f64>();
        let sf = (&sk as &dyn Any).downcast_ref::<f64>();
        let af = (&mut *a as &mut dyn Any).downcast_mut::<[f64; R]>();
        if let (Some(colf), Some(cf), Some(&pf), Some(&sf), Some(af)) = (colf, cf, pf, sf, af) {
            let blocks = colf
                .as_chunks_mut::<8>()
                .0
                .iter_mut()
                .zip(cf.as_chunks::<8>().0)
                .zip(af.as_chunks_mut::<8>().0);
            for ((w8, c8), a8) in blocks {
                wide.update8(w8, c8, pf, sf, a8);
            }
            return;
        }
    }
    for ((wl, &cl), al) in col.iter_mut().zip(c).zip(a.iter_mut()) {
        let x = fmadd::<T, FMA>(cl, pk, *wl);
        *wl = x;
        *al = fmadd::<T, FMA>(x, sk, *al);
    }
}

/// `a += x · b` for one block of rows (`wide`: as in [`update`]).
#[inline(always)]
fn axpy_block<T: Real, const FMA: bool>(a: &mut [T; LANES], x: &[T], b: T, wide: Option<Avx512>) {
    if let Some(wide) = wide.filter(|_| FMA == FMA_STATIC) {
        let xf = <&[T; LANES]>::try_from(x)
            .ok()
            .and_then(|x| (x as &dyn Any).downcast_ref::<[f64; LANES]>());
        let bf = (&b as &dyn Any).downcast_ref::<f64>();
        let af = (&mut *a as &mut dyn Any).downcast_mut::<[f64; LANES]>();
        if let (Some(xf), Some(&bf), Some(af)) = (xf, bf, af) {
            wide.axpy8(af, xf, bf);
            return;
        }
    }
    for (s, &xl) in a.iter_mut().zip(x) {
        *s = fmadd::<T, FMA>(xl, b, *s);
    }
}

/// `out = Φ U` (`U` upper triangular: only `U_lk`, `l ≤ k`, is read), with `Φ` padded to
/// the stride `ldr` and `out` of stride `ldr`: column `k` is `Σ_{l ≤ k} Φ[:, l] U_lk`, in
/// increasing `l`, up to three vector blocks of rows at a time (independent chains).
#[inline(always)]
fn phi_times_upper<T: Real, const FMA: bool>(
    out: &mut [T],
    phi_p: &[T],
    u: &[T],
    n: usize,
    ldr: usize,
    wide: Option<Avx512>,
) {
    let blocks = ldr / LANES;
    let mut b = 0;
    while b < blocks {
        match blocks - b {
            1 => product_tile::<T, FMA, 1>(out, phi_p, u, n, ldr, b * LANES, wide),
            2 => product_tile::<T, FMA, 2>(out, phi_p, u, n, ldr, b * LANES, wide),
            _ => product_tile::<T, FMA, 3>(out, phi_p, u, n, ldr, b * LANES, wide),
        }
        b += 3;
    }
}

/// Rows `i0 .. i0 + B·LANES` of [`phi_times_upper`].
#[inline(always)]
fn product_tile<T: Real, const FMA: bool, const B: usize>(
    out: &mut [T],
    phi_p: &[T],
    u: &[T],
    n: usize,
    ldr: usize,
    i0: usize,
    wide: Option<Avx512>,
) {
    for (k, col) in out.chunks_exact_mut(ldr).take(n).enumerate() {
        let mut a = [[T::zero(); LANES]; B];
        for (src, &ulk) in phi_p.chunks_exact(ldr).zip(&u[k * n..k * n + k + 1]) {
            for (bb, ab) in a.iter_mut().enumerate() {
                let o = i0 + bb * LANES;
                axpy_block::<T, FMA>(ab, &src[o..o + LANES], ulk, wide);
            }
        }
        for (bb, ab) in a.iter().enumerate() {
            let o = i0 + bb * LANES;
            col[o..o + LANES].copy_from_slice(ab);
        }
    }
}
