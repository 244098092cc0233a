//! Zero angular-rate update: a body at rest relative to the earth turns with the earth
//! only, so its gyros read the earth rate and nothing else (Groves 2013, §15.3.3: the
//! zero-angular-rate update beside the ZUPT). Over a window at rest the mean corrected gyro
//! output `ω̄` is a measurement of the gyro errors:
//!
//! $$ h(\delta x) = \omega_{EB}^B = (\bar\omega_{IB} - \delta\omega) - C_L^B\,\omega_{IE}^L = 0 $$
//!
//! with `δω` the gyro error of the bias and scale-factor states ([`crate::GnssVelocity`]'s
//! kinematics, eq. (18) and the notes' gyro error equations, Day 3 Segment 2) and
//! `C_B^L = exp([ψ×]) Ĉ_B^L`. It observes the gyro biases directly — the vertical one, which
//! a ZUPT sees only through the heading's slow drift, included — and, through the earth-rate
//! term, a little of the attitude.

use super::kinematics::body_rate_over_earth;
use crate::aid::Aid;
use crate::error_state::{block3, diagonal_variance, true_attitude};
use crate::index::ErrorStateIndex;
use estimation_core::Scalar;
use estimation_core::model::Measurement;
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

/// A window's mean gyro output at rest and the INS state it is compared with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZeroAngularRate {
    /// INS latitude \[rad\] (for the earth rate).
    pub ins_latitude: f64,
    /// INS attitude `Ĉ_B^L`.
    pub c_b_l: Matrix3<f64>,
    /// Mean corrected gyro output `ω̄_IB^B` over the window \[rad/s\].
    pub omega_ib_b: Vector3<f64>,
    /// Standard deviations of the mean rate about zero, body axes \[rad/s\] (the gyro noise
    /// averaged over the window, and the vibration of a body "at rest").
    pub sigma: Vector3<f64>,
    /// Where the INS blocks sit in the error state.
    pub index: ErrorStateIndex,
}

impl<const N: usize> Measurement<N, 3> for ZeroAngularRate {
    fn predict<S: Scalar>(&self, x: &SVector<S, N>) -> SVector<S, 3> {
        let c_b_l = true_attitude(&self.c_b_l, &block3(x, self.index.attitude));
        body_rate_over_earth(x, &self.index, &self.omega_ib_b, self.ins_latitude, &c_b_l)
    }

    fn noise_covariance(&self) -> SMatrix<f64, 3, 3> {
        diagonal_variance(&self.sigma)
    }
}

impl Aid<3> for ZeroAngularRate {
    const NAME: &'static str = "zaru";

    fn measured(&self) -> SVector<f64, 3> {
        Vector3::zeros()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aid::linearize;
    use crate::testing::cases;
    use estimation_core::jacobian::{central_difference, measurement_jacobian};
    use ins_models::earth::earth_rate_enu;

    /// The 15-state layout: the nine, then gyro bias at 9 and accelerometer bias at 12.
    const FIFTEEN: ErrorStateIndex = ErrorStateIndex {
        gyro_bias: Some(9),
        ..ErrorStateIndex::NINE
    };

    fn aid(c: &crate::testing::Case) -> ZeroAngularRate {
        ZeroAngularRate {
            ins_latitude: c.geodetic[0],
            c_b_l: c.c_b_l,
            omega_ib_b: c.omega_ib_b * 1e-3,
            sigma: Vector3::repeat(1e-4),
            index: FIFTEEN,
        }
    }

    /// `H` by num-dual equals central differences, and `∂h/∂b_g = −I` (the 15-state
    /// layout's gyro bias block), `∂h/∂δv = 0`.
    #[test]
    fn jacobian_matches_central_differences_and_the_bias_block() {
        for c in cases() {
            let a = aid(&c);
            let x = c.error_15();
            let fd = central_difference(|x| a.predict(x), &x, 1e-7);
            assert!((measurement_jacobian(&a, &x).1 - fd).abs().max() < 1e-8);
            let lin: crate::Linearized<15, 3> = linearize(&a);
            let b = 9;
            for r in 0..3 {
                for k in 0..3 {
                    let eye = if r == k { 1.0 } else { 0.0 };
                    assert!((lin.h[(r, b + k)] + eye).abs() < 1e-15);
                    assert_eq!(lin.h[(r, 3 + k)], 0.0);
                }
            }
        }
    }

    /// Physics: gyros at rest reading exactly the earth rate give a zero innovation; a bias
    /// on them is the innovation, with its sign.
    #[test]
    fn the_earth_rate_alone_gives_no_innovation_and_a_bias_is_seen() {
        for c in cases() {
            let earth_b = c.c_b_l.transpose() * earth_rate_enu(c.geodetic[0]);
            let bias = Vector3::new(1e-5, -2e-5, 3e-5);
            let mut a = aid(&c);
            a.omega_ib_b = earth_b;
            let lin: crate::Linearized<15, 3> = linearize(&a);
            assert!(lin.innovation.abs().max() < 1e-18);
            a.omega_ib_b = earth_b + bias;
            let lin: crate::Linearized<15, 3> = linearize(&a);
            assert!((lin.innovation + bias).abs().max() < 1e-15);
        }
    }
}
