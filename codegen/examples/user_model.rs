//! Pointing the generator at a model of your own: an odometer that measures the forward
//! body speed scaled by an unknown factor `(1 + k)`, with `k` a state the user appends to
//! the 15-state error model. The model is written once, generic over the scalar; this
//! example traces it with its context (the INS velocity and attitude) symbolic, prints the
//! readable `H` and the generated Rust, and checks `H` against num-dual.
//!
//! `cargo run -p codegen --example user_model`

use codegen::{
    AidContext, AidNames, CodegenError, ENU_VELOCITY, Scope, measurement_jacobian_at_zero,
};
use estimation_core::Scalar;
use estimation_core::jacobian::measurement_jacobian;
use estimation_core::model::Measurement;
use ins_models::error_model::{FifteenStateModel, StochasticModel, WhiteNoise};
use nalgebra::{Matrix3, Rotation3, SMatrix, SVector, Vector3};

// ANCHOR: model
/// An odometer: forward body speed `z = (1 + k) [C_L^B v]_x`, `v = v̂ − δv`,
/// `C_B^L = exp([ψ×]) Ĉ_B^L` (the psi-angle convention of `ins_models::error_model`).
struct Odometer {
    /// INS velocity `v̂^L` (ENU) [m/s].
    ins_velocity_enu: Vector3<f64>,
    /// INS attitude `Ĉ_B^L`.
    c_b_l: Matrix3<f64>,
}

impl Measurement<16, 1> for Odometer {
    fn predict<S: Scalar>(&self, x: &SVector<S, 16>) -> SVector<S, 1> {
        let dv = Vector3::new(x[3], x[4], x[5]);
        let psi = Vector3::new(x[6], x[7], x[8]);
        let v = self.ins_velocity_enu.map(S::from_f64) - dv;
        let c_b_l = aiding_models::true_attitude(&self.c_b_l, &psi);
        let forward = (c_b_l.transpose() * v)[0];
        SVector::<S, 1>::new((S::one() + x[15]) * forward)
    }

    fn noise_covariance(&self) -> SMatrix<f64, 1, 1> {
        SMatrix::<f64, 1, 1>::new(0.05 * 0.05)
    }
}
// ANCHOR_END: model

// ANCHOR: entry
/// The generator entry: the aid built from bound context values, traced and differentiated.
fn odometer_h16() -> Result<codegen::Derivation, CodegenError> {
    let rc = StochasticModel::RandomConstant;
    let mut layout = FifteenStateModel::with_biases(WhiteNoise::default(), rc, rc)?
        .layout()
        .clone();
    layout.push("odometer_scale", &["k_od"])?;
    let mut c = AidContext::new();
    let n = codegen::nominal_context();
    let aid = Odometer {
        ins_velocity_enu: c.vector_named("ins_velocity_enu", ENU_VELOCITY, n.velocity_enu)?,
        c_b_l: c.matrix("c_b_l", "C", n.c_b_l)?,
    };
    let names = AidNames {
        function: "odometer_h16",
        model: "Odometer",
        summary: "odometer forward speed with scale factor",
        rows: ["s"],
    };
    Ok(measurement_jacobian_at_zero::<_, 16, 1>(
        &aid, &layout, c, names,
    ))
}
// ANCHOR_END: entry

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let _scope = Scope::new();
    let d = odometer_h16()?;
    println!("{}", codegen::text(&d));
    println!("{}", codegen::rust(&d));
    // H of the graph at another context equals num-dual's H of the same model there
    let aid = Odometer {
        ins_velocity_enu: Vector3::new(3.0, 14.0, -0.2),
        c_b_l: *Rotation3::from_euler_angles(0.02, 0.03, -1.1).matrix(),
    };
    // the value of every input of the scope at that context, read by its Rust expression
    let value_of = |rust: &str| {
        let ix: Vec<usize> = rust
            .chars()
            .filter_map(|c| c.to_digit(10))
            .map(|d| d as usize)
            .collect();
        match ix.as_slice() {
            [i, j] if rust.starts_with("c_b_l") => aid.c_b_l[(*i, *j)],
            [i] if rust.starts_with("ins_velocity_enu") => aid.ins_velocity_enu[*i],
            _ => 0.0, // the error states: H is taken at δx = 0
        }
    };
    let values: Vec<f64> = (0..)
        .map_while(codegen::input_info)
        .map(|info| value_of(&info.rust))
        .collect();
    let context = |k: u32| values[k as usize];
    let (_, h_ad) = measurement_jacobian(&aid, &SVector::<f64, 16>::zeros());
    let h_gen = codegen::evaluate(&d.entries[0], context);
    let worst = (0..16)
        .map(|j| (h_gen[j] - h_ad[(0, j)]).abs())
        .fold(0.0, f64::max);
    println!("max |H_generated − H_num-dual| = {worst:e}");
    if worst > 1e-12 {
        return Err(format!("generated H differs from num-dual by {worst:e}").into());
    }
    Ok(())
}
