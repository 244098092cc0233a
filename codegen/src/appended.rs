//! The `H` of the aids that append error states of their own (Doppler velocity, barometer,
//! heading, pseudorange and its rate), traced like the others ([`AidContext`]) on a compact
//! layout: the INS blocks the aid can read (`ΔR`, `δv`, `ψ`, and the gyro bias and scale
//! factor for the aids that see the body turn), then the aid's own blocks
//! ([`Aid::append_states`]). `aiding_models::Aid::generated_h` places these columns at the
//! aid's `index` and state offsets in whatever layout the filter runs, so one generated
//! function serves every layout.

use crate::aid::{AidContext, AidNames, measurement_jacobian_at_zero};
use crate::derivation::Derivation;
use crate::nominal::{ENU_VELOCITY, bound_symbol, index, layout21, nominal_context};
use crate::sym::Sym;
use crate::{CodegenError, Entry};
use aiding_models::constellation::Transmission;
use aiding_models::{
    Aid, Barometer, DopplerErrors, DopplerVelocity, ErrorStateIndex, Heading, Pseudorange,
    PseudorangeRate, Receiver, ReceiverClock,
};
use estimation_core::Scalar;
use estimation_core::StateLayout;
use ins_models::earth::{c_enu_to_ecef, earth_rate_enu, geodetic_to_ecef};
use ins_models::error_model::StochasticModel;
use nalgebra::{Rotation3, SVector, Vector2, Vector3};

/// The derivations of the aids with appended states.
pub fn entries() -> Vec<Entry> {
    vec![
        Entry::new("aiding-models", "doppler1", doppler1),
        Entry::new("aiding-models", "doppler3", doppler3),
        Entry::new("aiding-models", "barometer", barometer),
        Entry::new("aiding-models", "heading", heading),
        Entry::new("aiding-models", "heading_bias", heading_bias),
        Entry::new("aiding-models", "pseudorange", pseudorange),
        Entry::new("aiding-models", "pseudorange_rate", pseudorange_rate),
    ]
}

const RC: StochasticModel = StochasticModel::RandomConstant;

/// `ΔR, δv, ψ` (and with `gyro` the gyro bias and scale factor) of the 21-state layout,
/// then the blocks the aid appends.
fn traced_layout<A: Aid<M>, const M: usize>(gyro: bool) -> Result<StateLayout, CodegenError> {
    let full = layout21()?;
    let mut layout = StateLayout::new();
    for b in full.blocks() {
        let ins = matches!(b.name.as_str(), "position" | "velocity" | "attitude");
        let turn = matches!(b.name.as_str(), "gyro_bias" | "gyro_scale_factor");
        if ins || (gyro && turn) {
            layout.push(&b.name, &b.components)?;
        }
    }
    A::append_states(&mut layout)?;
    Ok(layout)
}

/// The INS latitude as a context input `φ`, with the earth rate the aid derives from it in
/// `f64` (eq. (11)) bound to its symbolic expression; returns `φ` and `(Ω_N, Ω_U)`.
fn latitude_and_earth_rate(
    c: &mut AidContext,
    latitude: f64,
    arg: Option<&str>,
) -> Result<(f64, Sym, Sym), CodegenError> {
    let latitude = match arg {
        Some(arg) => c.scalar(arg, "φ", latitude)?,
        None => latitude,
    };
    let (w, w_sym) = (
        earth_rate_enu(latitude),
        earth_rate_enu(bound_symbol(latitude)),
    );
    for i in 0..3 {
        c.derived(w[i], w_sym[i])?;
    }
    Ok((latitude, w_sym[1], w_sym[2]))
}

fn doppler<const K: usize, const N: usize>(function: &str) -> Result<Derivation, CodegenError> {
    let n = nominal_context();
    let layout = traced_layout::<DopplerVelocity<K>, 3>(true)?;
    let mut c = AidContext::new();
    let (latitude, w_n, w_u) = latitude_and_earth_rate(&mut c, n.latitude, Some("latitude"))?;
    let mounting = *Rotation3::from_euler_angles(0.123, -0.217, 0.331).matrix();
    let aid = DopplerVelocity::<K> {
        ins_latitude: latitude,
        ins_velocity_enu: c.vector_named("ins_velocity_enu", ENU_VELOCITY, n.velocity_enu)?,
        c_b_l: c.matrix("c_b_l", "C", n.c_b_l)?,
        omega_ib_b: c.vector("omega_ib_b", "ω", n.omega_ib_b)?,
        lever_arm_b: c.vector("lever_arm_b", "l", n.lever_arm_b)?,
        c_b_s: c.matrix("c_b_s", "S", mounting)?,
        velocity_s: Vector3::zeros(),
        sigma_s: Vector3::repeat(1.0),
        index: index(&layout)?,
        states: 15,
        errors: DopplerErrors {
            bias: RC,
            scale_factor: RC,
            boresight: RC,
        },
    };
    let names = AidNames {
        function,
        model: "DopplerVelocity",
        summary: "sensor-axes velocity with lever arm, bias, scale factor and boresight",
        rows: ["v_sx", "v_sy", "v_sz"],
    };
    let d = measurement_jacobian_at_zero::<_, N, 3>(&aid, &layout, c, names);
    Ok(d.name(w_n, "Ω_N", "\\Omega_N")
        .name(w_u, "Ω_U", "\\Omega_U"))
}

fn doppler1() -> Result<Derivation, CodegenError> {
    doppler::<1, 22>("doppler1_h")
}

fn doppler3() -> Result<Derivation, CodegenError> {
    doppler::<3, 24>("doppler3_h")
}

// ANCHOR: barometer
fn barometer() -> Result<Derivation, CodegenError> {
    let n = nominal_context();
    let layout = traced_layout::<Barometer, 1>(false)?;
    let mut c = AidContext::new();
    let aid = Barometer {
        ins_height: 123.45,
        c_b_l: c.matrix("c_b_l", "C", n.c_b_l)?,
        lever_arm_b: c.vector("lever_arm_b", "l", n.lever_arm_b)?,
        height: 0.0,
        sigma: 1.0,
        index: index(&layout)?,
        state: 9,
        bias: RC,
    };
    let names = AidNames {
        function: "barometer_h",
        model: "Barometer",
        summary: "barometric height of the pressure port, with its bias",
        rows: ["h_b"],
    };
    Ok(measurement_jacobian_at_zero::<_, 10, 1>(
        &aid, &layout, c, names,
    ))
}
// ANCHOR_END: barometer

fn heading_of<const BIAS: bool, const N: usize>(
    function: &str,
) -> Result<Derivation, CodegenError> {
    let n = nominal_context();
    let layout = traced_layout::<Heading<BIAS>, 1>(false)?;
    let mut c = AidContext::new();
    let aid = Heading::<BIAS> {
        c_b_l: c.matrix("c_b_l", "C", n.c_b_l)?,
        heading: 0.0,
        sigma: 1.0,
        index: index(&layout)?,
        state: 9,
        bias: RC,
    };
    let names = AidNames {
        function,
        model: "Heading",
        summary: if BIAS {
            "heading of the body x axis, with a bias state"
        } else {
            "heading of the body x axis"
        },
        rows: ["ψ_h"],
    };
    Ok(measurement_jacobian_at_zero::<_, N, 1>(
        &aid, &layout, c, names,
    ))
}

fn heading() -> Result<Derivation, CodegenError> {
    heading_of::<false, 9>("heading_h")
}

fn heading_bias() -> Result<Derivation, CodegenError> {
    heading_of::<true, 10>("heading_bias_h")
}

/// Quantities to name in the printed forms: node, text, LaTeX.
type Names = Vec<(Sym, String, String)>;

/// Nominal satellite at transmission (ECEF, a GPS-like orbit radius).
fn satellite() -> Transmission {
    Transmission {
        satellite: 7,
        position: Vector3::new(1.5321e7, -1.1237e7, 1.8743e7),
        velocity: Vector3::new(1234.5, 2345.6, -987.6),
        travel_time: 0.0711,
    }
}

/// The receiver with its context bound: `φ, λ, h`, `Ĉ_B^L`, `ω̂_IB^B`, `l^B`, and the
/// quantities it derives in `f64` (`C_L^E`, the IMU's ECEF position, the earth rate) bound
/// to their symbolic expressions; returns the receiver and the named `C_L^E` entries.
fn receiver(c: &mut AidContext, layout: &StateLayout) -> Result<(Receiver, Names), CodegenError> {
    let n = nominal_context();
    let g = c.vector_named(
        "ins_geodetic",
        ["φ", "λ", "h"],
        Vector3::new(n.latitude, 0.2137, 123.45),
    )?;
    let (lat, lon, h) = (bound_symbol(g[0]), bound_symbol(g[1]), bound_symbol(g[2]));
    let (c_l_e, c_l_e_sym) = (c_enu_to_ecef(g[0], g[1]), c_enu_to_ecef(lat, lon));
    let mut named = vec![];
    for j in 0..3 {
        for i in 0..3 {
            c.derived(c_l_e[(i, j)], c_l_e_sym[(i, j)])?;
            let (r, k) = (i + 1, j + 1);
            named.push((
                c_l_e_sym[(i, j)],
                format!("E{r}{k}"),
                format!("E_{{{r}{k}}}"),
            ));
        }
    }
    let (r, r_sym) = (
        geodetic_to_ecef(g[0], g[1], g[2]),
        geodetic_to_ecef(lat, lon, h),
    );
    for i in 0..3 {
        c.derived(r[i], r_sym[i])?;
        let axis = ["x", "y", "z"][i];
        named.push((r_sym[i], format!("r_{axis}"), format!("r_{axis}")));
    }
    let (_, w_n, w_u) = latitude_and_earth_rate(c, g[0], None)?;
    named.push((w_n, "Ω_N".into(), "\\Omega_N".into()));
    named.push((w_u, "Ω_U".into(), "\\Omega_U".into()));
    let index: ErrorStateIndex = index(layout)?;
    let clock_index = layout.range("receiver_clock")?.start;
    let receiver = Receiver {
        ins_geodetic: g,
        ins_velocity_enu: c.vector_named("ins_velocity_enu", ENU_VELOCITY, n.velocity_enu)?,
        c_b_l: c.matrix("c_b_l", "C", n.c_b_l)?,
        omega_ib_b: c.vector("omega_ib_b", "ω", n.omega_ib_b)?,
        lever_arm_b: c.vector("lever_arm_b", "l", n.lever_arm_b)?,
        clock: Vector2::zeros(),
        clock_model: ReceiverClock::TCXO,
        index,
        clock_index,
    };
    Ok((receiver, named))
}

/// Names `C_L^E`, the IMU position, the earth rate, and the line of sight `d = r_s − r_a`
/// and geometric range `ρ_g = |d|` at `δx = 0` (computed by the aid's own `antenna_position`, so they are
/// the nodes its prediction built).
fn with_names<const N: usize>(
    d: Derivation,
    named: Names,
    receiver: &Receiver,
    satellite: &Vector3<f64>,
) -> Derivation {
    let r_a = receiver.antenna_position(&SVector::<Sym, N>::zeros());
    let los = satellite.map(bound_symbol) - r_a;
    let range = (los[0] * los[0] + los[1] * los[1] + los[2] * los[2]).sqrt();
    named
        .into_iter()
        .fold(d, |d, (s, text, latex)| d.name(s, &text, &latex))
        .name_vector(&los, "d", "d")
        .name(range, "ρ_g", "\\rho_g")
}

fn pseudorange() -> Result<Derivation, CodegenError> {
    let layout = traced_layout::<Pseudorange, 1>(false)?;
    let mut c = AidContext::new();
    let (receiver, named) = receiver(&mut c, &layout)?;
    let s = satellite();
    let aid = Pseudorange {
        receiver,
        satellite: Transmission {
            position: c.vector_named("satellite_position", ["x_s", "y_s", "z_s"], s.position)?,
            ..s
        },
        pseudorange: 0.0,
        sigma: 1.0,
    };
    let names = AidNames {
        function: "pseudorange_h",
        model: "Pseudorange",
        summary: "one satellite's pseudorange with the Sagnac correction and the clock bias",
        rows: ["ρ"],
    };
    let d = measurement_jacobian_at_zero::<_, 11, 1>(&aid, &layout, c, names);
    Ok(with_names::<11>(
        d,
        named,
        &aid.receiver,
        &aid.satellite.position,
    ))
}

fn pseudorange_rate() -> Result<Derivation, CodegenError> {
    let layout = traced_layout::<PseudorangeRate, 1>(true)?;
    let mut c = AidContext::new();
    let (receiver, named) = receiver(&mut c, &layout)?;
    let s = satellite();
    let aid = PseudorangeRate {
        receiver,
        satellite: Transmission {
            position: c.vector_named("satellite_position", ["x_s", "y_s", "z_s"], s.position)?,
            velocity: c.vector_named("satellite_velocity", ["v_sx", "v_sy", "v_sz"], s.velocity)?,
            ..s
        },
        rate: 0.0,
        sigma: 1.0,
    };
    let names = AidNames {
        function: "pseudorange_rate_h",
        model: "PseudorangeRate",
        summary: "one satellite's pseudorange rate with the Sagnac term and the clock drift",
        rows: ["dρ/dt"],
    };
    let d = measurement_jacobian_at_zero::<_, 17, 1>(&aid, &layout, c, names);
    Ok(with_names::<17>(
        d,
        named,
        &aid.receiver,
        &aid.satellite.position,
    ))
}
