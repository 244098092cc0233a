//! The Schmidt–Kalman (consider) filter in UD form: Bierman's update, then the considered
//! states' covariance restored by Agee–Turner rank-one updates.
//!
//! ## Derivation (the book's "Consider states in UD form")
//! Split the state into estimated `e` and considered `c` states, with `E_e`, `E_c` the
//! diagonal selectors (`E_e + E_c = I`). For a vector measurement with `G = P Hᵀ`,
//! `S = H P Hᵀ + R` and Schmidt's gain `K = E_e G S⁻¹`, the Joseph form (valid for any gain)
//! gives, with `M = G S⁻¹ Gᵀ`,
//!
//! $$ P(+) = P - E_e M - M E_e + E_e M E_e = \underbrace{(P - M)}_{\text{optimal } P(+)}
//!    + E_c M E_c , $$
//!
//! and `x̂(+) = x̂(−) + E_e G S⁻¹ ν`: the estimated states get the optimal filter's estimate,
//! the considered ones keep theirs. Bierman's `m` sequential scalar updates (after the
//! decorrelation `R = L Lᵀ`) produce the optimal `P − M` and, as by-products, the
//! unnormalized gains `b_k = P^{(k−1)} h̃_kᵀ` and innovation variances `α_k` with
//! `M = Σ_k b_k b_kᵀ / α_k` (the reductions of the sequential updates add up to the batch
//! one, in any coordinates of the measurement). So
//!
//! $$ E_c M E_c = \sum_k \frac{1}{\alpha_k} (E_c b_k)(E_c b_k)^\top , $$
//!
//! `m` Agee–Turner rank-one updates with positive weights `1/α_k`: the numerically safe
//! direction (`D` can only grow). This is the *batch* Schmidt–Kalman filter, the same
//! estimator as [`Consider`](crate::filter::Consider) with its Joseph form. Applying Schmidt's
//! gain to each decorrelated scalar in turn would be another, worse estimator (its `P_ee` is
//! larger): the considered states' information from the earlier scalars would be lost.

use super::bierman_update_with_gain;
use super::decorrelate::{FactoredNoise, decorrelate_rows};
use super::filter::innovation_covariance;
use super::{Ud, UdFactors, agee_turner_update};
use crate::filter::validate::validate_correct_inputs;
use crate::filter::{ConsiderUpdate, Considered, Filter, Gate, UpdateReport};
use crate::linalg::{ensure_finite, kernels};
use crate::{Real, Result};
use nalgebra::{DefaultAllocator, Dim, OMatrix, OVector, U1, allocator::Allocator};

/// The UD form of the Schmidt–Kalman filter ([`Considered`]): the same estimator as
/// [`Consider`](crate::filter::Consider) (batch Schmidt–Kalman), with the factors
/// `P = U D Uᵀ` and `D ≥ 0` by construction.
///
/// - Measurement update: Bierman's scalar updates on the decorrelated measurement, then the
///   considered states' estimate restored and their covariance added back by Agee–Turner
///   rank-one updates (module docs). `P_cc(+) = P_cc(−)` and `x̂_c(+) = x̂_c(−)`: the
///   estimate exactly, the covariance block to rounding (it is reduced, then restored, in
///   factored form).
/// - Time update: the UD filter's (Thornton's MWGS), like any other state.
///
/// With no considered state it is [`Ud`], with the same bits. Its measurement update is not
/// the tuned path of [`Ud`]: it allocates per scalar and costs `O(m n²)` more for the `m`
/// rank-one updates.
pub type UdConsider<T, N> = Considered<Ud<T, N>>;

impl<T: Real, N: Dim> UdConsider<T, N>
where
    DefaultAllocator: Allocator<N, N> + Allocator<N>,
{
    /// A filter with initial belief `N(x0, P0)` (`P0` is UD-factored) in which the states
    /// with the indices in `considered` (0-based) are considered, not estimated.
    ///
    /// Fails with [`EstimationError::InvalidParameter`](crate::EstimationError::InvalidParameter)
    /// when an index is out of range, and like [`Ud::new`] on a bad belief.
    pub fn new(x0: OVector<T, N>, p0: OMatrix<T, N, N>, considered: &[usize]) -> Result<Self> {
        Self::build(x0.nrows(), considered, || Ud::new(x0, p0))
    }

    /// A filter from an estimate and UD factors, as [`Ud::from_factors`].
    pub fn from_factors(
        x0: OVector<T, N>,
        factors: UdFactors<T, N>,
        considered: &[usize],
    ) -> Result<Self> {
        Self::build(x0.nrows(), considered, || Ud::from_factors(x0, factors))
    }

    /// The underlying UD filter (its factors `U`, `D`).
    pub fn ud(&self) -> &Ud<T, N> {
        self.inner()
    }
}

impl<T: Real, N: Dim> ConsiderUpdate<T, N> for Ud<T, N>
where
    DefaultAllocator: Allocator<N, N> + Allocator<N>,
{
    fn correct_considered<M: Dim>(
        &mut self,
        considered: &[bool],
        innovation: &OVector<T, M>,
        h: &OMatrix<T, M, N>,
        r: &OMatrix<T, M, M>,
        gate: Gate<T>,
    ) -> Result<UpdateReport<T, M>>
    where
        DefaultAllocator: Allocator<M> + Allocator<M, M> + Allocator<M, N> + Allocator<N, M>,
    {
        let n = considered.len();
        let m = innovation.nrows();
        let threshold = validate_correct_inputs(innovation, h, r, n, gate)?;
        let mut noise = FactoredNoise::default();
        noise.factor(r)?;
        let ud = &*self;
        // the NIS and gate use S = H P Hᵀ + R with the full P, as the UD filter's report
        let s = innovation_covariance(ud.u(), ud.d(), h, r, &mut Vec::new(), false);
        // the rows of H̃ = L⁻¹ H (each n long) and ν̃ = L⁻¹ ν; a diagonal R as is
        let mut rows = vec![T::zero(); n * m];
        if m > 0 {
            for (c, hc) in h.as_slice().chunks_exact(m).enumerate() {
                for (i, &v) in hc.iter().enumerate() {
                    rows[i * n + c] = v;
                }
            }
        }
        let mut nu_w = innovation.clone();
        if !noise.diagonal {
            decorrelate_rows(&mut rows, &noise.l, n, m);
            decorrelate_rows(nu_w.as_mut_slice(), &noise.l, 1, m);
        }
        // the optimal sequential updates (as the UD filter: the state change dx from zero),
        // keeping each scalar's considered part of b and 1/α
        let (nn, _) = ud.u().shape_generic();
        let (mut u, mut d) = (ud.u().clone(), ud.d().clone());
        let mut dx = OVector::<T, N>::zeros_generic(nn, U1);
        let mut restore = Vec::with_capacity(m);
        let mut nis = T::zero();
        for (i, h_row) in rows.chunks_exact(n.max(1)).take(m).enumerate() {
            let h_i = OVector::<T, N>::from_column_slice_generic(nn, U1, &h_row[..n]);
            let nu_i = nu_w[i] - kernels::dot(h_i.as_slice(), dx.as_slice());
            let (alpha, mut b) = bierman_update_with_gain(
                &mut dx,
                &mut u,
                &mut d,
                &h_i,
                noise.variance(i, m),
                nu_i,
            )?;
            nis += nu_i * nu_i / alpha;
            for (bj, &c) in b.iter_mut().zip(considered) {
                if !c {
                    *bj = T::zero();
                }
            }
            if b.iter().any(|&v| v != T::zero()) {
                restore.push((alpha.recip(), b));
            }
        }
        let report = UpdateReport::decide(innovation, s, nis, threshold);
        if report.accepted {
            // P_cc restored: + Σ_k (E_c b_k)(E_c b_k)ᵀ / α_k (Agee–Turner, positive weights)
            // (agee_turner_update checks b finite: an overflow is an error, nothing changed)
            for (c, b) in &restore {
                agee_turner_update(&mut u, &mut d, *c, b)?;
            }
            let x = OVector::<T, N>::from_fn_generic(nn, U1, |i, _| {
                if considered[i] {
                    ud.state()[i]
                } else {
                    ud.state()[i] + dx[i]
                }
            });
            ensure_finite("updated state", &x)?;
            self.commit(x, u, d)?;
        }
        Ok(report)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::EstimationError;
    use nalgebra::{Matrix1, Matrix1x2, Matrix2, Vector1, Vector2};

    /// The covariance filter's closed form (`filter::consider`): `x = [a, b]`, `z = a + b +
    /// v`, `P0 = diag(p1, p2)`, `b` considered: `S = p1 + p2 + r`, `P_aa = p1 (p2 + r)/S`,
    /// `P_ab = −p1 p2/S`, `P_bb = p2`, `x̂_a = 1 + p1 ν/S`, `x̂_b` unchanged.
    #[test]
    fn two_state_closed_form() {
        let (p1, p2, r) = (4.0f64, 2.0, 1.0);
        let s = p1 + p2 + r;
        let mut f = UdConsider::new(
            Vector2::new(1.0, -1.0),
            Matrix2::new(p1, 0.0, 0.0, p2),
            &[1],
        )
        .unwrap();
        let nu = 0.7;
        let h = Matrix1x2::new(1.0, 1.0);
        let report = f
            .correct(&Vector1::new(nu), &h, &Matrix1::new(r), Gate::None)
            .unwrap();
        let p = f.covariance();
        assert!((p[(0, 0)] - p1 * (p2 + r) / s).abs() < 1e-14);
        assert!((p[(0, 1)] + p1 * p2 / s).abs() < 1e-14);
        assert!((p[(1, 1)] - p2).abs() < 1e-14);
        assert!((f.state()[0] - (1.0 + p1 / s * nu)).abs() < 1e-15);
        assert_eq!(f.state()[1], -1.0);
        assert!((report.nis - nu * nu / s).abs() < 1e-15);
        assert!(f.is_considered(1) && !f.is_considered(0) && !f.is_considered(2));
    }

    #[test]
    fn bad_index_bad_inputs_and_a_gated_measurement_change_nothing() {
        let p0 = Matrix2::new(2.0, 0.3, 0.3, 1.0);
        assert!(matches!(
            UdConsider::new(Vector2::new(0.0, 0.0), p0, &[2]),
            Err(EstimationError::InvalidParameter { .. })
        ));
        let mut f = UdConsider::new(Vector2::new(0.5, 0.0), p0, &[0]).unwrap();
        let before = f.clone();
        let h = Matrix1x2::new(1.0, 1.0);
        let one = Matrix1::new(1.0);
        assert!(matches!(
            f.correct(&Vector1::new(0.1), &h, &Matrix1::new(-5.0), Gate::None),
            Err(EstimationError::NotPositiveDefinite { .. })
        ));
        assert!(
            f.correct(&Vector1::new(f64::NAN), &h, &one, Gate::None)
                .is_err()
        );
        let report = f
            .correct(&Vector1::new(100.0), &h, &one, Gate::Threshold(9.0))
            .unwrap();
        assert!(!report.accepted);
        assert_eq!(f, before);
    }
}
