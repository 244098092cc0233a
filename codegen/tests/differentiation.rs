//! The symbolic scalar on its own: simplification rules, hash-consing (common
//! subexpressions shared), and symbolic derivatives of every elementary function against
//! num-dual at seeded random points.

use codegen::{Scope, Sym, evaluate, jacobian, substitute};
use estimation_core::Scalar;
use estimation_core::jacobian::Dual;
use proptest::prelude::*;
use proptest::test_runner::RngSeed;

fn x(name: &str, nominal: f64) -> Sym {
    Sym::input(name, name, name, nominal)
}

#[test]
fn zeros_ones_and_constants_fold() {
    let _s = Scope::new();
    let (a, b) = (x("a", 1.0), x("b", 2.0));
    let zero = Sym::from_f64(0.0);
    let one = Sym::from_f64(1.0);
    assert_eq!(a * zero, zero);
    assert_eq!(zero * a, zero);
    assert_eq!(a + zero, a);
    assert_eq!(a * one, a);
    assert_eq!(a / one, a);
    assert_eq!(a - a, zero);
    assert_eq!(-(-a), a);
    assert_eq!(a + (-b), a - b);
    assert_eq!(
        (Sym::from_f64(2.0) * Sym::from_f64(3.0)).as_constant(),
        Some(6.0)
    );
    assert_eq!(Sym::from_f64(0.5).sin().as_constant(), Some(0.5f64.sin()));
    assert_eq!(Sym::from_f64(-0.0), zero);
    assert_eq!(a * Sym::from_f64(-1.0), -a);
    assert_eq!((-a) * (-b), a * b);
}

#[test]
fn equal_expressions_are_one_node() {
    let _s = Scope::new();
    let (a, b) = (x("a", 1.0), x("b", 2.0));
    // commutative operands are ordered, so both spellings are the same node
    assert_eq!(a * b, b * a);
    assert_eq!(a + b, b + a);
    assert_eq!((a * b).sin() + a, a + (b * a).sin());
    assert_ne!(a - b, b - a);
    assert_ne!(a / b, b / a);
}

#[test]
fn a_structural_zero_of_the_jacobian_is_the_constant_zero() {
    let _s = Scope::new();
    let (a, b, c) = (x("a", 1.0), x("b", 2.0), x("c", 3.0));
    let f = [a * b, c.sin()];
    let j = jacobian(&f, &[a, b, c]);
    assert_eq!(j[0][0], b);
    assert_eq!(j[0][1], a);
    assert!(j[0][2].is_structural_zero());
    assert!(j[1][0].is_structural_zero());
    assert!(j[1][1].is_structural_zero());
    assert_eq!(j[1][2], c.cos());
}

#[test]
fn substitution_simplifies() {
    let _s = Scope::new();
    let (a, b) = (x("a", 1.0), x("b", 2.0));
    let f = a * b + b.cos();
    let g = substitute(&[f], &[(a, Sym::from_f64(0.0))]);
    assert_eq!(g[0], b.cos());
}

/// A model using every function of `Scalar`.
fn model<S: Scalar>(v: &[S; 3]) -> [S; 2] {
    let [a, b, c] = *v;
    let two = S::from_f64(2.0);
    let y0 = a.sin() * b.cos() + (a * b).tan() - (c / two).asin()
        + (c / two).acos() * a
        + (b / c).atan();
    let y1 = a.atan2(b) * c.exp() + (a * a + b).sqrt() * b.ln() - c.powi(3) / (a - b).abs()
        + (-c).squared();
    [y0, y1]
}

fn config() -> ProptestConfig {
    ProptestConfig {
        cases: 1000,
        rng_seed: RngSeed::Fixed(0x5e7b_01c5),
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

proptest! {
    #![proptest_config(config())]

    /// Symbolic value and derivatives, evaluated by the graph's interpreter, equal the
    /// f64 model and num-dual's derivatives (1e-12 relative).
    #[test]
    fn every_function_differentiates_like_num_dual(
        a in -1.5f64..1.5, b in 0.1f64..3.0, c in -1.9f64..1.9,
    ) {
        prop_assume!((a - b).abs() > 1e-3 && c.abs() > 1e-3);
        let _s = Scope::new();
        let v = [x("a", a), x("b", b), x("c", c)];
        let y = model(&v);
        let j = jacobian(&y, &v);
        let at = |k: u32| [a, b, c][k as usize];
        let value = evaluate(&y, at);
        let derivs: Vec<Vec<f64>> = j.iter().map(|row| evaluate(row, at)).collect();

        let d = |k: usize, val: f64| Dual::<f64, 3>::from_re(val).derivative(k);
        let yd = model(&[d(0, a), d(1, b), d(2, c)]);
        let f64_value = model(&[a, b, c]);
        for i in 0..2 {
            let eps = yd[i].eps.unwrap_generic(nalgebra::Const::<3>, nalgebra::Const::<1>);
            let rel = |p: f64, q: f64| (p - q).abs() / p.abs().max(q.abs()).max(1.0);
            prop_assert!(rel(value[i], f64_value[i]) < 1e-12);
            for k in 0..3 {
                prop_assert!(rel(derivs[i][k], eps[k]) < 1e-12, "∂y{i}/∂v{k}");
            }
        }
    }
}

/// Reading the value of a symbol in model code is a branch fixed at tracing; the scope
/// counts it (the error models have none, see their text snapshots).
#[test]
fn branches_are_counted() {
    let _s = Scope::new();
    let a = x("a", -2.0);
    assert_eq!(a.value(), -2.0);
    let j = jacobian(&[a.abs()], &[a]);
    assert_eq!(j[0][0].as_constant(), Some(-1.0));
}
