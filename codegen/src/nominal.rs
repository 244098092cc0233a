//! The nominal linearization context and the error-state layouts at which the aids are
//! traced symbolically: shared by the loosely coupled aids ([`aids`](crate::aids)) and the
//! aids with appended states ([`appended`](crate::appended)).

use crate::CodegenError;
use crate::sym::Sym;
use aiding_models::ErrorStateIndex;
use estimation_core::StateLayout;
use ins_models::error_model::{
    FifteenStateModel, StochasticModel, TwentyOneStateModel, WhiteNoise,
};
use nalgebra::{Matrix3, Rotation3, Vector3};

/// Nominal linearization context at which the aids are traced: distinctive values (none
/// is a literal of the model code, no two equal), since each is bound to its symbol. Only
/// branches depend on them, and the aids have none besides the small-angle series of the
/// attitude error, taken at `ψ = 0` as it is at every linearization.
pub struct NominalContext {
    /// INS latitude \[rad\].
    pub latitude: f64,
    /// INS velocity, ENU \[m/s\].
    pub velocity_enu: Vector3<f64>,
    /// INS attitude `Ĉ_B^L`.
    pub c_b_l: Matrix3<f64>,
    /// Corrected gyro output \[rad/s\].
    pub omega_ib_b: Vector3<f64>,
    /// Lever arm, body axes \[m\].
    pub lever_arm_b: Vector3<f64>,
}

/// The context values the aid entries are traced at.
pub fn nominal_context() -> NominalContext {
    NominalContext {
        latitude: 0.713,
        velocity_enu: Vector3::new(12.31, -4.17, 0.373),
        c_b_l: *Rotation3::from_euler_angles(0.1, -0.05, 2.0).matrix(),
        omega_ib_b: Vector3::new(0.0123, -0.0311, 0.2471),
        lever_arm_b: Vector3::new(0.731, -0.217, -1.137),
    }
}

/// Names of the INS velocity components (local level, ENU).
pub const ENU_VELOCITY: [&str; 3] = ["v_E", "v_N", "v_U"];

const RC: StochasticModel = StochasticModel::RandomConstant;

/// The 15-state error layout (position, velocity, attitude, gyro and accelerometer bias).
pub(crate) fn layout15() -> Result<StateLayout, CodegenError> {
    Ok(
        FifteenStateModel::with_biases(WhiteNoise::default(), RC, RC)?
            .layout()
            .clone(),
    )
}

/// The 21-state error layout (… and gyro and accelerometer scale factors).
pub(crate) fn layout21() -> Result<StateLayout, CodegenError> {
    let m = TwentyOneStateModel::with_biases_and_scale_factors(WhiteNoise::default(), RC, RC, RC)?;
    Ok(m.layout().clone())
}

pub(crate) fn index(layout: &StateLayout) -> Result<ErrorStateIndex, CodegenError> {
    Ok(ErrorStateIndex::from_layout(layout)?)
}

/// The symbol bound to a context value (`Scalar::from_f64` returns it).
pub(crate) fn bound_symbol(value: f64) -> Sym {
    <Sym as estimation_core::Scalar>::from_f64(value)
}
