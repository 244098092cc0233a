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
use nalgebra::{DefaultAllocator, Dim, OMatrix, OVector, allocator::Allocator};

/// Returns the UD factors of `Φ U D Uᵀ Φᵀ + G diag(q) Gᵀ`.
///
/// `g` is `G U_q` when the process noise is given in UD form, `G` when it is diagonal; `q`
/// is the diagonal `D_q` (non-negative, checked by the caller).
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
    let p = g.ncols();
    // rows of W: a = Φ U (n × n) next to b = G U_q (n × p)
    let mut a = phi * u;
    let mut b = g.clone();
    let mut u_new = OMatrix::<T, N, N>::identity_generic(nn, nn);
    let mut d_new = OVector::<T, N>::zeros_generic(nn, nalgebra::Const::<1>);
    let mut wa = d.clone(); // D̃-weighted row j, first block
    let mut wb = q.clone(); // second block
    for j in (0..n).rev() {
        let mut sigma = T::zero();
        for k in 0..n {
            wa[k] = a[(j, k)] * d[k];
            sigma += a[(j, k)] * wa[k];
        }
        for l in 0..p {
            wb[l] = b[(j, l)] * q[l];
            sigma += b[(j, l)] * wb[l];
        }
        // (a non-finite σ from overflow passes on to D̄ and is caught by the caller)
        if sigma.is_finite() && sigma <= T::zero() {
            // zero weighted norm: D̄_j = 0, column j of Ū stays e_j
            d_new[j] = T::zero();
            continue;
        }
        d_new[j] = sigma;
        for i in 0..j {
            let mut c = T::zero();
            for k in 0..n {
                c += a[(i, k)] * wa[k];
            }
            for l in 0..p {
                c += b[(i, l)] * wb[l];
            }
            let uij = c / sigma;
            u_new[(i, j)] = uij;
            // modified Gram–Schmidt: remove the w_j component from w_i at once
            for k in 0..n {
                let v = a[(j, k)];
                a[(i, k)] -= uij * v;
            }
            for l in 0..p {
                let v = b[(j, l)];
                b[(i, l)] -= uij * v;
            }
        }
    }
    (u_new, d_new)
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
