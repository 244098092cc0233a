//! How a time update forms `Φ x̂` and `Φ P Φᵀ + Q`: densely by default, or by a structured
//! product that gives the same result at a fraction of the cost.
//!
//! A strapdown INS error model has a sparse `Φ` (about 80 non-zeros of 441 at 21 states),
//! and at the IMU rate the dense congruence is the bulk of the filter's work. A
//! [`Transition`] lets the caller hand the filter its own product — the sparse kernels of
//! `ins_models::error_model::FSparsity`, say — while the filter keeps what is its own:
//! validating the inputs and the result, and committing only on success.
//! [`Filter::propagate_by`] uses [`Transition::covariance`] in the covariance forms
//! ([`Kalman`](super::Kalman), [`Sequential`](super::Sequential)); the factored UD filter
//! propagates its factors from the dense [`Transition::phi`] (Thornton's step has no use for
//! `Φ P Φᵀ`).
//!
//! [`Filter::propagate_by`]: super::Filter::propagate_by

use crate::Real;
use crate::linalg::steps;
use nalgebra::{DefaultAllocator, Dim, OMatrix, OVector, allocator::Allocator};

/// One time step `x ← Φ x`, `P ← Φ P Φᵀ + Q`.
pub trait Transition<T: Real, N: Dim>
where
    DefaultAllocator: Allocator<N, N> + Allocator<N>,
{
    /// The dense transition matrix `Φ`.
    fn phi(&self) -> OMatrix<T, N, N>;

    /// The process noise `Q`.
    fn noise(&self) -> &OMatrix<T, N, N>;

    /// `Φ x`.
    fn state(&self, x: &OVector<T, N>) -> OVector<T, N> {
        self.phi() * x
    }

    /// `Φ P Φᵀ + Q` (`P` symmetric; the result exactly symmetric).
    fn covariance(&self, p: &OMatrix<T, N, N>) -> OMatrix<T, N, N> {
        steps::congruence_plus(&self.phi(), p, self.noise())
    }
}

/// The plain dense step of a given `Φ` and `Q`.
#[derive(Debug, Clone, Copy)]
pub struct Dense<'a, T: Real, N: Dim>
where
    DefaultAllocator: Allocator<N, N>,
{
    /// `Φ`.
    pub phi: &'a OMatrix<T, N, N>,
    /// `Q`.
    pub q: &'a OMatrix<T, N, N>,
}

impl<T: Real, N: Dim> Transition<T, N> for Dense<'_, T, N>
where
    DefaultAllocator: Allocator<N, N> + Allocator<N>,
{
    fn phi(&self) -> OMatrix<T, N, N> {
        self.phi.clone()
    }

    fn noise(&self) -> &OMatrix<T, N, N> {
        self.q
    }

    fn state(&self, x: &OVector<T, N>) -> OVector<T, N> {
        self.phi * x
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::filter::{AnyFilter, Filter, FilterKind};
    use nalgebra::{Matrix3, Vector3};

    fn filter(kind: FilterKind) -> AnyFilter<f64, nalgebra::U3> {
        let p0 = Matrix3::new(4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0);
        AnyFilter::new(kind, Vector3::new(1.0, -2.0, 0.5), p0).unwrap()
    }

    /// A step whose product is poisoned: the filter must reject it and stay as it was.
    struct Poisoned<'a>(Dense<'a, f64, nalgebra::U3>);

    impl Transition<f64, nalgebra::U3> for Poisoned<'_> {
        fn phi(&self) -> Matrix3<f64> {
            self.0.phi()
        }
        fn noise(&self) -> &Matrix3<f64> {
            self.0.noise()
        }
        fn covariance(&self, p: &Matrix3<f64>) -> Matrix3<f64> {
            let mut c = self.0.covariance(p);
            c[(1, 1)] = f64::NAN;
            c
        }
    }

    #[test]
    fn a_dense_transition_is_propagate_and_a_bad_product_changes_nothing() {
        let phi = Matrix3::new(1.0, 0.1, 0.0, 0.0, 1.0, 0.1, 0.0, 0.0, 1.0);
        let q = Matrix3::from_diagonal(&Vector3::new(0.01, 0.02, 0.03));
        for kind in FilterKind::ALL {
            let mut a = filter(kind);
            let mut b = filter(kind);
            let x = phi * a.state();
            a.propagate(x, &phi, &q).unwrap();
            b.propagate_by(&Dense { phi: &phi, q: &q }).unwrap();
            assert!((a.state() - b.state()).abs().max() < 1e-15, "{kind:?}");
            assert!(
                (a.covariance() - b.covariance()).abs().max() < 1e-14,
                "{kind:?}"
            );
            let before = b.clone();
            let bad = b.propagate_by(&Poisoned(Dense { phi: &phi, q: &q }));
            if kind != FilterKind::Ud {
                assert!(bad.is_err(), "{kind:?}");
            }
            if bad.is_err() {
                assert_eq!(b, before, "{kind:?}");
            }
        }
    }
}
