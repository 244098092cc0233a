//! `nav lkf` on bad input: every error exits non-zero and names what is wrong.

use crate::common;

use common::{example_path, nav, records, stderr, stdout, write_problem};
use serde_json::{Value, json};

fn valid() -> Value {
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

/// Runs `nav lkf` on `text`; asserts failure and that stderr contains every `needle`.
fn fails_naming(name: &str, text: &str, needles: &[&str]) {
    let path = write_problem(name, text);
    let out = nav(&["lkf", path.to_str().unwrap()]);
    let err = stderr(&out);
    assert!(!out.status.success(), "{name}: expected failure");
    assert_eq!(out.status.code(), Some(1), "{name}: {err}");
    for needle in needles {
        assert!(err.contains(needle), "{name}: `{needle}` not in: {err}");
    }
}

fn with(key: &str, value: Value) -> String {
    let mut v = valid();
    v[key] = value;
    v.to_string()
}

#[test]
fn the_valid_base_problem_runs() {
    let path = write_problem("valid", &valid().to_string());
    let out = nav(&["lkf", path.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(records(&stdout(&out)).len(), 3);
}

#[test]
fn malformed_json_reports_line_and_column() {
    fails_naming("malformed", "{\n  \"F\": [[1.0, ]]\n}", &["JSON", "line 2"]);
    fails_naming("not-object", "[1, 2]", &["object"]);
}

#[test]
fn wrong_dimensions_name_the_key() {
    fails_naming(
        "h-cols",
        &with("H", json!([[1.0, 0.0, 0.0]])),
        &["`H`", "columns"],
    );
    fails_naming("f-rows", &with("F", json!([[1.0, 1.0]])), &["`F`", "rows"]);
    fails_naming(
        "r-size",
        &with("R", json!([[1.0, 0.0], [0.0, 1.0]])),
        &["`R`"],
    );
    fails_naming(
        "z-len",
        &with("z", json!([[1.0], null, [1.0, 2.0]])),
        &["`z`", "step 2"],
    );
    fails_naming(
        "missing",
        &{
            let mut v = valid();
            v.as_object_mut().unwrap().remove("Q");
            v.to_string()
        },
        &["`Q`", "missing"],
    );
}

#[test]
fn inputs_and_control_lengths_are_checked() {
    let mut v = valid();
    v["B"] = json!([[0.5], [1.0]]);
    fails_naming("u-missing", &v.to_string(), &["`u`"]);
    v["u"] = json!([[0.1], [0.2]]);
    fails_naming("u-count", &v.to_string(), &["`u`", "3"]);
    v["u"] = json!([[0.1], [0.2], [0.3, 0.4]]);
    fails_naming("u-len", &v.to_string(), &["`u`", "step 2"]);
    v["u"] = json!([[0.1], [0.2], [0.3]]);
    let path = write_problem("u-ok", &v.to_string());
    assert!(nav(&["lkf", path.to_str().unwrap()]).status.success());
}

#[test]
fn non_finite_values_name_the_key() {
    // bare NaN, as Python's json.dumps writes it
    let text = valid()
        .to_string()
        .replace("[[1.0,0.0],[0.0,1.0]]", "[[1.0,0.0],[0.0,NaN]]");
    assert!(text.contains("NaN"));
    fails_naming("nan-p0", &text, &["`P0`", "NaN", "row 1, column 1"]);
    let text = valid().to_string().replace("[2.9]", "[-Infinity]");
    fails_naming("inf-z", &text, &["`z`", "step 2"]);
    // finite in f64 but not in f32
    let path = write_problem("f32-overflow", &with("x0", json!([1e39, 0.0])));
    let out = nav(&["lkf", path.to_str().unwrap(), "--precision", "f32"]);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("`x0`"), "{}", stderr(&out));
}

#[test]
fn covariances_must_be_symmetric_positive_definite() {
    fails_naming(
        "p0-indef",
        &with("P0", json!([[1.0, 2.0], [2.0, 1.0]])),
        &["`P0`", "positive definite"],
    );
    fails_naming(
        "p0-asym",
        &with("P0", json!([[1.0, 0.5], [0.0, 1.0]])),
        &["`P0`", "symmetric"],
    );
    fails_naming(
        "r-neg",
        &with("R", json!([[-0.25]])),
        &["`R`", "positive definite"],
    );
    fails_naming(
        "q-neg",
        &with("Q", json!([[-1.0, 0.0], [0.0, 0.0]])),
        &["`Q`", "semi-definite"],
    );
}

#[test]
fn unknown_keys_and_bad_options_are_rejected() {
    fails_naming("typo", &with("p0", json!(1)), &["`p0`"]);
    let path = write_problem("valid-opts", &valid().to_string());
    let p = path.to_str().unwrap();
    let gate = nav(&["lkf", p, "--gate", "1.5"]);
    assert!(!gate.status.success());
    assert!(stderr(&gate).contains("--gate"));
    // clap rejects an unknown filter name with its usage error status
    let unknown = nav(&["lkf", p, "--filter", "kalman"]);
    assert_eq!(unknown.status.code(), Some(2));
    // the consider filter: a form that has none, an index out of range
    let conventional = nav(&["lkf", p, "--filter", "conventional", "--consider", "1"]);
    assert_eq!(conventional.status.code(), Some(1));
    assert!(stderr(&conventional).contains("--consider"));
    assert!(stderr(&conventional).contains("conventional"));
    let out_of_range = nav(&["lkf", p, "--filter", "ud", "--consider", "0,2"]);
    assert_eq!(out_of_range.status.code(), Some(1));
    assert!(stderr(&out_of_range).contains("--consider"));
    assert!(stderr(&out_of_range).contains("state index 2 is out of range"));
    assert!(stdout(&out_of_range).is_empty());
    let missing = nav(&["lkf", "/nonexistent/problem.json"]);
    assert!(!missing.status.success());
    assert!(stderr(&missing).contains("/nonexistent/problem.json"));
}

/// A step whose update fails numerically stops the run with an error naming the step; the
/// steps before it have been written.
#[test]
fn a_failing_step_is_reported_after_the_steps_before_it() {
    // the ill-conditioned problem: with δ² below the f64 round-off the innovation covariance
    // of the 2-vector update is not positive definite in floating point
    let delta = 5e-9;
    let problem = json!({
        "F": [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        "Q": [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]],
        "H": [[1.0, 1.0, 1.0], [1.0, 1.0, 1.0 + delta]],
        "R": [[delta * delta, 0.0], [0.0, delta * delta]],
        "x0": [0.0, 0.0, 0.0],
        "P0": [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        "z": [null, [1.0, 1.0]]
    });
    let path = write_problem("ill", &problem.to_string());
    let out = nav(&["lkf", path.to_str().unwrap(), "--filter", "conventional"]);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("step 1"), "{}", stderr(&out));
    let lines = records(&stdout(&out));
    assert_eq!(lines.len(), 1);
    assert_eq!(lines[0]["k"], 0);
}

/// Every filter name is accepted by the parser; the example either runs to the end or fails
/// cleanly (filters of later issues may be absent from a build).
#[test]
fn every_filter_name_runs_or_fails_cleanly() {
    for filter in ["conventional", "joseph", "devries", "sequential", "ud"] {
        let out = nav(&["lkf", example_path().to_str().unwrap(), "--filter", filter]);
        match out.status.code() {
            Some(0) => assert_eq!(records(&stdout(&out)).len(), 20, "{filter}"),
            Some(1) => assert!(out.stdout.is_empty() && !out.stderr.is_empty(), "{filter}"),
            other => panic!("{filter}: status {other:?}"),
        }
    }
}

/// A covariance positive definite in f64 but singular once rounded to f32 is rejected in
/// f32 only.
#[test]
fn positive_definiteness_is_checked_in_the_working_precision() {
    // det = 1e-10 in f64; 1 - 1e-10 rounds to 1 in f32, making P0 singular
    let text = with("P0", json!([[1.0, 0.99999999995], [0.99999999995, 1.0]]));
    let path = write_problem("p0-f32", &text);
    let p = path.to_str().unwrap();
    assert!(nav(&["lkf", p]).status.success());
    let out = nav(&["lkf", p, "--precision", "f32"]);
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains("`P0`") && stderr(&out).contains("f32"),
        "{}",
        stderr(&out)
    );
}
