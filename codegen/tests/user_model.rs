//! A model of the user's own, through the same generator: a range to a beacon, linearized at
//! a symbolic state (the generated `H(x)` takes `x`). This is the example of the book's
//! codegen chapter; its derivative is checked against num-dual.

use codegen::{Derivation, LinearizeAt, Scope, Sym, evaluate, rust, text};
use estimation_core::Scalar;
use estimation_core::jacobian::jacobian;
use nalgebra::{SVector, Vector3};

// ANCHOR: model
/// The model, generic over the scalar as every model is: the range from a position
/// `x[0..3]` to a beacon at `b`, plus a range bias `x[3]`.
fn range<S: Scalar>(x: &SVector<S, 4>, beacon: &Vector3<S>) -> SVector<S, 1> {
    let d = Vector3::new(x[0], x[1], x[2]) - beacon;
    SVector::<S, 1>::new(d.norm_squared_scalar().sqrt() + x[3])
}

/// `|d|²` with `Scalar` operations only (nalgebra's `norm` needs `RealField`).
trait NormSquared<S> {
    fn norm_squared_scalar(&self) -> S;
}
impl<S: Scalar> NormSquared<S> for Vector3<S> {
    fn norm_squared_scalar(&self) -> S {
        self[0] * self[0] + self[1] * self[1] + self[2] * self[2]
    }
}
// ANCHOR_END: model

// ANCHOR: entry
/// The generator entry: name the inputs, run the model on symbols, differentiate.
fn range_jacobian() -> Derivation {
    let layout = estimation_core::StateLayout::new()
        .with("position", &["x", "y", "z"])
        .and_then(|l| l.with("bias", &["b"]))
        .unwrap_or_default();
    let x = Derivation::state::<4>(&layout, "x");
    let beacon = Vector3::from_fn(|i, _| {
        let axis = ["x", "y", "z"][i];
        Sym::input(
            format!("p_{axis}"),
            format!("p_{axis}"),
            format!("beacon[{i}]"),
            1.0,
        )
    });
    let h = range(&x, &beacon);
    let mut d = Derivation::new("range_jacobian", "H", "range")
        .doc("H = ∂h/∂x of the beacon range.")
        .uses("nalgebra::{SVector, Vector3}")
        .arg("x", "&SVector<f64, 4>")
        .arg("beacon", "&Vector3<f64>");
    d.cols = layout
        .state_names()
        .iter()
        .map(|s| codegen::Label {
            text: s.to_string(),
            latex: s.to_string(),
        })
        .collect();
    d.rows = vec![codegen::Label {
        text: "ρ".into(),
        latex: "\\rho".into(),
    }];
    d.jacobian(&h, &x, LinearizeAt::State)
}
// ANCHOR_END: entry

#[test]
fn user_model_derivative_equals_num_dual() {
    let _scope = Scope::new();
    let d = range_jacobian();
    let (xv, bv) = ([3.0, -4.0, 12.5, 0.7], [1.0, 2.0, -0.5]);
    let inputs = |k: u32| {
        if k < 4 {
            xv[k as usize]
        } else {
            bv[(k - 4) as usize]
        }
    };
    let h_sym = evaluate(&d.entries[0], inputs);
    let beacon = Vector3::from(bv);
    let (_, h_ad) = jacobian(
        |x| range(&x, &beacon.map(Scalar::from_f64)),
        &SVector::from(xv),
    );
    for j in 0..4 {
        assert!((h_sym[j] - h_ad[(0, j)]).abs() < 1e-14, "column {j}");
    }
    // the bias column is the constant 1, the position columns share one sqrt
    assert_eq!(d.entries[0][3].as_constant(), Some(1.0));
    let src = rust(&d);
    assert_eq!(src.matches(".sqrt()").count(), 1, "{src}");
    assert!(src.contains("pub fn range_jacobian(x: &SVector<f64, 4>, beacon: &Vector3<f64>)"));
    assert!(text(&d).contains("0 branches"));
}
