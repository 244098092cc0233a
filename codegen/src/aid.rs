//! The generic driver for measurement models: trace any [`Measurement`] whose linearization
//! context is held as `f64` fields, with that context symbolic, and differentiate it at
//! `δx = 0`.
//!
//! An aid (e.g. `aiding_models::GnssPosition`) lifts its context with `S::from_f64`. The
//! driver builds the aid with distinctive nominal context values, binds each value to a
//! named input symbol ([`Sym::bind`]) through an [`AidContext`], and runs the aid's own,
//! unchanged `Measurement::predict` on symbolic states. The generated function takes
//! exactly the context arguments its `H` depends on (the others are dropped).

use crate::derivation::{Derivation, Label, LinearizeAt};
use crate::diff::reachable;
use crate::expr;
use crate::notation::latex_of_text;
use crate::sym::{BindError, Sym};
use estimation_core::StateLayout;
use estimation_core::model::Measurement;
use nalgebra::{Matrix3, Vector3};
use std::collections::BTreeSet;

/// One argument of the generated function and the input symbols it provides.
#[derive(Clone, Debug)]
struct ContextArg {
    name: String,
    ty: String,
    symbols: Vec<Sym>,
}

/// The linearization context of a traced measurement: named, bound input symbols, one
/// group per argument of the generated function.
#[derive(Clone, Debug, Default)]
pub struct AidContext {
    args: Vec<ContextArg>,
}

fn input(text: &str, rust: String, value: f64) -> Result<Sym, BindError> {
    let s = Sym::input(text, latex_of_text(text), rust, value);
    s.bind(value)?;
    Ok(s)
}

impl AidContext {
    /// An empty context.
    pub fn new() -> Self {
        Self::default()
    }

    /// A scalar argument `arg: f64` named `text` (e.g. `φ`) with nominal value `value`.
    pub fn scalar(&mut self, arg: &str, text: &str, value: f64) -> Result<f64, BindError> {
        let s = input(text, arg.to_string(), value)?;
        self.push(arg, "f64", vec![s]);
        Ok(value)
    }

    /// A vector argument `arg: &Vector3<f64>` with components `text_x`, `text_y`, `text_z`
    /// (body axes).
    pub fn vector(
        &mut self,
        arg: &str,
        text: &str,
        value: Vector3<f64>,
    ) -> Result<Vector3<f64>, BindError> {
        let names = ["x", "y", "z"].map(|axis| format!("{text}_{axis}"));
        self.vector_named(arg, [&names[0], &names[1], &names[2]], value)
    }

    /// A vector argument `arg: &Vector3<f64>` with components named `names` (e.g.
    /// `["v_E", "v_N", "v_U"]` for a local-level vector).
    pub fn vector_named(
        &mut self,
        arg: &str,
        names: [&str; 3],
        value: Vector3<f64>,
    ) -> Result<Vector3<f64>, BindError> {
        let mut symbols = vec![];
        for (i, name) in names.iter().enumerate() {
            symbols.push(input(name, format!("{arg}[{i}]"), value[i])?);
        }
        self.push(arg, "&Vector3<f64>", symbols);
        Ok(value)
    }

    /// A matrix argument `arg: &Matrix3<f64>` with entries `text11` … `text33`.
    pub fn matrix(
        &mut self,
        arg: &str,
        text: &str,
        value: Matrix3<f64>,
    ) -> Result<Matrix3<f64>, BindError> {
        let mut symbols = vec![];
        for j in 0..3 {
            for i in 0..3 {
                let s = Sym::input(
                    format!("{text}{}{}", i + 1, j + 1),
                    format!("{text}_{{{}{}}}", i + 1, j + 1),
                    format!("{arg}[({i}, {j})]"),
                    value[(i, j)],
                );
                s.bind(value[(i, j)])?;
                symbols.push(s);
            }
        }
        self.push(arg, "&Matrix3<f64>", symbols);
        Ok(value)
    }

    /// Binds a context quantity the model derives in `f64` from the context before lifting
    /// it (e.g. `earth_rate_enu(latitude)`) to the symbolic expression of the same
    /// derivation; `0` and other literal-like values need no binding and are skipped.
    pub fn derived(&mut self, value: f64, symbolic: Sym) -> Result<(), BindError> {
        match symbolic.bind(value) {
            Err(BindError::Trivial(_)) if symbolic.as_constant() == Some(value) => Ok(()),
            r => r,
        }
    }

    fn push(&mut self, name: &str, ty: &str, symbols: Vec<Sym>) {
        self.args.push(ContextArg {
            name: name.into(),
            ty: ty.into(),
            symbols,
        });
    }
}

/// What the generated function of a measurement is called and how its rows read.
#[derive(Clone, Copy, Debug)]
pub struct AidNames<'a, const M: usize> {
    /// The generated function, e.g. `gnss_position_h15`.
    pub function: &'a str,
    /// The measurement type, as linked from the generated doc comment (`GnssPosition`).
    pub model: &'a str,
    /// One short line on the measurement, for the doc comment.
    pub summary: &'a str,
    /// Row (measurement component) names, e.g. `["z_E", "z_N", "z_U"]`.
    pub rows: [&'a str; M],
}

/// `H = ∂h/∂δx` at `δx = 0` of `model` on the error-state `layout`, its context symbolic
/// (built with the values `context` bound; call inside a [`Scope`](crate::Scope)).
pub fn measurement_jacobian_at_zero<A, const N: usize, const M: usize>(
    model: &A,
    layout: &StateLayout,
    context: AidContext,
    names: AidNames<'_, M>,
) -> Derivation
where
    A: Measurement<N, M>,
{
    let x = Derivation::state::<N>(layout, "x");
    let h = model.predict(&x);
    let source = format!("{} as Measurement<{N}, {M}>", names.model);
    let mut d = Derivation::new(names.function, "H", &source)
        .doc(&format!(
            "`H = ∂h/∂δx` at `δx = 0` of [`{}`](crate::{}): {}.",
            names.model, names.model, names.summary
        ))
        .doc(&format!(
            "Derived symbolically from its `Measurement::<{N}, {M}>::predict` by the `codegen` crate,"
        ))
        .doc("for the error-state layout below (the aid's `index` must match it).")
        .doc("")
        .doc(&format!("States: {}.", layout.state_names().join(", ")));
    d.cols = Label::all(&layout.state_names());
    d.col_blocks = layout.blocks().iter().map(|b| b.offset).collect();
    d.rows = Label::all(&names.rows);
    let mut d = d.jacobian(&h, &x, LinearizeAt::Zero);
    // the context the entries read: only those arguments are taken
    let used: BTreeSet<expr::Id> = expr::with(|a| {
        reachable(a, d.entries.iter().flatten().map(|s| s.id()))
            .into_iter()
            .collect()
    });
    let kept: Vec<ContextArg> = context
        .args
        .into_iter()
        .filter(|c| c.symbols.iter().any(|s| used.contains(&s.id())))
        .collect();
    for ty in ["Matrix3", "Vector3"] {
        if kept.iter().any(|c| c.ty.contains(ty)) {
            d = d.uses(&format!("nalgebra::{ty}"));
        }
    }
    for c in kept {
        d = d.arg(&c.name, &c.ty);
    }
    d
}
