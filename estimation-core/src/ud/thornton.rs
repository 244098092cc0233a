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

/// The modified weighted Gram–Schmidt sweep, from the last row to the first, on the `n`
/// rows stored as the columns (stride `ld`, a multiple of 8) of `rows` (overwritten), with
/// the weights `D̃` in `weights` (`ld`, zero-padded); `wd` (`ld`) and `coef` (`n`) are
/// scratch. Writes `D̄` into `d_out` and the strict upper triangle of `Ū` into `u_out`
/// (`n × n`, column-major; its diagonal and lower part are left as they are).
///
/// Not inlined on purpose: with the sizes unknown here, the dot products and axpys compile to
/// vector loops (inlined into a `Const<N>` caller, the fully unrolled scalar code is slower).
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
    for j in (0..n).rev() {
        let (head, tail) = rows.split_at_mut(j * ld);
        // row j from its first block of 8 with a non-zero entry (the leading zeros of an
        // upper triangular G): the products over the skipped entries are all zero
        let lo = tail[..ld].iter().position(|&v| v != T::zero()).unwrap_or(0) / 8 * 8;
        let w_j = &tail[lo..ld];
        let wd = &mut wd[lo..];
        for ((o, &v), &dk) in wd.iter_mut().zip(w_j).zip(&weights[lo..]) {
            *o = v * dk;
        }
        let sigma = kernels::dot(w_j, wd);
        // (a non-finite σ from overflow passes on to D̄ and is caught by the caller)
        if sigma.is_finite() && sigma <= T::zero() {
            // zero weighted norm: D̄_j = 0, column j of Ū stays e_j
            d_out[j] = T::zero();
            continue;
        }
        d_out[j] = sigma;
        // Ū_ij = w_i D̃ w_jᵀ / σ for every i < j (all inner products first: independent)
        for (c, w_i) in coef[..j].iter_mut().zip(head.chunks_exact(ld)) {
            *c = kernels::dot(&w_i[lo..], wd) / sigma;
        }
        // modified Gram–Schmidt: w_i ← w_i − Ū_ij w_j
        for (&c, w_i) in coef[..j].iter().zip(head.chunks_exact_mut(ld)) {
            kernels::axpy(&mut w_i[lo..], -c, w_j);
        }
        u_out[j * n..j * n + j].copy_from_slice(&coef[..j]);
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
}
