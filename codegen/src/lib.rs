//! # codegen
//!
//! The generated Jacobian layer. Model code is written once, generic over
//! [`estimation_core::Scalar`]; run on the symbolic scalar [`Sym`] it leaves behind its
//! expression graph, which this crate differentiates, simplifies and prints as
//!
//! - plain Rust functions (`psi21_dynamics_matrix(nav, block_decay) -> SMatrix<f64, 21, 21>`),
//!   straight-line code that does no work for structural zeros, written to the
//!   `src/generated/` directory of the crate that owns the model, marked `// @generated`;
//! - LaTeX of the derived matrix with the book's symbols, included by the book;
//! - a readable text form for review (snapshot-tested).
//!
//! `cargo run -p codegen` regenerates everything; the `no_drift` test fails when the
//! checked-in files differ from what the current model code gives.
//!
//! ## Design
//!
//! [`Sym`] is a `Copy` index into a thread-local arena opened by a [`Scope`]. Nodes are
//! hash-consed (each distinct expression exists once, so common subexpressions are shared
//! by construction) and built by simplifying constructors (constant folding, `0` and `1`
//! elimination, negations pulled outwards, canonical operand order). Differentiation
//! ([`jacobian`]) is forward mode over the graph with sparse partials, so a structural zero
//! is never built; the derivative nodes are hash-consed with the model's own, which is why
//! the printed `F` is written in the model's intermediate quantities (`ρ`, `α`, `k`, …).
//!
//! ## Adding a model
//!
//! One [`Entry`] in [`entries`]: a function that opens the inputs (e.g.
//! [`nav_point_symbols`], [`Derivation::state`] or [`Sym::input`]), calls the generic model
//! code on them and returns `Derivation::new(..).jacobian(&h, &x, at)`. See
//! `book/src/codegen.md`.
#![warn(missing_docs)]

mod aid;
mod aids;
mod appended;
mod derivation;
mod diff;
mod expr;
mod latex;
mod models;
mod nav;
mod nominal;
mod notation;
mod print;
mod rust;
mod sym;
mod text;

pub use aid::{AidContext, AidNames, measurement_jacobian_at_zero};
pub use nominal::{ENU_VELOCITY, NominalContext, nominal_context};

/// The derivations of every aid: the loosely coupled ones, then those with appended states.
pub fn aid_entries() -> Vec<Entry> {
    aids::entries()
        .into_iter()
        .chain(appended::entries())
        .collect()
}
pub use derivation::{Derivation, Label, LinearizeAt, Named};
pub use diff::{evaluate, jacobian, substitute};
pub use expr::{Func, Id, InputInfo, Node, Scope, input_info};
pub use latex::latex;
pub use models::{entries, nominal_nav};
pub use nav::nav_point_symbols;
pub use notation::latex_of_text;
pub use rust::rust;
pub use sym::{BindError, Sym};
pub use text::text;

use std::path::{Path, PathBuf};

/// Errors of the generator.
#[derive(Debug, thiserror::Error)]
pub enum CodegenError {
    /// A model could not be built.
    #[error("model: {0}")]
    Model(#[from] ins_models::error_model::ErrorModelError),
    /// A context value could not be bound to its symbol.
    #[error("context: {0}")]
    Bind(#[from] BindError),
    /// A state layout lacks a block the model reads.
    #[error("layout: {0}")]
    Layout(#[from] estimation_core::EstimationError),
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
}

/// One derivation the generator writes: the crate that owns the model, the module name of
/// the generated file, and the function that traces the model.
#[derive(Clone, Copy, Debug)]
pub struct Entry {
    /// Directory of the owning crate, relative to the workspace root (`ins-models`,
    /// `aiding-models`).
    pub crate_dir: &'static str,
    /// Module (file stem) of the generated code, e.g. `psi21`.
    pub module: &'static str,
    /// Traces the model inside a fresh [`Scope`].
    pub build: fn() -> Result<Derivation, CodegenError>,
}

impl Entry {
    /// An entry.
    pub const fn new(
        crate_dir: &'static str,
        module: &'static str,
        build: fn() -> Result<Derivation, CodegenError>,
    ) -> Self {
        Self {
            crate_dir,
            module,
            build,
        }
    }
}

/// The three printed forms of one derivation.
#[derive(Clone, Debug, PartialEq)]
pub struct Rendered {
    /// The entry's function name.
    pub function: String,
    /// Rust source.
    pub rust: String,
    /// Readable text.
    pub text: String,
    /// LaTeX (a markdown fragment).
    pub latex: String,
}

/// Traces `entry` in a fresh scope and prints it.
pub fn render(entry: &Entry) -> Result<Rendered, CodegenError> {
    let _scope = Scope::new();
    let d = (entry.build)()?;
    Ok(Rendered {
        function: d.function.clone(),
        rust: rust(&d),
        text: text(&d),
        latex: latex(&d),
    })
}

/// The workspace root (the parent of this crate's directory).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("."))
}

/// Every generated file: path relative to the workspace root, and contents.
pub fn generated_files() -> Result<Vec<(PathBuf, String)>, CodegenError> {
    let mut files = vec![];
    let mut crates: Vec<(&str, Vec<(&str, String)>)> = vec![];
    for e in entries() {
        let r = render(&e)?;
        let dir = Path::new(e.crate_dir).join("src/generated");
        files.push((dir.join(format!("{}.rs", e.module)), r.rust));
        let der = Path::new("codegen/derivations");
        files.push((der.join(format!("{}.txt", e.module)), r.text));
        files.push((der.join(format!("{}.md", e.module)), r.latex));
        match crates.iter_mut().find(|(c, _)| *c == e.crate_dir) {
            Some((_, m)) => m.push((e.module, r.function)),
            None => crates.push((e.crate_dir, vec![(e.module, r.function)])),
        }
    }
    for (dir, modules) in crates {
        files.push((
            Path::new(dir).join("src/generated/mod.rs"),
            module_file(&modules),
        ));
    }
    Ok(files)
}

fn module_file(modules: &[(&str, String)]) -> String {
    let mut s = String::from(
        "// @generated by `cargo run -p codegen`; do not edit.\n\
         //! Jacobians generated from the generic model code by the `codegen` crate: straight-line\n\
         //! code, no work for structural zeros. Regenerate with `cargo run -p codegen`; the\n\
         //! derivations (text and LaTeX) are in `codegen/derivations/`.\n\n",
    );
    // the orders rustfmt leaves: `mod` lines by string, `use` lines by natural order
    let mut by_string: Vec<&(&str, String)> = modules.iter().collect();
    by_string.sort_by_key(|(m, _)| m.to_string());
    for (m, _) in by_string {
        s.push_str(&format!("mod {m};\n"));
    }
    s.push('\n');
    let mut natural: Vec<&(&str, String)> = modules.iter().collect();
    natural.sort_by_key(|(m, _)| natural_key(m));
    for (m, f) in natural {
        s.push_str(&format!("pub use {m}::{f};\n"));
    }
    s
}

/// rustfmt's version order: runs of letters compared as text, runs of digits as numbers
/// (`psi9` before `psi9_free` before `psi15`).
fn natural_key(name: &str) -> Vec<(String, u64)> {
    // (text, the number after it) pairs
    let mut key: Vec<(String, u64)> = vec![];
    let mut in_digits = false;
    for c in name.chars() {
        let digit = c.to_digit(10);
        let start_pair = key.is_empty() || (in_digits && digit.is_none());
        if start_pair {
            key.push((String::new(), 0));
        }
        in_digits = digit.is_some();
        if let Some(last) = key.last_mut() {
            match digit {
                Some(d) => last.1 = last.1 * 10 + u64::from(d),
                None => last.0.push(c),
            }
        }
    }
    key
}

/// Writes every generated file under `root`; returns the files whose contents changed.
pub fn write_all(root: &Path) -> Result<Vec<PathBuf>, CodegenError> {
    let mut changed = vec![];
    for (rel, contents) in generated_files()? {
        let path = root.join(&rel);
        if std::fs::read_to_string(&path).ok().as_deref() == Some(contents.as_str()) {
            continue;
        }
        let io = |source| CodegenError::Io {
            path: path.clone(),
            source,
        };
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).map_err(io)?;
        }
        std::fs::write(&path, contents).map_err(io)?;
        changed.push(rel);
    }
    Ok(changed)
}

/// The generated files under `root` that are missing or differ from a fresh generation.
pub fn stale_files(root: &Path) -> Result<Vec<PathBuf>, CodegenError> {
    Ok(generated_files()?
        .into_iter()
        .filter(|(rel, contents)| {
            std::fs::read_to_string(root.join(rel)).ok().as_deref() != Some(contents.as_str())
        })
        .map(|(rel, _)| rel)
        .collect())
}
