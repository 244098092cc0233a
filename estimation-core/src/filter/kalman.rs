//! The covariance-form Kalman filter, generic over the update form.

use super::validate::{
    CheckedNoise, ensure_finite_fast, validate_correct_inputs, validate_covariance,
    validate_initial_covariance,
};
use super::{CovarianceUpdate, Filter, Gate, Gaussian, Joseph, Transition, UpdateReport};
use crate::linalg::steps::{self, innovation_terms};
use crate::linalg::{Cholesky, ensure_finite, ensure_shape};
use crate::{Real, Result};
use nalgebra::{DefaultAllocator, Dim, OMatrix, OVector, allocator::Allocator};

/// The Kalman filter in covariance form: estimate `x̂`, covariance `P`, and an update form
/// `F` ([`Joseph`] by default; [`CovarianceForm`](super::CovarianceForm) to choose at run
/// time).
///
/// ## Reference
/// Kalman (1960); Grewal & Andrews, *Kalman Filtering: Theory and Practice*; the seed's
/// Day 3, Segment 1.
#[derive(Debug, Clone, PartialEq)]
pub struct Kalman<T: Real, N: Dim, F: CovarianceUpdate = Joseph>
where
    DefaultAllocator: Allocator<N, N> + Allocator<N>,
{
    x: OVector<T, N>,
    p: OMatrix<T, N, N>,
    form: F,
    /// The last process noise `Q` that passed validation (not part of the belief).
    q_checked: CheckedNoise<T, N>,
}

/// Checks the inputs of a time update and returns `P(−) = Φ P Φᵀ + Q` (one triangle of the
/// second product, mirrored: exactly symmetric). Shared by the covariance-form filters;
/// `q_checked` skips the symmetry check of a `Q` equal to the last one that passed.
pub(crate) fn predicted_covariance<T: Real, N: Dim>(
    p: &OMatrix<T, N, N>,
    x_pred: &OVector<T, N>,
    phi: &OMatrix<T, N, N>,
    q: &OMatrix<T, N, N>,
    q_checked: &mut CheckedNoise<T, N>,
) -> Result<OMatrix<T, N, N>>
where
    DefaultAllocator: Allocator<N, N> + Allocator<N>,
{
    let n = p.nrows();
    ensure_shape("predicted state", x_pred, n, 1)?;
    ensure_shape("transition matrix Φ", phi, n, n)?;
    ensure_finite_fast("predicted state", x_pred)?;
    ensure_finite_fast("transition matrix Φ", phi)?;
    q_checked.validate("process noise Q", q, n)?;
    // P(−) = Φ P Φᵀ + Q: one triangle of the second product, mirrored (exactly symmetric),
    // on the CPU's best SIMD target
    let p_pred = steps::congruence_plus(phi, p, q);
    ensure_finite_fast("predicted covariance P(−)", &p_pred)?;
    Ok(p_pred)
}

/// `(Φ x, Φ P Φᵀ + Q)` by the transition `t`'s own product, validated: a finite predicted
/// state, a usable `Q`, a finite predicted covariance.
pub(crate) fn predicted_by<T: Real, N: Dim, S: Transition<T, N>>(
    p: &OMatrix<T, N, N>,
    x: &OVector<T, N>,
    t: &S,
    q_checked: &mut CheckedNoise<T, N>,
) -> Result<Gaussian<T, N>>
where
    DefaultAllocator: Allocator<N, N> + Allocator<N>,
{
    let n = p.nrows();
    let x_pred = t.state(x);
    ensure_shape("predicted state", &x_pred, n, 1)?;
    ensure_finite_fast("predicted state", &x_pred)?;
    q_checked.validate("process noise Q", t.noise(), n)?;
    let p_pred = t.covariance(p);
    ensure_shape("predicted covariance P(−)", &p_pred, n, n)?;
    ensure_finite_fast("predicted covariance P(−)", &p_pred)?;
    Ok(Gaussian {
        x: x_pred,
        p: p_pred,
    })
}

impl<T: Real, N: Dim, F: CovarianceUpdate> Kalman<T, N, F>
where
    DefaultAllocator: Allocator<N, N> + Allocator<N>,
{
    /// A filter with initial belief `N(x0, P0)` and update form `form`.
    ///
    /// `P0` must be finite, symmetric and positive semi-definite on its diagonal.
    pub fn new(x0: OVector<T, N>, p0: OMatrix<T, N, N>, form: F) -> Result<Self> {
        let n = x0.nrows();
        ensure_finite("initial state x0", &x0)?;
        validate_initial_covariance("initial covariance P0", &p0, n)?;
        Ok(Self {
            x: x0,
            p: p0,
            form,
            q_checked: CheckedNoise::new(),
        })
    }

    /// The update form.
    pub fn form(&self) -> &F {
        &self.form
    }

    /// Replaces the covariance (validated like `P0`).
    pub fn set_covariance(&mut self, p: OMatrix<T, N, N>) -> Result<()> {
        validate_covariance("covariance P", &p, self.x.nrows())?;
        self.p = p;
        Ok(())
    }

    /// The covariance `P` by reference (no copy).
    pub fn covariance_ref(&self) -> &OMatrix<T, N, N> {
        &self.p
    }

    /// Measurement update with a caller-supplied gain `K` (any gain, e.g. a suboptimal or
    /// steady-state one). Only forms that hold for an arbitrary gain give the correct
    /// `P(+)` here: Joseph and De Vries do, the conventional form does not.
    pub fn correct_with_gain<M: Dim>(
        &mut self,
        innovation: &OVector<T, M>,
        h: &OMatrix<T, M, N>,
        r: &OMatrix<T, M, M>,
        k: &OMatrix<T, N, M>,
    ) -> Result<OMatrix<T, N, N>>
    where
        DefaultAllocator: Allocator<M> + Allocator<M, M> + Allocator<M, N> + Allocator<N, M>,
    {
        let n = self.x.nrows();
        validate_correct_inputs(innovation, h, r, n, Gate::None)?;
        ensure_shape("gain K", k, n, innovation.nrows())?;
        ensure_finite_fast("gain K", k)?;
        let (pht, s) = innovation_terms(&self.p, h, r);
        self.commit_gain(innovation, h, r, k, &pht, &s)?;
        Ok(self.p.clone())
    }

    /// `x̂ += K ν`, `P = form(P, K, H, R)` (inputs already validated, `pht = P Hᵀ`,
    /// `s = H P Hᵀ + R`); nothing changes when `P(+)` is not finite.
    pub(crate) fn commit_gain<M: Dim>(
        &mut self,
        innovation: &OVector<T, M>,
        h: &OMatrix<T, M, N>,
        r: &OMatrix<T, M, M>,
        k: &OMatrix<T, N, M>,
        pht: &OMatrix<T, N, M>,
        s: &OMatrix<T, M, M>,
    ) -> Result<()>
    where
        DefaultAllocator: Allocator<M> + Allocator<M, M> + Allocator<M, N> + Allocator<N, M>,
    {
        let p_new = self.form.apply(&self.p, k, h, r, pht, s);
        ensure_finite_fast("updated covariance P(+)", &p_new)?;
        self.x += k * innovation;
        self.p = p_new;
        Ok(())
    }
}

/// The optimal gain and the terms it is made of, for validated inputs.
pub(crate) struct OptimalGain<T: Real, N: Dim, M: Dim>
where
    DefaultAllocator: Allocator<N, M> + Allocator<M, M>,
{
    /// `K = P Hᵀ S⁻¹`.
    pub k: OMatrix<T, N, M>,
    /// `P Hᵀ` (the seed's `F`, eq. (1)).
    pub pht: OMatrix<T, N, M>,
    /// `S = H P Hᵀ + R` (the seed's `D`, eq. (2)).
    pub s: OMatrix<T, M, M>,
    /// `νᵀ S⁻¹ ν`.
    pub nis: T,
}

/// The seed's eqs. (1)–(2) and the gain `K = P Hᵀ S⁻¹` by a Cholesky factor of `S` (two
/// triangular solves, no inverse), with the NIS of `innovation`. Fails when `S` is not
/// positive definite.
pub(crate) fn optimal_gain<T: Real, N: Dim, M: Dim>(
    p: &OMatrix<T, N, N>,
    innovation: &OVector<T, M>,
    h: &OMatrix<T, M, N>,
    r: &OMatrix<T, M, M>,
) -> Result<OptimalGain<T, N, M>>
where
    DefaultAllocator:
        Allocator<N, N> + Allocator<M> + Allocator<M, M> + Allocator<M, N> + Allocator<N, M>,
{
    // eq. (1): F = P Hᵀ ; eq. (2): D = H F + R
    let (pht, s) = innovation_terms(p, h, r);
    let chol = Cholesky::new(&s, "innovation covariance S")?;
    let mut s_inv_nu = innovation.clone();
    chol.solve_mut(&mut s_inv_nu);
    let nis = innovation.dot(&s_inv_nu);
    // K = P Hᵀ S⁻¹ = P Hᵀ L⁻ᵀ L⁻¹, by two triangular solves with the Cholesky factor
    // S = L Lᵀ (no explicit inverse)
    let k = steps::cholesky_gain(&pht, chol.l());
    Ok(OptimalGain { k, pht, s, nis })
}

impl<T: Real, N: Dim, F: CovarianceUpdate> Filter<T, N> for Kalman<T, N, F>
where
    DefaultAllocator: Allocator<N, N> + Allocator<N>,
{
    fn state(&self) -> &OVector<T, N> {
        &self.x
    }

    fn covariance(&self) -> OMatrix<T, N, N> {
        self.p.clone()
    }

    fn set_state(&mut self, x: OVector<T, N>) -> Result<()> {
        ensure_shape("state x", &x, self.x.nrows(), 1)?;
        ensure_finite("state x", &x)?;
        self.x = x;
        Ok(())
    }

    fn propagate(
        &mut self,
        x_pred: OVector<T, N>,
        phi: &OMatrix<T, N, N>,
        q: &OMatrix<T, N, N>,
    ) -> Result<()> {
        let p = predicted_covariance(&self.p, &x_pred, phi, q, &mut self.q_checked)?;
        self.x = x_pred;
        self.p = p;
        Ok(())
    }

    fn propagate_by<S: Transition<T, N>>(&mut self, t: &S) -> Result<()> {
        let Gaussian { x, p } = predicted_by(&self.p, &self.x, t, &mut self.q_checked)?;
        self.x = x;
        self.p = p;
        Ok(())
    }

    fn correct<M: Dim>(
        &mut self,
        innovation: &OVector<T, M>,
        h: &OMatrix<T, M, N>,
        r: &OMatrix<T, M, M>,
        gate: Gate<T>,
    ) -> Result<UpdateReport<T, M>>
    where
        DefaultAllocator: Allocator<M> + Allocator<M, M> + Allocator<M, N> + Allocator<N, M>,
    {
        let threshold = validate_correct_inputs(innovation, h, r, self.x.nrows(), gate)?;
        let OptimalGain { k, pht, s, nis } = optimal_gain(&self.p, innovation, h, r)?;
        let report = UpdateReport::decide(innovation, s, nis, threshold);
        if report.accepted {
            self.commit_gain(innovation, h, r, &k, &pht, &report.innovation_covariance)?;
        }
        Ok(report)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::filter::{CovarianceForm, DeVries};
    use nalgebra::{DMatrix, DVector, Matrix1x2, Matrix2, Vector1, Vector2};

    #[test]
    fn static_and_dynamic_filters_agree() {
        let mut a = Kalman::new(Vector2::new(0.0, 1.0), Matrix2::identity(), Joseph).unwrap();
        let mut b = Kalman::new(
            DVector::from_vec(vec![0.0, 1.0]),
            DMatrix::identity(2, 2),
            CovarianceForm::DeVries,
        )
        .unwrap();
        let phi = Matrix2::new(1.0, 0.1, 0.0, 1.0);
        let q = Matrix2::new(1e-3, 0.0, 0.0, 1e-2);
        let h = Matrix1x2::new(1.0, 0.0);
        let r = nalgebra::Matrix1::new(0.25);
        for k in 0..50 {
            let z = Vector1::new(0.1 * k as f64);
            let xp = phi * a.state();
            a.propagate(xp, &phi, &q).unwrap();
            a.correct(&(z - h * a.state()), &h, &r, Gate::None).unwrap();
            let (phid, qd) = (
                DMatrix::from_column_slice(2, 2, phi.as_slice()),
                DMatrix::from_column_slice(2, 2, q.as_slice()),
            );
            let (hd, rd) = (
                DMatrix::from_column_slice(1, 2, h.as_slice()),
                DMatrix::from_column_slice(1, 1, r.as_slice()),
            );
            let xp = &phid * b.state();
            b.propagate(xp, &phid, &qd).unwrap();
            let nu = DVector::from_column_slice(z.as_slice()) - &hd * b.state();
            b.correct(&nu, &hd, &rd, Gate::None).unwrap();
        }
        assert!((a.state() - Vector2::from_column_slice(b.state().as_slice())).norm() < 1e-12);
        let _ = DeVries;
    }

    #[test]
    fn a_kept_q_does_not_hide_a_bad_q() {
        let mut f = Kalman::new(Vector2::new(0.0, 1.0), Matrix2::identity(), Joseph).unwrap();
        let phi = Matrix2::new(1.0, 0.1, 0.0, 1.0);
        let q = Matrix2::new(1e-3, 0.0, 0.0, 1e-2);
        f.propagate(phi * f.state(), &phi, &q).unwrap();
        f.propagate(phi * f.state(), &phi, &q).unwrap();
        let before = f.clone();
        // after a valid Q has been kept: an asymmetric Q and a NaN Q are still rejected
        let asymmetric = Matrix2::new(1e-3, 1e-4, 0.0, 1e-2);
        assert!(matches!(
            f.propagate(phi * f.state(), &phi, &asymmetric),
            Err(crate::EstimationError::NotSymmetric { row: 0, col: 1, .. })
        ));
        let mut nan = q;
        nan[(1, 1)] = f64::NAN;
        assert!(matches!(
            f.propagate(phi * f.state(), &phi, &nan),
            Err(crate::EstimationError::NotFinite { .. })
        ));
        assert_eq!(f, before);
        assert_eq!(f.covariance_ref(), before.covariance_ref());
        // and the kept Q is unchanged by the rejections: the same step as without them
        let mut g = before.clone();
        f.propagate(phi * f.state(), &phi, &q).unwrap();
        g.q_checked = CheckedNoise::new();
        g.propagate(phi * g.state(), &phi, &q).unwrap();
        assert_eq!(f.covariance_ref(), g.covariance_ref());
    }

    #[test]
    fn failed_update_leaves_filter_unchanged() {
        let mut f = Kalman::new(Vector2::new(0.0, 1.0), Matrix2::identity(), Joseph).unwrap();
        let before = f.clone();
        let h = Matrix1x2::new(1.0, 0.0);
        assert!(
            f.correct(
                &Vector1::new(f64::NAN),
                &h,
                &nalgebra::Matrix1::new(1.0),
                Gate::None
            )
            .is_err()
        );
        assert!(
            f.correct(
                &Vector1::new(1.0),
                &h,
                &nalgebra::Matrix1::new(-2.0),
                Gate::None
            )
            .is_err()
        );
        assert_eq!(f, before);
    }
}
