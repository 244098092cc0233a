//! Helpers shared by the command-line tests: run the built `nav` binary, write problem
//! files, and read the example problem independently of the binary's own reader.

#![allow(dead_code)]

use nalgebra::{DMatrix, DVector};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The example problem shipped in the repository.
pub fn example_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/lkf/tracking.json")
}

/// Runs `nav` with `args`, stdin closed.
pub fn nav(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_nav"))
        .args(args)
        .stdin(std::process::Stdio::null())
        .output()
        .expect("the nav binary runs")
}

/// Standard output as text.
pub fn stdout(o: &Output) -> String {
    String::from_utf8(o.stdout.clone()).expect("utf-8 output")
}

/// Standard error as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8(o.stderr.clone()).expect("utf-8 error output")
}

/// Writes `text` to a fresh file in Cargo's per-test temporary directory.
pub fn write_problem(name: &str, text: &str) -> PathBuf {
    let path = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("nav-cli-{name}.json"));
    std::fs::write(&path, text).expect("temporary file written");
    path
}

/// A row-major nested array as a matrix.
pub fn matrix(v: &Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = serde_json::from_value(v.clone()).expect("matrix");
    let (r, c) = (rows.len(), rows[0].len());
    DMatrix::from_fn(r, c, |i, j| rows[i][j])
}

/// An array of numbers as a vector.
pub fn vector(v: &Value) -> DVector<f64> {
    let items: Vec<f64> = serde_json::from_value(v.clone()).expect("vector");
    DVector::from_vec(items)
}

/// The JSON lines of `nav lkf` output.
pub fn records(text: &str) -> Vec<Value> {
    text.lines()
        .map(|l| serde_json::from_str(l).expect("each line is one JSON object"))
        .collect()
}
