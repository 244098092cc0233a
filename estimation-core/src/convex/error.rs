//! The error type of the convex tools.

use crate::EstimationError;
use thiserror::Error;

/// Everything that can go wrong in sensor selection, constrained estimation or noise
/// identification.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ConvexError {
    /// An input failed a check of the estimation core (shape, finiteness, definiteness).
    #[error(transparent)]
    Input(#[from] EstimationError),
    /// The conic solver rejected the problem data or settings.
    #[error("the conic solver rejected the {problem}: {reason}")]
    SolverSetup {
        /// Which problem (e.g. "inequality projection").
        problem: &'static str,
        /// The solver's message.
        reason: String,
    },
    /// The conic solver stopped without a solution.
    #[error("the conic solver did not solve the {problem}: status {status}")]
    NotSolved {
        /// Which problem.
        problem: &'static str,
        /// The solver's final status (e.g. `MaxIterations`, `NumericalError`).
        status: String,
    },
    /// The constraints admit no state.
    #[error("the {problem} is infeasible: no state satisfies the constraints")]
    Infeasible {
        /// Which problem.
        problem: &'static str,
    },
    /// An iterative method did not converge.
    #[error("{method} did not converge in {iterations} iterations (last residual {residual:e})")]
    NotConverged {
        /// Which method.
        method: &'static str,
        /// Iterations performed.
        iterations: usize,
        /// The last convergence measure.
        residual: f64,
    },
    /// The data do not determine the unknowns (a rank-deficient least-squares problem).
    #[error("{what} is not identifiable: {parameters} unknowns but rank {rank}")]
    NotIdentifiable {
        /// What is being estimated.
        what: &'static str,
        /// Number of unknowns.
        parameters: usize,
        /// Numerical rank of the design matrix.
        rank: usize,
    },
    /// An exhaustive search would be too large.
    #[error("exhaustive search over {subsets} subsets exceeds the limit {limit}")]
    TooManySubsets {
        /// Number of subsets.
        subsets: f64,
        /// The limit.
        limit: f64,
    },
}
