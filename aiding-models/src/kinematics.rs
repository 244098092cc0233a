//! Kinematics shared by the aids that see the body turning: the body rate relative to the
//! earth from the corrected gyro output and the error state.

use crate::error_state::block3;
use crate::index::ErrorStateIndex;
use estimation_core::Scalar;
use ins_models::earth::earth_rate_enu;
use ins_models::error_model::instrument_error;
use nalgebra::{Matrix3, SVector, Vector3};

/// `ω_EB^B = ω_IB^B − C_L^B ω_IE^L` with the true rate `ω_IB = ω̂_IB − δω`, `δω` the gyro
/// error of the bias and scale-factor states present in `x` (eq. (18) and the notes' gyro
/// error equations, Day 3 Segment 2; the earth rate (11) in ENU), and `c_b_l` the true
/// attitude.
pub(crate) fn body_rate_over_earth<S: Scalar, const N: usize>(
    x: &SVector<S, N>,
    index: &ErrorStateIndex,
    omega_ib_b: &Vector3<f64>,
    latitude: f64,
    c_b_l: &Matrix3<S>,
) -> Vector3<S> {
    let bias = index.gyro_bias.map(|k| block3(x, k));
    let scale = index.gyro_scale_factor.map(|k| block3(x, k));
    let omega_hat = omega_ib_b.map(S::from_f64);
    let d_omega = instrument_error(&omega_hat, bias.as_ref(), scale.as_ref(), None);
    let w_ie_l = earth_rate_enu(latitude).map(S::from_f64);
    omega_hat - d_omega - c_b_l.transpose() * w_ie_l
}
