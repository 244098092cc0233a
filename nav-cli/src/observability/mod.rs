//! `nav observability`: rank, singular values and the named unobservable directions, of a
//! linear problem file or of an INS error model along a trajectory.
//!
//! - `nav observability PROBLEM.json` ([`problem`]): the `Φ, H` pair of a `nav lkf` file.
//! - `nav observability --model ins15 --aid gnss-position --trajectory turns` ([`ins`],
//!   [`ins_analysis`]): the psi-angle error model of `ins-models` linearized along a simulated
//!   trajectory, analysed as a time-varying system, as piecewise-constant segments (stripped
//!   observability matrix) and by a filter run.

#[cfg(test)]
mod classic_tests;
mod ins;
mod ins_analysis;
mod json;
mod problem;

use clap::ValueEnum;
use estimation_core::EstimationError;
use estimation_core::observability::Tolerance;
use ins_models::InsError;
use ins_models::error_model::ErrorModelError;
use std::path::PathBuf;

pub use ins::{Aid, InsCase, InsModel, TrajectoryKind, leg_name, nav_points};

/// Analyse observability: rank, singular values and the named unobservable directions
///
/// Of a linear problem (`nav lkf` JSON) or of an INS error model with an aid along a
/// trajectory.
#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// Linear problem file (`nav lkf` JSON: keys `F`, `H`, optional `P0`, `states`); not
    /// with `--model`.
    #[arg(required_unless_present = "model", conflicts_with = "model")]
    pub problem: Option<PathBuf>,
    /// INS error model to analyse instead of a problem file.
    #[arg(long, value_enum)]
    pub model: Option<InsModel>,
    /// Aiding measurement of the INS case.
    #[arg(long, value_enum, default_value_t = Aid::GnssPosition, requires = "model")]
    pub aid: Aid,
    /// Trajectory of the INS case.
    #[arg(long, value_enum, default_value_t = TrajectoryKind::Static, requires = "model")]
    pub trajectory: TrajectoryKind,
    /// Epoch interval of the INS case \[s\] (one aiding measurement per epoch).
    #[arg(long, default_value_t = 1.0, requires = "model")]
    pub interval: f64,
    /// Print the report as one JSON object.
    #[arg(long)]
    pub json: bool,
    /// Units of the analysis: prior standard deviations √P0_ii, or the states' own.
    #[arg(long, value_enum, default_value_t = Scale::Prior)]
    pub scale: Scale,
    /// Relative rank tolerance r (σ_i counts when σ_i > r·σ_max); default
    /// max(rows, cols)·ε.
    #[arg(long)]
    pub tolerance: Option<f64>,
}

impl Args {
    fn tolerance(&self) -> Tolerance {
        self.tolerance
            .map_or(Tolerance::Default, Tolerance::Relative)
    }
}

/// State scaling choice.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Scale {
    /// Scale by the prior standard deviations (needs `P0`).
    Prior,
    /// No scaling.
    None,
}

/// Failures of `nav observability`.
#[derive(Debug, thiserror::Error)]
pub enum ObservabilityCliError {
    /// The problem file could not be read.
    #[error("cannot read {path}: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The problem file is not valid JSON of the expected shape.
    #[error("{path}: {source}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// The parse error (with line and column).
        source: serde_json::Error,
    },
    /// A matrix in the file is malformed.
    #[error("{path}: `{key}` {reason}")]
    Matrix {
        /// The file.
        path: PathBuf,
        /// Which key.
        key: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// An option value is unusable.
    #[error("--{option}: {reason}")]
    Option {
        /// The option.
        option: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// The analysis failed.
    #[error(transparent)]
    Estimation(#[from] EstimationError),
    /// The INS error model could not be built or discretized.
    #[error(transparent)]
    Model(#[from] ErrorModelError),
    /// The trajectory could not be simulated.
    #[error(transparent)]
    Simulation(#[from] InsError),
}

/// Runs `nav observability` and prints the report (text, or JSON with `--json`).
pub fn run(args: Args) -> Result<(), ObservabilityCliError> {
    match (&args.problem, args.model) {
        (_, Some(model)) => {
            let case = ins::InsCase::new(model, args.aid, args.trajectory, args.interval)?;
            let analysis = ins_analysis::analyze(&case, args.scale, args.tolerance())?;
            if args.json {
                println!("{}", analysis.to_json());
            } else {
                print!("{analysis}");
            }
        }
        (Some(path), None) => {
            let report = problem::analyze(path, args.scale, args.tolerance())?;
            if args.json {
                println!("{}", json::report(&report));
            } else {
                print!("{report}");
            }
        }
        (None, None) => {
            return Err(ObservabilityCliError::Option {
                option: "model",
                reason: "give a problem file or --model".into(),
            });
        }
    }
    Ok(())
}
