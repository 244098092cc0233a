//! The dense steps of the covariance filters, behind one interface: the fast kernels for
//! `f32` and `f64`, the plain nalgebra expressions of [`reference`](mod@reference) for any other [`Real`].
//!
//! The filters call only these four functions. For `f32` and `f64` they run the
//! register-tiled kernels of `linalg::dispatch` (compiled per SIMD target and chosen at run time);
//! for a user's own scalar they run [`reference`](mod@reference). Which one is decided by the type alone
//! (a type identity test): no bound on [`Real`] names the kernels, so a new scalar
//! type needs nothing but `Real`. The two paths agree to round-off (the fast kernels'
//! tests compare them on every size they run).

use super::same_type::{back, view};
use super::{dispatch, reference};
use crate::Real;
use nalgebra::{DefaultAllocator, Dim, OMatrix, allocator::Allocator};

/// Runs `$fast` on the operands seen as matrices of `f64`, then of `f32`, and returns its
/// result when the generic float is that type.
macro_rules! fast_path {
    ($($arg:ident : $ty:ident<$($d:ident),+>),+ => $fast:path) => {
        fast_path!(@one f64; $($arg: $ty<$($d),+>),+ => $fast);
        fast_path!(@one f32; $($arg: $ty<$($d),+>),+ => $fast);
    };
    (@one $f:ty; $($arg:ident : $ty:ident<$($d:ident),+>),+ => $fast:path) => {
        if let ($(Some($arg)),+) = ($(view::<_, $ty<$f, $($d),+>>($arg)),+)
            && let Some(out) = back($fast($($arg),+))
        {
            return out;
        }
    };
}

/// `Φ P Φᵀ + Q` for symmetric `P`, `Q` (the covariance time update; exactly symmetric).
pub fn congruence_plus<T: Real, N: Dim>(
    phi: &OMatrix<T, N, N>,
    p: &OMatrix<T, N, N>,
    q: &OMatrix<T, N, N>,
) -> OMatrix<T, N, N>
where
    DefaultAllocator: Allocator<N, N>,
{
    fast_path!(phi: OMatrix<N, N>, p: OMatrix<N, N>, q: OMatrix<N, N> => dispatch::congruence_plus);
    reference::congruence_plus(phi, p, q)
}

/// The seed's eq. (1) `F = P Hᵀ` and eq. (2) `D = H F + R` (the innovation covariance `S`).
pub fn innovation_terms<T: Real, N: Dim, M: Dim>(
    p: &OMatrix<T, N, N>,
    h: &OMatrix<T, M, N>,
    r: &OMatrix<T, M, M>,
) -> (OMatrix<T, N, M>, OMatrix<T, M, M>)
where
    DefaultAllocator: Allocator<N, N> + Allocator<M, N> + Allocator<N, M> + Allocator<M, M>,
{
    fast_path!(p: OMatrix<N, N>, h: OMatrix<M, N>, r: OMatrix<M, M> => dispatch::innovation_terms);
    reference::innovation_terms(p, h, r)
}

/// The Joseph update `P(+) = (I − K H) P (I − K H)ᵀ + K R Kᵀ` for any gain `K`
/// (`pht = P Hᵀ`; exactly symmetric).
pub fn joseph_update<T: Real, N: Dim, M: Dim>(
    p: &OMatrix<T, N, N>,
    k: &OMatrix<T, N, M>,
    h: &OMatrix<T, M, N>,
    r: &OMatrix<T, M, M>,
    pht: &OMatrix<T, N, M>,
) -> OMatrix<T, N, N>
where
    DefaultAllocator: Allocator<N, N> + Allocator<N, M> + Allocator<M, N> + Allocator<M, M>,
{
    fast_path!(
        p: OMatrix<N, N>, k: OMatrix<N, M>, h: OMatrix<M, N>, r: OMatrix<M, M>, pht: OMatrix<N, M>
            => dispatch::joseph_update
    );
    reference::joseph_update(p, k, h, r, pht)
}

/// The gain `K = P Hᵀ S⁻¹` from `pht = P Hᵀ` and the Cholesky factor `l` of `S = L Lᵀ`, by
/// two triangular solves (no inverse). `l` must have a positive diagonal.
pub fn cholesky_gain<T: Real, N: Dim, M: Dim>(
    pht: &OMatrix<T, N, M>,
    l: &OMatrix<T, M, M>,
) -> OMatrix<T, N, M>
where
    DefaultAllocator: Allocator<N, M> + Allocator<M, M> + Allocator<M, N>,
{
    fast_path!(pht: OMatrix<N, M>, l: OMatrix<M, M> => dispatch::cholesky_gain);
    reference::cholesky_gain(pht, l)
}

#[cfg(test)]
mod tests {
    //! The fast kernels against the nalgebra reference on every size the kernels' own tests
    //! run (n = 1 … 26, m = 1, 2, 3, 6): equal to ≤ 1e-13 relative in `f64`, ≤ 1e-5 in
    //! `f32`. Constant sizes run the same kernels (the per-size compilation gives the per-type
    //! one's bits, `tiled_tests`).
    use super::*;
    use crate::linalg::Cholesky;
    use crate::random::SplitMix64;
    use nalgebra::{DMatrix, Dyn};

    fn rel<T: Real, R: Dim, C: Dim>(a: &OMatrix<T, R, C>, b: &OMatrix<T, R, C>) -> f64
    where
        DefaultAllocator: Allocator<R, C>,
    {
        (a - b).norm().to_f64_lossless() / b.norm().to_f64_lossless().max(f64::MIN_POSITIVE)
    }

    /// Checks the four steps on `Φ, P, Q, H, R` and the optimal gain.
    fn check<T: Real, N: Dim, M: Dim>(
        phi: &OMatrix<T, N, N>,
        p: &OMatrix<T, N, N>,
        q: &OMatrix<T, N, N>,
        h: &OMatrix<T, M, N>,
        r: &OMatrix<T, M, M>,
        tol: f64,
    ) where
        DefaultAllocator: Allocator<N, N> + Allocator<M, N> + Allocator<N, M> + Allocator<M, M>,
    {
        let what = format!("{} n={} m={}", T::NAME, p.nrows(), h.nrows());
        let e = rel(
            &congruence_plus(phi, p, q),
            &reference::congruence_plus(phi, p, q),
        );
        assert!(e <= tol, "Φ P Φᵀ + Q, {what}: {e:e}");
        let (pht, s) = innovation_terms(p, h, r);
        let (pht_ref, s_ref) = reference::innovation_terms(p, h, r);
        let (e1, e2) = (rel(&pht, &pht_ref), rel(&s, &s_ref));
        assert!(e1 <= tol && e2 <= tol, "P Hᵀ, S, {what}: {e1:e} {e2:e}");
        let l = Cholesky::new(&s_ref, "S")
            .expect("S is positive definite")
            .l()
            .clone();
        let k = cholesky_gain(&pht_ref, &l);
        let e = rel(&k, &reference::cholesky_gain(&pht_ref, &l));
        assert!(e <= tol, "K, {what}: {e:e}");
        let e = rel(
            &joseph_update(p, &k, h, r, &pht_ref),
            &reference::joseph_update(p, &k, h, r, &pht_ref),
        );
        assert!(e <= tol, "Joseph, {what}: {e:e}");
    }

    fn operands(g: &mut SplitMix64, n: usize, m: usize) -> [DMatrix<f64>; 5] {
        let phi =
            DMatrix::identity(n, n) * 0.95 + g.matrix(Dyn(n), Dyn(n)) * (0.3 / (n as f64).sqrt());
        [
            phi,
            g.spd(n, 0.1),
            g.spd(n, 1e-3),
            g.matrix(Dyn(m), Dyn(n)),
            g.spd(m, 0.05),
        ]
    }

    #[test]
    fn fast_kernels_match_the_reference_on_every_size() {
        let mut g = SplitMix64::new(0x57e9_5000);
        for n in 1..=26 {
            for m in [1, 2, 3, 6] {
                let [phi, p, q, h, r] = operands(&mut g, n, m);
                check(&phi, &p, &q, &h, &r, 1e-13);
                let f = |a: &DMatrix<f64>| a.map(|v| v as f32);
                check(&f(&phi), &f(&p), &f(&q), &f(&h), &f(&r), 1e-5);
            }
        }
    }
}
