//! The aiding models' `H`, one [`Entry`] each: the aids of `aiding-models` traced through
//! their own generic `Measurement` code with their linearization context symbolic
//! ([`AidContext`]), written to `aiding-models/src/generated/`.
//!
//! Adding an aid is one function here (build the aid from [`AidContext`] values, call
//! [`measurement_jacobian_at_zero`]) and one line in [`entries`]; see
//! `book/src/codegen.md`.

use crate::aid::{AidContext, AidNames, measurement_jacobian_at_zero};
use crate::derivation::Derivation;
use crate::nominal::{ENU_VELOCITY, bound_symbol, index, layout15, layout21, nominal_context};
use crate::{CodegenError, Entry};
use aiding_models::{GnssPosition, GnssVelocity, NonHolonomic, ZeroVelocity};
use estimation_core::StateLayout;
use ins_models::earth::earth_rate_enu;
use nalgebra::{Vector2, Vector3};

/// The derivations of the loosely coupled aids (their `H` over the 15 and 21 INS states).
pub fn entries() -> Vec<Entry> {
    vec![
        Entry::new("aiding-models", "gnss_position15", gnss_position15),
        Entry::new("aiding-models", "gnss_velocity15", gnss_velocity15),
        Entry::new("aiding-models", "gnss_velocity21", gnss_velocity21),
        Entry::new("aiding-models", "nhc15", nhc15),
        Entry::new("aiding-models", "zupt15", zupt15),
    ]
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
