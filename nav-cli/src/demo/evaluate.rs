//! Running one scenario through one filter in one precision, and the figures of merit.

use super::scenario::Scenario;
use crate::error::CliError;
use crate::filters::build;
use crate::health::{Health, widen};
use estimation_core::Real;
use estimation_core::filter::FilterKind;
use estimation_core::filter::Gate;
use estimation_core::linalg::Cholesky;
use nalgebra::{DMatrix, DVector};
use std::time::{Duration, Instant};

/// The figures of one (scenario, filter, precision) combination.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// The number of steps completed (all runs).
    pub steps: usize,
    /// `sqrt(mean ‖x̂ − x‖²)` over every step of every run.
    pub rms_error: f64,
    /// Mean NEES `(x̂ − x)ᵀ P⁻¹ (x̂ − x)`, or `None` if some `P` is not positive definite.
    pub mean_nees: Option<f64>,
    /// The smallest eigenvalue of `P` over every step.
    pub min_eigenvalue: f64,
    /// The largest `|P_ij − P_ji|` over every step.
    pub symmetry_error: f64,
    /// Mean wall-clock time of one step (prediction and all updates).
    pub time_per_step: Duration,
    /// The first failure, if the filter stopped (figures then cover the steps before it).
    pub failure: Option<String>,
}

fn narrow<T: Real>(m: &DMatrix<f64>) -> DMatrix<T> {
    m.map(T::of)
}

fn narrow_vector<T: Real>(v: &DVector<f64>) -> DVector<T> {
    v.map(T::of)
}

/// NEES of error `e` with covariance `p`, `None` when `p` is not positive definite.
fn nees(e: &DVector<f64>, p: &DMatrix<f64>) -> Option<f64> {
    let sym = (p + p.transpose()) * 0.5;
    let chol = Cholesky::new(&sym, "covariance P").ok()?;
    let mut w = e.clone();
    chol.solve_mut(&mut w);
    Some(e.dot(&w))
}

/// Runs `scenario` through filter `choice` in precision `T`.
pub fn evaluate<T: Real>(scenario: &Scenario, choice: FilterKind) -> Result<Outcome, CliError> {
    let f = narrow::<T>(&scenario.f);
    let q = narrow::<T>(&scenario.q);
    let updates: Vec<_> = scenario
        .updates
        .iter()
        .map(|u| (narrow::<T>(&u.h), narrow::<T>(&u.r)))
        .collect();
    let (mut sq_error, mut nees_sum, mut count) = (0.0, Some(0.0), 0usize);
    let (mut min_eigenvalue, mut symmetry_error) = (f64::INFINITY, 0.0f64);
    let mut elapsed = Duration::ZERO;
    let mut failure = None;
    'runs: for (run_index, run) in scenario.runs.iter().enumerate() {
        let x0 = narrow_vector::<T>(&scenario.x0);
        let p0 = narrow::<T>(&scenario.p0);
        let mut filter = build::<T>(choice, x0, p0)?;
        for (k, (truth, zs)) in run.truth.iter().zip(&run.z).enumerate() {
            let zs: Vec<DVector<T>> = zs.iter().map(narrow_vector::<T>).collect();
            let start = Instant::now();
            let x_pred = &f * filter.estimate();
            let mut result = filter
                .time_update(x_pred, &f, &q)
                .map_err(|e| ("predict".to_string(), e));
            for (j, (z, (h, r))) in zs.iter().zip(&updates).enumerate() {
                if result.is_err() {
                    break;
                }
                let innovation = z - h * filter.estimate();
                result = filter
                    .measurement_update(&innovation, h, r, Gate::None)
                    .map(|_| ())
                    .map_err(|e| (format!("update {j}"), e));
            }
            elapsed += start.elapsed();
            if let Err((stage, e)) = result {
                failure = Some(format!("failed at run {run_index}, step {k}, {stage}: {e}"));
                break 'runs;
            }
            let p = filter.covariance_matrix();
            let health = Health::of(&p);
            min_eigenvalue = min_eigenvalue.min(health.min_eigenvalue);
            symmetry_error = symmetry_error.max(health.symmetry_error);
            let e = filter.estimate().map(|v| v.to_f64_lossless()) - truth;
            sq_error += e.norm_squared();
            nees_sum = nees_sum.zip(nees(&e, &widen(&p))).map(|(s, v)| s + v);
            count += 1;
        }
    }
    let steps = count.max(1) as f64;
    Ok(Outcome {
        steps: count,
        rms_error: (sq_error / steps).sqrt(),
        mean_nees: nees_sum.map(|s| s / steps),
        min_eigenvalue,
        symmetry_error,
        time_per_step: elapsed / (count + usize::from(failure.is_some())).max(1) as u32,
        failure,
    })
}
