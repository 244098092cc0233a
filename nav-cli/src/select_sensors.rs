//! `nav select-sensors PROBLEM.json --count K`: choose `K` of the measurement rows of a
//! `nav lkf` problem (D-, A- or E-optimal, Joshi & Boyd 2009), with the certified gap.
//! `nav select-sensors --model ins15 --trajectory turns --budget K`: choose `K` aid
//! measurements (GNSS position, GNSS velocity, NHC, ZUPT at candidate epochs) for an INS
//! error model along a simulated trajectory, and check the observability they give
//! ([`ins`], [`schedule`]).
//!
//! The candidates are the rows of `H`; rows whose noise is correlated (a nonzero
//! off-diagonal element of `R` links them) form one candidate block. The prior is `P0`.
//! The output is one JSON object (format in `book/src/convex-tools.md`).

pub mod ins;
pub mod schedule;
#[cfg(test)]
mod tests;

use crate::error::CliError;
use crate::lkf::Problem;
use crate::observability::{InsModel, TrajectoryKind};
use clap::ValueEnum;
use estimation_core::convex::selection::{
    Candidate, Criterion, RelaxationMethod, SelectionProblem, select,
};
use estimation_core::observability::Tolerance;
use nalgebra::DMatrix;
use serde_json::{Value, json};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Choose K of the measurement rows (blocks) of a `nav lkf` problem to maximize the
/// posterior information; JSON output.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The problem file (`nav lkf` JSON; uses `H`, `R` and `P0`); not with `--model`.
    #[arg(required_unless_present = "model", conflicts_with = "model")]
    pub problem: Option<PathBuf>,
    /// How many candidates to choose (`--budget` for the INS schedules).
    #[arg(long, visible_alias = "budget")]
    pub count: Option<usize>,
    /// INS error model whose aid schedule to choose, instead of a problem file.
    #[arg(long, value_enum)]
    pub model: Option<InsModel>,
    /// Trajectory of the INS case.
    #[arg(long, value_enum, default_value_t = TrajectoryKind::Turns, requires = "model")]
    pub trajectory: TrajectoryKind,
    /// Transition interval of the INS case \[s\].
    #[arg(long, default_value_t = 10.0, requires = "model")]
    pub interval: f64,
    /// Spacing of the candidate epochs \[s\] (a multiple of `--interval`).
    #[arg(long, default_value_t = 30.0, requires = "model")]
    pub every: f64,
    /// Relative rank tolerance of the observability check (default max(rows, cols)·ε).
    #[arg(long)]
    pub tolerance: Option<f64>,
    /// Print the INS result as JSON (a problem file always gives JSON).
    #[arg(long)]
    pub json: bool,
    /// The score: D (log det of the information), A (minus the trace of the covariance),
    /// E (smallest eigenvalue of the information).
    #[arg(long, value_enum, default_value = "d")]
    pub criterion: CriterionChoice,
    /// The relaxation solver (`conic` needs the `sdp` build feature).
    #[arg(long, value_enum, default_value = "barrier")]
    pub method: MethodChoice,
    /// Write the JSON to this file instead of standard output.
    #[arg(long, value_name = "FILE")]
    pub output: Option<PathBuf>,
}

/// The selection criterion on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum CriterionChoice {
    /// D-optimal: `ln det F`.
    D,
    /// A-optimal: `−tr F⁻¹`.
    A,
    /// E-optimal: `λ_min(F)`.
    E,
}

/// The relaxation solver on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MethodChoice {
    /// Barrier Newton (D, A) or cutting planes (E).
    Barrier,
    /// clarabel with positive-semidefinite cones.
    Conic,
}

/// The candidate blocks: connected components of the rows linked by nonzero `R_ij`.
pub fn row_blocks(r: &DMatrix<f64>) -> Vec<Vec<usize>> {
    let m = r.nrows();
    let mut block = vec![usize::MAX; m];
    let mut blocks = Vec::new();
    for start in 0..m {
        if block[start] != usize::MAX {
            continue;
        }
        let id = blocks.len();
        let mut rows = vec![start];
        block[start] = id;
        let mut next = 0;
        while next < rows.len() {
            let i = rows[next];
            for j in 0..m {
                if block[j] == usize::MAX && (r[(i, j)] != 0.0 || r[(j, i)] != 0.0) {
                    block[j] = id;
                    rows.push(j);
                }
            }
            next += 1;
        }
        rows.sort_unstable();
        blocks.push(rows);
    }
    blocks
}

/// A matrix as nested JSON arrays, row major.
pub fn json_matrix(m: &DMatrix<f64>) -> Value {
    Value::Array(
        m.row_iter()
            .map(|row| json!(row.iter().copied().collect::<Vec<f64>>()))
            .collect(),
    )
}

/// Writes `value` (pretty, with a final newline) to `output` or standard output.
pub fn write_json(value: &Value, output: Option<&Path>) -> Result<(), CliError> {
    let text = format!(
        "{}\n",
        serde_json::to_string_pretty(value).unwrap_or_default()
    );
    match output {
        Some(path) => std::fs::write(path, text).map_err(|source| CliError::Write {
            target: format!("`{}`", path.display()),
            source,
        }),
        None => {
            let mut out = std::io::stdout().lock();
            out.write_all(text.as_bytes())
                .and_then(|()| out.flush())
                .map_err(|source| CliError::Write {
                    target: "standard output".to_string(),
                    source,
                })
        }
    }
}

/// Default INS budget: one aid measurement per state.
const INS_BUDGET: usize = 15;

/// Runs `nav select-sensors`.
pub fn run(args: Args) -> Result<(), CliError> {
    let method = match args.method {
        MethodChoice::Barrier => RelaxationMethod::Barrier,
        #[cfg(feature = "sdp")]
        MethodChoice::Conic => RelaxationMethod::Conic,
        #[cfg(not(feature = "sdp"))]
        MethodChoice::Conic => {
            return Err(CliError::Option {
                option: "--method",
                reason: "conic needs nav built with the `sdp` feature (system BLAS)".into(),
            });
        }
    };
    let (criterion, name) = match args.criterion {
        CriterionChoice::D => (Criterion::DOptimal, "D-optimal: ln det F"),
        CriterionChoice::A => (Criterion::AOptimal, "A-optimal: -tr F^-1"),
        CriterionChoice::E => (Criterion::EOptimal, "E-optimal: lambda_min(F)"),
    };
    match (&args.problem, args.model) {
        (_, Some(model)) => {
            let tolerance = args
                .tolerance
                .map_or(Tolerance::Default, Tolerance::Relative);
            let result = schedule::select_schedule(schedule::ScheduleRequest {
                model,
                trajectory: args.trajectory,
                interval: args.interval,
                every: args.every,
                budget: args.count.unwrap_or(INS_BUDGET),
                criterion,
                method,
                tolerance,
            })?;
            if args.json || args.output.is_some() {
                write_json(&result.to_json(), args.output.as_deref())
            } else {
                print!("{result}");
                Ok(())
            }
        }
        (Some(path), None) => run_problem(path, args.count, criterion, name, method, &args),
        (None, None) => Err(CliError::Option {
            option: "--model",
            reason: "give a problem file or --model".into(),
        }),
    }
}

/// `nav select-sensors PROBLEM.json --count K`.
fn run_problem(
    path: &Path,
    count: Option<usize>,
    criterion: Criterion,
    name: &str,
    method: RelaxationMethod,
    args: &Args,
) -> Result<(), CliError> {
    let problem = Problem::read(path)?;
    let blocks = row_blocks(&problem.r);
    let count = count.unwrap_or(0);
    if count == 0 || count > blocks.len() {
        return Err(CliError::Option {
            option: "--count",
            reason: format!(
                "{}: must be between 1 and the {} candidates",
                count,
                blocks.len()
            ),
        });
    }
    let candidates: Vec<Candidate> = blocks
        .iter()
        .map(|rows| Candidate {
            h: problem.h.select_rows(rows),
            r: problem.r.select_rows(rows).select_columns(rows),
        })
        .collect();
    let convex = |source| CliError::Convex {
        command: "select-sensors",
        source,
    };
    let selection_problem =
        SelectionProblem::new(&problem.p0, &candidates, count).map_err(convex)?;
    let selection = select(&selection_problem, criterion, method).map_err(convex)?;
    let chosen_rows: Vec<usize> = selection
        .chosen
        .iter()
        .flat_map(|&b| blocks[b].clone())
        .collect();
    let mut weights = nalgebra::DVector::zeros(blocks.len());
    for &b in &selection.chosen {
        weights[b] = 1.0;
    }
    let covariance = selection_problem
        .weighted_information(&weights)
        .try_inverse()
        .unwrap_or_else(|| DMatrix::from_element(problem.p0.nrows(), problem.p0.nrows(), f64::NAN));
    let value = json!({
        "criterion": name,
        "count": count,
        "candidates": blocks,
        "chosen": selection.chosen,
        "chosen_rows": chosen_rows,
        "score": selection.score,
        "rounded_score": selection.rounded_score,
        "swaps": selection.swaps,
        "bound": selection.relaxation.bound,
        "gap": selection.gap(),
        "relaxed_weights": selection.relaxation.weights.as_slice(),
        "posterior_std": covariance.diagonal().map(f64::sqrt).as_slice(),
    });
    write_json(&value, args.output.as_deref())
}
