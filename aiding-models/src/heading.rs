//! Heading aid (magnetometer compass after declination, dual-antenna GNSS, …): the true
//! heading of the body x axis, with an optional bias state.
//!
//! Heading `ψ_h` is measured clockwise from north; the body x axis in ENU is the first
//! column of `C_B^L`, so (the yaw of [`Euler::from_dcm_enu`](ins_models::attitude::Euler),
//! Titterton & Weston eq. 3.66)
//!
//! $$ h(\delta x) = \operatorname{atan2}\big(c_{11}, c_{21}\big) + b, \qquad C_B^L = \exp([\psi\times])\,\hat C_B^L $$
//!
//! (1-based indices, `c₁₁` east, `c₂₁` north). The residual `z − h` is wrapped into
//! `(−π, π]` by [`Measurement::residual`], so a heading near ±180° is not a 360° error.
//! At level attitude `∂h/∂ψ_U = −1`: a positive (counter-clockwise) ψ_U turns the true
//! axes left of the computed ones, and the true heading is smaller.
//!
//! With `BIAS = true` a bias state `b` \[rad\] is appended (a magnetometer's residual hard-iron
//! or declination error), with its [`StochasticModel`].

use crate::aid::{Aid, AppendedBlock};
use crate::dynamics::AppendedDynamics;
use crate::error_state::{block3, true_attitude};
use crate::index::ErrorStateIndex;
use estimation_core::Scalar;
use estimation_core::model::Measurement;
use ins_models::error_model::StochasticModel;
use nalgebra::{Matrix1, Matrix3, SMatrix, SVector, Vector1};
use std::f64::consts::PI;

/// An angle wrapped into `(−π, π]`.
pub fn wrap_angle(a: f64) -> f64 {
    let w = (a + PI).rem_euclid(2.0 * PI) - PI;
    if w == -PI { PI } else { w }
}

/// A heading measurement; `BIAS` appends a heading-bias state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Heading<const BIAS: bool> {
    /// INS attitude `Ĉ_B^L`.
    pub c_b_l: Matrix3<f64>,
    /// Measured heading, clockwise from north \[rad\].
    pub heading: f64,
    /// Its standard deviation \[rad\].
    pub sigma: f64,
    /// Where the INS blocks sit in the error state.
    pub index: ErrorStateIndex,
    /// Index of the bias state (ignored without `BIAS`).
    pub state: usize,
    /// Stochastic model of the bias (ignored without `BIAS`).
    pub bias: StochasticModel,
}

impl<const N: usize, const BIAS: bool> Measurement<N, 1> for Heading<BIAS> {
    fn predict<S: Scalar>(&self, x: &SVector<S, N>) -> SVector<S, 1> {
        let c = true_attitude(&self.c_b_l, &block3(x, self.index.attitude));
        let heading = c[(0, 0)].atan2(c[(1, 0)]);
        let bias = if BIAS { x[self.state] } else { S::zero() };
        Vector1::new(heading + bias)
    }

    fn noise_covariance(&self) -> SMatrix<f64, 1, 1> {
        Matrix1::new(self.sigma * self.sigma)
    }

    fn residual(&self, z: &SVector<f64, 1>, predicted: &SVector<f64, 1>) -> SVector<f64, 1> {
        Vector1::new(wrap_angle(z[0] - predicted[0]))
    }
}

impl<const BIAS: bool> Aid<1> for Heading<BIAS> {
    fn generated_h<const N: usize>(&self) -> Option<SMatrix<f64, 1, N>> {
        crate::generated_h::appended::heading(self)
    }

    const NAME: &'static str = "heading";

    fn measured(&self) -> SVector<f64, 1> {
        Vector1::new(self.heading)
    }

    fn appended_states() -> &'static [AppendedBlock] {
        if BIAS {
            &[("heading_bias", &["b_ψ"])]
        } else {
            &[]
        }
    }

    fn appended_dynamics(&self) -> AppendedDynamics {
        if BIAS {
            AppendedDynamics::diagonal(&[self.bias])
        } else {
            AppendedDynamics::default()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aid::linearize;
    use crate::testing::cases;
    use estimation_core::jacobian::{central_difference, measurement_jacobian};
    use ins_models::attitude::{Euler, body_to_enu};

    fn aid<const B: bool>(c_b_l: Matrix3<f64>, heading: f64) -> Heading<B> {
        Heading {
            c_b_l,
            heading,
            sigma: 0.01,
            index: ErrorStateIndex::NINE,
            state: 15,
            bias: StochasticModel::RandomConstant,
        }
    }

    #[test]
    fn jacobian_matches_central_differences() {
        for c in cases() {
            let a = aid::<true>(c.c_b_l, 0.0);
            let mut x = SVector::<f64, 16>::zeros();
            x.fixed_rows_mut::<15>(0).copy_from(&c.error_15());
            x[15] = 0.02;
            let fd = central_difference(|x| a.predict(x), &x, 1e-6);
            assert!((measurement_jacobian(&a, &x).1 - fd).abs().max() < 1e-8);
            assert_eq!(measurement_jacobian(&a, &x).1[(0, 15)], 1.0);
            let no_bias = aid::<false>(c.c_b_l, 0.0);
            let h: SMatrix<f64, 1, 15> = measurement_jacobian(&no_bias, &c.error_15()).1;
            assert_eq!(h.fixed_view::<1, 6>(0, 0).abs().max(), 0.0);
        }
    }

    /// Level: ∂h/∂ψ = (0, 0, −1) whatever the heading, and h(0) is the Euler yaw.
    #[test]
    fn level_jacobian_is_minus_one_on_psi_up_and_the_prediction_is_the_yaw() {
        for k in 0..12 {
            let yaw = -3.0 + 0.5 * k as f64;
            let c = body_to_enu(0.0, 0.0, yaw);
            let lin: crate::Linearized<9, 1> = linearize(&aid::<false>(c, yaw));
            assert!(lin.innovation[0].abs() < 1e-12);
            assert!(
                (lin.h.fixed_view::<1, 3>(0, 6) - nalgebra::RowVector3::new(0.0, 0.0, -1.0))
                    .abs()
                    .max()
                    < 1e-12
            );
            let tilted = body_to_enu(0.2, -0.3, yaw);
            let p: SVector<f64, 1> = aid::<false>(tilted, 0.0).predict(&SVector::<f64, 9>::zeros());
            assert!((wrap_angle(p[0] - Euler::from_dcm_enu(&tilted).yaw)).abs() < 1e-12);
        }
    }

    /// Near ±180° the residual is the short way round.
    #[test]
    fn residual_wraps_across_south() {
        let c = body_to_enu(0.0, 0.0, PI - 0.01);
        let a = aid::<false>(c, -PI + 0.01);
        let lin: crate::Linearized<9, 1> = linearize(&a);
        assert!((lin.innovation[0] - 0.02).abs() < 1e-12);
        assert_eq!(wrap_angle(-PI), PI);
        assert!((wrap_angle(7.0) - (7.0 - 2.0 * PI)).abs() < 1e-15);
    }
}
