//! `nav select-sensors` and `nav identify-noise` on `nav lkf` problem files: the JSON output
//! against the library (exhaustive search) and against the noise a simulation used.

use crate::common;

use common::{matrix, nav, stderr, stdout, write_problem};
use estimation_core::convex::selection::{Candidate, Criterion, SelectionProblem, exhaustive};
use nalgebra::{DMatrix, DVector};
use rand::{SeedableRng, rngs::StdRng};
use rand_distr::{Distribution, StandardNormal};
use serde_json::{Value, json};

fn rows(m: &DMatrix<f64>) -> Value {
    Value::Array(
        m.row_iter()
            .map(|r| json!(r.iter().copied().collect::<Vec<_>>()))
            .collect(),
    )
}

/// Three states, six scalar position-like sensors of different quality.
fn selection_problem_file() -> (std::path::PathBuf, DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let h = DMatrix::from_row_slice(
        6,
        3,
        &[
            1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 0.0, 0.0, 1.0, -1.0, 0.5, 0.5,
            0.5,
        ],
    );
    let r = DMatrix::from_diagonal(&DVector::from_vec(vec![1.0, 4.0, 0.25, 0.5, 2.0, 0.1]));
    let p0 = DMatrix::identity(3, 3) * 9.0;
    let text = json!({
        "F": rows(&DMatrix::identity(3, 3)), "Q": rows(&(DMatrix::identity(3, 3) * 0.01)),
        "H": rows(&h), "R": rows(&r), "x0": [0.0, 0.0, 0.0], "P0": rows(&p0),
        "z": [[0.0, 0.0, 0.0, 0.0, 0.0, 0.0]]
    });
    let path = write_problem("select-sensors", &text.to_string());
    (path, h, r, p0)
}

#[test]
fn select_sensors_finds_the_exhaustive_optimum_and_reports_a_valid_bound() {
    let (path, h, r, p0) = selection_problem_file();
    let candidates: Vec<Candidate> = (0..6)
        .map(|i| Candidate {
            h: h.rows(i, 1).into_owned(),
            r: DMatrix::from_element(1, 1, r[(i, i)]),
        })
        .collect();
    for (flag, criterion) in [
        ("d", Criterion::DOptimal),
        ("a", Criterion::AOptimal),
        ("e", Criterion::EOptimal),
    ] {
        let out = nav(&[
            "select-sensors",
            path.to_str().unwrap(),
            "--count",
            "2",
            "--criterion",
            flag,
        ]);
        assert!(out.status.success(), "{}", stderr(&out));
        let v: Value = serde_json::from_str(&stdout(&out)).unwrap();
        let problem = SelectionProblem::new(&p0, &candidates, 2).unwrap();
        let (best_set, best) = exhaustive(&problem, criterion, 1e6).unwrap();
        let chosen: Vec<usize> = serde_json::from_value(v["chosen"].clone()).unwrap();
        let score = v["score"].as_f64().unwrap();
        if flag == "e" {
            // E-optimal: the worst-direction score has ties and the local search is not
            // exact (81/100 optimal in the book's study); never above the optimum
            assert!(
                score <= best + 1e-9 * (1.0 + best.abs()),
                "{flag}: {score} > {best}"
            );
        } else {
            assert_eq!(chosen, best_set, "{flag}");
            assert!((score - best).abs() < 1e-12 * (1.0 + best.abs()));
        }
        assert!(v["bound"].as_f64().unwrap() >= best - 1e-9);
        assert!(v["gap"].as_f64().unwrap() >= -1e-9);
        assert_eq!(v["candidates"].as_array().unwrap().len(), 6);
    }
}

#[test]
fn select_sensors_rejects_a_bad_count() {
    let (path, ..) = selection_problem_file();
    let out = nav(&["select-sensors", path.to_str().unwrap(), "--count", "7"]);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("--count"), "{}", stderr(&out));
}

/// A scalar random walk observed in noise, simulated with known q and r.
fn noise_problem_file(steps: usize, with_gap: bool) -> std::path::PathBuf {
    let (q, r) = (0.3f64, 2.0f64);
    let mut rng = StdRng::seed_from_u64(9);
    let mut x = 0.0;
    let mut z: Vec<Value> = (0..steps)
        .map(|_| {
            let w: f64 = StandardNormal.sample(&mut rng);
            let v: f64 = StandardNormal.sample(&mut rng);
            x = 0.95 * x + q.sqrt() * w;
            json!([x + r.sqrt() * v])
        })
        .collect();
    if with_gap {
        z[10] = Value::Null;
    }
    let text = json!({
        "F": [[0.95]], "Q": [[1.0]], "H": [[1.0]], "R": [[1.0]],
        "x0": [0.0], "P0": [[1.0]], "z": z
    });
    write_problem(&format!("identify-noise-{with_gap}"), &text.to_string())
}

#[test]
fn identify_noise_recovers_the_simulated_covariances() {
    let path = noise_problem_file(20_000, false);
    let out = nav(&["identify-noise", path.to_str().unwrap(), "--lags", "10"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v: Value = serde_json::from_str(&stdout(&out)).unwrap();
    let q = matrix(&v["Q"])[(0, 0)];
    let r = matrix(&v["R"])[(0, 0)];
    assert!((q - 0.3).abs() < 0.1 * 0.3, "q = {q}");
    assert!((r - 2.0).abs() < 0.1 * 2.0, "r = {r}");
    assert_eq!(v["samples"].as_u64(), Some(20_000 - 50));
}

#[test]
fn identify_noise_needs_every_measurement() {
    let path = noise_problem_file(500, true);
    let out = nav(&["identify-noise", path.to_str().unwrap()]);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("step 10"), "{}", stderr(&out));
}
