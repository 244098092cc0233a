//! `nav lkf` on the example problem: the output format, covariance symmetry, agreement with
//! a direct run of the library filter, gating, and `--output`.

use crate::common;

use common::{example_path, matrix, nav, records, stderr, stdout, vector};
use estimation_core::Real;
use estimation_core::filter::{CovarianceForm, Filter, Gate, Kalman};
use nalgebra::{DMatrix, DVector, Dyn};
use serde_json::Value;

fn example() -> Value {
    serde_json::from_str(&std::fs::read_to_string(example_path()).unwrap()).unwrap()
}

/// Runs the example directly through the library: predict `x = F x + B u`, then update.
fn direct_run<T: Real>(form: CovarianceForm) -> Vec<(DVector<T>, DMatrix<T>)> {
    let p = example();
    let narrow = |m: DMatrix<f64>| m.map(T::of);
    let (f, q, h, r, b) = (
        narrow(matrix(&p["F"])),
        narrow(matrix(&p["Q"])),
        narrow(matrix(&p["H"])),
        narrow(matrix(&p["R"])),
        narrow(matrix(&p["B"])),
    );
    let x0 = vector(&p["x0"]).map(T::of);
    let mut filter: Kalman<T, Dyn, CovarianceForm> =
        Kalman::new(x0, narrow(matrix(&p["P0"])), form).unwrap();
    let zs = p["z"].as_array().unwrap();
    let us = p["u"].as_array().unwrap();
    zs.iter()
        .zip(us)
        .map(|(z, u)| {
            let x_pred = &f * filter.state() + &b * vector(u).map(T::of);
            filter.propagate(x_pred, &f, &q).unwrap();
            if !z.is_null() {
                let nu = vector(z).map(T::of) - &h * filter.state();
                filter.correct(&nu, &h, &r, Gate::None).unwrap();
            }
            (filter.state().clone(), filter.covariance())
        })
        .collect()
}

fn max_relative_difference(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs() / scale))
}

fn run_and_compare<T: Real>(filter: &str, form: CovarianceForm, precision: &str, tol: f64) {
    let out = nav(&[
        "lkf",
        example_path().to_str().unwrap(),
        "--filter",
        filter,
        "--precision",
        precision,
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let lines = records(&stdout(&out));
    let problem = example();
    let zs = problem["z"].as_array().unwrap();
    assert_eq!(lines.len(), zs.len());
    let direct = direct_run::<T>(form);
    for (k, (line, (x, p))) in lines.iter().zip(&direct).enumerate() {
        let object = line.as_object().unwrap();
        let mut keys: Vec<_> = object.keys().map(String::as_str).collect();
        keys.sort_unstable();
        assert_eq!(keys, ["P", "gated", "health", "k", "nis", "x"]);
        assert_eq!(line["k"], k);
        assert_eq!(line["nis"].is_null(), zs[k].is_null(), "step {k}");
        assert_eq!(line["gated"], false);
        let x_cli = vector(&line["x"]);
        let p_cli = matrix(&line["P"]);
        assert_eq!((x_cli.len(), p_cli.shape()), (4, (4, 4)));
        let x_lib: Vec<f64> = x.iter().map(|v| v.to_f64_lossless()).collect();
        let p_lib: Vec<f64> = p.iter().map(|v| v.to_f64_lossless()).collect();
        assert!(
            max_relative_difference(x_cli.as_slice(), &x_lib) <= tol,
            "x at step {k}"
        );
        assert!(
            max_relative_difference(p_cli.as_slice(), &p_lib) <= tol,
            "P at step {k}"
        );
        // P symmetric to round-off, and the reported health agrees with it
        let asym = (&p_cli - p_cli.transpose()).amax();
        assert!(asym <= 64.0 * T::default_epsilon().to_f64_lossless() * p_cli.amax());
        let health = &line["health"];
        assert_eq!(health["symmetry_error"].as_f64().unwrap(), asym);
        assert_eq!(health["positive_definite"], true);
        let eig = ((&p_cli + p_cli.transpose()) * 0.5).symmetric_eigenvalues();
        let min_eig = health["min_eigenvalue"].as_f64().unwrap();
        assert!((min_eig - eig.min()).abs() <= 1e-12 * eig.max());
        let cond = health["condition_number"].as_f64().unwrap();
        assert!((cond - eig.max() / eig.min()).abs() <= 1e-9 * cond);
        let min_diag = p_cli.diagonal().min();
        assert_eq!(health["min_diagonal"].as_f64().unwrap(), min_diag);
        if form == CovarianceForm::DeVries {
            assert_eq!(asym, 0.0, "De Vries is symmetric by construction");
        }
    }
}

#[test]
fn matches_the_library_in_f64() {
    run_and_compare::<f64>("conventional", CovarianceForm::Conventional, "f64", 1e-12);
    run_and_compare::<f64>("joseph", CovarianceForm::Joseph, "f64", 1e-12);
    run_and_compare::<f64>("devries", CovarianceForm::DeVries, "f64", 1e-12);
}

#[test]
fn matches_the_library_in_f32() {
    run_and_compare::<f32>("joseph", CovarianceForm::Joseph, "f32", 1e-6);
    run_and_compare::<f32>("devries", CovarianceForm::DeVries, "f32", 1e-6);
}

#[test]
fn default_filter_is_joseph_and_output_file_equals_stdout() {
    let path = example_path();
    let default = nav(&["lkf", path.to_str().unwrap()]);
    let joseph = nav(&["lkf", path.to_str().unwrap(), "--filter", "joseph"]);
    assert!(default.status.success() && joseph.status.success());
    assert_eq!(default.stdout, joseph.stdout);
    let file = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("nav-cli-out.jsonl");
    let to_file = nav(&[
        "lkf",
        path.to_str().unwrap(),
        "--output",
        file.to_str().unwrap(),
    ]);
    assert!(to_file.status.success(), "{}", stderr(&to_file));
    assert!(to_file.stdout.is_empty());
    assert_eq!(std::fs::read(&file).unwrap(), joseph.stdout);
}

/// With a gate at probability p, a 2-dimensional measurement is rejected exactly when its NIS
/// exceeds the χ²(2) quantile, which has the closed form −2 ln(1 − p).
#[test]
fn gate_rejects_exactly_above_the_chi_square_quantile() {
    let p = 0.5;
    let threshold = -2.0 * (1.0f64 - p).ln();
    let out = nav(&[
        "lkf",
        example_path().to_str().unwrap(),
        "--gate",
        &p.to_string(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let lines = records(&stdout(&out));
    let mut gated = 0;
    for line in &lines {
        let Some(nis) = line["nis"].as_f64() else {
            assert_eq!(line["gated"], false);
            continue;
        };
        let rejected = line["gated"].as_bool().unwrap();
        assert_eq!(rejected, nis > threshold, "step {}: nis {nis}", line["k"]);
        gated += usize::from(rejected);
    }
    assert!(gated > 0, "a 50 % gate rejects some of 18 measurements");
}

/// `--consider 3` (the example's second velocity, 0-based) with the covariance and the UD
/// consider filters: the same run, and the considered state is only ever propagated.
#[test]
fn consider_runs_the_schmidt_kalman_filter_in_covariance_and_ud_form() {
    let path = example_path();
    let run = |filter: &str| {
        let out = nav(&[
            "lkf",
            path.to_str().unwrap(),
            "--filter",
            filter,
            "--consider",
            "3",
        ]);
        assert!(out.status.success(), "{}", stderr(&out));
        records(&stdout(&out))
    };
    let (joseph, ud) = (run("joseph"), run("ud"));
    let problem = example();
    let (f, b) = (matrix(&problem["F"]), matrix(&problem["B"]));
    let us = problem["u"].as_array().unwrap();
    let mut x_prev = vector(&problem["x0"]);
    let mut updated = 0;
    for (k, (j, u)) in joseph.iter().zip(&ud).enumerate() {
        let (xj, xu) = (vector(&j["x"]), vector(&u["x"]));
        assert!(max_relative_difference(xu.as_slice(), xj.as_slice()) <= 1e-12);
        let (pj, pu) = (matrix(&j["P"]), matrix(&u["P"]));
        assert!(max_relative_difference(pu.as_slice(), pj.as_slice()) <= 1e-12);
        // the considered state: the prediction F x̂ + B u, whether or not z_k was used
        let predicted = &f * &x_prev + &b * vector(&us[k]);
        assert!((xj[3] - predicted[3]).abs() <= 1e-12 * predicted[3].abs().max(1.0));
        if !j["nis"].is_null() {
            updated += 1;
            assert!(
                (xj[1] - predicted[1]).abs() > 0.0,
                "step {k}: x1 is updated"
            );
        }
        x_prev = xj;
    }
    assert!(updated > 0);
}
