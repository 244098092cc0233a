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

use super::mwgs::SweepWork;
use crate::Real;
use nalgebra::{DefaultAllocator, Dim, OMatrix, OVector, allocator::Allocator};

/// Returns the UD factors of `Φ U D Uᵀ Φᵀ + G diag(q) Gᵀ`.
///
/// `g` is `G U_q` when the process noise is given in UD form, `G` when it is diagonal; `q`
/// is the diagonal `D_q` (non-negative, checked by the caller).
///
/// `W = [G  Φ U]` is built column-major (rows padded to a multiple of 8) and swept by the
/// private `mwgs` module in blocks of 8 rows (block modified Gram–Schmidt): inside a block,
/// per pivot, one pass over the columns does the Gram–Schmidt step and the next pivot's
/// inner products, as vector operations along the state index; the rows above a finished
/// block are projected against it by two matrix products. On the best SIMD target of the
/// CPU (runtime dispatch).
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
    let mut u_new = OMatrix::<T, N, N>::identity_generic(nn, nn);
    let mut d_new = OVector::<T, N>::zeros_generic(nn, nalgebra::Const::<1>);
    // (a one-off scratch; the filter keeps one between steps)
    SweepWork::default().sweep(
        phi.as_slice(),
        u.as_slice(),
        d.as_slice(),
        g.as_slice(),
        q.as_slice(),
        false,
        u_new.as_mut_slice(),
        d_new.as_mut_slice(),
    );
    (u_new, d_new)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problems::SplitMix64;
    use crate::ud::UdFactors;
    use nalgebra::{DMatrix, DVector, Matrix2, Matrix3, Matrix3x2, Vector2};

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

    /// The textbook MWGS (Bierman 1977 §VI.3, one pivot at a time, every row cleaned as soon
    /// as the pivot is final, sums in index order) on `W = [G  Φ U]`: the oracle for the
    /// vectorized sweep.
    fn textbook(
        phi: &DMatrix<f64>,
        u: &DMatrix<f64>,
        d: &DVector<f64>,
        g: &DMatrix<f64>,
        q: &DVector<f64>,
    ) -> (DMatrix<f64>, DVector<f64>) {
        let n = phi.nrows();
        let mut w = DMatrix::zeros(n, g.ncols() + n);
        w.columns_mut(0, g.ncols()).copy_from(g);
        w.columns_mut(g.ncols(), n).copy_from(&(phi * u));
        let weights: Vec<f64> = q.iter().chain(d.iter()).copied().collect();
        let (mut u_new, mut d_new) = (DMatrix::identity(n, n), DVector::zeros(n));
        let inner = |a: &DMatrix<f64>, i: usize, j: usize| -> f64 {
            (0..weights.len())
                .map(|k| a[(i, k)] * weights[k] * a[(j, k)])
                .sum()
        };
        for j in (0..n).rev() {
            let sigma = inner(&w, j, j);
            d_new[j] = sigma;
            if sigma <= 0.0 {
                continue;
            }
            for i in 0..j {
                let c = inner(&w, i, j) / sigma;
                u_new[(i, j)] = c;
                for k in 0..weights.len() {
                    w[(i, k)] -= c * w[(j, k)];
                }
            }
        }
        (u_new, d_new)
    }

    fn max_abs(a: impl Iterator<Item = f64>) -> f64 {
        a.fold(0.0, |m, v| m.max(v.abs()))
    }

    /// A seeded time update `(Φ, U, D, G, q)` of size `n` with `p` noise columns: `G` upper
    /// triangular with a unit diagonal (a `U_q`, `p = n`) or full; with `p = n`, `zeros`
    /// entries of the prior `D` set to zero (`Φ P Φᵀ` singular, `P(−)` not).
    #[allow(clippy::type_complexity)]
    fn case(
        rng: &mut SplitMix64,
        n: usize,
        p: usize,
        triangular: bool,
        zeros: usize,
    ) -> (
        DMatrix<f64>,
        DMatrix<f64>,
        DVector<f64>,
        DMatrix<f64>,
        DVector<f64>,
    ) {
        let dn = nalgebra::Dyn(n);
        let phi = DMatrix::identity(n, n) + rng.matrix(dn, dn) * 0.3;
        let mut u = rng.matrix(dn, dn).upper_triangle();
        u.fill_diagonal(1.0);
        let mut g = rng.matrix(dn, nalgebra::Dyn(p));
        if triangular {
            g = g.upper_triangle();
            g.fill_diagonal(1.0);
        }
        let mut d = DVector::from_fn(n, |_, _| 0.1 + rng.uniform().abs());
        let q = DVector::from_fn(p, |_, _| 0.1 + rng.uniform().abs());
        // (zeros only where the noise keeps P(−) non-singular: a singular P(−) has no unique
        // factors, and the two sweeps may then legitimately differ)
        if p == n {
            for k in 0..zeros.min(n) {
                d[(3 * k + 1) % n] = 0.0;
            }
        }
        (phi, u, d, g, q)
    }

    #[test]
    fn sweep_matches_the_textbook_sweep() {
        let mut rng = SplitMix64::new(2026);
        let mut worst = (0.0f64, 0.0f64);
        for n in 1..=23 {
            for (p, triangular) in [(n, true), (n, false), (3.min(n), false), (0, false)] {
                for zeros in [0, 2] {
                    let (phi, u, d, g, q) = case(&mut rng, n, p, triangular, zeros);
                    let (u_b, d_b) = thornton_update(&phi, &u, &d, &g, &q);
                    let (u_t, d_t) = textbook(&phi, &u, &d, &g, &q);
                    let scale_d = max_abs(d_t.iter().copied()).max(f64::MIN_POSITIVE);
                    let scale_u = max_abs(u_t.iter().copied()).max(1.0);
                    let ed = max_abs(d_b.iter().zip(d_t.iter()).map(|(a, b)| a - b)) / scale_d;
                    let eu = max_abs(u_b.iter().zip(u_t.iter()).map(|(a, b)| a - b)) / scale_u;
                    let tag = format!("n {n} p {p} triangular {triangular} zeros {zeros}");
                    assert!(ed < 1e-13 && eu < 1e-13, "{tag}: D {ed:e}, U {eu:e}");
                    // the factors are valid: unit upper triangular U, D ≥ 0
                    assert!(d_b.iter().all(|&v| v >= 0.0), "{tag}: {d_b}");
                    for j in 0..n {
                        assert_eq!(u_b[(j, j)], 1.0, "{tag}");
                        assert!((j + 1..n).all(|i| u_b[(i, j)] == 0.0), "{tag}");
                    }
                    // and reproduce Φ U D Uᵀ Φᵀ + G diag(q) Gᵀ
                    let pu = &phi * &u;
                    let expected = &pu * DMatrix::from_diagonal(&d) * pu.transpose()
                        + &g * DMatrix::from_diagonal(&q) * g.transpose();
                    let rec = crate::ud::factor::reconstruct(&u_b, &d_b);
                    let e = (rec - &expected).norm() / expected.norm().max(1e-300);
                    assert!(e < 1e-13, "{tag}: {e:e}");
                    worst = (worst.0.max(ed), worst.1.max(eu));
                }
            }
        }
        println!("sweep vs textbook, worst: D {:e}, U {:e}", worst.0, worst.1);
        // the two sweeps round differently (eight partial sums against one running sum):
        // they must not agree by accident of sharing one code path
        assert!(worst.0 + worst.1 > 0.0);
    }

    #[test]
    fn a_zero_pivot_leaves_its_column_a_unit_vector() {
        // row 5 of W is zero: D̄_5 = 0 and column 5 of Ū is e_5
        let n = 9;
        let mut rng = SplitMix64::new(7);
        let (mut phi, u, d, mut g, q) = case(&mut rng, n, n, false, 0);
        phi.row_mut(5).fill(0.0);
        g.row_mut(5).fill(0.0);
        let (u_b, d_b) = thornton_update(&phi, &u, &d, &g, &q);
        assert_eq!(d_b[5], 0.0);
        for i in 0..n {
            assert_eq!(u_b[(i, 5)], if i == 5 { 1.0 } else { 0.0 });
        }
        assert!(d_b.iter().enumerate().all(|(j, &v)| j == 5 || v > 0.0));
    }
}
