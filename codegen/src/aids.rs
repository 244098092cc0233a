//! The aiding models' `H`, one [`Entry`] each: the aids of `aiding-models` traced through
//! their own generic `Measurement` code with their linearization context symbolic
//! ([`AidContext`]), written to `aiding-models/src/generated/`.
//!
//! Adding an aid is one function here (build the aid from [`AidContext`] values, call
//! [`measurement_jacobian_at_zero`]) and one line in [`aid_entries`]; see
//! `book/src/codegen.md`.

use crate::aid::{AidContext, AidNames, measurement_jacobian_at_zero};
use crate::derivation::Derivation;
use crate::sym::Sym;
use crate::{CodegenError, Entry};
use aiding_models::{ErrorStateIndex, GnssPosition, GnssVelocity, NonHolonomic, ZeroVelocity};
use estimation_core::StateLayout;
use ins_models::earth::earth_rate_enu;
use ins_models::error_model::{
    FifteenStateModel, StochasticModel, TwentyOneStateModel, WhiteNoise,
};
use nalgebra::{Matrix3, Rotation3, Vector2, Vector3};

/// The aid derivations.
pub fn aid_entries() -> Vec<Entry> {
    vec![
        Entry::new("aiding-models", "gnss_position15", gnss_position15),
        Entry::new("aiding-models", "gnss_velocity15", gnss_velocity15),
        Entry::new("aiding-models", "gnss_velocity21", gnss_velocity21),
        Entry::new("aiding-models", "nhc15", nhc15),
        Entry::new("aiding-models", "zupt15", zupt15),
    ]
    .into_iter()
    .chain(crate::appended::appended_entries())
    .collect()
}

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
fn layout15() -> Result<StateLayout, CodegenError> {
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

fn gnss_position15() -> Result<Derivation, CodegenError> {
    let (n, layout) = (nominal_context(), layout15()?);
    let mut c = AidContext::new();
    let aid = GnssPosition {
        ins_geodetic: Vector3::new(n.latitude, 0.2, 100.0),
        c_b_l: c.matrix("c_b_l", "C", n.c_b_l)?,
        lever_arm_b: c.vector("lever_arm_b", "l", n.lever_arm_b)?,
        fix_geodetic: Vector3::zeros(),
        sigma_enu: Vector3::repeat(1.0),
        index: index(&layout)?,
    };
    let names = AidNames {
        function: "gnss_position_h15",
        model: "GnssPosition",
        summary: "GNSS antenna position with lever arm",
        rows: ["z_E", "z_N", "z_U"],
    };
    Ok(measurement_jacobian_at_zero::<_, 15, 3>(
        &aid, &layout, c, names,
    ))
}

fn gnss_velocity<const N: usize>(
    layout: StateLayout,
    function: &str,
) -> Result<Derivation, CodegenError> {
    let n = nominal_context();
    let mut c = AidContext::new();
    let latitude = c.scalar("latitude", "φ", n.latitude)?;
    // the aid computes the earth rate of its latitude in f64 (eq. (11)): bind its value
    let phi = bound_symbol(latitude);
    let (w, w_sym) = (earth_rate_enu(latitude), earth_rate_enu(phi));
    for i in 0..3 {
        c.derived(w[i], w_sym[i])?;
    }
    let aid = GnssVelocity {
        ins_latitude: latitude,
        ins_velocity_enu: c.vector_named("ins_velocity_enu", ENU_VELOCITY, n.velocity_enu)?,
        c_b_l: c.matrix("c_b_l", "C", n.c_b_l)?,
        omega_ib_b: c.vector("omega_ib_b", "ω", n.omega_ib_b)?,
        lever_arm_b: c.vector("lever_arm_b", "l", n.lever_arm_b)?,
        velocity_enu: Vector3::zeros(),
        sigma_enu: Vector3::repeat(1.0),
        index: index(&layout)?,
    };
    let names = AidNames {
        function,
        model: "GnssVelocity",
        summary: "GNSS antenna velocity with lever arm and `ω × l`",
        rows: ["z_vE", "z_vN", "z_vU"],
    };
    let d = measurement_jacobian_at_zero::<_, N, 3>(&aid, &layout, c, names);
    Ok(d.name(w_sym[1], "Ω_N", "\\Omega_N")
        .name(w_sym[2], "Ω_U", "\\Omega_U"))
}

/// The symbol bound to a context value (`Scalar::from_f64` returns it).
pub(crate) fn bound_symbol(value: f64) -> Sym {
    <Sym as estimation_core::Scalar>::from_f64(value)
}

fn gnss_velocity15() -> Result<Derivation, CodegenError> {
    gnss_velocity::<15>(layout15()?, "gnss_velocity_h15")
}

fn gnss_velocity21() -> Result<Derivation, CodegenError> {
    gnss_velocity::<21>(layout21()?, "gnss_velocity_h21")
}

fn nhc15() -> Result<Derivation, CodegenError> {
    let (n, layout) = (nominal_context(), layout15()?);
    let mut c = AidContext::new();
    let aid = NonHolonomic {
        ins_velocity_enu: c.vector_named("ins_velocity_enu", ENU_VELOCITY, n.velocity_enu)?,
        c_b_l: c.matrix("c_b_l", "C", n.c_b_l)?,
        sigma: Vector2::repeat(1.0),
        index: index(&layout)?,
    };
    let names = AidNames {
        function: "nhc_h15",
        model: "NonHolonomic",
        summary: "zero lateral and vertical body velocity",
        rows: ["v_y", "v_z"],
    };
    Ok(measurement_jacobian_at_zero::<_, 15, 2>(
        &aid, &layout, c, names,
    ))
}

fn zupt15() -> Result<Derivation, CodegenError> {
    let (n, layout) = (nominal_context(), layout15()?);
    let mut c = AidContext::new();
    let aid = ZeroVelocity {
        ins_velocity_enu: c.vector_named("ins_velocity_enu", ENU_VELOCITY, n.velocity_enu)?,
        sigma: 1.0,
        index: index(&layout)?,
    };
    let names = AidNames {
        function: "zupt_h15",
        model: "ZeroVelocity",
        summary: "zero velocity at rest",
        rows: ["v_E", "v_N", "v_U"],
    };
    Ok(measurement_jacobian_at_zero::<_, 15, 3>(
        &aid, &layout, c, names,
    ))
}
