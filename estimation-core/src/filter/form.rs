//! The covariance measurement-update forms.
//!
//! All three produce the same `P(+)` in exact arithmetic for the optimal gain; they differ in
//! round-off behaviour and in whether they hold for an arbitrary gain (see the book chapter
//! "Conventional, Joseph and De Vries updates").

use crate::Real;
use crate::linalg::kernels;
use nalgebra::{DefaultAllocator, Dim, OMatrix, allocator::Allocator};
use std::fmt::Debug;

/// A rule that computes `P(+)` from `P(−)`, the gain `K` and the measurement model.
pub trait CovarianceUpdate: Clone + Debug + PartialEq {
    /// Short name for reports ("conventional", "joseph", "devries").
    fn name(&self) -> &'static str;

    /// Returns `P(+)`.
    ///
    /// `pht = P(−) Hᵀ` (the seed's `F`, eq. (1)) and `s = H P(−) Hᵀ + R` (the seed's `D`,
    /// eq. (2)) are passed in because every caller has already formed them for the gain.
    fn apply<T: Real, N: Dim, M: Dim>(
        &self,
        p: &OMatrix<T, N, N>,
        k: &OMatrix<T, N, M>,
        h: &OMatrix<T, M, N>,
        r: &OMatrix<T, M, M>,
        pht: &OMatrix<T, N, M>,
        s: &OMatrix<T, M, M>,
    ) -> OMatrix<T, N, N>
    where
        DefaultAllocator: Allocator<N, N> + Allocator<N, M> + Allocator<M, N> + Allocator<M, M>;
}

/// The conventional update `P(+) = (I − K H) P(−)`, computed as `P − K (P Hᵀ)ᵀ`.
///
/// Correct only for the optimal gain, and known to lose symmetry and positive definiteness
/// to round-off.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Conventional;

/// The Joseph form `P(+) = (I − K H) P(−) (I − K H)ᵀ + K R Kᵀ`, valid for any gain,
/// computed in `O(n² m)` without forming `I − K H` (the "stabilized" Joseph mechanization, Bierman 1977, ch. II):
/// `M = P − K (H P)`, `P(+) = M − (M Hᵀ) Kᵀ + K R Kᵀ`, one triangle formed and mirrored.
///
/// Algebraically identical to the congruence for every gain; [`JosephCongruence`] keeps
/// the explicit `O(n³)` congruence for comparison (the book chapter "Numerical stability"
/// compares their round-off).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Joseph;

/// The Joseph form as the explicit congruence `(I − K H) P (I − K H)ᵀ + K R Kᵀ`: `I − K H`
/// is formed and the congruence computed (`O(n³)`); a sum of two positive semi-definite
/// terms for any `K` even in rounded arithmetic, up to the rounding of each product.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct JosephCongruence;

/// The De Vries mechanization of the Joseph form (seed eqs. (1)–(3)):
/// `G = F − K D / 2`, `P(+) = P(−) − G Kᵀ − (G Kᵀ)ᵀ`, with each element `(GKᵀ)_ij`
/// subtracted from both the `ij` and `ji` elements of `P(−)`. Valid for any gain and
/// symmetric by construction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct DeVries;

/// A covariance update form chosen at run time.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CovarianceForm {
    /// [`Conventional`].
    Conventional,
    /// [`Joseph`].
    #[default]
    Joseph,
    /// [`DeVries`].
    DeVries,
}

impl CovarianceUpdate for Conventional {
    fn name(&self) -> &'static str {
        "conventional"
    }
    fn apply<T: Real, N: Dim, M: Dim>(
        &self,
        p: &OMatrix<T, N, N>,
        k: &OMatrix<T, N, M>,
        _h: &OMatrix<T, M, N>,
        _r: &OMatrix<T, M, M>,
        pht: &OMatrix<T, N, M>,
        _s: &OMatrix<T, M, M>,
    ) -> OMatrix<T, N, N>
    where
        DefaultAllocator: Allocator<N, N> + Allocator<N, M> + Allocator<M, N> + Allocator<M, M>,
    {
        // (I − KH)P = P − K (HP) and HP = (PHᵀ)ᵀ for symmetric P; the full product, not
        // symmetrized (its round-off asymmetry is the point of this form)
        let (nd, md) = k.shape_generic();
        let (n, m) = (nd.value(), md.value());
        let mut out = OMatrix::<T, N, N>::zeros_generic(nd, nd);
        kernels::gemm_nt_acc(
            out.as_mut_slice(),
            Some(p.as_slice()),
            -T::one(),
            k.as_slice(),
            pht.as_slice(),
            n,
            m,
            n,
        );
        out
    }
}

impl CovarianceUpdate for Joseph {
    fn name(&self) -> &'static str {
        "joseph"
    }
    fn apply<T: Real, N: Dim, M: Dim>(
        &self,
        p: &OMatrix<T, N, N>,
        k: &OMatrix<T, N, M>,
        h: &OMatrix<T, M, N>,
        r: &OMatrix<T, M, M>,
        pht: &OMatrix<T, N, M>,
        _s: &OMatrix<T, M, M>,
    ) -> OMatrix<T, N, N>
    where
        DefaultAllocator: Allocator<N, N> + Allocator<N, M> + Allocator<M, N> + Allocator<M, M>,
    {
        // M = P − K (H P); P(+) = M − (M Hᵀ − K R) Kᵀ, lower triangle mirrored, on the
        // CPU's best SIMD target
        crate::linalg::steps::joseph_update(p, k, h, r, pht)
    }
}

impl CovarianceUpdate for JosephCongruence {
    fn name(&self) -> &'static str {
        "joseph-congruence"
    }
    fn apply<T: Real, N: Dim, M: Dim>(
        &self,
        p: &OMatrix<T, N, N>,
        k: &OMatrix<T, N, M>,
        h: &OMatrix<T, M, N>,
        r: &OMatrix<T, M, M>,
        _pht: &OMatrix<T, N, M>,
        _s: &OMatrix<T, M, M>,
    ) -> OMatrix<T, N, N>
    where
        DefaultAllocator: Allocator<N, N> + Allocator<N, M> + Allocator<M, N> + Allocator<M, M>,
    {
        // The textbook congruence (I − KH) P (I − KH)ᵀ + K R Kᵀ: a sum of two positive
        // semi-definite terms for any K, which is where the form's robustness comes from.
        // Only the lower triangle of the congruence is formed and then mirrored, so the
        // result is exactly symmetric.
        let (nd, md) = k.shape_generic();
        let (n, m) = (nd.value(), md.value());
        // I − K H
        let mut i_kh = OMatrix::<T, N, N>::zeros_generic(nd, nd);
        kernels::gemm_nn(i_kh.as_mut_slice(), k.as_slice(), h.as_slice(), n, m, n);
        for v in i_kh.iter_mut() {
            *v = -*v;
        }
        for i in 0..n {
            i_kh[(i, i)] += T::one();
        }
        // K R Kᵀ
        let mut kr = OMatrix::<T, N, M>::zeros_generic(nd, md);
        kernels::gemm_nn(kr.as_mut_slice(), k.as_slice(), r.as_slice(), n, m, m);
        let mut krk = OMatrix::<T, N, N>::zeros_generic(nd, nd);
        kernels::gemm_nt_acc(
            krk.as_mut_slice(),
            None,
            T::one(),
            kr.as_slice(),
            k.as_slice(),
            n,
            m,
            n,
        );
        let mut out = OMatrix::<T, N, N>::zeros_generic(nd, nd);
        let mut tmp = OMatrix::<T, N, N>::zeros_generic(nd, nd);
        kernels::congruence_plus(
            out.as_mut_slice(),
            tmp.as_mut_slice(),
            i_kh.as_slice(),
            p.as_slice(),
            krk.as_slice(),
            n,
        );
        out
    }
}

impl CovarianceUpdate for DeVries {
    fn name(&self) -> &'static str {
        "devries"
    }
    fn apply<T: Real, N: Dim, M: Dim>(
        &self,
        p: &OMatrix<T, N, N>,
        k: &OMatrix<T, N, M>,
        _h: &OMatrix<T, M, N>,
        _r: &OMatrix<T, M, M>,
        pht: &OMatrix<T, N, M>,
        s: &OMatrix<T, M, M>,
    ) -> OMatrix<T, N, N>
    where
        DefaultAllocator: Allocator<N, N> + Allocator<N, M> + Allocator<M, N> + Allocator<M, M>,
    {
        // eq. (3): G = F − K D/2
        let (nd, md) = k.shape_generic();
        let (n, m) = (nd.value(), md.value());
        let mut g = pht.clone();
        kernels::gemm_nn_acc(
            g.as_mut_slice(),
            k.as_slice(),
            (s * T::of(-0.5)).as_slice(),
            n,
            m,
            m,
        );
        // subtract (GKᵀ)_ij from both the ij and ji elements: P(+)_ij = P_ij − (GKᵀ)_ij − (GKᵀ)_ji,
        // accumulated so that the ij and ji results are bit-identical for a symmetric P
        let mut out = OMatrix::<T, N, N>::zeros_generic(nd, nd);
        kernels::symmetric_rank2_downdate(
            out.as_mut_slice(),
            p.as_slice(),
            g.as_slice(),
            k.as_slice(),
            n,
            m,
        );
        out
    }
}

impl CovarianceUpdate for CovarianceForm {
    fn name(&self) -> &'static str {
        match self {
            CovarianceForm::Conventional => Conventional.name(),
            CovarianceForm::Joseph => Joseph.name(),
            CovarianceForm::DeVries => DeVries.name(),
        }
    }
    fn apply<T: Real, N: Dim, M: Dim>(
        &self,
        p: &OMatrix<T, N, N>,
        k: &OMatrix<T, N, M>,
        h: &OMatrix<T, M, N>,
        r: &OMatrix<T, M, M>,
        pht: &OMatrix<T, N, M>,
        s: &OMatrix<T, M, M>,
    ) -> OMatrix<T, N, N>
    where
        DefaultAllocator: Allocator<N, N> + Allocator<N, M> + Allocator<M, N> + Allocator<M, M>,
    {
        match self {
            CovarianceForm::Conventional => Conventional.apply(p, k, h, r, pht, s),
            CovarianceForm::Joseph => Joseph.apply(p, k, h, r, pht, s),
            CovarianceForm::DeVries => DeVries.apply(p, k, h, r, pht, s),
        }
    }
}
