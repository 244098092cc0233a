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
/// The rows `w_i` of `W` are stored as contiguous columns (of `(Φ U)ᵀ` and `Gᵀ`), so every
/// weighted inner product `w_i D̃ w_jᵀ` is a dot product over contiguous memory and every
/// Gram–Schmidt step `w_i ← w_i − Ū_ij w_j` a contiguous axpy, both over the whole row
/// (`n` and `p` entries): long loops that vectorize, instead of the short, variable-length
/// column pieces of the textbook loop. The leading zeros of the rows of an upper triangular
/// `G U_q` (which the sweep preserves) are skipped.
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
    let (n, p) = (phi.nrows(), g.ncols());
    // rows of G as contiguous columns of Gᵀ (p × n)
    let mut g_rows = vec![T::zero(); p * n];
    transpose_into(&mut g_rows, g.as_slice(), n, p);
    let mut wb = q.clone();
    thornton_rows(phi, u, d, &mut g_rows, q.as_slice(), wb.as_mut_slice())
}

/// [`thornton_update`] for a square noise input (`p = n`, e.g. `G = U_q` of a full `Q`),
/// with no heap allocation.
pub(crate) fn thornton_update_square<T: Real, N: Dim>(
    phi: &OMatrix<T, N, N>,
    u: &OMatrix<T, N, N>,
    d: &OVector<T, N>,
    g: &OMatrix<T, N, N>,
    q: &OVector<T, N>,
) -> (OMatrix<T, N, N>, OVector<T, N>)
where
    DefaultAllocator: Allocator<N, N> + Allocator<N>,
{
    let n = phi.nrows();
    let mut g_rows = g.clone();
    transpose_into(g_rows.as_mut_slice(), g.as_slice(), n, n);
    let mut wb = q.clone();
    thornton_rows(
        phi,
        u,
        d,
        g_rows.as_mut_slice(),
        q.as_slice(),
        wb.as_mut_slice(),
    )
}

/// `out` (`c × r`) `= aᵀ` for the column-major `r × c` matrix `a`.
#[inline(always)]
fn transpose_into<T: Real>(out: &mut [T], a: &[T], r: usize, c: usize) {
    for (j, column) in a.chunks_exact(r.max(1)).enumerate().take(c) {
        for (i, &v) in column.iter().enumerate() {
            out[j + i * c] = v;
        }
    }
}

/// The MWGS sweep on `W = [Φ U  G]` with its rows as columns: `g_rows` holds `Gᵀ` (`p × n`,
/// overwritten), `q` the weights `D_q`, `wb` scratch of `q`'s length.
#[inline(always)]
fn thornton_rows<T: Real, N: Dim>(
    phi: &OMatrix<T, N, N>,
    u: &OMatrix<T, N, N>,
    d: &OVector<T, N>,
    g_rows: &mut [T],
    q: &[T],
    wb_s: &mut [T],
) -> (OMatrix<T, N, N>, OVector<T, N>)
where
    DefaultAllocator: Allocator<N, N> + Allocator<N>,
{
    let (nn, _) = phi.shape_generic();
    let n = phi.nrows();
    let p = q.len();
    // rows of Φ U as contiguous columns of (Φ U)ᵀ
    let mut phi_u = OMatrix::<T, N, N>::zeros_generic(nn, nn);
    kernels::gemm_upper_right(phi_u.as_mut_slice(), phi.as_slice(), u.as_slice(), n);
    let mut a_rows = OMatrix::<T, N, N>::zeros_generic(nn, nn);
    transpose_into(a_rows.as_mut_slice(), phi_u.as_slice(), n, n);
    let mut u_new = OMatrix::<T, N, N>::identity_generic(nn, nn);
    let mut d_new = OVector::<T, N>::zeros_generic(nn, nalgebra::Const::<1>);
    // D̃-weighted row j (first block in `wa`, second in `wb`) and the coefficients Ū[0..j, j]
    let mut wa = d.clone();
    let mut coef = d.clone();
    let (a_s, d_s) = (a_rows.as_mut_slice(), d.as_slice());
    let (wa_s, c_s) = (wa.as_mut_slice(), coef.as_mut_slice());
    let u_s = u_new.as_mut_slice();
    for j in (0..n).rev() {
        let (a_head, a_tail) = a_s.split_at_mut(j * n);
        let a_j = &a_tail[..n];
        let (g_head, g_tail) = g_rows.split_at_mut(j * p);
        let g_j = &g_tail[..p];
        // row j of G from its first non-zero entry on (G U_q upper triangular: from j)
        let s0 = g_j.iter().position(|&v| v != T::zero()).unwrap_or(p);
        let sigma = weigh(a_j, d_s, wa_s) + weigh(&g_j[s0..], &q[s0..], &mut wb_s[s0..]);
        // (a non-finite σ from overflow passes on to D̄ and is caught by the caller)
        if sigma.is_finite() && sigma <= T::zero() {
            // zero weighted norm: D̄_j = 0, column j of Ū stays e_j
            d_new[j] = T::zero();
            continue;
        }
        d_new[j] = sigma;
        // Ū_ij = w_i D̃ w_jᵀ / σ for every i < j (all inner products first, then the
        // updates: independent chains; the same arithmetic as interleaving them)
        for (i, c) in c_s[..j].iter_mut().enumerate() {
            let dot_a = kernels::dot(&a_head[i * n..(i + 1) * n], wa_s);
            let dot_g = kernels::dot(&g_head[i * p + s0..(i + 1) * p], &wb_s[s0..]);
            *c = (dot_a + dot_g) / sigma;
        }
        // modified Gram–Schmidt: w_i ← w_i − Ū_ij w_j
        for (i, &c) in c_s[..j].iter().enumerate() {
            kernels::axpy(&mut a_head[i * n..(i + 1) * n], -c, a_j);
            kernels::axpy(&mut g_head[i * p + s0..(i + 1) * p], -c, &g_j[s0..]);
        }
        u_s[j * n..j * n + j].copy_from_slice(&c_s[..j]);
    }
    (u_new, d_new)
}

/// `w[k] = x[k] · weight[k]`; returns `Σ_k x[k] w[k]`.
#[inline(always)]
fn weigh<T: Real>(x: &[T], weight: &[T], w: &mut [T]) -> T {
    for ((wk, &dk), &v) in w.iter_mut().zip(weight).zip(x) {
        *wk = v * dk;
    }
    kernels::dot(x, w)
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
