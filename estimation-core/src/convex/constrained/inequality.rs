//! Projection onto linear inequalities `A x ≤ b` and norm bounds `‖S x‖ ≤ c`, as a conic
//! program solved by clarabel.
//!
//! With `P = L Lᵀ` and `x = x̂ + L u`, the projection becomes the well-scaled program
//! $$ \min_u \tfrac12 \|u\|^2 \quad\text{s.t.}\quad (A L)\,u \le b - A\hat x,\qquad \|S\hat x + S L u\| \le c , $$
//! a quadratic program with nonnegative and second-order cones. Its multipliers `λ` give
//! `x̃ = x̂ − P Aᵀ λ` (the stationarity condition). When only linear constraints are
//! active, the solution is polished by the closed form on the active set
//! ([`project_equality`]), so that it is exact to round-off.

use super::{ConstrainedEstimate, CovarianceTreatment, project_equality};
use crate::convex::conic::{Cone, ConicProgram};
use crate::convex::{ConvexError, ensure_symmetric};
use crate::filter::Filter;
use crate::linalg::{Cholesky, ensure_finite, ensure_shape};
use nalgebra::{DMatrix, DVector, Dyn};

/// Convex constraints on the state: `A x ≤ b` and any number of `‖S x‖ ≤ c`.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearInequalities {
    a: DMatrix<f64>,
    b: DVector<f64>,
    norm_bounds: Vec<(DMatrix<f64>, f64)>,
}

impl LinearInequalities {
    /// The constraints `A x ≤ b` on an `n`-state (`A` is `r × n`).
    pub fn new(a: DMatrix<f64>, b: DVector<f64>) -> Result<Self, ConvexError> {
        ensure_finite("constraint matrix A", &a)?;
        ensure_shape("constraint bounds b", &b, a.nrows(), 1)?;
        ensure_finite("constraint bounds b", &b)?;
        Ok(Self {
            a,
            b,
            norm_bounds: Vec::new(),
        })
    }

    /// Bounds `lower ≤ x_i ≤ upper` on single states of an `n`-state (a bias bound, a
    /// height above terrain, a per-axis speed limit); `None` for no bound on that side.
    pub fn bounds(
        n: usize,
        bounds: &[(usize, Option<f64>, Option<f64>)],
    ) -> Result<Self, ConvexError> {
        let mut rows = Vec::new();
        let mut values = Vec::new();
        for &(i, lower, upper) in bounds {
            if i >= n {
                return Err(crate::EstimationError::InvalidParameter {
                    what: "bound state index",
                    reason: "must be smaller than the state dimension",
                }
                .into());
            }
            for (sign, value) in [(-1.0, lower.map(|v| -v)), (1.0, upper)] {
                if let Some(v) = value {
                    let mut row = DVector::zeros(n);
                    row[i] = sign;
                    rows.push(row.transpose());
                    values.push(v);
                }
            }
        }
        let a = if rows.is_empty() {
            DMatrix::zeros(0, n)
        } else {
            DMatrix::from_rows(&rows)
        };
        Self::new(a, DVector::from_vec(values))
    }

    /// Adds the bound `‖S x‖ ≤ c` (a speed limit on the velocity block, `S` selecting it).
    pub fn with_norm_bound(mut self, s: DMatrix<f64>, c: f64) -> Result<Self, ConvexError> {
        ensure_shape("norm bound S", &s, s.nrows(), self.a.ncols())?;
        ensure_finite("norm bound S", &s)?;
        if !(c.is_finite() && c >= 0.0) {
            return Err(crate::EstimationError::InvalidParameter {
                what: "norm bound",
                reason: "must be finite and nonnegative",
            }
            .into());
        }
        self.norm_bounds.push((s, c));
        Ok(self)
    }

    /// Number of linear rows.
    pub fn rows(&self) -> usize {
        self.a.nrows()
    }

    /// The largest violation `max(A x − b, ‖S x‖ − c, 0)`.
    pub fn violation(&self, x: &DVector<f64>) -> f64 {
        let linear = (&self.a * x - &self.b).max().max(0.0);
        self.norm_bounds
            .iter()
            .map(|(s, c)| (s * x).norm() - c)
            .fold(linear, f64::max)
    }
}

/// Rows of `g` (as columns) independent in the Euclidean sense, greedily.
fn independent_rows(g: &DMatrix<f64>, candidates: &[usize]) -> Vec<usize> {
    let mut basis: Vec<DVector<f64>> = Vec::new();
    let mut kept = Vec::new();
    for &i in candidates {
        let gi = g.row(i).transpose();
        let mut v = gi.clone();
        for b in &basis {
            v -= b * b.dot(&v);
        }
        if v.norm() > 1e-9 * gi.norm().max(f64::MIN_POSITIVE) {
            basis.push(v.normalize());
            kept.push(i);
        }
    }
    kept
}

/// Projects `N(x, P)` onto `constraints` in the metric of `P⁻¹`.
///
/// An estimate that already satisfies every constraint is returned unchanged (no constraint
/// active). Fails with [`ConvexError::Infeasible`] when no state satisfies the constraints.
pub fn project_inequality(
    x: &DVector<f64>,
    p: &DMatrix<f64>,
    constraints: &LinearInequalities,
    treatment: CovarianceTreatment,
) -> Result<ConstrainedEstimate, ConvexError> {
    let n = x.len();
    ensure_finite("state x", x)?;
    ensure_symmetric("covariance P", p, n)?;
    ensure_shape("constraint matrix A", &constraints.a, constraints.rows(), n)?;
    let chol = Cholesky::<f64, Dyn>::new(p, "covariance P")?;
    let r = constraints.rows();
    let scale = 1.0 + x.norm();
    if constraints.violation(x) <= 0.0 {
        return Ok(ConstrainedEstimate {
            x: x.clone(),
            p: p.clone(),
            active: Vec::new(),
            multipliers: DVector::zeros(r),
        });
    }
    let l = chol.l();
    let al = &constraints.a * l;
    let norm_rows: usize = constraints
        .norm_bounds
        .iter()
        .map(|(s, _)| 1 + s.nrows())
        .sum();
    let mut a = DMatrix::zeros(r + norm_rows, n);
    let mut b = DVector::zeros(r + norm_rows);
    a.rows_mut(0, r).copy_from(&al);
    b.rows_mut(0, r)
        .copy_from(&(&constraints.b - &constraints.a * x));
    let mut cones = vec![Cone::Nonnegative(r)];
    let mut row = r;
    for (s, c) in &constraints.norm_bounds {
        // (c, S x̂ + S L u) ∈ second-order cone
        b[row] = *c;
        a.rows_mut(row + 1, s.nrows()).copy_from(&-(s * l));
        b.rows_mut(row + 1, s.nrows()).copy_from(&(s * x));
        cones.push(Cone::SecondOrder(1 + s.nrows()));
        row += 1 + s.nrows();
    }
    let program = ConicProgram {
        p: Some(DMatrix::identity(n, n)),
        q: DVector::zeros(n),
        a,
        b,
        cones,
    };
    let solution = program.solve("inequality-constrained projection")?;
    let x_qp = x + l * &solution.x;
    let tolerance =
        |i: usize| 1e-7 * (1.0 + constraints.b[i].abs() + constraints.a.row(i).norm() * scale);
    let slack = &constraints.b - &constraints.a * &x_qp;
    let active_linear: Vec<usize> = (0..r).filter(|&i| slack[i] <= tolerance(i)).collect();
    let active_norms: Vec<usize> = constraints
        .norm_bounds
        .iter()
        .enumerate()
        .filter(|(_, (s, c))| (s * &x_qp).norm() >= c - 1e-7 * (1.0 + c))
        .map(|(j, _)| j)
        .collect();
    // the rows treated as equalities: active linear rows, and the linearized active norms
    let mut gradient_rows: Vec<DVector<f64>> = active_linear
        .iter()
        .map(|&i| constraints.a.row(i).transpose())
        .collect();
    for &j in &active_norms {
        let (s, _) = &constraints.norm_bounds[j];
        let sx = s * &x_qp;
        gradient_rows.push(s.transpose() * sx / (s * &x_qp).norm().max(f64::MIN_POSITIVE));
    }
    let mut multipliers = DVector::zeros(r);
    for i in 0..r {
        multipliers[i] = solution.z[i].max(0.0);
    }
    let mut estimate = x_qp.clone();
    if !gradient_rows.is_empty() {
        let g = DMatrix::from_columns(&gradient_rows).transpose();
        let gl = &g * l;
        let kept = independent_rows(&gl, &(0..g.nrows()).collect::<Vec<_>>());
        let g_kept = DMatrix::from_rows(
            &kept
                .iter()
                .map(|&i| g.row(i).into_owned())
                .collect::<Vec<_>>(),
        );
        if active_norms.is_empty() {
            // polish: the closed form on the independent active rows
            let rhs = DVector::from_iterator(
                kept.len(),
                kept.iter().map(|&i| constraints.b[active_linear[i]]),
            );
            let polished = project_equality(x, p, &g_kept, &rhs, CovarianceTreatment::Unchanged)?;
            let feasible = constraints.violation(&polished.x) <= 1e-9 * scale;
            let dual_feasible = polished.multipliers.iter().all(|&m| m >= -1e-9);
            if feasible && dual_feasible {
                estimate = polished.x;
                multipliers.fill(0.0);
                for (slot, &i) in kept.iter().enumerate() {
                    multipliers[active_linear[i]] = polished.multipliers[slot];
                }
            }
        }
        let covariance = match treatment {
            CovarianceTreatment::Unchanged => p.clone(),
            CovarianceTreatment::ProjectActive => {
                let rhs = &g_kept * &estimate;
                project_equality(
                    &estimate,
                    p,
                    &g_kept,
                    &rhs,
                    CovarianceTreatment::ProjectActive,
                )?
                .p
            }
        };
        return Ok(ConstrainedEstimate {
            x: estimate,
            p: covariance,
            active: active_linear,
            multipliers,
        });
    }
    Ok(ConstrainedEstimate {
        x: estimate,
        p: p.clone(),
        active: active_linear,
        multipliers,
    })
}

/// The optional step after any update: projects the filter's estimate onto `constraints`
/// and writes it back with [`Filter::set_state`]; the filter's covariance is not changed
/// (the `Filter` trait does not set covariances), and the returned estimate carries the
/// covariance of `treatment` for reporting. On error the filter is unchanged.
pub fn project_filter_estimate<F: Filter<f64, Dyn>>(
    filter: &mut F,
    constraints: &LinearInequalities,
    treatment: CovarianceTreatment,
) -> Result<ConstrainedEstimate, ConvexError> {
    let estimate =
        project_inequality(filter.state(), &filter.covariance(), constraints, treatment)?;
    filter.set_state(estimate.x.clone())?;
    Ok(estimate)
}
