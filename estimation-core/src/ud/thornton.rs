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
/// The loops are column-oriented on nalgebra's column-major storage: for row `j` of `W`,
/// the inner products `w_i D̃ w_jᵀ` of all rows `i < j` at once are a sum of columns of `W`
/// (`c = Σ_k W[0..j, k] (D̃ w_j)_k`), and the Gram–Schmidt step `w_i ← w_i − Ū_ij w_j`
/// for all `i < j` is one contiguous column update per column of `W`. Columns whose
/// entry in row `j` is zero are skipped (an upper triangular `G U_q` stays upper triangular
/// under the sweep, so with `G = I` half of that block is never touched).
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
    let n = phi.nrows();
    // rows of W: a = Φ U (n × n) next to b = G U_q (n × p)
    let mut a = OMatrix::<T, N, N>::zeros_generic(nn, nn);
    kernels::gemm_upper_right(a.as_mut_slice(), phi.as_slice(), u.as_slice(), n);
    let mut b = g.clone();
    let mut u_new = OMatrix::<T, N, N>::identity_generic(nn, nn);
    let mut d_new = OVector::<T, N>::zeros_generic(nn, nalgebra::Const::<1>);
    let mut wa = d.clone(); // D̃-weighted row j, first block
    let mut wb = q.clone(); // second block
    let (a_s, b_s) = (a.as_mut_slice(), b.as_mut_slice());
    let (wa_s, wb_s) = (wa.as_mut_slice(), wb.as_mut_slice());
    let (d_s, q_s) = (d.as_slice(), q.as_slice());
    let u_s = u_new.as_mut_slice();
    for j in (0..n).rev() {
        let sigma = weighted_row(a_s, d_s, wa_s, n, j) + weighted_row(b_s, q_s, wb_s, n, j);
        // (a non-finite σ from overflow passes on to D̄ and is caught by the caller)
        if sigma.is_finite() && sigma <= T::zero() {
            // zero weighted norm: D̄_j = 0, column j of Ū stays e_j
            d_new[j] = T::zero();
            continue;
        }
        d_new[j] = sigma;
        if j == 0 {
            continue;
        }
        // column j of Ū, rows 0..j: c = Σ_k W[0..j, k] (D̃ w_j)_k, then / σ
        let col = &mut u_s[j * n..j * n + j];
        accumulate_columns(col, a_s, wa_s, n);
        accumulate_columns(col, b_s, wb_s, n);
        for c in col.iter_mut() {
            *c /= sigma;
        }
        // modified Gram–Schmidt: w_i ← w_i − Ū_ij w_j for every i < j, column by column
        let col = &u_s[j * n..j * n + j];
        subtract_multiples(a_s, col, n, j);
        subtract_multiples(b_s, col, n, j);
    }
    (u_new, d_new)
}

/// `w[k] = x[j, k] · weight[k]` for every column `k` of the column-major `x` (`n` rows);
/// returns `Σ_k x[j, k] w[k]`.
#[inline(always)]
fn weighted_row<T: Real>(x: &[T], weight: &[T], w: &mut [T], n: usize, j: usize) -> T {
    let mut sigma = T::zero();
    for ((wk, &dk), column) in w.iter_mut().zip(weight).zip(x.chunks_exact(n)) {
        let v = column[j];
        *wk = v * dk;
        sigma += v * *wk;
    }
    sigma
}

/// `out[0..j] += Σ_k x[0..j, k] w[k]`, over the columns from the first non-zero weight on
/// (an upper triangular `G U_q` has zero weights before column `j`).
#[inline(always)]
fn accumulate_columns<T: Real>(out: &mut [T], x: &[T], w: &[T], n: usize) {
    let first = w.iter().position(|&v| v != T::zero()).unwrap_or(w.len());
    kernels::gemv_prefix(out, &x[first * n..], n, &w[first..]);
}

/// `x[0..j, k] −= coef[0..j] · x[j, k]` for every column `k` with a non-zero `x[j, k]`.
#[inline(always)]
fn subtract_multiples<T: Real>(x: &mut [T], coef: &[T], n: usize, j: usize) {
    for column in x.chunks_exact_mut(n) {
        let v = -column[j];
        if v == T::zero() {
            continue;
        }
        for (o, &c) in column[..j].iter_mut().zip(coef) {
            *o = kernels::mul_add(c, v, *o);
        }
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
