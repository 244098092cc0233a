//! Symbols for the INS inputs: a [`NavPoint<Sym>`] whose every field is a named input,
//! read in the generated code from `nav: &NavPoint<f64>`.

use crate::sym::Sym;
use estimation_core::Scalar;
use ins_models::error_model::{EarthShape, NavPoint};
use ins_models::transport_rate::Azimuth;
use nalgebra::{Matrix3, Vector3};

fn vector(
    nominal: &Vector3<f64>,
    text: [&str; 3],
    latex: [&str; 3],
    rust: &str,
    arg: &str,
) -> Vector3<Sym> {
    Vector3::from_fn(|i, _| Sym::input(text[i], latex[i], format!("{arg}.{rust}[{i}]"), nominal[i]))
}

/// A nav point of input symbols named as in the book: `φ`, `h`, `v_E`, `v_N`, `v_U`,
/// `C_ij` (of `C_B^L`), `a_x`… (`a_sf^B`), `ω_x`… (`ω_IB^B`), `R_M`, `R_N`, `g`, `R`, `Ω`.
/// The generated code reads them from the argument `arg` (a `&NavPoint<f64>`); `nominal`
/// gives the values at which branches of the model (if any) are taken.
///
/// The frame follows `nominal.azimuth`: geographic (north-slaved, as in the course notes'
/// F) has the wander angle `α = 0` as a constant; wander and free azimuth read it as one
/// more input, `α_w` (`nav.wander_angle`; `α` names the earth rate in the printed F), so
/// their generated F serves any wander angle, and their velocity components are `v_x`,
/// `v_y`, `v_z` (L axes).
pub fn nav_point_symbols(arg: &str, nominal: &NavPoint<f64>) -> NavPoint<Sym> {
    let s = |text: &str, latex: &str, rust: &str, v: f64| {
        Sym::input(text, latex, format!("{arg}.{rust}"), v)
    };
    let c = Matrix3::from_fn(|i, j| {
        Sym::input(
            format!("C{}{}", i + 1, j + 1),
            format!("C_{{{}{}}}", i + 1, j + 1),
            format!("{arg}.c_b_l[({i}, {j})]"),
            nominal.c_b_l[(i, j)],
        )
    });
    let e = &nominal.earth;
    // inputs in this order, so that sums print as `R_M + h`
    let earth = EarthShape {
        meridian_radius: s("R_M", "R_M", "earth.meridian_radius", e.meridian_radius),
        transverse_radius: s("R_N", "R_N", "earth.transverse_radius", e.transverse_radius),
        gravity: s("g", "g", "earth.gravity", e.gravity),
        gravity_radius: s("R", "R", "earth.gravity_radius", e.gravity_radius),
        earth_rate: s("Ω", "\\Omega", "earth.earth_rate", e.earth_rate),
    };
    let latitude = s("φ", "\\varphi", "latitude", nominal.latitude);
    let height = s("h", "h", "height", nominal.height);
    let geographic = nominal.azimuth == Azimuth::Geographic;
    let v_names = if geographic {
        ["v_E", "v_N", "v_U"]
    } else {
        ["v_x", "v_y", "v_z"]
    };
    NavPoint {
        latitude,
        height,
        velocity_l: vector(&nominal.velocity_l, v_names, v_names, "velocity_l", arg),
        c_b_l: c,
        specific_force_b: vector(
            &nominal.specific_force_b,
            ["a_x", "a_y", "a_z"],
            ["a_x", "a_y", "a_z"],
            "specific_force_b",
            arg,
        ),
        angular_rate_b: vector(
            &nominal.angular_rate_b,
            ["ω_x", "ω_y", "ω_z"],
            ["\\omega_x", "\\omega_y", "\\omega_z"],
            "angular_rate_b",
            arg,
        ),
        earth,
        wander_angle: match nominal.azimuth {
            Azimuth::Geographic => Sym::from_f64(0.0),
            Azimuth::WanderAzimuth | Azimuth::FreeAzimuth => {
                s("α_w", "\\alpha_w", "wander_angle", nominal.wander_angle)
            }
        },
        azimuth: nominal.azimuth,
    }
}
