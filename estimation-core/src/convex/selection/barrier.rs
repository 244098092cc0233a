//! The D- and A-optimal relaxations by a log-barrier Newton method (Joshi & Boyd 2009, §III;
//! Boyd & Vandenberghe, *Convex Optimization*, §11.3).
//!
//! With `φ = −score` (convex), the barrier problem for parameter `t` is
//! $$ \min_z\; t\,\varphi(z) - \sum_i \ln z_i - \sum_i \ln(1 - z_i) \quad\text{s.t.}\quad \mathbf 1^\top z = k , $$
//! solved by Newton steps on the equality-constrained problem. At its minimizer `z(t)` the
//! relaxed optimum is at most `2m/t` better than `φ(z(t))` (the duality gap of the central
//! path, B&V eq. 11.6), which gives the certified bound.
//!
//! Derivatives with `W = F(z)⁻¹`, `A_i = H_iᵀR_i⁻¹H_i`:
//! - D: `φ = −ln det F`, `∂φ/∂z_i = −tr(W A_i)`, `∂²φ/∂z_i∂z_j = tr(W A_i W A_j)`;
//! - A: `φ = tr W`, `∂φ/∂z_i = −tr(W A_i W)`, `∂²φ/∂z_i∂z_j = 2 tr(W A_i W A_j W)`.

use super::{Criterion, Relaxation, SelectionProblem};
use crate::convex::ConvexError;
use crate::linalg::Cholesky;
use nalgebra::{DMatrix, DVector, Dyn};

/// `φ(z)`, its gradient and Hessian; `None` if `F(z)` is not positive definite.
pub(super) fn derivatives(
    problem: &SelectionProblem,
    criterion: Criterion,
    z: &DVector<f64>,
) -> Option<(f64, DVector<f64>, DMatrix<f64>)> {
    let f = problem.weighted_information(z);
    let n = f.nrows();
    let chol = Cholesky::<f64, Dyn>::new(&f, "information").ok()?;
    let mut w = DMatrix::identity(n, n);
    chol.solve_mut(&mut w);
    let m = problem.candidates();
    let dot_transposed = |a: &DMatrix<f64>, b: &DMatrix<f64>| a.dot(&b.transpose());
    let mut g = DVector::zeros(m);
    let mut h = DMatrix::zeros(m, m);
    let phi = match criterion {
        Criterion::DOptimal => {
            let b: Vec<DMatrix<f64>> = (0..m).map(|i| &w * problem.information(i)).collect();
            for i in 0..m {
                g[i] = -b[i].trace();
                for j in 0..=i {
                    h[(i, j)] = dot_transposed(&b[i], &b[j]);
                    h[(j, i)] = h[(i, j)];
                }
            }
            -chol.ln_determinant()
        }
        Criterion::AOptimal | Criterion::EOptimal => {
            let d: Vec<DMatrix<f64>> = (0..m).map(|j| problem.information(j) * &w).collect();
            let c: Vec<DMatrix<f64>> = d.iter().map(|dj| &w * dj).collect();
            for i in 0..m {
                g[i] = -c[i].trace();
                for j in 0..=i {
                    h[(i, j)] = 2.0 * dot_transposed(&c[i], &d[j]);
                    h[(j, i)] = h[(i, j)];
                }
            }
            w.trace()
        }
    };
    Some((phi, g, h))
}

/// The barrier objective `t φ(z) − Σ ln z − Σ ln(1−z)`, its gradient and Hessian.
fn barrier(
    problem: &SelectionProblem,
    criterion: Criterion,
    t: f64,
    z: &DVector<f64>,
) -> Option<(f64, DVector<f64>, DMatrix<f64>)> {
    if z.iter().any(|&zi| !(zi > 0.0 && zi < 1.0)) {
        return None;
    }
    let (phi, g, h) = derivatives(problem, criterion, z)?;
    let mut value = t * phi;
    let mut grad = g * t;
    let mut hess = h * t;
    for i in 0..z.len() {
        let (a, b) = (z[i], 1.0 - z[i]);
        value -= a.ln() + b.ln();
        grad[i] += -1.0 / a + 1.0 / b;
        hess[(i, i)] += 1.0 / (a * a) + 1.0 / (b * b);
    }
    Some((value, grad, hess))
}

const NEWTON_ITERATIONS: usize = 100;

/// Minimizes the barrier objective for one `t` from `z`; returns the squared Newton
/// decrement at the end.
fn center(
    problem: &SelectionProblem,
    criterion: Criterion,
    t: f64,
    z: &mut DVector<f64>,
) -> Result<f64, ConvexError> {
    let not_converged = |residual| ConvexError::NotConverged {
        method: "barrier Newton centering",
        iterations: NEWTON_ITERATIONS,
        residual,
    };
    let mut decrement = f64::INFINITY;
    for _ in 0..NEWTON_ITERATIONS {
        let (value, grad, hess) =
            barrier(problem, criterion, t, z).ok_or_else(|| not_converged(f64::NAN))?;
        let chol = Cholesky::<f64, Dyn>::new(&hess, "barrier Hessian")?;
        // KKT system [H 1; 1ᵀ 0][dz; ν] = [−g; 0] by elimination of ν
        let mut h_inv_g = grad.clone();
        chol.solve_mut(&mut h_inv_g);
        let mut h_inv_1 = DVector::from_element(z.len(), 1.0);
        chol.solve_mut(&mut h_inv_1);
        let nu = -h_inv_g.sum() / h_inv_1.sum();
        let dz = -(h_inv_g + h_inv_1 * nu);
        decrement = -grad.dot(&dz);
        if decrement / 2.0 <= 1e-11 {
            return Ok(decrement.max(0.0));
        }
        // backtracking line search (B&V Algorithm 9.2, α = 0.25, β = 0.5)
        let mut step = 1.0;
        loop {
            let trial = &*z + &dz * step;
            if let Some((v, _, _)) = barrier(problem, criterion, t, &trial)
                && v <= value - 0.25 * step * decrement
            {
                *z = trial;
                break;
            }
            step *= 0.5;
            if step < 1e-16 {
                // no progress possible at this precision: the point is as central as f64 allows
                return Ok(decrement.max(0.0));
            }
        }
    }
    // round-off limits the decrement at large t; the bound includes it, so a small one is
    // accepted
    if decrement <= 1e-6 {
        return Ok(decrement.max(0.0));
    }
    Err(not_converged(decrement))
}

/// Solves the relaxation by the barrier method.
pub(super) fn solve(
    problem: &SelectionProblem,
    criterion: Criterion,
) -> Result<Relaxation, ConvexError> {
    let m = problem.candidates();
    let mut z = DVector::from_element(m, problem.count() as f64 / m as f64);
    let inequalities = 2.0 * m as f64;
    let mut t = 1.0;
    let mut last: Option<Relaxation> = None;
    loop {
        let decrement = match (center(problem, criterion, t, &mut z), last.take()) {
            (Ok(d), _) => d,
            // round-off stalls the centering at a large t on ill-conditioned problems: the
            // last completed centering still certifies its (looser) bound
            (Err(ConvexError::NotConverged { .. }), Some(previous)) => return Ok(previous),
            (Err(e), _) => return Err(e),
        };
        let score =
            SelectionProblem::score_information(criterion, &problem.weighted_information(&z));
        let slack = (inequalities + decrement) / t;
        let relaxation = Relaxation {
            weights: z.clone(),
            score,
            bound: score + slack,
        };
        if slack <= 1e-8 * (1.0 + score.abs()) {
            return Ok(relaxation);
        }
        last = Some(relaxation);
        t *= 10.0;
    }
}
