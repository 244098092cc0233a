//! Bierman's scalar measurement update of the UD factors.
//!
//! ## Algorithm
//! For one scalar measurement `z = h x + v`, `v ~ N(0, r)`, `r > 0`, with `P(−) = U D Uᵀ`
//! (Bierman 1977, *Factorization Methods for Discrete Sequential Estimation*, §V.3;
//! Grewal & Andrews, *Kalman Filtering*, §6.5):
//!
//! $$ f = U^\top h^\top,\quad v_j = d_j f_j,\quad \alpha_0 = r,\quad
//!    \alpha_j = \alpha_{j-1} + f_j v_j, $$
//! $$ \bar d_j = d_j\,\alpha_{j-1}/\alpha_j,\quad \lambda_j = -f_j/\alpha_{j-1},\quad
//!    \bar U_{ij} = U_{ij} + b_i \lambda_j,\quad b_i \leftarrow b_i + U_{ij} v_j\ (i<j),
//!    \quad b_j = v_j, $$
//!
//! and the gain is `K = b / α_n`, where `α_n = h P(−) hᵀ + r` is the innovation variance.
//! No matrix is inverted: the only division is by the `α_j ≥ r > 0`. Because every
//! `\bar d_j` is a product of non-negative numbers, `D` stays non-negative whatever the
//! round-off: this is the property the covariance forms lack.
//!
//! ## Loop order
//! The kernel works on `U` stored with its columns padded to a multiple of [`LANES`] rows
//! (the padding is never read into a result), in blocks of `LANES` rows:
//! - `f_j` sums `U_kj h_k` in `LANES` independent lanes (`k mod LANES`) and reduces them as
//!   [`kernels::dot`] does; the last, partial block of a column is masked instead of run as
//!   a scalar remainder loop.
//! - The recursion for `α` alone is a chain (one fused add per state), run as each `f_j`
//!   arrives; `d̄_j` and `λ_j` are then element-wise vector operations over `j`
//!   (independent divisions).
//! - The column loop keeps one block of `b` in registers while it walks the columns: the
//!   chain of each `b_i` never goes through memory.
//!
//! Every element gets the operations of the textbook loop in the same order (the same bits:
//! tested against it).

use super::columns::{pad_columns, unpad_columns};
use crate::linalg::tiled::{FMA_STATIC, fmadd};
use crate::linalg::{ensure_shape, kernels};
use crate::{EstimationError, Real, Result};
use nalgebra::{DefaultAllocator, Dim, OMatrix, OVector, allocator::Allocator};

/// Rows per block of the kernel (one 512-bit or two 256-bit vectors of `f64`).
pub(super) const LANES: usize = 8;

/// The padded column length of `U` (and length of `x`, `h`) for `n` states.
pub(super) fn padded(n: usize) -> usize {
    n.next_multiple_of(LANES)
}

/// The scratch length [`scalar_update`] needs for `n` states.
pub(super) fn scratch_len(n: usize) -> usize {
    4 * padded(n) + n + 1
}

/// Applies one scalar update in place to the estimate `x` and the factors `(u, d)`.
///
/// `h` is the measurement row (as a column vector `hᵀ`), `r` the noise variance (must be
/// positive and finite) and `nu` the innovation `z − h x̂(−)`. Returns the innovation
/// variance `α = h P(−) hᵀ + r`. On error nothing is modified: a non-positive or
/// non-finite `r` ([`EstimationError::NotPositiveDefinite`]), or `u`, `x`, `h` of another size
/// than `d` ([`EstimationError::DimensionMismatch`]).
pub fn bierman_update<T: Real, N: Dim>(
    x: &mut OVector<T, N>,
    u: &mut OMatrix<T, N, N>,
    d: &mut OVector<T, N>,
    h: &OVector<T, N>,
    r: T,
    nu: T,
) -> Result<T>
where
    DefaultAllocator: Allocator<N, N> + Allocator<N>,
{
    checked_update(x, u, d, h, r, nu, None)
}

/// [`bierman_update`], also returning the unnormalized gain `b = P(−) hᵀ` (the gain is
/// `K = b / α`): `(α, b)`. The same bits in `x`, `u`, `d` and `α`, and the same errors.
///
/// `b` is what a caller needs to modify the update: the UD consider filter
/// ([`UdConsider`](super::UdConsider)) restores the considered states' covariance with
/// the rank-one terms `b_c b_cᵀ / α`.
pub fn bierman_update_with_gain<T: Real, N: Dim>(
    x: &mut OVector<T, N>,
    u: &mut OMatrix<T, N, N>,
    d: &mut OVector<T, N>,
    h: &OVector<T, N>,
    r: T,
    nu: T,
) -> Result<(T, OVector<T, N>)>
where
    DefaultAllocator: Allocator<N, N> + Allocator<N>,
{
    let (nn, _) = h.shape_generic();
    let mut b = OVector::<T, N>::zeros_generic(nn, nalgebra::U1);
    let alpha = checked_update(x, u, d, h, r, nu, Some(b.as_mut_slice()))?;
    Ok((alpha, b))
}

/// The checks and the padded copies of [`bierman_update`], then the kernel; the
/// unnormalized gain into `gain` when given (`n` long).
fn checked_update<T: Real, N: Dim>(
    x: &mut OVector<T, N>,
    u: &mut OMatrix<T, N, N>,
    d: &mut OVector<T, N>,
    h: &OVector<T, N>,
    r: T,
    nu: T,
    gain: Option<&mut [T]>,
) -> Result<T>
where
    DefaultAllocator: Allocator<N, N> + Allocator<N>,
{
    if !r.is_finite() || r <= T::zero() {
        return Err(EstimationError::NotPositiveDefinite {
            what: "measurement noise variance r",
            index: 0,
            pivot: r.to_f64_lossless(),
        });
    }
    let n = d.nrows();
    ensure_shape("factor U", u, n, n)?;
    ensure_shape("state", x, n, 1)?;
    ensure_shape("measurement row h", h, n, 1)?;
    let ld = padded(n);
    // the padded copies of U, x and h, then the kernel's scratch
    let mut buf = vec![T::zero(); ld * n + 2 * ld + scratch_len(n)];
    let (up, rest) = buf.split_at_mut(ld * n);
    let (xp, rest) = rest.split_at_mut(ld);
    let (hp, scratch) = rest.split_at_mut(ld);
    pad_columns(up, u.as_slice(), n, ld);
    xp[..n].copy_from_slice(x.as_slice());
    hp[..n].copy_from_slice(h.as_slice());
    let alpha = scalar_update(xp, up, d.as_mut_slice(), hp, r, nu, scratch);
    unpad_columns(u.as_mut_slice(), up, n, ld);
    x.as_mut_slice().copy_from_slice(&xp[..n]);
    if let Some(gain) = gain {
        gain.copy_from_slice(&scratch[GAIN * ld..GAIN * ld + n]);
    }
    Ok(alpha)
}

/// Where the kernel leaves the unnormalized gain `b` in its scratch: the block `GAIN` of
/// `padded(n)` entries (after `f` and `v`; see the split at the top of [`update_body`]).
const GAIN: usize = 2;

crate::linalg::dispatch::simd_dispatch! {
/// The body of [`bierman_update`] on slices, on the best SIMD target of the CPU. `d` holds
/// the `n` diagonal entries; `u` is column-major with columns [`padded`]`(n)` long (`n`
/// columns: the unit upper triangular factor in the first `n` rows; the entries on and
/// below the diagonal are neither read into a result nor written), `x` and `h` are
/// `padded(n)` long (entries past `n` ignored); `r > 0` checked by the caller; `scratch` at
/// least [`scratch_len`]`(n)` long, overwritten. Returns `α`.
pub(super) fn scalar_update<T: Real>(
    x: &mut [T],
    u: &mut [T],
    d: &mut [T],
    h: &[T],
    r: T,
    nu: T,
    scratch: &mut [T],
) -> T {
    // the build's arithmetic in every clone (the clones differ in vector width only)
    update_body::<T, FMA_STATIC>(x, u, d, h, r, nu, scratch)
}
}

/// `LIVE[k][l]`: whether lane `l` is one of the first `k` (a table, not a comparison: the
/// compiler turns a comparison with a run-time `k` into a branch per lane).
const LIVE: [[bool; LANES]; LANES + 1] = {
    let mut t = [[false; LANES]; LANES + 1];
    let mut k = 0;
    while k <= LANES {
        let mut l = 0;
        while l < LANES {
            t[k][l] = l < k;
            l += 1;
        }
        k += 1;
    }
    t
};

/// [`scalar_update`] for one arithmetic (`FMA`: fused multiply-adds).
#[inline(always)]
fn update_body<T: Real, const FMA: bool>(
    x: &mut [T],
    u: &mut [T],
    d: &mut [T],
    h: &[T],
    r: T,
    nu: T,
    scratch: &mut [T],
) -> T {
    let n = d.len();
    let ld = padded(n);
    let (u, x, h) = (&mut u[..ld * n], &mut x[..ld], &h[..ld]);
    // scratch: f, v, b, λ (ld each; b is block GAIN), α_0..α_n (every entry read is
    // written first)
    let (f, rest) = scratch.split_at_mut(ld);
    let (v, rest) = rest.split_at_mut(ld);
    let (b, rest) = rest.split_at_mut(ld);
    let (lambda, rest) = rest.split_at_mut(ld);
    let alpha = &mut rest[..n + 1];
    alpha[0] = r;
    // the running α in a register (through the array, each step would wait for a store)
    let mut alpha_j = r;
    // f = Uᵀ hᵀ (U unit upper triangular): f_j = h_j + Σ_{k<j} U_kj h_k, summed in LANES
    // lanes (k mod LANES) as `kernels::dot` does; the partial block masked
    for (j, col) in u.chunks_exact(ld).enumerate() {
        let mut acc = [T::zero(); LANES];
        let full = j / LANES;
        let blocks = col.chunks_exact(LANES).zip(h.chunks_exact(LANES));
        for (uc, hc) in blocks.take(full) {
            for l in 0..LANES {
                acc[l] = fmadd::<T, FMA>(uc[l], hc[l], acc[l]);
            }
        }
        let live = j % LANES;
        if live > 0 {
            let o = full * LANES;
            let (uc, hc) = (&col[o..o + LANES], &h[o..o + LANES]);
            for l in 0..LANES {
                let t = fmadd::<T, FMA>(uc[l], hc[l], acc[l]);
                acc[l] = if LIVE[live][l] { t } else { acc[l] };
            }
        }
        let fj = h[j] + kernels::lane_sum(&acc);
        f[j] = fj;
        // the recursion as f_j arrives (the only chain, it overlaps the next columns):
        // v_j = d_j f_j, α_j = α_{j−1} + f_j v_j
        let vj = d[j] * fj;
        v[j] = vj;
        alpha_j = fmadd::<T, FMA>(fj, vj, alpha_j);
        alpha[j + 1] = alpha_j;
    }
    // D̄_j = d_j (α_{j−1}/α_j) and λ_j = −f_j/α_{j−1}, element-wise (independent divisions)
    v[n..].fill(T::zero());
    for (j, dj) in d.iter_mut().enumerate() {
        *dj *= alpha[j] / alpha[j + 1];
    }
    for ((lj, &fj), &aj) in lambda.iter_mut().zip(f.iter()).zip(alpha.iter()).take(n) {
        *lj = -fj / aj;
    }
    // the columns: Ū[i, j] = U[i, j] + λ_j b_i;  b_i += U[i, j] v_j (old U), for i < j,
    // b_j = v_j; one block of LANES rows of b in registers across all columns
    b.copy_from_slice(v);
    for (blk, bs) in b.chunks_exact_mut(LANES).enumerate() {
        let i0 = blk * LANES;
        let mut bb = [T::zero(); LANES];
        bb.copy_from_slice(bs);
        // the columns that cut the block (rows i < j only), then the columns right of it
        for j in i0 + 1..n.min(i0 + LANES) {
            let (lj, vj, live) = (lambda[j], v[j], j - i0);
            let col = &mut u[j * ld + i0..j * ld + i0 + LANES];
            for l in 0..LANES {
                let old = col[l];
                let new_u = fmadd::<T, FMA>(bb[l], lj, old);
                let new_b = fmadd::<T, FMA>(old, vj, bb[l]);
                col[l] = if LIVE[live][l] { new_u } else { old };
                bb[l] = if LIVE[live][l] { new_b } else { bb[l] };
            }
        }
        for j in i0 + LANES..n {
            let (lj, vj) = (lambda[j], v[j]);
            let col = &mut u[j * ld + i0..j * ld + i0 + LANES];
            for l in 0..LANES {
                let old = col[l];
                col[l] = fmadd::<T, FMA>(bb[l], lj, old);
                bb[l] = fmadd::<T, FMA>(old, vj, bb[l]);
            }
        }
        bs.copy_from_slice(&bb);
    }
    // K = b / α, x̂(+) = x̂(−) + K ν
    let scale = nu / alpha[n];
    for (xi, &bi) in x.iter_mut().zip(b.iter()).take(n) {
        *xi = fmadd::<T, FMA>(bi, scale, *xi);
    }
    alpha[n]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::random::SplitMix64;
    use crate::ud::UdFactors;
    use nalgebra::{Matrix3, Vector3};

    #[test]
    fn matches_the_scalar_kalman_update() {
        let p = Matrix3::new(4.0, 1.0, 0.5, 1.0, 3.0, -0.2, 0.5, -0.2, 2.0);
        let h = Vector3::new(1.0, -2.0, 0.5);
        let (r, nu) = (0.7f64, 0.3);
        let f = UdFactors::factor(&p, "P").unwrap();
        let (mut u, mut d, mut x) = (f.u, f.d, Vector3::new(1.0, 2.0, 3.0));
        let alpha = bierman_update(&mut x, &mut u, &mut d, &h, r, nu).unwrap();
        let s = (h.transpose() * p * h)[0] + r;
        let k = p * h / s;
        let p_plus = p - k * (p * h).transpose();
        assert!((alpha - s).abs() < 1e-14);
        assert!((x - (Vector3::new(1.0, 2.0, 3.0) + k * nu)).norm() < 1e-14);
        let rec = crate::ud::factor::reconstruct(&u, &d);
        assert!((rec - p_plus).norm() < 1e-14);
    }

    /// The textbook loop (the first kernel of this filter): `f` by one `kernels::dot` per
    /// column, the recursion in one scalar loop, the columns through memory.
    fn textbook<T: Real>(x: &mut [T], u: &mut [T], d: &mut [T], h: &[T], r: T, nu: T) -> T {
        let n = d.len();
        let (mut f, mut b, mut lambda) =
            (vec![T::zero(); n], vec![T::zero(); n], vec![T::zero(); n]);
        for (j, fj) in f.iter_mut().enumerate() {
            *fj = h[j] + kernels::dot(&u[j * n..j * n + j], &h[..j]);
        }
        let mut alpha = r;
        for j in 0..n {
            let vj = d[j] * f[j];
            let alpha_prev = alpha;
            alpha = fmadd::<T, FMA_STATIC>(f[j], vj, alpha);
            d[j] *= alpha_prev / alpha;
            lambda[j] = -f[j] / alpha_prev;
            b[j] = vj;
        }
        for j in 1..n {
            let (lj, vj) = (lambda[j], b[j]);
            let column = &mut u[j * n..j * n + j];
            for (uij, bi) in column.iter_mut().zip(b[..j].iter_mut()) {
                let old = *uij;
                *uij = fmadd::<T, FMA_STATIC>(*bi, lj, old);
                *bi = fmadd::<T, FMA_STATIC>(old, vj, *bi);
            }
        }
        let scale = nu / alpha;
        for (xi, &bi) in x.iter_mut().zip(b.iter()) {
            *xi = fmadd::<T, FMA_STATIC>(bi, scale, *xi);
        }
        alpha
    }

    /// The blocked kernel against the textbook loop, every size 1..=26, bit for bit (with
    /// zero entries of `D` and `h`, and garbage in the padding, which must not matter).
    fn blocked_matches_textbook<T: Real>() {
        let mut s = SplitMix64::new(7);
        for n in 1..=26 {
            let ld = padded(n);
            let mut u = vec![T::zero(); n * n];
            for j in 0..n {
                u[j + j * n] = T::one();
                for i in 0..j {
                    u[i + j * n] = T::of(s.uniform());
                }
            }
            let d: Vec<T> = (0..n)
                .map(|i| {
                    if i % 5 == 3 {
                        T::zero()
                    } else {
                        T::of(s.uniform() + 1.5)
                    }
                })
                .collect();
            let h: Vec<T> = (0..n)
                .map(|i| {
                    if i % 7 == 2 {
                        T::zero()
                    } else {
                        T::of(s.uniform())
                    }
                })
                .collect();
            let x: Vec<T> = (0..n).map(|_| T::of(s.uniform())).collect();
            let (r, nu) = (T::of(0.3), T::of(0.7));
            let (mut u0, mut d0, mut x0) = (u.clone(), d.clone(), x.clone());
            let a0 = textbook(&mut x0, &mut u0, &mut d0, &h, r, nu);
            // the padded operands, the padding (and U below its diagonal) NaN
            let mut up = vec![T::of(f64::NAN); ld * n];
            for j in 0..n {
                up[j * ld..j * ld + j + 1].copy_from_slice(&u[j * n..j * n + j + 1]);
            }
            let mut xp = vec![T::of(f64::NAN); ld];
            xp[..n].copy_from_slice(&x);
            let mut hp = vec![T::of(f64::NAN); ld];
            hp[..n].copy_from_slice(&h);
            let mut d1 = d.clone();
            let mut scratch = vec![T::of(f64::NAN); scratch_len(n)];
            let a1 = scalar_update(&mut xp, &mut up, &mut d1, &hp, r, nu, &mut scratch);
            let bits = |v: &[T]| {
                v.iter()
                    .map(|e| e.to_f64_lossless().to_bits())
                    .collect::<Vec<_>>()
            };
            assert_eq!(bits(&[a0]), bits(&[a1]), "alpha, n = {n}");
            assert_eq!(bits(&x0), bits(&xp[..n]), "x, n = {n}");
            assert_eq!(bits(&d0), bits(&d1), "D, n = {n}");
            for j in 0..n {
                let col = &up[j * ld..j * ld + j + 1];
                assert_eq!(
                    bits(&u0[j * n..j * n + j + 1]),
                    bits(col),
                    "U column {j}, n = {n}"
                );
                assert!(
                    up[j * ld + j + 1..(j + 1) * ld]
                        .iter()
                        .all(|e| e.to_f64_lossless().is_nan()),
                    "padding kept"
                );
            }
        }
    }

    #[test]
    fn blocked_kernel_gives_the_bits_of_the_textbook_loop() {
        blocked_matches_textbook::<f64>();
        blocked_matches_textbook::<f32>();
    }

    #[test]
    fn public_update_matches_the_textbook_loop() {
        let mut s = SplitMix64::new(11);
        let n = 13;
        let mut u = nalgebra::DMatrix::<f64>::identity(n, n);
        for j in 0..n {
            for i in 0..j {
                u[(i, j)] = s.uniform();
            }
        }
        let d = nalgebra::DVector::from_fn(n, |_, _| s.uniform() + 1.5);
        let h = nalgebra::DVector::from_fn(n, |_, _| s.uniform());
        let x = nalgebra::DVector::from_fn(n, |_, _| s.uniform());
        let (mut u0, mut d0, mut x0) = (u.clone(), d.clone(), x.clone());
        let a0 = textbook(
            x0.as_mut_slice(),
            u0.as_mut_slice(),
            d0.as_mut_slice(),
            h.as_slice(),
            0.2,
            -0.4,
        );
        let (mut u1, mut d1, mut x1) = (u, d, x);
        let a1 = bierman_update(&mut x1, &mut u1, &mut d1, &h, 0.2, -0.4).unwrap();
        assert_eq!(a0.to_bits(), a1.to_bits());
        assert_eq!((x0, u0, d0), (x1, u1, d1));
    }

    #[test]
    fn operands_of_another_size_are_an_error_that_changes_nothing() {
        let n = 6;
        let u0 = nalgebra::DMatrix::<f64>::identity(n, n);
        let d0 = nalgebra::DVector::from_element(n, 2.0);
        let x0 = nalgebra::DVector::from_element(n, 0.5);
        let h = nalgebra::DVector::from_element(n, 1.0);
        let short = nalgebra::DVector::from_element(n - 1, 1.0);
        let cases: [(&str, _, _, _); 3] = [
            (
                "factor U",
                nalgebra::DMatrix::identity(n + 1, n + 1),
                &x0,
                &h,
            ),
            ("state", u0.clone(), &short, &h),
            ("measurement row h", u0.clone(), &x0, &short),
        ];
        for (what, u_in, x_in, h_in) in cases {
            let (mut u, mut d, mut x) = (u_in.clone(), d0.clone(), x_in.clone());
            let e = bierman_update(&mut x, &mut u, &mut d, h_in, 0.2, 0.1).unwrap_err();
            assert!(
                matches!(e, EstimationError::DimensionMismatch { what: w, .. } if w == what),
                "{what}: {e}"
            );
            assert_eq!((&u, &d, &x), (&u_in, &d0, x_in), "{what}: changed");
        }
    }
}
