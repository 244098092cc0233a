//! The linear problem file of `nav lkf`: reading and validation.
//!
//! The format is documented in the book chapter "The `nav lkf` problem format"
//! (`book/src/lkf-format.md`). Every check names the key, and for the per-step keys `z` and
//! `u` the step index, together with the row, column or element at fault.

use super::json_text::{non_finite, quote_non_finite};
use crate::error::CliError;
use estimation_core::EstimationError;
use estimation_core::linalg::{Cholesky, max_asymmetry};
use nalgebra::{DMatrix, DVector};
use serde_json::{Map, Value};
use std::path::Path;

/// The keys a problem file may contain.
const KEYS: [&str; 10] = ["description", "F", "Q", "H", "R", "x0", "P0", "B", "u", "z"];

/// A validated linear problem `x_{k+1} = F x_k + B u_k + w_k`, `z_k = H x_k + v_k`.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// Transition matrix `F` (`n × n`).
    pub f: DMatrix<f64>,
    /// Process noise covariance `Q` (`n × n`, symmetric positive semi-definite).
    pub q: DMatrix<f64>,
    /// Measurement matrix `H` (`m × n`).
    pub h: DMatrix<f64>,
    /// Measurement noise covariance `R` (`m × m`, symmetric positive definite).
    pub r: DMatrix<f64>,
    /// Initial estimate `x0` (length `n`).
    pub x0: DVector<f64>,
    /// Initial covariance `P0` (`n × n`, symmetric positive definite).
    pub p0: DMatrix<f64>,
    /// Input matrix `B` (`n × p`) and the inputs `u_k`, one per step.
    pub input: Option<(DMatrix<f64>, Vec<DVector<f64>>)>,
    /// Measurements `z_k` (length `m`), `None` for a predict-only step.
    pub z: Vec<Option<DVector<f64>>>,
}

type Fallible<T> = Result<T, CliError>;

fn problem(key: &'static str, step: Option<usize>, reason: impl Into<String>) -> CliError {
    CliError::Problem {
        key,
        step,
        reason: reason.into(),
    }
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

/// Reads one finite number; `place` says where it is ("row 1, column 2").
fn number(v: &Value, key: &'static str, step: Option<usize>, place: &str) -> Fallible<f64> {
    let value = match v {
        Value::Number(x) => x.as_f64(),
        Value::String(s) => non_finite(s),
        _ => None,
    };
    match value {
        Some(x) if x.is_finite() => Ok(x),
        Some(x) => Err(problem(
            key,
            step,
            format!("{place} is {x}, not a finite number"),
        )),
        None => Err(problem(
            key,
            step,
            format!("{place} must be a number, found {}", kind(v)),
        )),
    }
}

fn array<'a>(
    v: &'a Value,
    key: &'static str,
    step: Option<usize>,
    what: &str,
) -> Fallible<&'a [Value]> {
    v.as_array().map(Vec::as_slice).ok_or_else(|| {
        problem(
            key,
            step,
            format!("{what} must be an array, found {}", kind(v)),
        )
    })
}

/// Reads a vector; `len` is the required length, if known.
fn vector(
    v: &Value,
    key: &'static str,
    step: Option<usize>,
    len: Option<usize>,
) -> Fallible<DVector<f64>> {
    let items = array(v, key, step, "the value")?;
    if let Some(n) = len.filter(|&n| n != items.len()) {
        return Err(problem(
            key,
            step,
            format!("must have {n} elements, found {}", items.len()),
        ));
    }
    let values = items
        .iter()
        .enumerate()
        .map(|(i, x)| number(x, key, step, &format!("element {i}")))
        .collect::<Fallible<Vec<_>>>()?;
    Ok(DVector::from_vec(values))
}

/// Reads a row-major matrix of `rows × cols` (`None`: any positive size); `dims` explains
/// the required size in error messages.
fn matrix(
    v: &Value,
    key: &'static str,
    rows: Option<usize>,
    cols: Option<usize>,
    dims: &str,
) -> Fallible<DMatrix<f64>> {
    let row_values = array(v, key, None, "the value (an array of rows)")?;
    if row_values.is_empty() {
        return Err(problem(key, None, "must have at least one row"));
    }
    if let Some(r) = rows.filter(|&r| r != row_values.len()) {
        return Err(problem(
            key,
            None,
            format!("must have {r} rows {dims}, found {}", row_values.len()),
        ));
    }
    let mut data = Vec::new();
    let mut width = cols;
    for (i, row) in row_values.iter().enumerate() {
        let items = array(row, key, None, &format!("row {i}"))?;
        if items.is_empty() {
            return Err(problem(key, None, format!("row {i} is empty")));
        }
        let w = *width.get_or_insert(items.len());
        if items.len() != w {
            return Err(problem(
                key,
                None,
                format!(
                    "row {i} must have {w} columns {dims}, found {}",
                    items.len()
                ),
            ));
        }
        for (j, x) in items.iter().enumerate() {
            data.push(number(x, key, None, &format!("row {i}, column {j}"))?);
        }
    }
    let ncols = width.unwrap_or(0);
    Ok(DMatrix::from_row_slice(row_values.len(), ncols, &data))
}

/// Symmetric to the tolerance the filters apply (`1000 ε max |a_ij|`).
fn check_symmetric(key: &'static str, a: &DMatrix<f64>) -> Fallible<()> {
    let (d, i, j) = max_asymmetry(a);
    if d > 1e3 * f64::EPSILON * a.amax() {
        return Err(problem(
            key,
            None,
            format!("must be symmetric: |{key}[{i}][{j}] - {key}[{j}][{i}]| = {d:e}"),
        ));
    }
    Ok(())
}

fn check_positive_definite(key: &'static str, a: &DMatrix<f64>) -> Fallible<()> {
    check_symmetric(key, a)?;
    match Cholesky::new(a, key) {
        Ok(_) => Ok(()),
        Err(EstimationError::NotPositiveDefinite { index, pivot, .. }) => Err(problem(
            key,
            None,
            format!(
                "must be positive definite, but its Cholesky factorization fails at pivot \
                 {index} ({pivot:e})"
            ),
        )),
        Err(e) => Err(problem(
            key,
            None,
            format!("must be positive definite ({e})"),
        )),
    }
}

fn check_positive_semidefinite(key: &'static str, a: &DMatrix<f64>) -> Fallible<()> {
    check_symmetric(key, a)?;
    let sym = (a + a.transpose()) * 0.5;
    let min = sym.symmetric_eigenvalues().min();
    let tolerance = a.nrows() as f64 * f64::EPSILON * a.amax();
    if min < -tolerance {
        return Err(problem(
            key,
            None,
            format!("must be positive semi-definite: its smallest eigenvalue is {min:e}"),
        ));
    }
    Ok(())
}

fn required<'a>(object: &'a Map<String, Value>, key: &'static str) -> Fallible<&'a Value> {
    object
        .get(key)
        .ok_or_else(|| problem(key, None, "is required but missing"))
}

impl Problem {
    /// Reads and validates a problem file.
    pub fn read(path: &Path) -> Fallible<Self> {
        let text = std::fs::read_to_string(path).map_err(|source| CliError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse(&text, path)
    }

    /// Parses and validates the text of a problem file (`path` is used in messages).
    pub fn parse(text: &str, path: &Path) -> Fallible<Self> {
        let value: Value =
            serde_json::from_str(&quote_non_finite(text)).map_err(|source| CliError::Json {
                path: path.to_path_buf(),
                line: source.line(),
                column: source.column(),
                source,
            })?;
        Self::from_value(&value)
    }

    /// Validates a parsed problem.
    pub fn from_value(value: &Value) -> Fallible<Self> {
        let Some(object) = value.as_object() else {
            return Err(problem(
                "(top level)",
                None,
                format!(
                    "must be an object with keys {KEYS:?}, found {}",
                    kind(value)
                ),
            ));
        };
        if let Some(unknown) = object.keys().find(|k| !KEYS.contains(&k.as_str())) {
            return Err(CliError::Problem {
                key: "(top level)",
                step: None,
                reason: format!("unknown key `{unknown}` (allowed: {})", KEYS.join(", ")),
            });
        }
        let x0 = vector(required(object, "x0")?, "x0", None, None)?;
        let n = x0.len();
        if n == 0 {
            return Err(problem("x0", None, "must have at least one element"));
        }
        let nn = format!("(n = {n}, the length of `x0`)");
        let f = matrix(required(object, "F")?, "F", Some(n), Some(n), &nn)?;
        let q = matrix(required(object, "Q")?, "Q", Some(n), Some(n), &nn)?;
        check_positive_semidefinite("Q", &q)?;
        let p0 = matrix(required(object, "P0")?, "P0", Some(n), Some(n), &nn)?;
        check_positive_definite("P0", &p0)?;
        let h = matrix(required(object, "H")?, "H", None, Some(n), &nn)?;
        let m = h.nrows();
        let mm = format!("(m = {m}, the number of rows of `H`)");
        let r = matrix(required(object, "R")?, "R", Some(m), Some(m), &mm)?;
        check_positive_definite("R", &r)?;

        let z_steps = array(
            required(object, "z")?,
            "z",
            None,
            "the value (one entry per step)",
        )?;
        let z = z_steps
            .iter()
            .enumerate()
            .map(|(k, zk)| match zk {
                Value::Null => Ok(None),
                _ => vector(zk, "z", Some(k), Some(m)).map(Some),
            })
            .collect::<Fallible<Vec<_>>>()?;

        let input = match (object.get("B"), object.get("u")) {
            (None, None) => None,
            (None, Some(_)) => return Err(problem("u", None, "is given but `B` is missing")),
            (Some(_), None) => return Err(problem("u", None, "is required when `B` is given")),
            (Some(b), Some(u)) => {
                let b = matrix(b, "B", Some(n), None, &nn)?;
                let p = b.ncols();
                let u_steps = array(u, "u", None, "the value (one entry per step)")?;
                if u_steps.len() != z.len() {
                    return Err(problem(
                        "u",
                        None,
                        format!(
                            "must have one entry per step ({}, the length of `z`), found {}",
                            z.len(),
                            u_steps.len()
                        ),
                    ));
                }
                let u = u_steps
                    .iter()
                    .enumerate()
                    .map(|(k, uk)| vector(uk, "u", Some(k), Some(p)))
                    .collect::<Fallible<Vec<_>>>()?;
                Some((b, u))
            }
        };
        Ok(Self {
            f,
            q,
            h,
            r,
            x0,
            p0,
            input,
            z,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn base() -> Value {
        json!({
            "F": [[1.0, 1.0], [0.0, 1.0]],
            "Q": [[0.0, 0.0], [0.0, 0.01]],
            "H": [[1.0, 0.0]],
            "R": [[0.25]],
            "x0": [0.0, 1.0],
            "P0": [[1.0, 0.0], [0.0, 1.0]],
            "z": [[1.1], null, [2.9]]
        })
    }

    fn error(v: &Value) -> (String, Option<usize>, String) {
        match Problem::from_value(v) {
            Err(CliError::Problem { key, step, reason }) => (key.to_string(), step, reason),
            other => panic!("expected a problem error, got {other:?}"),
        }
    }

    #[test]
    fn reads_a_valid_problem_row_major() {
        let mut v = base();
        v["F"] = json!([[1.0, 2.0], [3.0, 4.0]]);
        let p = Problem::from_value(&v).unwrap();
        assert_eq!(p.f[(0, 1)], 2.0);
        assert_eq!(p.f[(1, 0)], 3.0);
        assert_eq!(p.z.len(), 3);
        assert!(p.z[1].is_none());
        assert!(p.input.is_none());
    }

    #[test]
    fn every_defect_names_its_key_and_step() {
        let cases: Vec<(&str, Value, &str, Option<usize>)> = vec![
            ("F", json!([[1.0, 1.0]]), "F", None),
            ("H", json!([[1.0, 0.0, 0.0]]), "H", None),
            ("R", json!([[-1.0]]), "R", None),
            ("P0", json!([[1.0, 2.0], [2.0, 1.0]]), "P0", None),
            ("P0", json!([[1.0, 0.5], [0.0, 1.0]]), "P0", None),
            ("Q", json!([[-1.0, 0.0], [0.0, 0.0]]), "Q", None),
            ("z", json!([[1.0], [1.0, 2.0]]), "z", Some(1)),
            ("z", json!([[1.0], null, ["NaN"]]), "z", Some(2)),
            ("x0", json!([0.0, "Infinity"]), "x0", None),
            ("B", json!([[1.0], [0.0]]), "u", None),
        ];
        for (key, value, want_key, want_step) in cases {
            let mut v = base();
            v[key] = value;
            let (got_key, got_step, reason) = error(&v);
            assert_eq!(
                (got_key.as_str(), got_step),
                (want_key, want_step),
                "{reason}"
            );
        }
        let mut v = base();
        v["B"] = json!([[1.0], [0.0]]);
        v["u"] = json!([[0.0], [0.0], [0.0, 1.0]]);
        assert_eq!(error(&v).1, Some(2));
        v["u"] = json!([[0.0]]);
        assert_eq!(error(&v).0, "u");
        let mut v = base();
        v.as_object_mut().unwrap().remove("R");
        assert_eq!(error(&v).0, "R");
        let mut v = base();
        v["p0"] = json!(1);
        assert!(error(&v).2.contains("p0"));
    }
}
