//! The blocked column-major MWGS sweep behind [`thornton_update`](super::thornton_update).
//!
//! ## Layout
//! `W = [G U_q  Φ U]` (`n × L`, `L = p + n`) is stored **column-major** with the row stride
//! `ldr` = `n` rounded up to a multiple of [`LANES`]: `W[i + k·ldr]`, padding rows zero. A
//! column of `Φ U` is written straight into its column of `W` (no scatter into rows).
//!
//! ## Blocks of rows (block modified Gram–Schmidt)
//! The sweep takes the pivots `j = n−1, …, 0`. For pivot `j` it needs the weighted inner
//! products `a_i = Σ_k W_ik D̃_k W_jk` for `i ≤ j` (`a_j = σ_j = D̄_j`, `Ū_ij = a_i / σ_j`),
//! then the modified Gram–Schmidt step `W_ik ← W_ik − Ū_ij W_jk` (`i < j`).
//!
//! The rows are taken in blocks of [`LANES`] (`8t … 8t + 7`, the last block first; a block is
//! one vector of a column). Inside a block, pivot by pivot, as MGS (the fused pass below);
//! then the rows above the block are projected against the whole finished block at once:
//! `Ū_IJ = W_I D̃ V_Jᵀ D̄_J⁻¹`, `W_I ← W_I − Ū_IJ V_J`, two products of 8-row tiles
//! (`project_rows_above`). Those inner products are taken before the steps of the block's
//! later pivots instead of after them, which changes them by `Ū_ij' v_j' D̃ v_jᵀ` with
//! `v_j' D̃ v_jᵀ = 0` in exact arithmetic: the same factors, with the rounding of block MGS,
//! whose loss of orthogonality is that of MGS when the block is itself done by MGS (Jalby &
//! Philippe 1991, *Stability analysis and improvement of the block Gram–Schmidt
//! algorithm*). `D̄_j` is still a weighted sum of squares, so it cannot be negative.
//!
//! ## One pass per pivot inside a block
//! The pass over column `k` for pivot `j` updates the block's rows of `W[·, k]` and, in the
//! same pass, accumulates the inner products of the **next** pivot `j−1` from the updated
//! values, as vector operations along `i` (a column of the block) with no horizontal
//! reduction:
//!
//! $$ x_{ik} = W_{ik} - \bar U_{ij} W_{jk},\qquad
//!    a'_i \mathrel{+}= x_{ik}\,\big(\tilde D_k\, x_{j-1,k}\big) \quad (i < j). $$
//!
//! *Why this is MGS exactly.* In the textbook order (Bierman 1977 §VI.3) the inner products
//! of pivot `j−1` are taken on the rows after every step of pivots `n−1, …, j`, i.e. on
//! `x_{·k}`; pivot `j−1` reads nothing else, and no later step of pivot `j` changes `x`
//! (each entry `W_ik`, `i < j`, is updated once by pivot `j`). So `a'` holds the same sums
//! as the textbook's, of the same terms; only the order of the additions differs (two
//! partial sums over `k`). A block's first pivot's products come from a pass with zero
//! coefficients (`x = W` exactly: `W + 0 · y = W` for finite `y`).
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
//! use explicit 512-bit vectors ([`wide`](super::wide), the same operations and bits). For
//! `n ≤ 8` there is one block, and the sweep is the unblocked MGS.
//!
//! The scratch (`W`, `Φ` padded when `n < 8`, `D̃`, the block's broadcast panel) is a
//! [`SweepWork`] the filter keeps between steps: a time update allocates nothing.

use super::columns::{copy_column, pad_columns};
use super::wide::{Avx512, axpy_lanes};
use crate::Real;
use crate::linalg::tiled::{FMA_STATIC, fmadd};

/// Rows per vector block (one 512-bit or two 256-bit vectors of `f64`).
pub(super) const LANES: usize = 8;

/// The scratch of one sweep, kept between calls (by the filter) so that a time update does
/// not allocate: `buf` holds `W`, the padded `Φ` (`n < 8`), `D̃` and the block panel,
/// `first` the bounds on the first non-zero column of each row. Resized (zeroed) when the sizes change.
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

/// Sizes a sweep's outputs for `n` states: `u` becomes the `n × n` identity when its size
/// changes and is kept otherwise (a sweep writes only the strict upper triangle of `u`, so
/// the rest stays the identity's from one sweep to the next), `d` gets `n` entries.
pub(super) fn size_outputs<T: Real>(u: &mut Vec<T>, d: &mut Vec<T>, n: usize) {
    if u.len() != n * n {
        u.clear();
        u.resize(n * n, T::zero());
        for i in 0..n {
            u[i + i * n] = T::one();
        }
    }
    d.resize(n, T::zero());
}

/// The length of the sweep's scratch for `n` states and `p` noise columns.
fn scratch_len(n: usize, p: usize) -> usize {
    let ldr = n.div_ceil(LANES) * LANES;
    let cols = p + n;
    ldr * cols + padded_phi_len(n, ldr) + cols + LANES * cols
}

/// The length of the padded copy of `Φ`: only `n < 8` needs one ([`phi_times_upper`]).
fn padded_phi_len(n: usize, ldr: usize) -> usize {
    if n < LANES { ldr * n } else { 0 }
}

crate::linalg::dispatch::simd_dispatch! {
/// Writes the UD factors of `Φ U D Uᵀ Φᵀ + G diag(q) Gᵀ` into `u_out` (strict upper
/// triangle; the rest must already be the identity's) and `d_out`, on the best SIMD target
/// of the CPU. All matrices column-major: `phi`, `u` (`n × n`), `g` (`n × p`); `buf` of
/// [`scratch_len`] (its padding rows are zeroed by every sweep: a padding row's value is
/// multiplied by a zero coefficient in the projections, so a non-finite one left by an
/// overflowing sweep would reach the state rows), `first` of `n`; `g_upper` as in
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
    // W, Φ padded to the stride ldr (n < 8 only), D̃, the block's broadcast panel (the
    // caller's scratch)
    let (w, rest) = buf.split_at_mut(ldr * cols);
    let (phi_p, rest) = rest.split_at_mut(padded_phi_len(n, ldr));
    let (weights, rest) = rest.split_at_mut(cols);
    let panel = &mut rest[..LANES * cols];
    copy_column(weights, q);
    copy_column(&mut weights[p..], d);
    // zero the padding rows of W (a sweep that overflowed may have left non-finite values
    // in them, and a padding row's value multiplies its zero coefficient in a projection),
    // then write W = [G  Φ U] over the rows 0..n
    if ldr != n {
        let zero = [T::zero(); LANES];
        for col in w.chunks_exact_mut(ldr) {
            copy_column(&mut col[ldr - LANES..], &zero);
        }
    }
    pad_columns(w, g, n, ldr);
    phi_times_upper::<T, FMA>(&mut w[p * ldr..], phi, phi_p, u, n, ldr, wide);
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
    // the row blocks [8t, 8t + 8), the last first: MGS inside the block, then the rows
    // above it projected against the whole block at once (block modified Gram–Schmidt)
    for t in (0..ldr / LANES).rev() {
        let (j0, j1) = (t * LANES, ((t + 1) * LANES).min(n));
        // the block's rows are zero left of the least of their bounds
        let lo = first[j0..j1].iter().copied().min().unwrap_or(cols);
        block_mgs::<T, FMA>(
            &mut w[lo * ldr..],
            ldr,
            &weights[lo..],
            (j0, j1, lo),
            first,
            d_out,
            u_out,
            wide,
        );
        if j0 > 0 {
            project_rows_above::<T, FMA>(
                &mut w[lo * ldr..],
                ldr,
                &weights[lo..],
                (j0, j1),
                d_out,
                u_out,
                panel,
                wide,
            );
            for f in &mut first[..j0] {
                *f = (*f).min(lo);
            }
        }
    }
}

/// Modified Gram–Schmidt inside one block of rows `j0 .. j1` (`w`, `weights`: from the
/// block's first column `lo` on; `first` the rows' bounds): for each pivot `j`, last
/// first, `D̄_j = σ_j` and `Ū_ij = a_i / σ_j` (`i` in the block, `i < j`) from the inner
/// products of the previous pass, then one fused pass (see [`fused_pass`]). A zero pivot
/// leaves column `j` of `Ū` the unit vector and the rows as they are.
#[inline(always)]
#[allow(clippy::too_many_arguments)] // the sweep's workspace, passed apart to borrow apart
fn block_mgs<T: Real, const FMA: bool>(
    w: &mut [T],
    ldr: usize,
    weights: &[T],
    (j0, j1, lo): (usize, usize, usize),
    first: &mut [usize],
    d_out: &mut [T],
    u_out: &mut [T],
    wide: Option<Avx512>,
) {
    let n = d_out.len();
    let last = j1 - j0 - 1;
    // the first pivot's inner products: a pass with zero coefficients (x = W)
    let zero = [T::zero(); LANES];
    let start = first[j1 - 1].max(lo) - lo;
    let mut a = fused_pass::<T, FMA>(w, ldr, weights, j0, &zero, (last, last), start, wide);
    for jl in (0..=last).rev() {
        let j = j0 + jl;
        let sigma = a[jl];
        let column = &mut u_out[j * n + j0..j * n + j];
        // (a non-finite σ from overflow passes on to D̄ and is caught by the caller)
        let c = if sigma.is_finite() && sigma <= T::zero() {
            // zero weighted norm: D̄_j = 0, column j of Ū stays e_j, no update
            d_out[j] = T::zero();
            copy_column(column, &zero[..jl]);
            zero
        } else {
            d_out[j] = sigma;
            // all lanes at once (one vector division; the lanes from the pivot's on are
            // not used: their coefficients are zero)
            let uj: [T; LANES] = std::array::from_fn(|l| a[l] / sigma);
            copy_column(column, &uj[..jl]);
            std::array::from_fn(|l| if l < jl { -uj[l] } else { T::zero() })
        };
        if jl == 0 {
            break;
        }
        let start = first[j].min(first[j - 1]).max(lo) - lo;
        a = fused_pass::<T, FMA>(w, ldr, weights, j0, &c, (jl, jl - 1), start, wide);
        let fj = first[j];
        for f in &mut first[j0..j] {
            *f = (*f).min(fj);
        }
    }
}

/// One pass over the columns (from `start` on) of the block at row `j0`, pivot lane `pl`,
/// next pivot lane `tl`: `x = W + c · W[pl, ·]` (stored; `c` is `−Ū_{·,pivot}`, zero from
/// the pivot's lane on), and the next pivot's inner products `Σ_k x_{·k} D̃_k x_{tl,k}`,
/// returned (two partial sums over `k`, alternate columns).
///
/// *Why this is MGS exactly.* In the textbook order the inner products of the next pivot
/// are taken on the rows after every step of the later pivots, i.e. on `x`; no later step
/// of this pivot changes `x` (each entry is updated once per pivot), so the sums are the
/// textbook's, of the same terms, in another order.
#[inline(always)]
#[allow(clippy::too_many_arguments)] // the sweep's workspace, passed apart to borrow apart
fn fused_pass<T: Real, const FMA: bool>(
    w: &mut [T],
    ldr: usize,
    weights: &[T],
    j0: usize,
    c: &[T; LANES],
    (pl, tl): (usize, usize),
    start: usize,
    wide: Option<Avx512>,
) -> [T; LANES] {
    let mut a0 = [T::zero(); LANES];
    let mut a1 = [T::zero(); LANES];
    let mut columns = w[start * ldr..]
        .chunks_exact_mut(ldr)
        .zip(&weights[start..]);
    while let Some((col, &dk)) = columns.next() {
        fused_step::<T, FMA>(&mut col[j0..j0 + LANES], c, (pl, tl), dk, &mut a0, wide);
        let Some((col, &dk)) = columns.next() else {
            break;
        };
        fused_step::<T, FMA>(&mut col[j0..j0 + LANES], c, (pl, tl), dk, &mut a1, wide);
    }
    std::array::from_fn(|l| a0[l] + a1[l])
}

/// One column of [`fused_pass`]: `x = block + c · block[pl]` (stored), `a += x · D̃_k x[tl]`;
/// for `f64` with `wide` (the AVX-512 clone), in explicit 512-bit vectors with the same
/// operations ([`mgs_step`](crate::linalg::wide::mgs_step), which other types do not
/// take).
#[inline(always)]
fn fused_step<T: Real, const FMA: bool>(
    block: &mut [T],
    c: &[T; LANES],
    (pl, tl): (usize, usize),
    dk: T,
    a: &mut [T; LANES],
    wide: Option<Avx512>,
) {
    if let Some(wide) = wide.filter(|_| FMA == FMA_STATIC)
        && let Ok(w8) = <&mut [T; LANES]>::try_from(&mut *block)
        && crate::linalg::wide::mgs_step(wide, w8, c, (pl, tl), dk, a)
    {
        return;
    }
    let pk = block[pl];
    for (o, &cl) in block.iter_mut().zip(c) {
        *o = fmadd::<T, FMA>(cl, pk, *o);
    }
    let sk = dk * block[tl];
    for (al, &xl) in a.iter_mut().zip(&*block) {
        *al = fmadd::<T, FMA>(xl, sk, *al);
    }
}

/// The rows `0..j0` of `W` (column-major, from the block's first column `lo` on: `w`,
/// `weights`) projected against the finished rows `v_j`, `j ∈ j0 .. j1`:
/// `Ū_ij = w_i D̃ v_jᵀ / D̄_j` (zero where `D̄_j` is a zero pivot) into `u_out`, then
/// `w_i ← w_i − Σ_j Ū_ij v_j`. The inner products use `w_i` before any of the block's
/// steps; the textbook MGS takes them after the steps of the block's later pivots, which
/// differ by `Ū_ij' v_j' D̃ v_jᵀ` = 0 in exact arithmetic (the rows of a block are
/// orthogonal): block MGS (Jalby & Philippe 1991), as two products of 8-row tiles with the
/// block's entries broadcast per column (`panel`: `D̃_k v_jk`).
#[inline(always)]
#[allow(clippy::too_many_arguments)] // the sweep's workspace, passed apart to borrow apart
fn project_rows_above<T: Real, const FMA: bool>(
    w: &mut [T],
    ldr: usize,
    weights: &[T],
    (j0, j1): (usize, usize),
    d_out: &[T],
    u_out: &mut [T],
    panel: &mut [T],
    wide: Option<Avx512>,
) {
    let n = d_out.len();
    let m = weights.len();
    let w = &mut w[..m * ldr];
    let panel = &mut panel[..m * LANES];
    // (the block's padding rows, past the last state, are zero)
    for ((pk, col), &dk) in panel
        .chunks_exact_mut(LANES)
        .zip(w.chunks_exact(ldr))
        .zip(weights)
    {
        if let (Some(pk), Some(v)) = (
            pk.first_chunk_mut::<LANES>(),
            col[j0..].first_chunk::<LANES>(),
        ) {
            *pk = v.map(|v| dk * v);
        }
    }
    for i0 in (0..j0).step_by(LANES) {
        // a[jj] = w_{i0 .. i0+8} D̃ v_{j0+jj}ᵀ
        let mut a = [[T::zero(); LANES]; LANES];
        for (col, pk) in w.chunks_exact(ldr).zip(panel.chunks_exact(LANES)) {
            let x: [T; LANES] = std::array::from_fn(|l| col[i0 + l]);
            for (aj, &sk) in a.iter_mut().zip(pk) {
                axpy_lanes::<T, FMA, LANES>(aj, &x, sk, wide);
            }
        }
        // −Ū_ij, zero for a zero pivot (as inside the block) and for the block's padding
        let mut c = [[T::zero(); LANES]; LANES];
        for (j, (cj, aj)) in (j0..j1).zip(c.iter_mut().zip(&a)) {
            let sigma = d_out[j];
            let out = &mut u_out[j * n + i0..j * n + i0 + LANES];
            if sigma.is_finite() && sigma <= T::zero() {
                out.fill(T::zero());
            } else {
                for ((o, cl), &al) in out.iter_mut().zip(cj.iter_mut()).zip(aj) {
                    let uij = al / sigma;
                    *o = uij;
                    *cl = -uij;
                }
            }
        }
        // w_i ← w_i − Σ_j Ū_ij v_j, the block's last pivot first (the textbook's order)
        for col in w.chunks_exact_mut(ldr) {
            let mut x: [T; LANES] = std::array::from_fn(|l| col[i0 + l]);
            for (cj, &v) in c.iter().zip(&col[j0..j0 + LANES]).rev() {
                axpy_lanes::<T, FMA, LANES>(&mut x, cj, v, wide);
            }
            col[i0..i0 + LANES].copy_from_slice(&x);
        }
    }
}

/// `out = Φ U` (`U` upper triangular: only `U_lk`, `l ≤ k`, is read), `out` of stride
/// `ldr`: column `k` is `Σ_{l ≤ k} Φ[:, l] U_lk`, in increasing `l`, up to three vector
/// blocks of rows at a time (independent chains).
///
/// For `n ≥ 8`, `Φ` is read in place (stride `n`): the blocks start at rows `0, 8, …` and
/// the last one at row `n − 8`, so that it ends at the last row instead of in the padding.
/// It overlaps the block before it; the rows they share get the same values from both (the
/// same operations in the same order), and the padding rows of `out` are not written. For
/// `n < 8`, `Φ` is first copied into `phi_p` (stride `ldr`, zero padding).
#[inline(always)]
#[allow(clippy::too_many_arguments)] // the operands, the output and the scratch
fn phi_times_upper<T: Real, const FMA: bool>(
    out: &mut [T],
    phi: &[T],
    phi_p: &mut [T],
    u: &[T],
    n: usize,
    ldr: usize,
    wide: Option<Avx512>,
) {
    let (src, stride, last) = if n >= LANES {
        (phi, n, n - LANES)
    } else {
        pad_columns(phi_p, phi, n, ldr);
        (&*phi_p, ldr, 0)
    };
    let blocks = ldr / LANES;
    let at = |b: usize| (b * LANES).min(last);
    let mut b = 0;
    while b < blocks {
        match blocks - b {
            1 => product_tile::<T, FMA, 1>(out, src, stride, u, n, ldr, [at(b)], wide),
            2 => {
                product_tile::<T, FMA, 2>(out, src, stride, u, n, ldr, [at(b), at(b + 1)], wide);
            }
            _ => product_tile::<T, FMA, 3>(
                out,
                src,
                stride,
                u,
                n,
                ldr,
                [at(b), at(b + 1), at(b + 2)],
                wide,
            ),
        }
        b += 3;
    }
}

/// The row blocks starting at `rows` of [`phi_times_upper`] (`src`: `Φ`, columns `stride`
/// apart).
#[inline(always)]
#[allow(clippy::too_many_arguments)] // the operands, the output and the blocks
fn product_tile<T: Real, const FMA: bool, const B: usize>(
    out: &mut [T],
    src: &[T],
    stride: usize,
    u: &[T],
    n: usize,
    ldr: usize,
    rows: [usize; B],
    wide: Option<Avx512>,
) {
    for (k, col) in out.chunks_exact_mut(ldr).take(n).enumerate() {
        let mut a = [[T::zero(); LANES]; B];
        // (whole columns of Φ, `stride` long: the bound of each block's slice is the same in
        // every iteration, and the optimizer hoists it)
        for (column, &ulk) in src.chunks_exact(stride).zip(&u[k * n..k * n + k + 1]) {
            for (ab, &o) in a.iter_mut().zip(&rows) {
                axpy_lanes::<T, FMA, LANES>(ab, &column[o..o + LANES], ulk, wide);
            }
        }
        for (ab, &o) in a.iter().zip(&rows) {
            col[o..o + LANES].copy_from_slice(ab);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::random::SplitMix64;

    /// A seeded time update of size `n` (`G = U_q` unit upper triangular, `p = n`), column
    /// major: `(Φ, U, D, U_q, q)`, the entries of `Φ` scaled by `scale`.
    fn case(rng: &mut SplitMix64, n: usize, scale: f64) -> [Vec<f64>; 5] {
        // (uniform in [−a/2, a/2))
        let mut v = |a: f64| 0.5 * a * rng.uniform();
        let phi = (0..n * n)
            .map(|i| scale * (f64::from(u8::from(i % (n + 1) == 0)) + v(0.6)))
            .collect();
        let upper = |v: &mut dyn FnMut(f64) -> f64| -> Vec<f64> {
            (0..n * n)
                .map(|i| match (i % n).cmp(&(i / n)) {
                    std::cmp::Ordering::Less => v(2.0),
                    std::cmp::Ordering::Equal => 1.0,
                    std::cmp::Ordering::Greater => 0.0,
                })
                .collect()
        };
        let u = upper(&mut v);
        let g = upper(&mut v);
        let d = (0..n).map(|_| 0.6 + v(1.0)).collect();
        let q = (0..n).map(|_| 0.6 + v(1.0)).collect();
        [phi, u, d, g, q]
    }

    /// `(U, D)` of one sweep of `c` with `work`.
    fn run_with(work: &mut SweepWork<f64>, c: &[Vec<f64>; 5]) -> (Vec<f64>, Vec<f64>) {
        let n = c[2].len();
        let mut u = vec![0.0; n * n];
        for j in 0..n {
            u[j * n + j] = 1.0;
        }
        let mut d = vec![0.0; n];
        work.sweep(&c[0], &c[1], &c[2], &c[3], &c[4], true, &mut u, &mut d);
        (u, d)
    }

    #[test]
    fn a_kept_workspace_gives_a_fresh_ones_bits_after_an_overflow_and_a_change_of_size() {
        let mut rng = SplitMix64::new(31);
        let mut work = SweepWork::default();
        for n in [21, 9, 21, 13, 3, 16, 21] {
            // an overflowing sweep first (its workspace is left holding non-finite values,
            // the padding rows included), then a finite one on the same workspace
            let (_, d_bad) = run_with(&mut work, &case(&mut rng, n, 1e200));
            assert!(d_bad.iter().any(|v| !v.is_finite()), "n = {n}: no overflow");
            let c = case(&mut rng, n, 1.0);
            let kept = run_with(&mut work, &c);
            let fresh = run_with(&mut SweepWork::default(), &c);
            assert!(
                kept.1.iter().all(|v| v.is_finite() && *v > 0.0),
                "n = {n}: {:?}",
                kept.1
            );
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&kept.0), bits(&fresh.0), "n = {n}: U");
            assert_eq!(bits(&kept.1), bits(&fresh.1), "n = {n}: D");
        }
    }
}
