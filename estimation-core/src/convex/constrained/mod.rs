//! Constrained state estimates: project the estimate onto linear constraints in the metric
//! of `P⁻¹` (Simon & Chia 2002; D. Simon, "Kalman filtering with state constraints: a survey
//! of linear and nonlinear algorithms", IET Control Theory & Applications 4(8), 2010, §2.3).
//!
//! Given the belief `N(x̂, P)` after an update and a convex set `C` that the true state is
//! known to lie in, the projection
//! $$ \tilde x = \arg\min_{x \in C} (x - \hat x)^\top P^{-1} (x - \hat x) $$
//! is the most probable state in `C`. Because a projection onto a closed convex set is
//! non-expansive, `‖x̃ − x‖_{P⁻¹} ≤ ‖x̂ − x‖_{P⁻¹}` for every `x ∈ C`, in particular for the
//! truth: the projection never increases the error in this norm, and shrinks it where a
//! constraint is active.
//!
//! - [`project_equality`]: `D x = d` in closed form.
//! - [`project_inequality`]: `A x ≤ b` as a quadratic program (clarabel), polished by the
//!   closed form on the active set.
//!
//! ## Covariance
//! The projection is an optional output step after any update; the filter itself can keep
//! running on the unconstrained belief. The covariance reported with a projected estimate
//! is chosen by [`CovarianceTreatment`]: unchanged, or the covariance of the belief
//! conditioned on the (active) equality constraints,
//! $$ \tilde P = P - P D^\top (D P D^\top)^{-1} D P , $$
//! which is singular along `D` (`D P̃ = 0`: the constraint is treated as exact).
//! For inequalities this treats the active set as equalities; it is the covariance of the
//! projected estimate for errors small enough not to change the active set, and is
//! optimistic otherwise (a truncated-Gaussian treatment would be needed there; Simon 2010,
//! §2.6).

mod equality;
mod inequality;

pub use equality::project_equality;
pub use inequality::{LinearInequalities, project_filter_estimate, project_inequality};

use nalgebra::{DMatrix, DVector};

/// Which covariance goes with a projected estimate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CovarianceTreatment {
    /// Keep `P` (the projection changes the estimate only).
    Unchanged,
    /// Condition `P` on the active constraints as equalities: `P − P Dᵀ(D P Dᵀ)⁻¹ D P`.
    ProjectActive,
}

/// A projected estimate.
#[derive(Debug, Clone, PartialEq)]
pub struct ConstrainedEstimate {
    /// The projected state `x̃`.
    pub x: DVector<f64>,
    /// Its covariance, by the chosen [`CovarianceTreatment`].
    pub p: DMatrix<f64>,
    /// Indices of the constraints active at `x̃` (all rows, for equalities).
    pub active: Vec<usize>,
    /// The Lagrange multipliers of the constraints (zero for inactive inequalities).
    pub multipliers: DVector<f64>,
}

#[cfg(test)]
mod tests;
