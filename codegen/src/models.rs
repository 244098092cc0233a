//! The models the generator derives: one [`Entry`] each.
//!
//! The error-model entries trace [`ErrorModel::rates`] itself (random-constant instrument
//! blocks, whose own dynamics are then exactly `0`) and add the block dynamics
//! `ẋ_b = λ_b x_b` with a symbolic `λ_b` per block (`0` for a random constant or random
//! walk, `−1/τ` for a Gauss–Markov block, [`StochasticModel::decay_rate`]), so one generated
//! function serves every stochastic model. Each is generated in the geographic frame
//! (`psi9`, …), the wander-azimuth frame (`psi9_wander`, …) and the free-azimuth frame
//! (`psi9_free`, …).

use crate::derivation::{Derivation, LinearizeAt};
use crate::nav::nav_point_symbols;
use crate::sym::Sym;
use crate::{CodegenError, Entry};
use estimation_core::Scalar;
use ins_models::error_model::{
    ErrorModel, FifteenStateModel, NavPoint, NineStateModel, StochasticModel, TwentyOneStateModel,
    WhiteNoise,
};
use ins_models::transport_rate::Azimuth;
use nalgebra::{Rotation3, Vector3};

/// Every derivation the generator writes.
pub fn entries() -> Vec<Entry> {
    vec![
        Entry::new("ins-models", "psi9", psi9),
        Entry::new("ins-models", "psi15", psi15),
        Entry::new("ins-models", "psi21", psi21),
        Entry::new("ins-models", "psi9_wander", psi9_wander),
        Entry::new("ins-models", "psi15_wander", psi15_wander),
        Entry::new("ins-models", "psi21_wander", psi21_wander),
        Entry::new("ins-models", "psi9_free", psi9_free),
        Entry::new("ins-models", "psi15_free", psi15_free),
        Entry::new("ins-models", "psi21_free", psi21_free),
    ]
    .into_iter()
    .chain(crate::aid_entries())
    .collect()
}

/// The point at which the models are traced (it only matters for branches, and the error
/// models have none): the error-model benchmark's nav point.
pub fn nominal_nav() -> NavPoint<f64> {
    NavPoint::wgs84(
        0.8,
        3000.0,
        Vector3::new(120.0, -80.0, 2.0),
        *Rotation3::from_euler_angles(0.1, -0.05, 2.0).matrix(),
        Vector3::new(1.5, 0.4, -9.9),
        Vector3::new(0.02, -0.05, 0.1),
    )
}

fn short_block_name(block: &str) -> &'static str {
    match block {
        "gyro_bias" => "bg",
        "accel_bias" => "ba",
        "gyro_scale_factor" => "kg",
        "accel_scale_factor" => "ka",
        "gyro_misalignment" => "θg",
        _ => "θa",
    }
}

/// The nominal point in the frame of `azimuth` (wander angle `0.37` rad off geographic).
fn nominal_nav_in(azimuth: Azimuth) -> NavPoint<f64> {
    let mut nav = nominal_nav();
    if azimuth != Azimuth::Geographic {
        nav.azimuth = azimuth;
        nav.wander_angle = 0.37;
    }
    nav
}

/// The frame sentence of the generated doc comment (none for the geographic frame).
fn frame_doc(azimuth: Azimuth) -> Option<&'static str> {
    match azimuth {
        Azimuth::Geographic => None,
        Azimuth::WanderAzimuth => Some(
            "Wander-azimuth frame (`ρ_z = 0`, any wander angle `nav.wander_angle`; `nav.azimuth` must be `WanderAzimuth`).",
        ),
        Azimuth::FreeAzimuth => Some(
            "Free-azimuth frame (`ρ_z = −Ω sin φ`, any wander angle `nav.wander_angle`; `nav.azimuth` must be `FreeAzimuth`).",
        ),
    }
}

/// `F = ∂ẋ/∂δx` of an error model at `δx = 0` in the frame of `azimuth`; `model` must have
/// random-constant blocks.
fn error_model<const N: usize>(
    model: &ErrorModel<N>,
    function: &str,
    azimuth: Azimuth,
) -> Derivation {
    let nav = nav_point_symbols("nav", &nominal_nav_in(azimuth));
    let layout = model.layout();
    let x = Derivation::state::<N>(layout, "x");
    let blocks = &layout.blocks()[3..];
    let mut f = model.rates(&x, &nav);
    for (k, b) in blocks.iter().enumerate() {
        let short = short_block_name(&b.name);
        let lambda = Sym::input(
            format!("λ_{short}"),
            format!("\\lambda_{{{}}}", short.replace('θ', "\\theta ")),
            format!("block_decay[{k}]"),
            0.0,
        );
        for i in b.range() {
            f[i] += lambda * x[i];
        }
    }
    let rho = nav.transport_rate_l();
    let alpha = nav.earth_rate_l();
    let two = Sym::from_f64(2.0);
    let mut d = Derivation::new(function, "F", &format!("ErrorModel::<{N}>::rates"))
        .doc(&format!(
            "The {N}-state psi-angle dynamics matrix `F = ∂ẋ/∂δx` at `δx = 0` (eqs. (25)–(27)"
        ))
        .doc("and the instrument-error equations), derived symbolically from")
        .doc("[`ErrorModel::rates`](crate::error_model::ErrorModel::rates) by the `codegen` crate.")
        .doc("")
        .doc(&format!("States: {}.", layout.state_names().join(", ")));
    if let Some(frame) = frame_doc(azimuth) {
        d = d.doc("").doc(frame);
    }
    d = d
        .uses("crate::error_model::NavPoint")
        .arg("nav", "&NavPoint<f64>");
    if !blocks.is_empty() {
        let names: Vec<&str> = blocks.iter().map(|b| b.name.as_str()).collect();
        d = d
            .doc("")
            .doc("`block_decay[k]` is `∂ẋ/∂x` of instrument block `k` (")
            .doc(&format!(
                "{}): [`StochasticModel::decay_rate`](crate::error_model::StochasticModel::decay_rate).",
                names.join(", ")
            ))
            .arg("block_decay", &format!("&[f64; {}]", blocks.len()));
    }
    d.square_labels(layout)
        .name_vector(&rho, "ρ", "\\rho")
        .name_vector(&alpha, "α", "\\alpha")
        .name(nav.earth.gravity / nav.earth.gravity_radius, "k", "k")
        .name_vector(&nav.specific_force_l(), "f", "f")
        .name_vector(&(alpha + rho), "w", "w")
        .name_vector(&(alpha * two + rho), "c", "c")
        .jacobian(&f, &x, LinearizeAt::Zero)
}

fn noise() -> WhiteNoise {
    WhiteNoise::default()
}

const RC: StochasticModel = StochasticModel::RandomConstant;

fn nine(function: &str, azimuth: Azimuth) -> Result<Derivation, CodegenError> {
    let m = NineStateModel::canonical(noise())?;
    Ok(error_model(&m, function, azimuth))
}

fn fifteen(function: &str, azimuth: Azimuth) -> Result<Derivation, CodegenError> {
    let m = FifteenStateModel::with_biases(noise(), RC, RC)?;
    Ok(error_model(&m, function, azimuth))
}

fn twenty_one(function: &str, azimuth: Azimuth) -> Result<Derivation, CodegenError> {
    let m = TwentyOneStateModel::with_biases_and_scale_factors(noise(), RC, RC, RC)?;
    Ok(error_model(&m, function, azimuth))
}

fn psi9() -> Result<Derivation, CodegenError> {
    nine("psi9_dynamics_matrix", Azimuth::Geographic)
}

fn psi15() -> Result<Derivation, CodegenError> {
    fifteen("psi15_dynamics_matrix", Azimuth::Geographic)
}

fn psi21() -> Result<Derivation, CodegenError> {
    twenty_one("psi21_dynamics_matrix", Azimuth::Geographic)
}

fn psi9_wander() -> Result<Derivation, CodegenError> {
    nine("psi9_wander_dynamics_matrix", Azimuth::WanderAzimuth)
}

fn psi15_wander() -> Result<Derivation, CodegenError> {
    fifteen("psi15_wander_dynamics_matrix", Azimuth::WanderAzimuth)
}

fn psi21_wander() -> Result<Derivation, CodegenError> {
    twenty_one("psi21_wander_dynamics_matrix", Azimuth::WanderAzimuth)
}

fn psi9_free() -> Result<Derivation, CodegenError> {
    nine("psi9_free_dynamics_matrix", Azimuth::FreeAzimuth)
}

fn psi15_free() -> Result<Derivation, CodegenError> {
    fifteen("psi15_free_dynamics_matrix", Azimuth::FreeAzimuth)
}

fn psi21_free() -> Result<Derivation, CodegenError> {
    twenty_one("psi21_free_dynamics_matrix", Azimuth::FreeAzimuth)
}
