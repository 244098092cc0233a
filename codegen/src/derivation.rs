//! A derivation: a Jacobian matrix traced from model code, with everything the emitters
//! need to print it (function name and arguments, state labels, named intermediates).

use crate::diff;
use crate::expr;
use crate::notation::latex_of_text;
use crate::sym::Sym;
use estimation_core::{Scalar, StateLayout};
use nalgebra::{SVector, Vector3};

/// A row or column label: the state or output name.
#[derive(Clone, Debug, PartialEq)]
pub struct Label {
    /// Readable name, e.g. `ΔR_E`.
    pub text: String,
    /// LaTeX, e.g. `\Delta R_E`.
    pub latex: String,
}

impl Label {
    /// Labels of names written with Unicode (LaTeX by [`latex_of_text`]).
    pub fn all(names: &[&str]) -> Vec<Label> {
        names
            .iter()
            .map(|t| Label {
                text: t.to_string(),
                latex: latex_of_text(t),
            })
            .collect()
    }
}

/// A named intermediate quantity, printed by name in the text and LaTeX forms (the book's
/// `ρ`, `α`, `k`, …) and defined once in their "where" lists.
#[derive(Clone, Debug, PartialEq)]
pub struct Named {
    /// The node.
    pub sym: Sym,
    /// Readable name, e.g. `ρ_z`.
    pub text: String,
    /// LaTeX, e.g. `\rho_z`.
    pub latex: String,
}

/// Where the Jacobian is evaluated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LinearizeAt {
    /// At `x = 0` (error-state models): the state symbols are replaced by `0`.
    Zero,
    /// At a symbolic `x`: the generated function takes the state as an argument.
    State,
}

/// A traced Jacobian and its presentation. Build it inside a [`Scope`](crate::Scope) (the
/// generator does this for each [`Entry`](crate::Entry)).
#[derive(Clone, Debug, PartialEq)]
pub struct Derivation {
    /// Name of the generated Rust function, e.g. `psi21_dynamics_matrix`.
    pub function: String,
    /// The matrix symbol in the text and LaTeX forms, e.g. `F`.
    pub symbol: String,
    /// Doc comment of the generated function (markdown lines).
    pub doc: Vec<String>,
    /// The model code that was traced, e.g. `ErrorModel::<21>::rates`.
    pub source: String,
    /// `use` paths of the generated file.
    pub uses: Vec<String>,
    /// Arguments of the generated function: `(name, type)`.
    pub args: Vec<(String, String)>,
    /// Row labels (outputs).
    pub rows: Vec<Label>,
    /// Column labels (states).
    pub cols: Vec<Label>,
    /// First index of each row block (for the separators of the LaTeX matrix).
    pub row_blocks: Vec<usize>,
    /// First index of each column block.
    pub col_blocks: Vec<usize>,
    /// The entries, row by row; structural zeros are the constant `0`.
    pub entries: Vec<Vec<Sym>>,
    /// Named intermediates, in definition order.
    pub named: Vec<Named>,
    /// Values of non-constant nodes read by the model code while tracing (branches fixed
    /// at the nominal point). Generated code is only valid on the traced branch if this is
    /// nonzero; the text form reports it.
    pub branches: usize,
}

impl Derivation {
    /// An empty derivation of the function `function` with matrix symbol `symbol`.
    pub fn new(function: &str, symbol: &str, source: &str) -> Self {
        Self {
            function: function.into(),
            symbol: symbol.into(),
            doc: vec![],
            source: source.into(),
            uses: vec![],
            args: vec![],
            rows: vec![],
            cols: vec![],
            row_blocks: vec![0],
            col_blocks: vec![0],
            entries: vec![],
            named: vec![],
            branches: 0,
        }
    }

    /// Adds a line to the doc comment.
    pub fn doc(mut self, line: &str) -> Self {
        self.doc.push(line.into());
        self
    }

    /// Adds a `use` path to the generated file.
    pub fn uses(mut self, path: &str) -> Self {
        self.uses.push(path.into());
        self
    }

    /// Adds an argument `name: ty` to the generated function.
    pub fn arg(mut self, name: &str, ty: &str) -> Self {
        self.args.push((name.into(), ty.into()));
        self
    }

    /// State symbols named after a layout's components; in the generated code component
    /// `i` reads `{rust}[i]` (used when linearizing at a symbolic state).
    pub fn state<const N: usize>(layout: &StateLayout, rust: &str) -> SVector<Sym, N> {
        SVector::from_fn(|i, _| {
            let text = layout.state_name(i).unwrap_or("x").to_string();
            let latex = latex_of_text(&text);
            Sym::input(text, latex, format!("{rust}[{i}]"), 0.0)
        })
    }

    /// Labels and blocks from a layout (rows and columns of a square `F`).
    pub fn square_labels(mut self, layout: &StateLayout) -> Self {
        let labels = Label::all(&layout.state_names());
        let blocks: Vec<usize> = layout.blocks().iter().map(|b| b.offset).collect();
        self.rows = labels.iter().map(dot_label).collect();
        self.cols = labels;
        self.row_blocks = blocks.clone();
        self.col_blocks = blocks;
        self
    }

    /// Names a vector's components `name_x`, `name_y`, `name_z` (skipping components that
    /// are constants, inputs or already named).
    pub fn name_vector(self, v: &Vector3<Sym>, text: &str, latex: &str) -> Self {
        ["x", "y", "z"].iter().enumerate().fold(self, |d, (i, c)| {
            d.name(v[i], &format!("{text}_{c}"), &format!("{latex}_{c}"))
        })
    }

    /// Names one node (skipped if it is a constant, an input or already named).
    pub fn name(mut self, s: Sym, text: &str, latex: &str) -> Self {
        let trivial = expr::with(|a| {
            matches!(
                a.node(s.0),
                crate::expr::Node::Const(_) | crate::expr::Node::Input(_)
            )
        });
        if !trivial && !self.named.iter().any(|n| n.sym == s) {
            self.named.push(Named {
                sym: s,
                text: text.into(),
                latex: latex.into(),
            });
        }
        self
    }

    /// Sets the entries to `∂f/∂x` at `at`; records the branches read while tracing.
    pub fn jacobian<const M: usize, const N: usize>(
        mut self,
        f: &SVector<Sym, M>,
        x: &SVector<Sym, N>,
        at: LinearizeAt,
    ) -> Self {
        let mut j = diff::jacobian(f.as_slice(), x.as_slice());
        if at == LinearizeAt::Zero {
            let zero = Sym::from_f64(0.0);
            let replace: Vec<(Sym, Sym)> = x.iter().map(|&s| (s, zero)).collect();
            j = j
                .iter()
                .map(|row| diff::substitute(row, &replace))
                .collect();
            // named quantities that depended on x are rebuilt too
            for n in &mut self.named {
                n.sym = diff::substitute(&[n.sym], &replace)[0];
            }
        }
        self.entries = j;
        self.branches = expr::with(|a| a.branches);
        self
    }

    /// Number of entries that are not structural zeros.
    pub fn nonzeros(&self) -> usize {
        self.entries
            .iter()
            .flatten()
            .filter(|s| !s.is_structural_zero())
            .count()
    }
}

/// The time derivative of a state label: `ΔR_E` → `ΔṘ_E` style is hard to do in general,
/// so rows read `d(ΔR_E)/dt` in text and `\dot{\Delta R_E}` in LaTeX.
fn dot_label(l: &Label) -> Label {
    Label {
        text: format!("d({})/dt", l.text),
        latex: format!("\\dot{{{}}}", l.latex),
    }
}
