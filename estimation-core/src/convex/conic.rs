//! The bridge to clarabel: dense nalgebra data in, a checked solution out.
//!
//! clarabel solves
//! $$ \min_x \tfrac12 x^\top P x + q^\top x \quad \text{s.t.}\quad A x + s = b,\; s \in \mathcal K, $$
//! with `P` upper triangular and `A` in compressed sparse columns. The problems of this
//! module are small and dense, so they are assembled densely and converted here, in one
//! place.

use super::ConvexError;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::{DMatrix, DVector};

/// A cone of the constraint `b − A x ∈ K`, one block of rows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Cone {
    /// `s = 0` (equalities), the number of rows.
    Zero(usize),
    /// `s ≥ 0` (inequalities), the number of rows.
    Nonnegative(usize),
    /// `‖s₁..‖ ≤ s₀`, the number of rows.
    SecondOrder(usize),
    /// `(s₀, s₁, s₂)` with `s₁ exp(s₀/s₁) ≤ s₂`, three rows.
    Exponential,
    /// A positive-semidefinite `d × d` matrix in scaled upper-triangle vector form
    /// ([`svec_index`]), `d(d+1)/2` rows. Needs the `sdp` feature.
    #[cfg(feature = "sdp")]
    PositiveSemidefinite(usize),
}

impl Cone {
    fn rows(self) -> usize {
        match self {
            Cone::Zero(n) | Cone::Nonnegative(n) | Cone::SecondOrder(n) => n,
            Cone::Exponential => 3,
            #[cfg(feature = "sdp")]
            Cone::PositiveSemidefinite(d) => d * (d + 1) / 2,
        }
    }

    fn clarabel(self) -> SupportedConeT<f64> {
        match self {
            Cone::Zero(n) => SupportedConeT::ZeroConeT(n),
            Cone::Nonnegative(n) => SupportedConeT::NonnegativeConeT(n),
            Cone::SecondOrder(n) => SupportedConeT::SecondOrderConeT(n),
            Cone::Exponential => SupportedConeT::ExponentialConeT(),
            #[cfg(feature = "sdp")]
            Cone::PositiveSemidefinite(d) => SupportedConeT::PSDTriangleConeT(d),
        }
    }
}

/// Position of element `(i, j)` (either order) of a symmetric `d × d` matrix in clarabel's
/// vector form (upper triangle, column by column) and its scale (`√2` off the diagonal, so
/// that the vector inner product equals the trace inner product).
pub fn svec_index(i: usize, j: usize) -> (usize, f64) {
    let (row, col) = if i <= j { (i, j) } else { (j, i) };
    let scale = if row == col {
        1.0
    } else {
        std::f64::consts::SQRT_2
    };
    (col * (col + 1) / 2 + row, scale)
}

/// A conic program assembled densely.
#[derive(Debug, Clone)]
pub struct ConicProgram {
    /// Quadratic cost (only the upper triangle is used); `None` for a linear cost.
    pub p: Option<DMatrix<f64>>,
    /// Linear cost.
    pub q: DVector<f64>,
    /// Constraint matrix, one row per cone row.
    pub a: DMatrix<f64>,
    /// Constraint offsets.
    pub b: DVector<f64>,
    /// The cones, in row order.
    pub cones: Vec<Cone>,
}

/// The solver's answer.
#[derive(Debug, Clone)]
pub struct ConicSolution {
    /// Primal solution.
    pub x: DVector<f64>,
    /// Dual variables (one per constraint row).
    pub z: DVector<f64>,
    /// Slacks `b − A x`.
    pub s: DVector<f64>,
    /// Primal objective value.
    pub primal_objective: f64,
    /// Dual objective value (a lower bound on the optimum when solved).
    pub dual_objective: f64,
}

fn csc(m: &DMatrix<f64>, upper_only: bool) -> CscMatrix<f64> {
    let (mut rows, mut cols, mut vals) = (Vec::new(), Vec::new(), Vec::new());
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            if (!upper_only || i <= j) && m[(i, j)] != 0.0 {
                rows.push(i);
                cols.push(j);
                vals.push(m[(i, j)]);
            }
        }
    }
    CscMatrix::new_from_triplets(m.nrows(), m.ncols(), rows, cols, vals)
}

impl ConicProgram {
    /// Solves the program; `problem` names it in errors.
    ///
    /// An infeasibility certificate becomes [`ConvexError::Infeasible`]; any other status
    /// than solved (or solved to reduced accuracy) becomes [`ConvexError::NotSolved`].
    pub fn solve(&self, problem: &'static str) -> Result<ConicSolution, ConvexError> {
        let n = self.q.len();
        let rows: usize = self.cones.iter().map(|c| c.rows()).sum();
        if self.a.nrows() != rows || self.a.ncols() != n || self.b.len() != rows {
            return Err(ConvexError::SolverSetup {
                problem,
                reason: format!(
                    "A is {}×{}, b has {} rows, the cones {} rows, x {} elements",
                    self.a.nrows(),
                    self.a.ncols(),
                    self.b.len(),
                    rows,
                    n
                ),
            });
        }
        let p = match &self.p {
            Some(p) => csc(p, true),
            None => CscMatrix::zeros((n, n)),
        };
        let a = csc(&self.a, false);
        let cones: Vec<_> = self.cones.iter().map(|c| c.clarabel()).collect();
        let settings = DefaultSettings {
            verbose: false,
            max_iter: 400,
            ..DefaultSettings::default()
        };
        let mut solver = DefaultSolver::new(
            &p,
            self.q.as_slice(),
            &a,
            self.b.as_slice(),
            &cones,
            settings,
        )
        .map_err(|e| ConvexError::SolverSetup {
            problem,
            reason: e.to_string(),
        })?;
        solver.solve();
        let sol = &solver.solution;
        match sol.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => Ok(ConicSolution {
                x: DVector::from_column_slice(&sol.x),
                z: DVector::from_column_slice(&sol.z),
                s: DVector::from_column_slice(&sol.s),
                primal_objective: sol.obj_val,
                dual_objective: sol.obj_val_dual,
            }),
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                Err(ConvexError::Infeasible { problem })
            }
            status => Err(ConvexError::NotSolved {
                problem,
                status: format!("{status:?}"),
            }),
        }
    }
}

/// Appends the rows of `M(x) = m0 + Σ_v x_v M_v ⪰ 0` (each `M_v` symmetric `d × d`).
#[cfg(feature = "sdp")]
pub(crate) fn psd_rows(
    a: &mut Vec<Vec<f64>>,
    b: &mut Vec<f64>,
    m0: &DMatrix<f64>,
    coefficients: &[(usize, DMatrix<f64>)],
    variables: usize,
) {
    let d = m0.nrows();
    let first = a.len();
    for _ in 0..d * (d + 1) / 2 {
        a.push(vec![0.0; variables]);
        b.push(0.0);
    }
    for c in 0..d {
        for r in 0..=c {
            let (k, scale) = svec_index(r, c);
            b[first + k] = scale * m0[(r, c)];
            for (v, mv) in coefficients {
                a[first + k][*v] -= scale * mv[(r, c)];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exponential_cone_gives_the_logarithm() {
        // maximize t subject to t ≤ ln 5, i.e. (t, 1, 5) ∈ K_exp
        let program = ConicProgram {
            p: None,
            q: DVector::from_vec(vec![-1.0]),
            a: DMatrix::from_row_slice(3, 1, &[-1.0, 0.0, 0.0]),
            b: DVector::from_vec(vec![0.0, 1.0, 5.0]),
            cones: vec![Cone::Exponential],
        };
        let sol = program.solve("test program").unwrap();
        assert!((sol.x[0] - 5f64.ln()).abs() < 1e-7, "{}", sol.x[0]);
    }

    #[test]
    fn infeasible_and_malformed_programs_are_errors() {
        // x ≤ −1 and −x ≤ −1 (x ≥ 1)
        let program = ConicProgram {
            p: Some(DMatrix::identity(1, 1)),
            q: DVector::zeros(1),
            a: DMatrix::from_row_slice(2, 1, &[1.0, -1.0]),
            b: DVector::from_vec(vec![-1.0, -1.0]),
            cones: vec![Cone::Nonnegative(2)],
        };
        assert!(matches!(
            program.solve("test program"),
            Err(ConvexError::Infeasible { .. })
        ));
        let malformed = ConicProgram {
            cones: vec![Cone::Nonnegative(3)],
            ..program
        };
        assert!(matches!(
            malformed.solve("test program"),
            Err(ConvexError::SolverSetup { .. })
        ));
    }

    #[test]
    fn svec_layout_is_column_wise_upper_triangle() {
        assert_eq!(svec_index(0, 0), (0, 1.0));
        assert_eq!(svec_index(1, 0).0, 1);
        assert_eq!(svec_index(1, 1).0, 2);
        assert_eq!(svec_index(2, 0).0, 3);
        assert_eq!(svec_index(2, 2).0, 5);
        assert!((svec_index(0, 2).1 - 2f64.sqrt()).abs() < 1e-15);
    }
}
