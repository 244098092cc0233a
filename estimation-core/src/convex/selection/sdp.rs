//! The relaxations as conic programs with positive-semidefinite cones (feature `sdp`).
//!
//! With `F(z) = P₀⁻¹ + Σ z_i A_i`, the constraints `Σ z = k`, `0 ≤ z ≤ 1` and:
//! - D: maximize `Σ t_j` with `[[F(z), Δ], [Δᵀ, Diag(Δ)]] ⪰ 0`, `Δ` lower triangular and
//!   `(t_j, 1, Δ_jj) ∈ K_exp` (so `t_j ≤ ln Δ_jj`); at the optimum `Σ t_j = ln det F`
//!   (Ben-Tal & Nemirovski, *Lectures on Modern Convex Optimization*, §4.2);
//! - A: minimize `tr Y` with `[[F(z), I], [I, Y]] ⪰ 0` (Schur complement: `Y ⪰ F⁻¹`);
//! - E: maximize `λ` with `F(z) − λ I ⪰ 0`.
//!
//! The score is minus the objective; minus the dual objective bounds it from above.

use super::{Criterion, Relaxation, SelectionProblem};
use crate::convex::ConvexError;
use crate::convex::conic::{Cone, ConicProgram, psd_rows};
use nalgebra::{DMatrix, DVector};

/// Solves the relaxation of `problem` for `criterion` with clarabel.
pub(super) fn solve(
    problem: &SelectionProblem,
    criterion: Criterion,
) -> Result<Relaxation, ConvexError> {
    let m = problem.candidates();
    let n = problem.prior_information().nrows();
    let f0 = problem.prior_information();
    // variables: z first, then the criterion's own
    let extra = match criterion {
        Criterion::DOptimal => n * (n + 1) / 2 + n,
        Criterion::AOptimal => n * (n + 1) / 2,
        Criterion::EOptimal => 1,
    };
    let variables = m + extra;
    let (mut a, mut b) = (Vec::new(), Vec::new());
    let mut cones = vec![Cone::Zero(1), Cone::Nonnegative(2 * m)];
    let mut row = vec![0.0; variables];
    row[..m].fill(1.0);
    a.push(row);
    b.push(problem.count() as f64);
    for (sign, bound) in [(-1.0, 0.0), (1.0, 1.0)] {
        for i in 0..m {
            let mut row = vec![0.0; variables];
            row[i] = sign;
            a.push(row);
            b.push(bound);
        }
    }
    let mut q = DVector::zeros(variables);
    // the z-terms of a block matrix whose top-left block is F(z)
    let embed = |d: usize, top: &DMatrix<f64>| {
        let mut big = DMatrix::zeros(d, d);
        big.view_mut((0, 0), (n, n)).copy_from(top);
        big
    };
    match criterion {
        Criterion::DOptimal => {
            let d = 2 * n;
            let mut coefficients: Vec<(usize, DMatrix<f64>)> = (0..m)
                .map(|i| (i, embed(d, problem.information(i))))
                .collect();
            let mut delta_index = vec![vec![0; n]; n];
            let mut v = m;
            for j in 0..n {
                for i in j..n {
                    delta_index[i][j] = v;
                    let mut mv = DMatrix::zeros(d, d);
                    mv[(i, n + j)] = 1.0;
                    mv[(n + j, i)] = 1.0;
                    if i == j {
                        mv[(n + j, n + j)] = 1.0;
                    }
                    coefficients.push((v, mv));
                    v += 1;
                }
            }
            psd_rows(&mut a, &mut b, &embed(d, f0), &coefficients, variables);
            cones.push(Cone::PositiveSemidefinite(d));
            for j in 0..n {
                let t = v + j;
                q[t] = -1.0;
                let mut rows = [
                    vec![0.0; variables],
                    vec![0.0; variables],
                    vec![0.0; variables],
                ];
                rows[0][t] = -1.0;
                rows[2][delta_index[j][j]] = -1.0;
                a.extend(rows);
                b.extend([0.0, 1.0, 0.0]);
                cones.push(Cone::Exponential);
            }
        }
        Criterion::AOptimal => {
            let d = 2 * n;
            let mut coefficients: Vec<(usize, DMatrix<f64>)> = (0..m)
                .map(|i| (i, embed(d, problem.information(i))))
                .collect();
            let mut v = m;
            for c in 0..n {
                for r in 0..=c {
                    let mut mv = DMatrix::zeros(d, d);
                    mv[(n + r, n + c)] = 1.0;
                    mv[(n + c, n + r)] = 1.0;
                    if r == c {
                        q[v] = 1.0;
                    }
                    coefficients.push((v, mv));
                    v += 1;
                }
            }
            let mut m0 = embed(d, f0);
            for i in 0..n {
                m0[(i, n + i)] = 1.0;
                m0[(n + i, i)] = 1.0;
            }
            psd_rows(&mut a, &mut b, &m0, &coefficients, variables);
            cones.push(Cone::PositiveSemidefinite(d));
        }
        Criterion::EOptimal => {
            let mut coefficients: Vec<(usize, DMatrix<f64>)> = (0..m)
                .map(|i| (i, problem.information(i).clone()))
                .collect();
            coefficients.push((m, -DMatrix::identity(n, n)));
            q[m] = -1.0;
            psd_rows(&mut a, &mut b, f0, &coefficients, variables);
            cones.push(Cone::PositiveSemidefinite(n));
        }
    }
    let a = DMatrix::from_fn(a.len(), variables, |i, j| a[i][j]);
    let program = ConicProgram {
        p: None,
        q,
        a,
        b: DVector::from_vec(b),
        cones,
    };
    let solution = program.solve("sensor-selection relaxation (PSD cones)")?;
    let weights = solution.x.rows(0, m).map(|v| v.clamp(0.0, 1.0));
    let score =
        SelectionProblem::score_information(criterion, &problem.weighted_information(&weights));
    // interior-point tolerance (about 1e-8 relative) added to the dual bound
    let dual = -solution.dual_objective;
    Ok(Relaxation {
        weights,
        score,
        bound: dual.max(score) + 1e-7 * (1.0 + dual.abs()),
    })
}
