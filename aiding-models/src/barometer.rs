//! Barometric height with a first-order Gauss–Markov bias: the weather drifts the
//! pressure-to-height conversion slowly (Groves 2013, §6.2.1 and §16.2.2), and the aid damps
//! the unstable vertical channel of the INS (the notes' vertical-channel discussion,
//! eqs. (14)–(16): `δḣ = δv_U`, `δv̇_U ≈ (2g/R) δh`).
//!
//! The barometer at the lever arm `l^B` reads the height of its own port plus its bias `b`.
//! With `ĥ = h + ΔR_U` (eq. (18), `δA = Â − A`) and `C_B^L = exp([ψ×]) Ĉ_B^L`:
//!
//! $$ h(\delta x) = \hat h - \Delta R_U + \big[C_B^L l^B\big]_U + b $$
//!
//! The appended state `b` \[m\] is Gauss–Markov, `ḃ = −b/τ + w`, `E[w w] = (2σ²/τ) δ(t)`:
//! `F_a = −1/τ`, `Q_c,a = 2σ²/τ` (Gelb 1974, table 3.8-1), or any other
//! [`StochasticModel`].

use crate::aid::{Aid, AppendedBlock};
use crate::dynamics::AppendedDynamics;
use crate::error_state::{block3, true_attitude};
use crate::index::ErrorStateIndex;
use estimation_core::Scalar;
use estimation_core::model::Measurement;
use ins_models::error_model::StochasticModel;
use nalgebra::{Matrix1, Matrix3, SMatrix, SVector, Vector1, Vector3};

// ANCHOR: barometer_struct
/// A barometric height and the INS state it is compared with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Barometer {
    /// INS height `ĥ` of the IMU \[m\].
    pub ins_height: f64,
    /// INS attitude `Ĉ_B^L`.
    pub c_b_l: Matrix3<f64>,
    /// Pressure port lever arm from the IMU, body axes \[m\].
    pub lever_arm_b: Vector3<f64>,
    /// Measured height \[m\].
    pub height: f64,
    /// Its standard deviation (white noise) \[m\].
    pub sigma: f64,
    /// Where the INS blocks sit in the error state.
    pub index: ErrorStateIndex,
    /// Index of the bias state in the error state.
    pub state: usize,
    /// Stochastic model of the bias.
    pub bias: StochasticModel,
}
// ANCHOR_END: barometer_struct

// ANCHOR: barometer_predict
impl<const N: usize> Measurement<N, 1> for Barometer {
    fn predict<S: Scalar>(&self, x: &SVector<S, N>) -> SVector<S, 1> {
        let dr = block3(x, self.index.position);
        let c_b_l = true_attitude(&self.c_b_l, &block3(x, self.index.attitude));
        let port = c_b_l * self.lever_arm_b.map(S::from_f64);
        Vector1::new(S::from_f64(self.ins_height) - dr[2] + port[2] + x[self.state])
    }

    fn noise_covariance(&self) -> SMatrix<f64, 1, 1> {
        Matrix1::new(self.sigma * self.sigma)
    }
}
// ANCHOR_END: barometer_predict

// ANCHOR: barometer_aid
impl Aid<1> for Barometer {
    fn generated_h<const N: usize>(&self) -> Option<SMatrix<f64, 1, N>> {
        crate::generated_h::appended::barometer(self)
    }

    const NAME: &'static str = "barometer";

    fn measured(&self) -> SVector<f64, 1> {
        Vector1::new(self.height)
    }

    fn appended_states() -> &'static [AppendedBlock] {
        &[("baro_bias", &["b_h"])]
    }

    fn appended_dynamics(&self) -> AppendedDynamics {
        AppendedDynamics::diagonal(&[self.bias])
    }
}
// ANCHOR_END: barometer_aid

// ANCHOR: barometer_tests
#[cfg(test)]
mod tests {
    use super::*;
    use crate::aid::linearize;
    use crate::testing::cases;
    use estimation_core::jacobian::{central_difference, measurement_jacobian};

    fn aid(c: &crate::testing::Case) -> Barometer {
        Barometer {
            ins_height: c.geodetic[2],
            c_b_l: c.c_b_l,
            lever_arm_b: c.lever_arm_b,
            height: c.geodetic[2] + 3.0,
            sigma: 0.5,
            index: ErrorStateIndex::NINE,
            state: 15,
            bias: StochasticModel::GaussMarkov {
                sigma: 5.0,
                correlation_time: 600.0,
            },
        }
    }

    #[test]
    fn jacobian_matches_central_differences_and_the_closed_form() {
        for c in cases() {
            let a = aid(&c);
            let mut x = SVector::<f64, 16>::zeros();
            x.fixed_rows_mut::<15>(0).copy_from(&c.error_15());
            x[15] = 4.0;
            let fd = central_difference(|x| a.predict(x), &x, 1e-6);
            // heights of hundreds of metres: round-off ≈ 500 ε / 1e-6 ≈ 1e-7 in the differences
            assert!((measurement_jacobian(&a, &x).1 - fd).abs().max() < 5e-7);
            // at δx = 0: −1 on ΔR_U, +1 on the bias, −[(Ĉ l)×] row U on ψ
            let lin: crate::Linearized<16, 1> = linearize(&a);
            let cl = c.c_b_l * c.lever_arm_b;
            let psi = -ins_models::attitude::skew(&cl).row(2).into_owned();
            assert_eq!((lin.h[(0, 2)], lin.h[(0, 15)]), (-1.0, 1.0));
            assert!((lin.h.fixed_view::<1, 3>(0, 6) - psi).abs().max() < 1e-14);
            assert!((lin.innovation[0] - (3.0 - cl[2])).abs() < 1e-12);
        }
    }

    /// The true state (height `ĥ − ΔR_U`, attitude `exp([ψ×])Ĉ`) and a barometer reading
    /// with bias `b` are reproduced by `h(δx)` with `δx = (ΔR, δv, ψ, …, b)`.
    #[test]
    fn whole_state_perturbation_gives_the_reading() {
        for c in cases() {
            let dx15 = c.error_15();
            let mut dx = SVector::<f64, 16>::zeros();
            dx.fixed_rows_mut::<15>(0).copy_from(&dx15);
            dx[15] = -2.5;
            let h_true = c.geodetic[2] - dx[2];
            let c_true = true_attitude(&c.c_b_l, &Vector3::new(dx[6], dx[7], dx[8]));
            let reading = h_true + (c_true * c.lever_arm_b)[2] + dx[15];
            let a = aid(&c);
            assert!((a.predict(&dx)[0] - reading).abs() < 1e-9);
        }
    }
}
// ANCHOR_END: barometer_tests
