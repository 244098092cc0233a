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

/// Pivot rows per block of the blocked sweep (see [`mwgs_sweep`]).
const PIVOTS: usize = 4;

/// Returns the UD factors of `Φ U D Uᵀ Φᵀ + G diag(q) Gᵀ`.
///
/// `g` is `G U_q` when the process noise is given in UD form, `G` when it is diagonal; `q`
/// is the diagonal `D_q` (non-negative, checked by the caller).
///
/// `W = [G  Φ U]` is laid out column-major (nalgebra's order, leading dimension `n`): the
/// columns of `G` are copied as they are and `Φ U` is written straight behind them by the
/// triangular kernel (`kernels::gemm_upper_right`), with no temporary and no scatter. The
/// sweep then works on blocks of pivot rows (the private `mwgs_sweep`).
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
    let cols = n + p;
    // one allocation: W (n × cols), the weights D̃ (cols), and the sweep's scratch
    let mut work = vec![T::zero(); (n + 1 + SCRATCH_ROWS) * cols];
    let (w, rest) = work.split_at_mut(n * cols);
    let (weights, scratch) = rest.split_at_mut(cols);
    w[..n * p].copy_from_slice(g.as_slice());
    kernels::gemm_upper_right(&mut w[n * p..], phi.as_slice(), u.as_slice(), n);
    weights[..p].copy_from_slice(q.as_slice());
    weights[p..].copy_from_slice(d.as_slice());
    let mut u_new = OMatrix::<T, N, N>::identity_generic(nn, nn);
    let mut d_new = OVector::<T, N>::zeros_generic(nn, nalgebra::Const::<1>);
    mwgs_sweep(
        w,
        n,
        weights,
        scratch,
        u_new.as_mut_slice(),
        d_new.as_mut_slice(),
    );
    (u_new, d_new)
}

/// Rows of `cols` elements of scratch the sweep needs: the pivot block and its weighted
/// copy `D̃ w̃ᵀ`, both by columns.
const SCRATCH_ROWS: usize = 2 * PIVOTS;

/// The modified weighted Gram–Schmidt sweep, from the last row to the first, on the rows of
/// the column-major `n × cols` matrix `w` (overwritten), with the weights `D̃` (`cols`);
/// `scratch` holds [`SCRATCH_ROWS`] · `cols` elements. Writes `D̄` into `d_out` and the
/// strict upper triangle of `Ū` into `u_out` (`n × n`, column-major; its diagonal and
/// lower part are left as they are).
///
/// ## Blocked MGS
/// The pivot rows are taken in blocks `J = j0 .. j0 + b` (`b ≤ PIVOTS`, the last rows first;
/// `j0` a multiple of `PIVOTS`). Within the block the textbook sweep runs on a copy of the
/// `b` rows (`Block::mgs`): it yields `d̄_j`, the `Ū_ij` with `i, j ∈ J`, and the final
/// pivots `w̃_j`. For a row `i < j0` the textbook sweep would then take
///
/// $$ \bar U_{ij} = w_i^{(j)} \tilde D \tilde w_j^\top / \bar d_j,\qquad
///    w_i^{(j)} = w_i - \sum_{l \in J,\ l > j} \bar U_{il}\, \tilde w_l , $$
///
/// with `w_i` the row as it enters the block. Expanding `w_i^{(j)}` gives the exact identity
///
/// $$ \bar U_{ij} = \Big( w_i \tilde D \tilde w_j^\top
///    - \sum_{l > j} \bar U_{il}\, \tilde w_l \tilde D \tilde w_j^\top \Big) / \bar d_j , $$
///
/// so all inner products `w_i D̃ w̃_jᵀ` of the block can be formed first, for every row `i`
/// and pivot `j` at once — a small matrix product with `b` independent accumulators per
/// row vector and one load of `W` shared by the `b` pivots — and the MGS coefficients follow
/// by this `b`-term recurrence with the block's Gram entries `w̃_l D̃ w̃_jᵀ` (`l > j`; zero
/// in exact arithmetic, since MGS made the block's pivots `D̃`-orthogonal, and kept so that
/// the result is the MGS one, not the classical Gram–Schmidt one, whatever the rounding).
/// The rows are then updated at once, `w_i ← w_i − Σ_j Ū_ij w̃_j`, a rank-`b` product held
/// in registers across the columns. `D̄` is still a weighted sum of squares (`Block::mgs`),
/// so `D̄ ≥ 0` holds by construction.
///
/// Layout: the block's rows are held by columns (`PIVOTS` lanes per column of `W`, one
/// vector), so the in-block sweep forms all its inner products with one pivot in one pass
/// (`Block::mgs`), and the rows above read the pivots' values for a column as one vector.
///
/// The upper triangular `G U_q` stays upper triangular under the sweep (row `j` is zero
/// left of column `j`, and is only ever updated with rows below it), so each block starts
/// at its first non-zero column: the products over the columns skipped are all zero.
///
/// Not inlined on purpose: with the sizes unknown here, the loops compile to vector code
/// over run-time lengths (inlined into a `Const<N>` caller, fully unrolled scalar code is
/// slower).
#[inline(never)]
fn mwgs_sweep<T: Real>(
    w: &mut [T],
    n: usize,
    weights: &[T],
    scratch: &mut [T],
    u_out: &mut [T],
    d_out: &mut [T],
) {
    let cols = weights.len();
    debug_assert!(w.len() == n * cols && scratch.len() >= SCRATCH_ROWS * cols);
    let (pt, rest) = scratch.split_at_mut(PIVOTS * cols);
    let vt = &mut rest[..PIVOTS * cols];
    let mut hi = n;
    while hi > 0 {
        let j0 = (hi - 1) / PIVOTS * PIVOTS;
        let bs = hi - j0;
        // the block's rows by columns: (k, j) at k · PIVOTS + j, lanes j ≥ bs zero
        let mut lo = cols;
        for (k, (lanes, column)) in pt
            .chunks_exact_mut(PIVOTS)
            .zip(w.chunks_exact(n))
            .enumerate()
        {
            if bs == PIVOTS {
                lanes.copy_from_slice(&column[j0..j0 + PIVOTS]);
            } else {
                lanes.fill(T::zero());
                lanes[..bs].copy_from_slice(&column[j0..hi]);
            }
            // its first column with a non-zero entry (the leading zeros of a triangular G)
            if lo == cols && lanes.iter().any(|&v| v != T::zero()) {
                lo = k;
            }
        }
        let block = Block::mgs(pt, vt, weights, lo, bs, j0, n, u_out, d_out);
        if j0 > 0 {
            let (pt, vt) = (&pt[lo * PIVOTS..], &vt[lo * PIVOTS..]);
            project_rows(w, n, lo, j0, pt, vt, &block, u_out);
        }
        hi = j0;
    }
}

/// What the rows above a pivot block need from it: `1 / d̄_j` (0 for a zero `d̄_j`, whose
/// column of `Ū` stays `e_j`) and the Gram entries `gram[l][j] = w̃_l D̃ w̃_jᵀ`, `l > j`.
struct Block<T> {
    j0: usize,
    bs: usize,
    inv: [T; PIVOTS],
    gram: [[T; PIVOTS]; PIVOTS],
}

/// `Σ_k x_k · y_k · s_k` for every lane, the vectors `x_k, y_k` being the `PIVOTS` lanes of
/// column `k`: four independent accumulators (columns `k mod 4`), summed as a tree.
#[inline(always)]
fn lane_dots<T: Real>(lanes: &[T], weighted: impl Fn(&[T], usize) -> T) -> [T; PIVOTS] {
    let mut acc = [[T::zero(); PIVOTS]; 4];
    for (k, x) in lanes.chunks_exact(PIVOTS).enumerate() {
        let s = weighted(x, k);
        let acc = &mut acc[k % 4];
        for (o, &v) in acc.iter_mut().zip(x) {
            *o = kernels::mul_add(v, s, *o);
        }
    }
    let mut out = [T::zero(); PIVOTS];
    for (l, o) in out.iter_mut().enumerate() {
        *o = (acc[0][l] + acc[2][l]) + (acc[1][l] + acc[3][l]);
    }
    out
}

impl<T: Real> Block<T> {
    /// The textbook sweep within the block, on its rows held by columns in `pt` (from
    /// column `lo`; lanes `j ≥ bs` are zero): `D̄_j`, the in-block `Ū_aj`, the final pivots
    /// (in place) and their weighted copies `vt_j = D̃ w̃_jᵀ` (zero for a zero `D̄_j`).
    ///
    /// For pivot `j` one pass over the columns forms `w_a D̃ w̃_jᵀ` for all four lanes at
    /// once: `d̄_j` (lane `j`), the numerators of `Ū_aj` (lanes `a < j`) and the Gram
    /// entries of the final pivots `l > j`; a second pass removes `w̃_j` from the lanes
    /// `a < j`.
    #[allow(clippy::too_many_arguments)] // the sweep's state, passed explicitly
    fn mgs(
        pt: &mut [T],
        vt: &mut [T],
        weights: &[T],
        lo: usize,
        bs: usize,
        j0: usize,
        n: usize,
        u_out: &mut [T],
        d_out: &mut [T],
    ) -> Self {
        let mut block = Block {
            j0,
            bs,
            inv: [T::zero(); PIVOTS],
            gram: [[T::zero(); PIVOTS]; PIVOTS],
        };
        let (pt, vt, weights) = (
            &mut pt[lo * PIVOTS..],
            &mut vt[lo * PIVOTS..],
            &weights[lo..],
        );
        if bs < PIVOTS {
            for v in vt.chunks_exact_mut(PIVOTS) {
                v[bs..].fill(T::zero());
            }
        }
        for jj in (0..bs).rev() {
            let j = j0 + jj;
            let dots = lane_dots(pt, |x, k| x[jj] * weights[k]);
            let sigma = dots[jj];
            let v_j = vt.chunks_exact_mut(PIVOTS).map(|v| &mut v[jj]);
            // (a non-finite σ from overflow passes on to D̄ and is caught by the caller)
            if sigma.is_finite() && sigma <= T::zero() {
                // zero weighted norm: D̄_j = 0, column j of Ū stays e_j
                d_out[j] = T::zero();
                v_j.for_each(|v| *v = T::zero());
                continue;
            }
            d_out[j] = sigma;
            block.inv[jj] = T::one() / sigma;
            for l in jj + 1..bs {
                block.gram[l][jj] = dots[l];
            }
            // Ū_aj = w_a D̃ w̃_jᵀ / σ for the block rows a < j, then w_a ← w_a − Ū_aj w̃_j
            let mut minus_c = [T::zero(); PIVOTS];
            for a in 0..jj {
                let c = dots[a] / sigma;
                u_out[j * n + j0 + a] = c;
                minus_c[a] = -c;
            }
            for (x, (v, &dk)) in pt.chunks_exact_mut(PIVOTS).zip(v_j.zip(weights)) {
                let p = x[jj];
                *v = p * dk;
                for (o, &c) in x.iter_mut().zip(&minus_c) {
                    *o = kernels::mul_add(c, p, *o);
                }
            }
        }
        block
    }
}

/// Removes the block's pivots from the rows `0 .. j0` of `w` (column-major, leading
/// dimension `n`, columns from `lo`), and writes their `Ū_ij` (see [`mwgs_sweep`]).
/// `pt`, `vt`: the pivots `w̃_j` and `D̃ w̃_jᵀ` by columns (`PIVOTS` lanes per column).
#[inline(always)]
#[allow(clippy::too_many_arguments)] // the sweep's state, passed explicitly
fn project_rows<T: Real>(
    w: &mut [T],
    n: usize,
    lo: usize,
    j0: usize,
    pt: &[T],
    vt: &[T],
    block: &Block<T>,
    u_out: &mut [T],
) {
    let w = &mut w[lo * n..];
    let mut i0 = 0;
    while i0 + 8 <= j0 {
        project_row_block::<T, 8>(w, n, i0, pt, vt, block, u_out);
        i0 += 8;
    }
    if i0 + 4 <= j0 {
        project_row_block::<T, 4>(w, n, i0, pt, vt, block, u_out);
        i0 += 4;
    }
    while i0 < j0 {
        project_row_block::<T, 1>(w, n, i0, pt, vt, block, u_out);
        i0 += 1;
    }
}

/// [`project_rows`] on the `R` rows `i0 .. i0 + R` (all above the block): the
/// `R × PIVOTS` inner products accumulated in registers over the columns, the MGS
/// recurrence, then the rank-`PIVOTS` update of the rows.
#[inline(always)]
fn project_row_block<T: Real, const R: usize>(
    w: &mut [T],
    n: usize,
    i0: usize,
    pt: &[T],
    vt: &[T],
    block: &Block<T>,
    u_out: &mut [T],
) {
    let mut acc = [[T::zero(); R]; PIVOTS];
    for (column, v) in w.chunks_exact(n).zip(vt.chunks_exact(PIVOTS)) {
        let x = &column[i0..i0 + R];
        for (acc_j, &vj) in acc.iter_mut().zip(v) {
            for (s, &xi) in acc_j.iter_mut().zip(x) {
                *s = kernels::mul_add(xi, vj, *s);
            }
        }
    }
    // Ū_ij = (w_i D̃ w̃_jᵀ − Σ_{l>j} Ū_il w̃_l D̃ w̃_jᵀ) / d̄_j, the last pivot first
    let mut c = [[T::zero(); R]; PIVOTS];
    for jj in (0..PIVOTS).rev() {
        let mut x = acc[jj];
        for l in jj + 1..PIVOTS {
            let t = -block.gram[l][jj];
            for (s, &cl) in x.iter_mut().zip(&c[l]) {
                *s = kernels::mul_add(cl, t, *s);
            }
        }
        for (o, &s) in c[jj].iter_mut().zip(&x) {
            *o = s * block.inv[jj];
        }
        if jj < block.bs {
            let o = (block.j0 + jj) * n + i0;
            u_out[o..o + R].copy_from_slice(&c[jj]);
        }
    }
    // w_i ← w_i − Σ_j Ū_ij w̃_j
    for (column, p) in w.chunks_exact_mut(n).zip(pt.chunks_exact(PIVOTS)) {
        let x = &mut column[i0..i0 + R];
        let mut s = [T::zero(); R];
        s.copy_from_slice(x);
        for (c_j, &pj) in c.iter().zip(p) {
            let minus = -pj;
            for (si, &ci) in s.iter_mut().zip(c_j) {
                *si = kernels::mul_add(ci, minus, *si);
            }
        }
        x.copy_from_slice(&s);
    }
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
    /// as the pivot is final) on `W = [G  Φ U]`: the oracle for the blocked sweep.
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
    fn blocked_sweep_matches_the_textbook_sweep() {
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
        println!(
            "blocked vs textbook, worst: D {:e}, U {:e}",
            worst.0, worst.1
        );
        // the two sweeps round differently for n > 4 (they must not agree by accident of
        // sharing one code path)
        assert!(worst.0 + worst.1 > 0.0);
    }

    #[test]
    fn a_zero_pivot_leaves_its_column_a_unit_vector() {
        // row 5 of W is zero: D̄_5 = 0 and column 5 of Ū is e_5, in the middle of a block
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
