//! The ill-conditioned measurement problem shared by `tests/ud_ill_conditioned.rs` and
//! `examples/ill_conditioned.rs`:
//! `P0 = I₃`, `H = [[1,1,1],[1,1,1+δ]]`, `R = δ² I`, with `1 + δ² = 1` in the working
//! precision.
#![allow(dead_code)]

use estimation_core::Real;
use estimation_core::filter::{
    Conventional, CovarianceUpdate, DeVries, Filter, Gate, Joseph, JosephCongruence, Kalman,
};
use estimation_core::ud::Ud;
use nalgebra::{
    Matrix1, Matrix1x3, Matrix2, Matrix2x3, Matrix3, SymmetricEigen, Vector1, Vector2, Vector3,
};

/// The δ used in each precision: `δ² < u` (unit round-off) so `1 + δ² = 1`, while `1 + δ ≠ 1`.
pub fn delta<T: Real>() -> T {
    if T::NAME == "f32" {
        T::of(1e-4)
    } else {
        T::of(1e-9)
    }
}

/// The problem in precision `T`: `(P0, H, R)`.
pub fn problem<T: Real>() -> (Matrix3<T>, Matrix2x3<T>, Matrix2<T>) {
    let d = delta::<T>();
    let one = T::one();
    let h = Matrix2x3::new(one, one, one, one, one, one + d);
    let r = Matrix2::identity() * (d * d);
    (Matrix3::identity(), h, r)
}

/// The exact posterior of the problem *as stored* in precision `T` (`e = fl(1+δ) − 1`,
/// `r = fl(δ²)`), from the closed form of `(I + HᵀH/r)⁻¹` (derived symbolically; every term
/// is positive, so evaluating it in f64 is accurate to a few ulps of f64).
pub fn exact_posterior<T: Real>() -> Matrix3<f64> {
    let (_, h, r) = problem::<T>();
    let e = h[(1, 2)].to_f64_lossless() - 1.0; // exact: Sterbenz
    let r = r[(0, 0)].to_f64_lossless();
    let den = e * e * r + 2.0 * e * e + 2.0 * e * r + r * r + 6.0 * r;
    let p00 = (e * e * r + e * e + 2.0 * e * r + r * r + 4.0 * r) / den;
    let p01 = -(e * e + 2.0 * r) / den;
    let p02 = -r * (e + 2.0) / den;
    let p22 = r * (r + 4.0) / den;
    Matrix3::new(p00, p01, p02, p01, p00, p02, p02, p02, p22)
}

/// What a form did to `P`.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// The update returned an error (its message).
    Error(String),
    /// A negative diagonal element of `P`.
    NegativeDiagonal,
    /// Non-negative diagonal, but a negative eigenvalue beyond the round-off level
    /// `3 ε ‖P‖` of the working precision.
    NegativeEigenvalue,
    /// Positive semi-definite to round-off.
    SemiDefinite,
}

/// One row of the table.
#[derive(Debug, Clone)]
pub struct Row {
    /// "conventional", "joseph", "devries", "ud".
    pub form: &'static str,
    /// "batch" or "sequential".
    pub mode: &'static str,
    /// "f32" or "f64".
    pub precision: &'static str,
    /// What happened.
    pub outcome: Outcome,
    /// `P` (as f64) when there was one.
    pub p: Option<Matrix3<f64>>,
    /// Smallest eigenvalue of the symmetric part of `P`.
    pub min_eigenvalue: f64,
    /// Smallest diagonal element.
    pub min_diagonal: f64,
    /// `‖P − P_exact‖_F / ‖P_exact‖_F`.
    pub relative_error: f64,
    /// `max |P_ij − P_ji|`.
    pub asymmetry: f64,
}

fn classify<T: Real>(form: &'static str, mode: &'static str, p: Result<Matrix3<T>, String>) -> Row {
    let exact = exact_posterior::<T>();
    match p {
        Err(e) => Row {
            form,
            mode,
            precision: T::NAME,
            outcome: Outcome::Error(e),
            p: None,
            min_eigenvalue: f64::NAN,
            min_diagonal: f64::NAN,
            relative_error: f64::NAN,
            asymmetry: f64::NAN,
        },
        Ok(p) => {
            let p64 = p.map(|v| v.to_f64_lossless());
            let sym = (p64 + p64.transpose()) * 0.5;
            let min_eigenvalue = SymmetricEigen::new(sym).eigenvalues.min();
            let min_diagonal = p64.diagonal().min();
            let eps = T::default_epsilon().to_f64_lossless();
            let outcome = if min_diagonal < 0.0 {
                Outcome::NegativeDiagonal
            } else if min_eigenvalue < -3.0 * eps * sym.norm() {
                Outcome::NegativeEigenvalue
            } else {
                Outcome::SemiDefinite
            };
            Row {
                form,
                mode,
                precision: T::NAME,
                outcome,
                p: Some(p64),
                min_eigenvalue,
                min_diagonal,
                relative_error: (p64 - exact).norm() / exact.norm(),
                asymmetry: (p64 - p64.transpose()).amax(),
            }
        }
    }
}

fn batch_kalman<T: Real, F: CovarianceUpdate>(form: F) -> Result<Matrix3<T>, String> {
    let (p0, h, r) = problem::<T>();
    let mut f = Kalman::new(Vector3::zeros(), p0, form).map_err(|e| e.to_string())?;
    f.correct(&Vector2::zeros(), &h, &r, Gate::None)
        .map_err(|e| e.to_string())?;
    Ok(f.covariance())
}

fn sequential<T: Real, Fi: Filter<T, nalgebra::U3>>(mut f: Fi) -> Result<Matrix3<T>, String> {
    let (_, h, r) = problem::<T>();
    for i in 0..2 {
        let hi = Matrix1x3::from_row_slice(&[h[(i, 0)], h[(i, 1)], h[(i, 2)]]);
        let ri = Matrix1::new(r[(i, i)]);
        f.correct(&Vector1::zeros(), &hi, &ri, Gate::None)
            .map_err(|e| e.to_string())?;
    }
    Ok(f.covariance())
}

fn batch_ud<T: Real>() -> Result<Matrix3<T>, String> {
    let (p0, h, r) = problem::<T>();
    let mut f = Ud::new(Vector3::zeros(), p0).map_err(|e| e.to_string())?;
    f.correct(&Vector2::zeros(), &h, &r, Gate::None)
        .map_err(|e| e.to_string())?;
    Ok(f.covariance())
}

fn seq_kalman<T: Real, F: CovarianceUpdate>(form: F) -> Result<Matrix3<T>, String> {
    let f = Kalman::new(Vector3::zeros(), Matrix3::identity(), form).map_err(|e| e.to_string())?;
    sequential(f)
}

/// Every form, batch and sequential, in precision `T`.
pub fn table<T: Real>() -> Vec<Row> {
    let p0 = Matrix3::<T>::identity();
    let x0 = Vector3::<T>::zeros();
    vec![
        classify::<T>("conventional", "batch", batch_kalman::<T, _>(Conventional)),
        classify::<T>("joseph", "batch", batch_kalman::<T, _>(Joseph)),
        classify::<T>(
            "joseph-congruence",
            "batch",
            batch_kalman::<T, _>(JosephCongruence),
        ),
        classify::<T>("devries", "batch", batch_kalman::<T, _>(DeVries)),
        classify::<T>("ud", "batch", batch_ud::<T>()),
        classify::<T>(
            "conventional",
            "sequential",
            seq_kalman::<T, _>(Conventional),
        ),
        classify::<T>("joseph", "sequential", seq_kalman::<T, _>(Joseph)),
        classify::<T>(
            "joseph-congruence",
            "sequential",
            seq_kalman::<T, _>(JosephCongruence),
        ),
        classify::<T>("devries", "sequential", seq_kalman::<T, _>(DeVries)),
        classify::<T>(
            "ud",
            "sequential",
            Ud::new(x0, p0)
                .map_err(|e| e.to_string())
                .and_then(sequential),
        ),
    ]
}

/// The table as Markdown.
pub fn markdown(rows: &[Row]) -> String {
    let mut s = String::from(
        "| precision | form | processing | outcome | min eigenvalue | min diagonal | rel. error ‖P−P*‖/‖P*‖ | asymmetry |\n|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        let outcome = match &r.outcome {
            Outcome::Error(e) => format!("error: {e}"),
            Outcome::NegativeDiagonal => "negative diagonal".into(),
            Outcome::NegativeEigenvalue => "negative eigenvalue".into(),
            Outcome::SemiDefinite => "PSD".into(),
        };
        s += &format!(
            "| {} | {} | {} | {} | {:.3e} | {:.3e} | {:.3e} | {:.1e} |\n",
            r.precision,
            r.form,
            r.mode,
            outcome,
            r.min_eigenvalue,
            r.min_diagonal,
            r.relative_error,
            r.asymmetry
        );
    }
    s
}

/// The seeded generator of the library's test problems (splitmix64, Box–Muller normals).
pub use estimation_core::random::SplitMix64 as Rng;
pub mod long_run;
