//! Sequential scalar processing of a vector measurement.

use super::Transition;
use super::kalman::{predicted_by, predicted_covariance};
use super::validate::{
    CheckedNoise, is_diagonal, validate_correct_inputs, validate_covariance,
    validate_initial_covariance,
};
use super::{CovarianceUpdate, Filter, Gate, Joseph, UpdateReport};
use crate::linalg::{Cholesky, ensure_finite, ensure_shape};
use crate::{EstimationError, Real, Result};
use nalgebra::{DefaultAllocator, Dim, OMatrix, OVector, U1, allocator::Allocator};

/// A covariance-form Kalman filter that processes an `m`-vector measurement as `m` scalar
/// updates, so that no matrix is ever inverted or factored for the gain (the seed, Day 3,
/// Segment 1, "Matrix Inversion": "process measurements sequentially as scalars").
///
/// With a diagonal `R` the rows of `z = H x + v` are independent and are processed one at a
/// time: for row `i`, `s_i = h_i P h_iᵀ + r_i` (a scalar), `k_i = P h_iᵀ / s_i`,
/// `x̂ ← x̂ + k_i (ν_i − h_i δx)` and `P ← F(P, k_i, h_i, r_i)` with the update form `F`
/// ([`Joseph`] by default). A non-diagonal `R = L Lᵀ` is first decorrelated by its
/// lower-triangular Cholesky factor: `z̃ = L⁻¹ z`, `H̃ = L⁻¹ H` (forward substitutions), and
/// `R̃ = I`.
///
/// The report describes the whole vector measurement: the full innovation, its covariance
/// `S = H P(−) Hᵀ + R` formed from the prior, and the NIS `νᵀ S⁻¹ ν`, accumulated as
/// `Σ ν̃_i² / s_i` over the scalar updates (the chain rule of the Gaussian likelihood makes
/// the two equal in exact arithmetic). The gate decides on that NIS for the whole vector;
/// all scalar updates run on a copy, which is committed only if every step succeeded and the
/// gate accepted.
///
/// ## Reference
/// Bierman, *Factorization Methods for Discrete Sequential Estimation* (1977), ch. II;
/// Grewal & Andrews, *Kalman Filtering: Theory and Practice*, § "sequential processing".
#[derive(Debug, Clone, PartialEq)]
pub struct Sequential<T: Real, N: Dim, F: CovarianceUpdate = Joseph>
where
    DefaultAllocator: Allocator<N, N> + Allocator<N>,
{
    x: OVector<T, N>,
    p: OMatrix<T, N, N>,
    form: F,
    /// The last process noise `Q` that passed validation (not part of the belief).
    q_checked: CheckedNoise<T, N>,
}

impl<T: Real, N: Dim, F: CovarianceUpdate> Sequential<T, N, F>
where
    DefaultAllocator: Allocator<N, N> + Allocator<N>,
{
    /// A filter with initial belief `N(x0, P0)` and scalar update form `form`.
    ///
    /// `P0` must be finite, symmetric and non-negative on its diagonal.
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

    /// The update form applied to each scalar measurement.
    pub fn form(&self) -> &F {
        &self.form
    }

    /// The covariance `P` by reference (no copy).
    pub fn covariance_ref(&self) -> &OMatrix<T, N, N> {
        &self.p
    }

    /// Replaces the covariance (validated like `P0`).
    pub fn set_covariance(&mut self, p: OMatrix<T, N, N>) -> Result<()> {
        validate_covariance("covariance P", &p, self.x.nrows())?;
        self.p = p;
        Ok(())
    }
}

impl<T: Real, N: Dim, F: CovarianceUpdate> Filter<T, N> for Sequential<T, N, F>
where
    DefaultAllocator: Allocator<N, N> + Allocator<N> + Allocator<U1, N>,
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
        let super::Gaussian { x, p } = predicted_by(&self.p, &self.x, t, &mut self.q_checked)?;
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
        let m = innovation.nrows();
        let threshold = validate_correct_inputs(innovation, h, r, self.x.nrows(), gate)?;
        // S = H P(−) Hᵀ + R from the prior, for the report only (eq. (2), D = H F + R)
        let s = h * &self.p * h.transpose() + r;

        // Decorrelate: with R = L Lᵀ, ν̃ = L⁻¹ ν, H̃ = L⁻¹ H, R̃ = I (triangular solves).
        let diagonal = is_diagonal(r);
        if diagonal
            && let Some(i) = (0..m)
                .find(|&i| r[(i, i)].partial_cmp(&T::zero()) != Some(std::cmp::Ordering::Greater))
        {
            return Err(EstimationError::NotPositiveDefinite {
                what: "measurement noise R",
                index: i,
                pivot: r[(i, i)].to_f64_lossless(),
            });
        }
        let mut nu_w = innovation.clone();
        let mut h_w = h.clone();
        if !diagonal {
            let chol = Cholesky::new(r, "measurement noise R")?;
            chol.solve_lower_mut(&mut nu_w);
            chol.solve_lower_mut(&mut h_w);
        }

        // Scalar updates on a copy; nothing is committed until all succeed and the gate
        // accepts.
        let (rows_n, _) = self.x.shape_generic();
        let mut dx = OVector::<T, N>::zeros_generic(rows_n, U1);
        let mut p = self.p.clone();
        let mut nis = T::zero();
        for i in 0..m {
            let h_i: OMatrix<T, U1, N> = h_w.row(i).into_owned();
            let r_i = if diagonal { r[(i, i)] } else { T::one() };
            let r_mat = OMatrix::<T, U1, U1>::new(r_i);
            // F = P h_iᵀ (eq. (1)); s_i = h_i F + r_i (eq. (2), a scalar)
            let pht: OMatrix<T, N, U1> = &p * h_i.transpose();
            let s_i = (&h_i * &pht)[(0, 0)] + r_i;
            if !(s_i > T::zero() && s_i.is_finite()) {
                return Err(EstimationError::NotPositiveDefinite {
                    what: "scalar innovation variance h P hᵀ + r in sequential update",
                    index: i,
                    pivot: s_i.to_f64_lossless(),
                });
            }
            // innovation of row i about the partially updated estimate
            let nu_i = nu_w[i] - (&h_i * &dx)[(0, 0)];
            nis += nu_i * nu_i / s_i;
            let k = &pht / s_i;
            let s_mat = OMatrix::<T, U1, U1>::new(s_i);
            p = self.form.apply(&p, &k, &h_i, &r_mat, &pht, &s_mat);
            dx += &k * nu_i;
        }
        let report = UpdateReport::decide(innovation, s, nis, threshold);
        if report.accepted {
            ensure_finite("updated covariance P(+)", &p)?;
            ensure_finite("state correction", &dx)?;
            self.x += dx;
            self.p = p;
        }
        Ok(report)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::filter::{CovarianceForm, Kalman};
    use nalgebra::{Matrix2, Matrix2x3, Matrix3, Vector2, Vector3};

    fn problem() -> (Vector3<f64>, Matrix3<f64>, Matrix2x3<f64>, Vector2<f64>) {
        let p = Matrix3::new(2.0, 0.3, 0.1, 0.3, 1.5, -0.2, 0.1, -0.2, 1.0);
        let h = Matrix2x3::new(1.0, 0.5, 0.0, 0.0, 1.0, -1.0);
        (Vector3::new(0.1, -0.2, 0.3), p, h, Vector2::new(0.4, -0.7))
    }

    #[test]
    fn matches_batch_update_for_diagonal_and_correlated_noise() {
        let (x0, p0, h, nu) = problem();
        for r in [
            Matrix2::new(0.5, 0.0, 0.0, 0.2),
            Matrix2::new(0.5, 0.15, 0.15, 0.2),
        ] {
            let mut batch = Kalman::new(x0, p0, CovarianceForm::Joseph).unwrap();
            let mut seq = Sequential::new(x0, p0, CovarianceForm::Joseph).unwrap();
            let a = batch.correct(&nu, &h, &r, Gate::None).unwrap();
            let b = seq.correct(&nu, &h, &r, Gate::None).unwrap();
            assert!((batch.state() - seq.state()).norm() < 1e-14);
            assert!((batch.covariance() - seq.covariance()).norm() < 1e-14);
            assert!((a.nis - b.nis).abs() < 1e-13 * a.nis);
            // the batch kernel and the sequential path sum H P Hᵀ + R in different orders
            let s_scale = a.innovation_covariance.norm();
            assert!(
                (a.innovation_covariance - b.innovation_covariance).norm() < 1e-15 * s_scale * 4.0
            );
        }
    }

    #[test]
    fn gate_decides_on_the_whole_vector_and_failures_change_nothing() {
        let (x0, p0, h, _) = problem();
        let r = Matrix2::new(0.5, 0.1, 0.1, 0.2);
        let mut f = Sequential::new(x0, p0, Joseph).unwrap();
        let before = f.clone();
        // a large innovation fails the 99 % gate: nothing changes, the report says so
        let report = f
            .correct(&Vector2::new(10.0, -10.0), &h, &r, Gate::Probability(0.99))
            .unwrap();
        assert!(!report.accepted);
        assert!(report.nis > report.threshold.unwrap());
        assert_eq!(f, before);
        // a non-positive-definite R is an error, and nothing changes
        let bad = Matrix2::new(0.5, 0.9, 0.9, 0.2);
        assert!(
            f.correct(&Vector2::new(0.1, 0.1), &h, &bad, Gate::None)
                .is_err()
        );
        assert_eq!(f, before);
    }
}
