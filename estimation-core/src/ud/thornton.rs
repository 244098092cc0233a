//! Thornton's modified weighted Gram–Schmidt (MWGS) time update of the UD factors.
//!
//! ## Algorithm
//! The predicted covariance `P(−) = Φ U D Uᵀ Φᵀ + G Q Gᵀ`, with the process noise in UD
//! form `Q = U_q D_q U_qᵀ` (or diagonal: `U_q = I`), is `W D̃ Wᵀ` with
//!
//! $$ W = [\,\Phi U \;\; G U_q\,] \in \mathbb{R}^{n\times(n+p)},\qquad
//!    \tilde D = \operatorname{diag}(D, D_q). $$
//!
//! Orthogonalizing the rows `w_j` of `W` in the `D̃`-weighted inner product, from the last
//! row to the first (Thornton 1976; Bierman 1977 §VI.3; Grewal & Andrews §6.6), gives the
//! factors of `P(−)` directly:
//!
//! $$ \bar d_j = w_j \tilde D w_j^\top,\qquad \bar U_{ij} = w_i \tilde D w_j^\top / \bar d_j,
//!    \qquad w_i \leftarrow w_i - \bar U_{ij} w_j \quad (i < j). $$
//!
//! Every `\bar d_j` is a weighted sum of squares with non-negative weights, so it cannot be
//! negative. A row with `\bar d_j = 0` (semi-definite `P(−)`) leaves column `j` of `Ū` as
//! the unit vector.

use crate::Real;
use crate::linalg::kernels;
use nalgebra::{DefaultAllocator, Dim, OMatrix, OVector, allocator::Allocator};

/// Returns the UD factors of `Φ U D Uᵀ Φᵀ + G diag(q) Gᵀ`.
///
/// `g` is `G U_q` when the process noise is given in UD form, `G` when it is diagonal; `q`
/// is the diagonal `D_q` (non-negative, checked by the caller).
///
/// The rows `w_i = [ (Φ U)_i  G_i ]` of `W` are copied into contiguous, zero-padded
/// columns of a workspace (stride a multiple of 8), so every weighted inner product
/// `w_i D̃ w_jᵀ` is one dot product and every Gram–Schmidt step `w_i ← w_i − Ū_ij w_j` one
/// axpy over whole, equally long rows (the private `mwgs_sweep`): loops that vectorize, instead of the
/// short, variable-length column pieces of the textbook loop.
#[must_use]
pub fn thornton_update<T: Real, N: Dim, P: Dim>(
    phi: &OMatrix<T, N, N>,
    u: &OMatrix<T, N, N>,
    d: &OVector<T, N>,
    g: &OMatrix<T, N, P>,
    q: &OVector<T, P>,
) -> (OMatrix<T, N, N>, OVector<T, N>)
where
    DefaultAllocator: Allocator<N, N> + Allocator<N> + Allocator<N, P> + Allocator<P>,
{
    let (nn, _) = phi.shape_generic();
    let (n, p) = (phi.nrows(), g.ncols());
    let mut phi_u = OMatrix::<T, N, N>::zeros_generic(nn, nn);
    kernels::gemm_upper_right(phi_u.as_mut_slice(), phi.as_slice(), u.as_slice(), n);
    // row i of W stored as [G_i, (Φ U)_i, 0…] (G first: an upper triangular G keeps its
    // leading zeros, so the sweep can start each row at the first non-zero block of 8);
    // the stride is p + n rounded up to a multiple of 8
    let ld = (n + p).div_ceil(8) * 8;
    let mut rows = vec![T::zero(); n * ld];
    let mut weights = vec![T::zero(); 2 * ld];
    let (weights, wd) = weights.split_at_mut(ld);
    weights[..p].copy_from_slice(q.as_slice());
    weights[p..p + n].copy_from_slice(d.as_slice());
    scatter_rows(&mut rows, ld, 0, g.as_slice(), n);
    scatter_rows(&mut rows, ld, p, phi_u.as_slice(), n);
    let mut u_new = OMatrix::<T, N, N>::identity_generic(nn, nn);
    let mut d_new = OVector::<T, N>::zeros_generic(nn, nalgebra::Const::<1>);
    let mut coef = d.clone();
    mwgs_sweep(
        &mut rows,
        ld,
        weights,
        wd,
        u_new.as_mut_slice(),
        d_new.as_mut_slice(),
        coef.as_mut_slice(),
    );
    (u_new, d_new)
}

/// Copies the column-major `a` (`n` rows) into `rows` as rows: `a[i, k]` goes to
/// `rows[i · ld + offset + k]`.
#[inline(always)]
fn scatter_rows<T: Real>(rows: &mut [T], ld: usize, offset: usize, a: &[T], n: usize) {
    if n == 0 {
        return;
    }
    for (k, column) in a.chunks_exact(n).enumerate() {
        for (row, &v) in rows.chunks_exact_mut(ld).zip(column) {
            row[offset + k] = v;
        }
    }
}

/// Rows per block of the fused sweep: four rows share every load of the pivot row and of
/// the next pivot's weighted row.
const ROWS: usize = 4;

/// Row `j`'s first block of 8 with a non-zero entry, times 8 (the leading zeros of an upper
/// triangular `G`: the products over the skipped entries are all zero), and `wd[lo..] =
/// D̃ w_j` from there; returns `(lo, σ_j = w_j D̃ w_jᵀ)`.
#[inline(always)]
fn pivot<T: Real>(w_j: &[T], weights: &[T], wd: &mut [T]) -> (usize, T) {
    let lo = w_j.iter().position(|&v| v != T::zero()).unwrap_or(0) / 8 * 8;
    for ((o, &v), &dk) in wd[lo..].iter_mut().zip(&w_j[lo..]).zip(&weights[lo..]) {
        *o = v * dk;
    }
    (lo, kernels::dot(&w_j[lo..], &wd[lo..]))
}

/// For `R` rows `y_r` (stride `ld` in `block`), from column `from`: `y_r ← y_r − c_r x` on the
/// columns `≥ lo_x` (where `x` may be non-zero), and the dot products `y_r · w` (the updated
/// `y_r`) on the columns `≥ lo_w`, each in eight lanes summed as [`kernels::dot`] sums them
/// (bit-identical to an axpy pass followed by a dot pass). `from`, `lo_x`, `lo_w` and `ld`
/// are multiples of 8.
#[inline(always)]
#[allow(clippy::too_many_arguments)] // the sweep's state: rows, coefficients, two ranges
fn update_and_dot<T: Real, const R: usize>(
    block: &mut [T],
    ld: usize,
    c: &[T],
    x: &[T],
    lo_x: usize,
    w: &[T],
    lo_w: usize,
    out: &mut [T],
) {
    let from = lo_x.min(lo_w);
    let mut acc = [[T::zero(); 8]; R];
    let mut k = from;
    while k < ld {
        let (xs, ws) = (&x[k..k + 8], &w[k..k + 8]);
        for (r, acc_r) in acc.iter_mut().enumerate() {
            let y = &mut block[r * ld + k..r * ld + k + 8];
            if k >= lo_x {
                let s = -c[r];
                for (yl, &xl) in y.iter_mut().zip(xs) {
                    *yl = kernels::mul_add(xl, s, *yl);
                }
            }
            if k >= lo_w {
                for ((a, &yl), &wl) in acc_r.iter_mut().zip(y.iter()).zip(ws) {
                    *a = kernels::mul_add(yl, wl, *a);
                }
            }
        }
        k += 8;
    }
    for (o, a) in out.iter_mut().zip(&acc) {
        *o = ((a[0] + a[4]) + (a[1] + a[5])) + ((a[2] + a[6]) + (a[3] + a[7]));
    }
}

/// The modified weighted Gram–Schmidt sweep, from the last row to the first, on the `n`
/// rows stored as the columns (stride `ld`, a multiple of 8) of `rows` (overwritten), with
/// the weights `D̃` in `weights` (`ld`, zero-padded); `wd` (`ld`) and `coef` (`n`) are
/// scratch. Writes `D̄` into `d_out` and the strict upper triangle of `Ū` into `u_out`
/// (`n × n`, column-major; its diagonal and lower part are left as they are).
///
/// One pass over the rows per pivot: the Gram–Schmidt step of pivot `j`
/// (`w_i ← w_i − Ū_ij w_j`) and the inner products `w_i D̃ w_{j−1}ᵀ` of the next pivot are
/// fused (row `j − 1` is updated first, so `D̃ w_{j−1}ᵀ` is known), four rows at a time.
/// The arithmetic, and so every rounding, is that of the textbook order: the same products
/// summed in the same order.
///
/// Not inlined on purpose: with the sizes unknown here, the loops compile to vector code
/// (inlined into a `Const<N>` caller, the fully unrolled scalar code is slower).
#[inline(never)]
fn mwgs_sweep<T: Real>(
    rows: &mut [T],
    ld: usize,
    weights: &[T],
    wd: &mut [T],
    u_out: &mut [T],
    d_out: &mut [T],
    coef: &mut [T],
) {
    let n = d_out.len();
    debug_assert!(rows.len() == n * ld && weights.len() == ld && wd.len() == ld);
    if n == 0 {
        return;
    }
    // pivot n − 1: its weighted row and the inner products of every other row with it
    let (mut lo, mut sigma) = pivot(&rows[(n - 1) * ld..], weights, wd);
    for (c, w_i) in coef[..n - 1].iter_mut().zip(rows.chunks_exact(ld)) {
        *c = kernels::dot(&w_i[lo..], &wd[lo..]);
    }
    for j in (0..n).rev() {
        // here coef[..j] holds w_i D̃ w_jᵀ for the current rows i < j
        // (a non-finite σ from overflow passes on to D̄ and is caught by the caller)
        let active = !(sigma.is_finite() && sigma <= T::zero());
        if active {
            d_out[j] = sigma;
            for c in coef[..j].iter_mut() {
                *c /= sigma;
            }
            u_out[j * n..j * n + j].copy_from_slice(&coef[..j]);
        } else {
            // zero weighted norm: D̄_j = 0, column j of Ū stays e_j, no row changes
            d_out[j] = T::zero();
            coef[..j].fill(T::zero());
        }
        if j == 0 {
            break;
        }
        let (head, tail) = rows.split_at_mut(j * ld);
        let w_j = &tail[..ld];
        // row j − 1 first: it is the next pivot
        let next = j - 1;
        if active {
            kernels::axpy(
                &mut head[next * ld + lo..(next + 1) * ld],
                -coef[next],
                &w_j[lo..],
            );
        }
        let (lo_next, sigma_next) = pivot(&head[next * ld..], weights, wd);
        // every other row: this pivot's step, then the next pivot's inner product, in one pass
        let (others, _) = head.split_at_mut(next * ld);
        let lo_x = if active { lo } else { ld };
        let mut i0 = 0;
        while i0 + ROWS <= next {
            let mut dots = [T::zero(); ROWS];
            update_and_dot::<T, ROWS>(
                &mut others[i0 * ld..(i0 + ROWS) * ld],
                ld,
                &coef[i0..i0 + ROWS],
                w_j,
                lo_x,
                wd,
                lo_next,
                &mut dots,
            );
            coef[i0..i0 + ROWS].copy_from_slice(&dots);
            i0 += ROWS;
        }
        while i0 < next {
            let mut dots = [T::zero(); 1];
            update_and_dot::<T, 1>(
                &mut others[i0 * ld..(i0 + 1) * ld],
                ld,
                &coef[i0..i0 + 1],
                w_j,
                lo_x,
                wd,
                lo_next,
                &mut dots,
            );
            coef[i0] = dots[0];
            i0 += 1;
        }
        (lo, sigma) = (lo_next, sigma_next);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ud::UdFactors;
    use nalgebra::{Matrix3, Matrix3x2, Vector2};

    #[test]
    fn reproduces_phi_p_phit_plus_gqgt() {
        let p = Matrix3::new(4.0, 1.0, 0.5, 1.0, 3.0, -0.2, 0.5, -0.2, 2.0);
        let phi = Matrix3::new(1.0, 0.1, 0.0, 0.0, 1.0, 0.1, 0.3, 0.0, 0.9);
        let g = Matrix3x2::new(1.0, 0.0, 0.5, 1.0, 0.0, 2.0);
        let q = Vector2::new(0.2, 0.05);
        let f = UdFactors::factor(&p, "P").unwrap();
        let (u, d) = thornton_update(&phi, &f.u, &f.d, &g, &q);
        let expected = phi * p * phi.transpose() + g * Matrix2::from_diagonal(&q) * g.transpose();
        let rec = crate::ud::factor::reconstruct(&u, &d);
        assert!((rec - expected).norm() < 1e-13);
        for j in 0..3 {
            assert_eq!(u[(j, j)], 1.0);
            for i in j + 1..3 {
                assert_eq!(u[(i, j)], 0.0);
            }
        }
    }
    use nalgebra::Matrix2;

    /// The textbook sweep (all inner products of a pivot, then all its Gram–Schmidt steps),
    /// the order the fused sweep must reproduce bit for bit.
    fn textbook_sweep(
        rows: &mut [f64],
        ld: usize,
        weights: &[f64],
        u_out: &mut [f64],
        d_out: &mut [f64],
    ) {
        let n = d_out.len();
        let mut wd = vec![0.0; ld];
        for j in (0..n).rev() {
            let (head, tail) = rows.split_at_mut(j * ld);
            let w_j = &tail[..ld];
            let lo = w_j.iter().position(|&v| v != 0.0).unwrap_or(0) / 8 * 8;
            for k in lo..ld {
                wd[k] = w_j[k] * weights[k];
            }
            let sigma = kernels::dot(&w_j[lo..], &wd[lo..]);
            if sigma <= 0.0 {
                d_out[j] = 0.0;
                continue;
            }
            d_out[j] = sigma;
            let coef: Vec<f64> = head
                .chunks_exact(ld)
                .map(|w_i| kernels::dot(&w_i[lo..], &wd[lo..]) / sigma)
                .collect();
            for (&c, w_i) in coef.iter().zip(head.chunks_exact_mut(ld)) {
                kernels::axpy(&mut w_i[lo..], -c, &w_j[lo..]);
            }
            u_out[j * n..j * n + j].copy_from_slice(&coef);
        }
    }

    #[test]
    fn fused_sweep_is_bit_identical_to_the_textbook_order() {
        // 11 rows of [G (upper triangular, 7 columns), ΦU (11 columns)], one zero row
        // (a zero pivot) and sizes that exercise the 4-row blocks and the single-row tail
        let (n, p) = (11, 7);
        let ld = (n + p).div_ceil(8) * 8;
        let mut g = crate::problems::SplitMix64::new(7);
        let mut rows = vec![0.0; n * ld];
        for i in 0..n {
            for k in 0..n + p {
                let in_g = k < p;
                if (in_g && k >= i) || !in_g {
                    rows[i * ld + k] = g.uniform();
                }
            }
        }
        rows[5 * ld..6 * ld].fill(0.0);
        let mut weights = vec![0.0; ld];
        for w in weights[..n + p].iter_mut() {
            *w = g.uniform() + 1.5;
        }
        let (mut u_a, mut d_a) = (vec![0.0; n * n], vec![0.0; n]);
        let (mut u_b, mut d_b) = (vec![0.0; n * n], vec![0.0; n]);
        let mut rows_b = rows.clone();
        textbook_sweep(&mut rows_b, ld, &weights, &mut u_b, &mut d_b);
        let (mut wd, mut coef) = (vec![0.0; ld], vec![0.0; n]);
        mwgs_sweep(
            &mut rows, ld, &weights, &mut wd, &mut u_a, &mut d_a, &mut coef,
        );
        assert_eq!(d_b[5], 0.0);
        assert_eq!(d_a, d_b);
        assert_eq!(u_a, u_b);
    }
}
