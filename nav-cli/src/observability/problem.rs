//! `nav observability PROBLEM.json`: the `Φ, H` pair of a linear problem file.
//!
//! Reads the keys it needs from a `nav lkf` problem file: `F` (the `n × n` transition
//! matrix, nested arrays, row major), `H` (`m × n`), optional `P0` (`n × n`, for
//! `--scale prior`) and optional `states` (the `n` state names; `x1 … xn` otherwise).

use super::{ObservabilityCliError, Scale};
use estimation_core::StateLayout;
use estimation_core::observability::{Analyzer, ObservabilityReport, StateScaling, Tolerance};
use nalgebra::DMatrix;
use serde::Deserialize;
use std::path::Path;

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
    path: &Path,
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

/// The analysis of the problem file `path` (what `run` prints).
pub fn analyze(
    path: &Path,
    scale: Scale,
    tolerance: Tolerance,
) -> Result<ObservabilityReport, ObservabilityCliError> {
    let text = std::fs::read_to_string(path).map_err(|source| ObservabilityCliError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    let p: Problem =
        serde_json::from_str(&text).map_err(|source| ObservabilityCliError::Parse {
            path: path.to_path_buf(),
            source,
        })?;
    let n = p.f.len();
    let phi = matrix(path, "F", &p.f, n)?;
    let h = matrix(path, "H", &p.h, n)?;
    let layout = match &p.states {
        Some(names) if names.len() != n => {
            return Err(ObservabilityCliError::Matrix {
                path: path.to_path_buf(),
                key: "states",
                reason: format!("has {} names for {n} states", names.len()),
            });
        }
        Some(names) => StateLayout::new().with("state", names)?,
        None => StateLayout::numbered(n),
    };
    let scaling = match (scale, &p.p0) {
        (Scale::None, _) => StateScaling::none(),
        (Scale::Prior, Some(p0)) => {
            StateScaling::from_prior_covariance(&matrix(path, "P0", p0, n)?)?
        }
        (Scale::Prior, None) => {
            return Err(ObservabilityCliError::Matrix {
                path: path.to_path_buf(),
                key: "P0",
                reason: "is needed for --scale prior (or use --scale none)".into(),
            });
        }
    };
    let analyzer = Analyzer::new(layout)
        .with_scaling(scaling)?
        .with_tolerance(tolerance)?;
    Ok(analyzer.analyze_pair(&phi, &h)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::observability::json;
    use serde_json::Value;
    use std::path::PathBuf;

    fn write(name: &str, text: &str) -> PathBuf {
        let path = std::env::temp_dir().join(format!("nav-obs-{}-{name}.json", std::process::id()));
        std::fs::write(&path, text).unwrap();
        path
    }

    fn run(path: &Path, scale: Scale) -> Result<ObservabilityReport, ObservabilityCliError> {
        analyze(path, scale, Tolerance::Default)
    }

    /// The notes' two-state example from a problem file, text and JSON.
    #[test]
    fn two_state_problem_file() {
        let path = write(
            "two",
            r#"{"F": [[1, 0], [0, 1]], "H": [[1, 0]], "P0": [[4, 0], [0, 1]],
                "Q": [[0, 0], [0, 0]], "states": ["x₁", "x₂"]}"#,
        );
        let r = run(&path, Scale::Prior).unwrap();
        assert_eq!(r.rank(), 1);
        let j = json::report(&r);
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
        let e = run(&ragged, Scale::None).unwrap_err();
        assert!(
            e.to_string()
                .contains("`F` row 1 has 1 entries, expected 2"),
            "{e}"
        );
        let no_p0 = write("nop0", r#"{"F": [[1]], "H": [[1]]}"#);
        let e = run(&no_p0, Scale::Prior).unwrap_err();
        assert!(e.to_string().contains("P0"), "{e}");
        let bad = write("bad", r#"{"F": [[1]], "H": [[1]"#);
        let e = run(&bad, Scale::None).unwrap_err();
        assert!(matches!(e, ObservabilityCliError::Parse { .. }), "{e}");
        let names = write("names", r#"{"F": [[1]], "H": [[1]], "states": ["a", "b"]}"#);
        assert!(run(&names, Scale::None).is_err());
        for p in [ragged, no_p0, bad, names] {
            std::fs::remove_file(p).unwrap();
        }
    }
}
