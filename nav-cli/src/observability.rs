//! `nav observability PROBLEM.json`: rank, singular values and the named unobservable
//! directions of a linear problem.
//!
//! Reads the keys it needs from a `nav lkf` problem file: `F` (the `n × n` transition
//! matrix, nested arrays, row major), `H` (`m × n`), optional `P0` (`n × n`, for
//! `--scale prior`) and optional `states` (the `n` state names; `x1 … xn` otherwise).

use clap::ValueEnum;
use estimation_core::observability::{Analyzer, ObservabilityReport, StateScaling, Tolerance};
use estimation_core::{EstimationError, StateLayout};
use nalgebra::DMatrix;
use serde::Deserialize;
use serde_json::{Value, json};
use std::path::PathBuf;

/// Options of `nav observability`.
#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// Linear problem file (`nav lkf` JSON: keys `F`, `H`, optional `P0`, `states`).
    pub problem: PathBuf,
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
    /// The analysis failed.
    #[error(transparent)]
    Estimation(#[from] EstimationError),
}

#[derive(Debug, Deserialize)]
struct Problem {
    #[serde(rename = "F")]
    f: Vec<Vec<f64>>,
    #[serde(rename = "H")]
    h: Vec<Vec<f64>>,
    #[serde(rename = "P0", default)]
    p0: Option<Vec<Vec<f64>>>,
    #[serde(default)]
    states: Option<Vec<String>>,
}

fn matrix(
    path: &std::path::Path,
    key: &'static str,
    rows: &[Vec<f64>],
    cols: usize,
) -> Result<DMatrix<f64>, ObservabilityCliError> {
    let err = |reason: String| ObservabilityCliError::Matrix {
        path: path.to_path_buf(),
        key,
        reason,
    };
    if rows.is_empty() {
        return Err(err("has no rows".into()));
    }
    if let Some((i, r)) = rows.iter().enumerate().find(|(_, r)| r.len() != cols) {
        return Err(err(format!(
            "row {i} has {} entries, expected {cols}",
            r.len()
        )));
    }
    Ok(DMatrix::from_fn(rows.len(), cols, |i, j| rows[i][j]))
}

/// The analysis of a problem file with the given options (what `run` prints).
pub fn analyze(args: &Args) -> Result<ObservabilityReport, ObservabilityCliError> {
    let path = &args.problem;
    let text = std::fs::read_to_string(path).map_err(|source| ObservabilityCliError::Read {
        path: path.clone(),
        source,
    })?;
    let p: Problem =
        serde_json::from_str(&text).map_err(|source| ObservabilityCliError::Parse {
            path: path.clone(),
            source,
        })?;
    let n = p.f.len();
    let phi = matrix(path, "F", &p.f, n)?;
    let h = matrix(path, "H", &p.h, n)?;
    let layout = match &p.states {
        Some(names) if names.len() != n => {
            return Err(ObservabilityCliError::Matrix {
                path: path.clone(),
                key: "states",
                reason: format!("has {} names for {n} states", names.len()),
            });
        }
        Some(names) => StateLayout::new().with("state", names)?,
        None => StateLayout::numbered(n),
    };
    let scaling = match (args.scale, &p.p0) {
        (Scale::None, _) => StateScaling::none(),
        (Scale::Prior, Some(p0)) => {
            StateScaling::from_prior_covariance(&matrix(path, "P0", p0, n)?)?
        }
        (Scale::Prior, None) => {
            return Err(ObservabilityCliError::Matrix {
                path: path.clone(),
                key: "P0",
                reason: "is needed for --scale prior (or use --scale none)".into(),
            });
        }
    };
    let tolerance = args
        .tolerance
        .map_or(Tolerance::Default, Tolerance::Relative);
    let analyzer = Analyzer::new(layout)
        .with_scaling(scaling)?
        .with_tolerance(tolerance)?;
    Ok(analyzer.analyze_pair(&phi, &h)?)
}

fn finite_or_null(x: f64) -> Value {
    if x.is_finite() { json!(x) } else { Value::Null }
}

/// The report as JSON.
pub fn to_json(r: &ObservabilityReport) -> Value {
    let direction = |d: &estimation_core::observability::NamedDirection| {
        json!({
            "name": d.to_string(),
            "terms": d.terms.iter().map(|(s, c)| json!({"state": s, "coefficient": c})).collect::<Vec<_>>(),
        })
    };
    json!({
        "rank": r.rank(),
        "states": r.dim(),
        "rows": r.rows,
        "scaling": r.scaling.to_string(),
        "units": r.units.iter().copied().collect::<Vec<_>>(),
        "threshold": r.threshold(),
        "singular_values": r.singular_values(),
        "unobservable": r.unobservable.iter().map(direction).collect::<Vec<_>>(),
        "weakest_observable": r.weakest_observable(3).iter().map(|d| json!({
            "relative_singular_value": d.relative,
            "direction": direction(&d.direction),
        })).collect::<Vec<_>>(),
        "per_state": r.states.iter().map(|s| json!({
            "state": s.name,
            "observable": s.is_observable(),
            "unobservable_fraction": s.unobservable_fraction,
            "information_std": finite_or_null(s.information_std),
        })).collect::<Vec<_>>(),
    })
}

/// Runs `nav observability` and prints the report (text, or JSON with `--json`).
pub fn run(args: Args) -> Result<(), ObservabilityCliError> {
    let report = analyze(&args)?;
    if args.json {
        println!("{}", to_json(&report));
    } else {
        print!("{report}");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(name: &str, text: &str) -> PathBuf {
        let path = std::env::temp_dir().join(format!("nav-obs-{}-{name}.json", std::process::id()));
        std::fs::write(&path, text).unwrap();
        path
    }

    fn args(path: PathBuf, scale: Scale) -> Args {
        Args {
            problem: path,
            json: true,
            scale,
            tolerance: None,
        }
    }

    /// The notes' two-state example from a problem file, text and JSON.
    #[test]
    fn two_state_problem_file() {
        let path = write(
            "two",
            r#"{"F": [[1, 0], [0, 1]], "H": [[1, 0]], "P0": [[4, 0], [0, 1]],
                "Q": [[0, 0], [0, 0]], "states": ["x₁", "x₂"]}"#,
        );
        let r = analyze(&args(path.clone(), Scale::Prior)).unwrap();
        assert_eq!(r.rank(), 1);
        let j = to_json(&r);
        assert_eq!(j["rank"], 1);
        assert_eq!(j["unobservable"][0]["name"], "x₂");
        assert_eq!(j["per_state"][1]["information_std"], Value::Null);
        assert!(r.to_string().contains("unobservable: x₂"));
        std::fs::remove_file(path).unwrap();
    }

    /// Malformed files get errors that say what and where.
    #[test]
    fn malformed_files_are_reported() {
        let ragged = write("ragged", r#"{"F": [[1, 0], [0]], "H": [[1, 0]]}"#);
        let e = analyze(&args(ragged.clone(), Scale::None)).unwrap_err();
        assert!(
            e.to_string()
                .contains("`F` row 1 has 1 entries, expected 2"),
            "{e}"
        );
        let no_p0 = write("nop0", r#"{"F": [[1]], "H": [[1]]}"#);
        let e = analyze(&args(no_p0.clone(), Scale::Prior)).unwrap_err();
        assert!(e.to_string().contains("P0"), "{e}");
        let bad = write("bad", r#"{"F": [[1]], "H": [[1]"#);
        let e = analyze(&args(bad.clone(), Scale::None)).unwrap_err();
        assert!(matches!(e, ObservabilityCliError::Parse { .. }), "{e}");
        let names = write("names", r#"{"F": [[1]], "H": [[1]], "states": ["a", "b"]}"#);
        assert!(analyze(&args(names.clone(), Scale::None)).is_err());
        for p in [ragged, no_p0, bad, names] {
            std::fs::remove_file(p).unwrap();
        }
    }
}
