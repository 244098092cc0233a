//! The models the generator derives: one [`Entry`] each.
//!
//! The error-model entries trace [`ErrorModel::rates`] itself (random-constant instrument
//! blocks, whose own dynamics are then exactly `0`) and add the block dynamics
//! `ẋ_b = λ_b x_b` with a symbolic `λ_b` per block (`0` for a random constant or random
//! walk, `−1/τ` for a Gauss–Markov block, [`StochasticModel::decay_rate`]), so one generated
//! function serves every stochastic model.

use crate::derivation::{Derivation, LinearizeAt};
use crate::nav::nav_point_symbols;
use crate::sym::Sym;
use crate::{CodegenError, Entry};
use estimation_core::Scalar;
use ins_models::error_model::{
    ErrorModel, FifteenStateModel, NavPoint, NineStateModel, StochasticModel, TwentyOneStateModel,
    WhiteNoise,
};
use nalgebra::{Rotation3, Vector3};

/// Every derivation the generator writes.
pub fn entries() -> Vec<Entry> {
    vec![
        Entry::new("ins-models", "psi9", psi9),
        Entry::new("ins-models", "psi15", psi15),
        Entry::new("ins-models", "psi21", psi21),
    ]
    .into_iter()
    .chain(crate::aids::aid_entries())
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

/// `F = ∂ẋ/∂δx` of an error model at `δx = 0`; `model` must have random-constant blocks.
fn error_model<const N: usize>(model: &ErrorModel<N>, function: &str) -> Derivation {
    let nav = nav_point_symbols("nav", &nominal_nav());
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
        .doc(&format!("States: {}.", layout.state_names().join(", ")))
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

fn psi9() -> Result<Derivation, CodegenError> {
    let m = NineStateModel::canonical(noise())?;
    Ok(error_model(&m, "psi9_dynamics_matrix"))
}

fn psi15() -> Result<Derivation, CodegenError> {
    let m = FifteenStateModel::with_biases(noise(), RC, RC)?;
    Ok(error_model(&m, "psi15_dynamics_matrix"))
}

fn psi21() -> Result<Derivation, CodegenError> {
    let m = TwentyOneStateModel::with_biases_and_scale_factors(noise(), RC, RC, RC)?;
    Ok(error_model(&m, "psi21_dynamics_matrix"))
}
