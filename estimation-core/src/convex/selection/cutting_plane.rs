//! The E-optimal relaxation by cutting planes (Kelley's method), each a linear program
//! solved by clarabel.
//!
//! `λ_min(F(z)) = min_{‖v‖=1} vᵀF(z)v` is the minimum of linear functions of `z`. Keeping a
//! finite set of directions `v_c` gives the linear program
//! $$ \max_{z,\lambda}\ \lambda \quad\text{s.t.}\quad \lambda \le v_c^\top F(z) v_c\ \forall c,\quad \mathbf 1^\top z = k,\quad 0 \le z \le 1 , $$
//! a relaxation of the relaxation: its optimum bounds `λ_min` from above. The eigenvector of
//! the smallest eigenvalue at the LP solution is the next cut; the best `λ_min(F(z))` seen
//! bounds from below. The loop ends when the two meet.

use super::{Relaxation, SelectionProblem};
use crate::convex::ConvexError;
use crate::convex::conic::{Cone, ConicProgram};
use nalgebra::{DMatrix, DVector};

const ITERATIONS: usize = 500;

/// `(λ_min(F), its unit eigenvector)`.
fn smallest_eigenpair(f: &DMatrix<f64>) -> (f64, DVector<f64>) {
    let eig = f.clone().symmetric_eigen();
    let i = eig.eigenvalues.imin();
    (eig.eigenvalues[i], eig.eigenvectors.column(i).into_owned())
}

/// Solves the E-optimal relaxation.
pub(super) fn solve(problem: &SelectionProblem) -> Result<Relaxation, ConvexError> {
    let (m, k) = (problem.candidates(), problem.count() as f64);
    let start = DVector::from_element(m, k / m as f64);
    let f0 = problem.weighted_information(&start);
    let eig = f0.symmetric_eigen();
    let mut cuts: Vec<DVector<f64>> = eig
        .eigenvectors
        .column_iter()
        .map(|c| c.into_owned())
        .collect();
    let (mut best_score, mut best_weights) = (
        smallest_eigenpair(&problem.weighted_information(&start)).0,
        start,
    );
    let mut upper = f64::INFINITY;
    for _ in 0..ITERATIONS {
        // variables x = [z; λ]; minimize −λ
        let rows = 1 + 2 * m + cuts.len();
        let mut a = DMatrix::zeros(rows, m + 1);
        let mut b = DVector::zeros(rows);
        for i in 0..m {
            a[(0, i)] = 1.0; // Σ z = k (zero cone)
            a[(1 + i, i)] = -1.0; // z_i ≥ 0
            a[(1 + m + i, i)] = 1.0; // z_i ≤ 1
            b[1 + m + i] = 1.0;
        }
        b[0] = k;
        for (c, v) in cuts.iter().enumerate() {
            // λ − Σ z_i vᵀA_i v ≤ vᵀ P₀⁻¹ v
            let row = 1 + 2 * m + c;
            a[(row, m)] = 1.0;
            for i in 0..m {
                a[(row, i)] = -v.dot(&(problem.information(i) * v));
            }
            b[row] = v.dot(&(problem.prior_information() * v));
        }
        let mut q = DVector::zeros(m + 1);
        q[m] = -1.0;
        let program = ConicProgram {
            p: None,
            q,
            a,
            b,
            cones: vec![Cone::Zero(1), Cone::Nonnegative(rows - 1)],
        };
        let solution = program.solve("E-optimal cutting-plane program")?;
        let z = solution.x.rows(0, m).map(|v| v.clamp(0.0, 1.0));
        upper = upper.min(solution.x[m]);
        let (lambda, v) = smallest_eigenpair(&problem.weighted_information(&z));
        if lambda > best_score {
            best_score = lambda;
            best_weights = z;
        }
        if upper - best_score <= 1e-7 * (1.0 + best_score.abs()) {
            return Ok(Relaxation {
                weights: best_weights,
                score: best_score,
                // the LP is solved to about 1e-8: widen the bound by that much
                bound: upper.max(best_score) + 1e-8 * (1.0 + upper.abs()),
            });
        }
        cuts.push(v);
    }
    Err(ConvexError::NotConverged {
        method: "E-optimal cutting planes",
        iterations: ITERATIONS,
        residual: upper - best_score,
    })
}
