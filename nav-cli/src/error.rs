//! The error type of the `nav` command.
//!
//! Every failure the user can cause is a value of [`CliError`]; `main` prints it with its
//! chain of causes and exits with a non-zero status. Messages name the input that is wrong
//! (file, JSON key, step index, matrix element) so that it can be fixed without a debugger.

use estimation_core::EstimationError;
use std::path::PathBuf;
use thiserror::Error;

/// Everything that can go wrong in a `nav` subcommand.
#[derive(Debug, Error)]
pub enum CliError {
    /// An input file could not be read.
    #[error("cannot read `{}`", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// An output could not be written.
    #[error("cannot write {target}")]
    Write {
        /// The output (a file name, or "standard output").
        target: String,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// A file is not valid JSON.
    #[error("`{}` is not valid JSON (line {line}, column {column})", path.display())]
    Json {
        /// The file.
        path: PathBuf,
        /// Line of the syntax error (1-based).
        line: usize,
        /// Column of the syntax error (1-based).
        column: usize,
        /// The parser's message.
        #[source]
        source: serde_json::Error,
    },
    /// A problem file is valid JSON but its content is wrong.
    #[error("problem key `{key}`{}: {reason}", step_suffix(*step))]
    Problem {
        /// The JSON key (`F`, `P0`, `z`, ...).
        key: &'static str,
        /// The step index, for the per-step keys `z` and `u`.
        step: Option<usize>,
        /// What is wrong, including the row/column or element where it applies.
        reason: String,
    },
    /// A command-line option has an invalid value.
    #[error("invalid option {option}: {reason}")]
    Option {
        /// The option, e.g. `--gate`.
        option: &'static str,
        /// Why it is invalid.
        reason: String,
    },
    /// A filter could not be constructed from the initial belief.
    #[error("cannot start the {filter} filter")]
    FilterStart {
        /// The filter's command-line name.
        filter: &'static str,
        /// The estimation error.
        #[source]
        source: EstimationError,
    },
    /// A filter step failed (the filter state is unchanged by the failed operation).
    #[error("step {step}: {stage} failed")]
    Step {
        /// The step index.
        step: usize,
        /// "predict" or "update".
        stage: &'static str,
        /// The estimation error.
        #[source]
        source: EstimationError,
    },
    /// `nav observability` failed.
    #[error(transparent)]
    Observability(#[from] crate::observability::ObservabilityCliError),
    /// `nav simulate` failed.
    #[error(transparent)]
    Simulate(#[from] crate::simulate::SimulateError),
    /// `nav evaluate` failed.
    #[error(transparent)]
    Evaluate(#[from] nav_engine::evaluate::EvaluationError),
    /// A convex tool (`nav select-sensors`, `nav identify-noise`) failed.
    #[error("{command} failed")]
    Convex {
        /// The subcommand.
        command: &'static str,
        /// The error of the convex tool.
        #[source]
        source: estimation_core::convex::ConvexError,
    },
    /// `nav run` failed.
    #[error(transparent)]
    Run(#[from] nav_run::run::RunError),
    /// `nav allan` failed.
    #[error(transparent)]
    Allan(#[from] nav_cli::allan_cmd::AllanError),
    /// The demo's simulated flight failed.
    #[error(transparent)]
    Flight(#[from] nav_run::flight::FlightError),
}

fn step_suffix(step: Option<usize>) -> String {
    step.map_or_else(String::new, |k| format!(" at step {k}"))
}
