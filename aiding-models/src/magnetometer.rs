//! A three-axis magnetometer: the earth's magnetic field in body axes, with the hard-iron
//! bias of the installation appended as three states.
//!
//! The local field `m^L` (ENU; from a geomagnetic model such as the WMM for the place and
//! date, or measured) is fixed over a run; the sensor reads it in its own axes (the body
//! axes here) plus the hard-iron bias `b` of the vehicle's magnetized parts (Groves 2013,
//! §6.1.1 and §10.4). With `C_B^L = exp([ψ×]) Ĉ_B^L`:
//!
//! $$ h(\delta x) = (C_B^L)^\mathsf{T} m^L + b $$
//!
//! Unlike a heading from a compass, the three axes see roll and pitch as well as yaw, and
//! the bias is estimated rather than calibrated away. Soft-iron (a matrix on `m`) is left to
//! a calibration before the run. The bias states take any [`StochasticModel`] (a random
//! constant for a fixed installation).

use crate::aid::{Aid, AppendedBlock};
use crate::dynamics::AppendedDynamics;
use crate::error_state::{block3, diagonal_variance, true_attitude};
use crate::index::ErrorStateIndex;
use estimation_core::Scalar;
use estimation_core::model::Measurement;
use ins_models::error_model::StochasticModel;
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

/// A magnetometer reading and the INS attitude it is compared with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Magnetometer {
    /// INS attitude `Ĉ_B^L`.
    pub c_b_l: Matrix3<f64>,
    /// The local field `m^L`, ENU (units of the readings: µT, nT, gauss).
    pub field_enu: Vector3<f64>,
    /// Measured field, body axes.
    pub field_b: Vector3<f64>,
    /// Its standard deviations, body axes.
    pub sigma: Vector3<f64>,
    /// Where the INS blocks sit in the error state.
    pub index: ErrorStateIndex,
    /// Index of the first of the three bias states.
    pub state: usize,
    /// Stochastic model of each bias component.
    pub bias: StochasticModel,
}

impl<const N: usize> Measurement<N, 3> for Magnetometer {
    fn predict<S: Scalar>(&self, x: &SVector<S, N>) -> SVector<S, 3> {
        let c_b_l = true_attitude(&self.c_b_l, &block3(x, self.index.attitude));
        c_b_l.transpose() * self.field_enu.map(S::from_f64) + block3(x, self.state)
    }

    fn noise_covariance(&self) -> SMatrix<f64, 3, 3> {
        diagonal_variance(&self.sigma)
    }
}

impl Aid<3> for Magnetometer {
    const NAME: &'static str = "magnetometer";

    fn measured(&self) -> SVector<f64, 3> {
        self.field_b
    }

    fn appended_states() -> &'static [AppendedBlock] {
        &[("magnetometer_bias", &["b_mx", "b_my", "b_mz"])]
    }

    fn appended_dynamics(&self) -> AppendedDynamics {
        AppendedDynamics::diagonal(&[self.bias; 3])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aid::linearize;
    use crate::testing::cases;
    use estimation_core::jacobian::{central_difference, measurement_jacobian};
    use ins_models::attitude::skew;

    /// A field of a mid-latitude site (WMM, Munich): 22 µT north, 1.5 µT east, 44 µT down.
    const FIELD: [f64; 3] = [1.5, 22.0, -44.0];

    fn aid(c: &crate::testing::Case) -> Magnetometer {
        let m = Vector3::from(FIELD);
        Magnetometer {
            c_b_l: c.c_b_l,
            field_enu: m,
            field_b: c.c_b_l.transpose() * m + Vector3::new(0.3, -0.2, 0.5),
            sigma: Vector3::repeat(0.2),
            index: ErrorStateIndex::NINE,
            state: 15,
            bias: StochasticModel::RandomConstant,
        }
    }

    /// `H` by num-dual equals central differences and the closed form
    /// `∂h/∂ψ = Ĉ_L^B [m^L×]` (from `(exp([ψ×]) Ĉ)ᵀ m ≈ Ĉᵀ (m − ψ × m)`), `∂h/∂b = I`;
    /// the innovation at the true field is the bias.
    #[test]
    fn jacobian_matches_central_differences_and_the_closed_form() {
        for c in cases() {
            let a = aid(&c);
            let mut x = SVector::<f64, 18>::zeros();
            x.fixed_rows_mut::<15>(0).copy_from(&c.error_15());
            let fd = central_difference(|x| a.predict(x), &x, 1e-6);
            assert!((measurement_jacobian(&a, &x).1 - fd).abs().max() < 1e-7);
            let lin: crate::Linearized<18, 3> = linearize(&a);
            let d_psi = c.c_b_l.transpose() * skew(&a.field_enu);
            for r in 0..3 {
                for k in 0..3 {
                    assert!((lin.h[(r, 6 + k)] - d_psi[(r, k)]).abs() < 1e-12);
                    let eye = if r == k { 1.0 } else { 0.0 };
                    assert!((lin.h[(r, 15 + k)] - eye).abs() < 1e-15);
                    assert_eq!(lin.h[(r, 3 + k)], 0.0);
                }
            }
            assert!((lin.innovation - Vector3::new(0.3, -0.2, 0.5)).abs().max() < 1e-12);
        }
    }

    /// Physics: a level body heading north reads the field's north component on x, east on
    /// y and down on z.
    #[test]
    fn a_level_body_heading_north_reads_north_east_down() {
        let c_b_l = ins_models::alignment::body_to_enu(0.0, 0.0, 0.0);
        let a = Magnetometer {
            c_b_l,
            ..aid(&cases()[0])
        };
        let h = a.predict(&SVector::<f64, 18>::zeros());
        assert!(
            (h - Vector3::new(22.0, 1.5, 44.0)).abs().max() < 1e-12,
            "{h}"
        );
    }
}
