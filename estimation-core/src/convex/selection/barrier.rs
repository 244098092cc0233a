//! The D- and A-optimal relaxations by a log-barrier Newton method (Joshi & Boyd 2009, §III;
//! Boyd & Vandenberghe, *Convex Optimization*, §11.3).
//!
//! With `φ = −score` (convex), the barrier problem for parameter `t` is
//! $$ \min_z\; t\,\varphi(z) - \sum_i \ln z_i - \sum_i \ln(1 - z_i) \quad\text{s.t.}\quad \mathbf 1^\top z = k , $$
//! solved by Newton steps on the equality-constrained problem; `t` grows tenfold per
//! centering until the central-path gap `2m/t` (B&V eq. 11.6) is below the tolerance.
//!
//! **Certificate.** The bound does not rely on exact centering: the score `ψ = −φ` is
//! concave, so for every feasible `z` and every feasible `z'`,
//! `ψ(z') ≤ ψ(z) + ∇ψ(z)ᵀ(z' − z)`; the maximum of the right side over the relaxed set
//! (`0 ≤ z' ≤ 1`, `Σ z' = k`) puts `z'` on the `k` largest gradient entries. Hence
//! $$ \psi^\star \le \psi(z) + \sum_{\text{k largest}} \partial_i\psi(z) - \nabla\psi(z)^\top z , $$
//! the linearization (Frank–Wolfe) gap, valid at any iterate.
//!
//! **Stopping.** A centering ends when half the squared Newton decrement `λ²/2` (the
//! predicted decrease) is below `10⁻¹⁰` or below the round-off of the barrier value (`64 ε`
//! times the magnitude of its terms, `t|φ| + |Σ ln|`): past that the line search compares
//! numbers that differ only in round-off. The old absolute rule (`λ²/2 ≤ 10⁻¹¹`) sat below
//! that floor on the `static` INS schedules (ZUPT at every epoch: many nearly equal
//! rank-deficient candidates; `|t φ| ≈ 10⁴` at `t = 10²`, `10⁸` at `t = 10⁶`), so Newton
//! ran into its iteration cap at every such `t`, each step with a full-Hessian line search
//! (book, convex-tools chapter). A centering stopped by a Newton
//! system that lost definiteness or the iteration cap ends the method with the current
//! iterate and its (valid) certificate; it is never an error, and the method never spins.
//! A line search that finds no decrease counts as centred (round-off again).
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

/// `Σ ln z_i + Σ ln(1 − z_i)`; `None` outside the open box.
fn box_log_barrier(z: &DVector<f64>) -> Option<f64> {
    if z.iter().any(|&zi| !(zi > 0.0 && zi < 1.0)) {
        return None;
    }
    Some(z.iter().map(|&zi| zi.ln() + (1.0 - zi).ln()).sum())
}

/// The barrier objective `t φ(z) − Σ ln z − Σ ln(1−z)` alone (one Cholesky factor: what the
/// line search needs); `None` outside the domain.
fn barrier_value(
    problem: &SelectionProblem,
    criterion: Criterion,
    t: f64,
    z: &DVector<f64>,
) -> Option<f64> {
    let logs = box_log_barrier(z)?;
    let phi = -SelectionProblem::score_information(criterion, &problem.weighted_information(z));
    phi.is_finite().then_some(t * phi - logs)
}

/// The barrier objective, the magnitude of its terms (`t|φ| + |Σ ln|`, the scale of its
/// round-off), its gradient and Hessian.
fn barrier(
    problem: &SelectionProblem,
    criterion: Criterion,
    t: f64,
    z: &DVector<f64>,
) -> Option<(f64, f64, DVector<f64>, DMatrix<f64>)> {
    let logs = box_log_barrier(z)?;
    let (phi, g, h) = derivatives(problem, criterion, z)?;
    let mut grad = g * t;
    let mut hess = h * t;
    for i in 0..z.len() {
        let (a, b) = (z[i], 1.0 - z[i]);
        grad[i] += -1.0 / a + 1.0 / b;
        hess[(i, i)] += 1.0 / (a * a) + 1.0 / (b * b);
    }
    Some((t * phi - logs, t * phi.abs() + logs.abs(), grad, hess))
}

/// Newton iterations per centering.
const NEWTON_ITERATIONS: usize = 50;
/// Centerings (`t` from 1 to 10²⁴ at most).
const CENTERINGS: usize = 25;
/// Relative tolerance on the gap.
const GAP_TOLERANCE: f64 = 1e-8;

/// How a centering ended.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Centering {
    /// `λ²/2` below `10⁻¹⁰` or below the round-off of the barrier value, or no decrease
    /// left along the Newton direction: as central as the working precision allows, so `t`
    /// may grow.
    Centered,
    /// The Newton system lost definiteness or the iteration cap was reached: round-off rules
    /// the Newton system, a larger `t` cannot help.
    Stalled,
}

/// Minimizes the barrier objective for one `t` from `z`.
fn center(
    problem: &SelectionProblem,
    criterion: Criterion,
    t: f64,
    z: &mut DVector<f64>,
) -> Result<Centering, ConvexError> {
    for _ in 0..NEWTON_ITERATIONS {
        let Some((value, magnitude, grad, hess)) = barrier(problem, criterion, t, z) else {
            // unreachable from a feasible start (the line search keeps z in the domain)
            return Err(ConvexError::NotConverged {
                method: "barrier Newton centering",
                iterations: 0,
                residual: f64::NAN,
            });
        };
        let Ok(chol) = Cholesky::<f64, Dyn>::new(&hess, "barrier Hessian") else {
            // the Newton system lost definiteness to round-off
            return Ok(Centering::Stalled);
        };
        // KKT system [H 1; 1ᵀ 0][dz; ν] = [−g; 0] by elimination of ν
        let mut h_inv_g = grad.clone();
        chol.solve_mut(&mut h_inv_g);
        let mut h_inv_1 = DVector::from_element(z.len(), 1.0);
        chol.solve_mut(&mut h_inv_1);
        let nu = -h_inv_g.sum() / h_inv_1.sum();
        let dz = -(h_inv_g + h_inv_1 * nu);
        // λ² = −gᵀdz = dzᵀ H dz (B&V eq. 10.12)
        let decrement = -grad.dot(&dz);
        if !decrement.is_finite() {
            return Ok(Centering::Stalled);
        }
        // the predicted decrease λ²/2 below 10⁻¹⁰, or below the round-off of the value: as
        // central as f64 allows
        if decrement / 2.0 <= 1e-10_f64.max(64.0 * f64::EPSILON * magnitude) {
            return Ok(Centering::Centered);
        }
        // backtracking line search (B&V Algorithm 9.2, α = 0.25, β = 0.5), on values only
        let mut step = 1.0;
        loop {
            let trial = &*z + &dz * step;
            if let Some(v) = barrier_value(problem, criterion, t, &trial)
                && v <= value - 0.25 * step * decrement
            {
                *z = trial;
                break;
            }
            step *= 0.5;
            if step < 1e-10 {
                // no decrease along a descent direction: round-off, the point is as central
                // as f64 allows
                return Ok(Centering::Centered);
            }
        }
    }
    Ok(Centering::Stalled)
}

/// The score of `z` and its linearization bound (module documentation).
fn certified(problem: &SelectionProblem, criterion: Criterion, z: &DVector<f64>) -> Relaxation {
    let f = problem.weighted_information(z);
    let score = SelectionProblem::score_information(criterion, &f);
    let bound = match derivatives(problem, criterion, z) {
        Some((_, g, _)) => {
            // ∇ψ = −∇φ
            let mut ascent: Vec<f64> = g.iter().map(|&gi| -gi).collect();
            let along = -g.dot(z);
            ascent.sort_by(|a, b| b.total_cmp(a));
            let best: f64 = ascent.iter().take(problem.count()).sum();
            score + (best - along).max(0.0)
        }
        None => f64::INFINITY,
    };
    Relaxation {
        weights: z.clone(),
        score,
        bound,
    }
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
    let mut relaxation = certified(problem, criterion, &z);
    for _ in 0..CENTERINGS {
        let centering = center(problem, criterion, t, &mut z)?;
        relaxation = certified(problem, criterion, &z);
        let tolerance = GAP_TOLERANCE * (1.0 + relaxation.score.abs());
        if centering == Centering::Stalled
            || inequalities / t <= tolerance
            || relaxation.bound - relaxation.score <= tolerance
        {
            break;
        }
        t *= 10.0;
    }
    Ok(relaxation)
}
