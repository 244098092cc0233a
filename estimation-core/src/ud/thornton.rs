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

use super::UdFactors;
use super::mwgs::{SweepWork, size_outputs};
use crate::filter::validate::ensure_finite_fast;
use crate::linalg::{ensure_finite, ensure_shape, kernels};
use crate::{EstimationError, Real, Result};
use nalgebra::{DefaultAllocator, Dim, OMatrix, OVector, U1, allocator::Allocator};

/// Returns the UD factors of `Φ U D Uᵀ Φᵀ + G diag(q) Gᵀ`.
///
/// `g` is `G U_q` when the process noise is given in UD form, `G` when it is diagonal; `q`
/// is the diagonal `D_q`. Only the upper triangle of `u` (with its diagonal) is read.
///
/// `W = [G  Φ U]` is built column-major (rows padded to a multiple of 8) and swept by the
/// private `mwgs` module in blocks of 8 rows (block modified Gram–Schmidt): inside a block,
/// per pivot, one pass over the columns does the Gram–Schmidt step and the next pivot's
/// inner products, as vector operations along the state index; the rows above a finished
/// block are projected against it by two matrix products. On the best SIMD target of the
/// CPU (runtime dispatch).
///
/// This allocates a scratch per call; [`ThorntonWorkspace`] keeps one across calls.
///
/// # Errors
/// As [`ThorntonWorkspace::update`].
pub fn thornton_update<T: Real, N: Dim, P: Dim>(
    phi: &OMatrix<T, N, N>,
    u: &OMatrix<T, N, N>,
    d: &OVector<T, N>,
    g: &OMatrix<T, N, P>,
    q: &OVector<T, P>,
) -> Result<UdFactors<T, N>>
where
    DefaultAllocator: Allocator<N, N> + Allocator<N> + Allocator<N, P> + Allocator<P>,
{
    let (nn, _) = d.shape_generic();
    let mut u_new = OMatrix::<T, N, N>::identity_generic(nn, nn);
    let mut d_new = OVector::<T, N>::zeros_generic(nn, U1);
    // (a one-off scratch; the filter and `ThorntonWorkspace` keep one between calls)
    checked_sweep(
        &mut SweepWork::default(),
        (u, d, phi, g, q),
        u_new.as_mut_slice(),
        d_new.as_mut_slice(),
    )?;
    Ok(UdFactors { u: u_new, d: d_new })
}

/// The scratch of Thornton's time update, kept across calls by a caller that runs the
/// update itself (outside a [`Ud`](super::Ud) filter, which keeps its own): after the first
/// call at a size, [`update`](Self::update) allocates nothing.
///
/// It holds no state between calls that changes a result: a kept workspace gives the bits
/// of a fresh one, also after a failed call or a change of size.
#[derive(Debug)]
pub struct ThorntonWorkspace<T> {
    sweep: SweepWork<T>,
    u: Vec<T>,
    d: Vec<T>,
}

impl<T> Default for ThorntonWorkspace<T> {
    fn default() -> Self {
        Self {
            sweep: SweepWork::default(),
            u: Vec::new(),
            d: Vec::new(),
        }
    }
}

impl<T: Real> ThorntonWorkspace<T> {
    /// An empty workspace (sized on first use).
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Replaces the factors `(u, d)` of `P` by those of `Φ P Φᵀ + G diag(q) Gᵀ`, as
    /// [`thornton_update`] computes them (the same bits). `g` is `G U_q` when the process
    /// noise is given in UD form, `G` when it is diagonal. Only the upper triangle of `u`
    /// (with its diagonal) is read; the new `u` is unit upper triangular.
    ///
    /// # Errors
    /// [`EstimationError::DimensionMismatch`] unless `u` and `phi` are `n × n`, `d` has `n`
    /// entries and `g` is `n × p` for the `p` entries of `q`;
    /// [`EstimationError::NotFinite`] for a non-finite input, or when the new factors are
    /// not finite (overflow: "predicted factor U" / "predicted factor D");
    /// [`EstimationError::NotPositiveDefinite`] for a negative entry of `d` or `q` (with
    /// its index). On error `u` and `d` are left as they were.
    pub fn update<N: Dim, P: Dim>(
        &mut self,
        u: &mut OMatrix<T, N, N>,
        d: &mut OVector<T, N>,
        phi: &OMatrix<T, N, N>,
        g: &OMatrix<T, N, P>,
        q: &OVector<T, P>,
    ) -> Result<()>
    where
        DefaultAllocator: Allocator<N, N> + Allocator<N> + Allocator<N, P> + Allocator<P>,
    {
        size_outputs(&mut self.u, &mut self.d, d.nrows());
        checked_sweep(&mut self.sweep, (u, d, phi, g, q), &mut self.u, &mut self.d)?;
        u.as_mut_slice().copy_from_slice(&self.u);
        d.as_mut_slice().copy_from_slice(&self.d);
        Ok(())
    }

    /// The sweep of [`update`](Self::update) on slices whose shapes, finiteness and signs
    /// the caller has checked (the filter's time updates), into the kept factors
    /// ([`kept`](Self::kept)); `g_upper` as in `SweepWork::sweep`. The result is not checked.
    #[allow(clippy::too_many_arguments)] // one time update's operands
    pub(super) fn sweep_unchecked(
        &mut self,
        phi: &[T],
        u: &[T],
        d: &[T],
        g: &[T],
        q: &[T],
        g_upper: bool,
    ) {
        size_outputs(&mut self.u, &mut self.d, d.len());
        self.sweep
            .sweep(phi, u, d, g, q, g_upper, &mut self.u, &mut self.d);
    }

    /// The factors of the last sweep: `U` (column-major, `n × n`) and the diagonal of `D`.
    pub(super) fn kept(&self) -> (&[T], &[T]) {
        (&self.u, &self.d)
    }
}

/// The operands of one time update: `(U, D, Φ, G, q)`.
type Operands<'a, T, N, P> = (
    &'a OMatrix<T, N, N>,
    &'a OVector<T, N>,
    &'a OMatrix<T, N, N>,
    &'a OMatrix<T, N, P>,
    &'a OVector<T, P>,
);

/// The checks of [`ThorntonWorkspace::update`] on its operands (in the order its errors
/// list), the sweep into `u_out` (strict upper triangle; the rest must be the identity's)
/// and `d_out`, then the check of the result.
fn checked_sweep<T: Real, N: Dim, P: Dim>(
    work: &mut SweepWork<T>,
    (u, d, phi, g, q): Operands<'_, T, N, P>,
    u_out: &mut [T],
    d_out: &mut [T],
) -> Result<()>
where
    DefaultAllocator: Allocator<N, N> + Allocator<N> + Allocator<N, P> + Allocator<P>,
{
    let n = d.nrows();
    ensure_shape("factor U", u, n, n)?;
    ensure_shape("transition matrix Φ", phi, n, n)?;
    ensure_shape("noise input matrix G", g, n, q.nrows())?;
    ensure_finite_fast("factor U", u)?;
    ensure_finite_fast("factor D", d)?;
    ensure_finite_fast("transition matrix Φ", phi)?;
    ensure_finite_fast("noise input matrix G", g)?;
    ensure_finite_fast("process noise q", q)?;
    first_negative("factor D", d.as_slice())?;
    first_negative("process noise q", q.as_slice())?;
    work.sweep(
        phi.as_slice(),
        u.as_slice(),
        d.as_slice(),
        g.as_slice(),
        q.as_slice(),
        false,
        u_out,
        d_out,
    );
    let (nn, _) = d.shape_generic();
    check_predicted_factors::<T, N>(nn, u_out, d_out)
}

/// [`EstimationError::NotFinite`] at the first non-finite entry of the new factors
/// (column-major `u`, `d` of `nn` states): an overflow in the sweep. (The filter's time
/// updates check their factors with it too.)
pub(super) fn check_predicted_factors<T: Real, N: Dim>(nn: N, u: &[T], d: &[T]) -> Result<()>
where
    DefaultAllocator: Allocator<N, N> + Allocator<N>,
{
    if !kernels::all_finite(u) {
        let bad = OMatrix::<T, N, N>::from_column_slice_generic(nn, nn, u);
        ensure_finite("predicted factor U", &bad)?;
    }
    if !kernels::all_finite(d) {
        let bad = OVector::<T, N>::from_column_slice_generic(nn, U1, d);
        ensure_finite("predicted factor D", &bad)?;
    }
    Ok(())
}

/// [`EstimationError::NotPositiveDefinite`] at the first negative entry of `v`.
pub(super) fn first_negative<T: Real>(what: &'static str, v: &[T]) -> Result<()> {
    match v.iter().position(|&x| x < T::zero()) {
        Some(index) => Err(EstimationError::NotPositiveDefinite {
            what,
            index,
            pivot: v[index].to_f64_lossless(),
        }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::random::SplitMix64;
    use crate::ud::UdFactors;
    use nalgebra::{DMatrix, DVector, Matrix2, Matrix3, Matrix3x2, Vector2};

    #[test]
    fn reproduces_phi_p_phit_plus_gqgt() {
        let p = Matrix3::new(4.0, 1.0, 0.5, 1.0, 3.0, -0.2, 0.5, -0.2, 2.0);
        let phi = Matrix3::new(1.0, 0.1, 0.0, 0.0, 1.0, 0.1, 0.3, 0.0, 0.9);
        let g = Matrix3x2::new(1.0, 0.0, 0.5, 1.0, 0.0, 2.0);
        let q = Vector2::new(0.2, 0.05);
        let f = UdFactors::factor(&p, "P").unwrap();
        let UdFactors { u, d } = thornton_update(&phi, &f.u, &f.d, &g, &q).unwrap();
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
                    let UdFactors { u: u_b, d: d_b } =
                        thornton_update(&phi, &u, &d, &g, &q).unwrap();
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
        let UdFactors { u: u_b, d: d_b } = thornton_update(&phi, &u, &d, &g, &q).unwrap();
        assert_eq!(d_b[5], 0.0);
        for i in 0..n {
            assert_eq!(u_b[(i, 5)], if i == 5 { 1.0 } else { 0.0 });
        }
        assert!(d_b.iter().enumerate().all(|(j, &v)| j == 5 || v > 0.0));
    }

    #[test]
    fn a_kept_workspace_gives_the_free_functions_bits_across_sizes_and_failures() {
        let mut rng = SplitMix64::new(41);
        let mut work = ThorntonWorkspace::new();
        for (n, p) in [(21, 21), (9, 3), (21, 0), (1, 1), (16, 16), (13, 5)] {
            let (phi, u, d, g, q) = case(&mut rng, n, p, false, 0);
            // an overflowing update first: refused, the factors left as they were
            let (mut u_w, mut d_w) = (u.clone(), d.clone());
            let err = work
                .update(&mut u_w, &mut d_w, &(&phi * 1e200), &g, &q)
                .unwrap_err();
            assert!(
                matches!(err, EstimationError::NotFinite { what, .. } if what.starts_with("predicted factor")),
                "n {n}: {err}"
            );
            assert_eq!((&u_w, &d_w), (&u, &d), "n {n}: changed by a failed update");
            work.update(&mut u_w, &mut d_w, &phi, &g, &q).unwrap();
            let UdFactors { u: u_f, d: d_f } = thornton_update(&phi, &u, &d, &g, &q).unwrap();
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(u_w.as_slice()), bits(u_f.as_slice()), "n {n}: U");
            assert_eq!(bits(d_w.as_slice()), bits(d_f.as_slice()), "n {n}: D");
        }
    }

    #[test]
    fn bad_operands_are_errors_that_name_them_and_change_nothing() {
        let mut rng = SplitMix64::new(43);
        let (phi, u, d, g, q) = case(&mut rng, 5, 3, false, 0);
        let mut work = ThorntonWorkspace::new();
        let run = |work: &mut ThorntonWorkspace<f64>,
                   phi: &DMatrix<f64>,
                   d: &DVector<f64>,
                   g: &DMatrix<f64>,
                   q: &DVector<f64>| {
            let (mut u_w, mut d_w) = (u.clone(), d.clone());
            let r = work.update(&mut u_w, &mut d_w, phi, g, q);
            assert_eq!((&u_w, &d_w), (&u, d), "changed by a refused update");
            r.unwrap_err()
        };
        // (the variant, the operand named and the index reported)
        let described = |e: EstimationError| match e {
            EstimationError::DimensionMismatch { what, .. } => ("DimensionMismatch", what, None),
            EstimationError::NotFinite { what, index, .. } => ("NotFinite", what, Some(index)),
            EstimationError::NotPositiveDefinite { what, index, .. } => {
                ("NotPositiveDefinite", what, Some(index))
            }
            other => panic!("unexpected error {other}"),
        };
        let mut nan_phi = phi.clone();
        nan_phi[(2, 3)] = f64::NAN;
        let mut neg_q = q.clone();
        neg_q[1] = -1e-9;
        let mut neg_d = d.clone();
        neg_d[4] = -2.0;
        let cases = [
            // shapes (the Dyn sizes a caller can get wrong)
            (
                (&DMatrix::zeros(4, 4), &d, &q),
                ("DimensionMismatch", "transition matrix Φ", None),
            ),
            (
                (&phi, &d, &DVector::zeros(2)),
                ("DimensionMismatch", "noise input matrix G", None),
            ),
            (
                (&phi, &DVector::from_element(4, 1.0), &q),
                ("DimensionMismatch", "factor U", None),
            ),
            // values
            (
                (&nan_phi, &d, &q),
                ("NotFinite", "transition matrix Φ", Some(17)),
            ),
            (
                (&phi, &d, &neg_q),
                ("NotPositiveDefinite", "process noise q", Some(1)),
            ),
            (
                (&phi, &neg_d, &q),
                ("NotPositiveDefinite", "factor D", Some(4)),
            ),
        ];
        for ((phi_c, d_c, q_c), expected) in cases {
            assert_eq!(described(run(&mut work, phi_c, d_c, &g, q_c)), expected);
        }
        // and the free function reports the same
        assert!(thornton_update(&nan_phi, &u, &d, &g, &q).is_err());
    }
}
