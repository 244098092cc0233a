//! Sensor selection: choose `k` of `m` candidate measurements to make the posterior
//! information as large as possible.
//!
//! Candidate `i` is a block of measurement rows `z_i = H_i x + v_i`, `v_i ~ N(0, R_i)`; it
//! contributes the information `A_i = H_iᵀ R_i⁻¹ H_i`. With the prior covariance `P₀`, the
//! posterior information of a selection `S` is
//! $$ F(S) = P_0^{-1} + \sum_{i \in S} H_i^\top R_i^{-1} H_i , $$
//! and the covariance after the update is `F(S)⁻¹` (information form of the Kalman update).
//! Three [`Criterion`]s score a selection (larger is better): D-optimal `ln det F` (the
//! volume of the uncertainty ellipsoid), A-optimal `−tr F⁻¹` (the mean squared error) and
//! E-optimal `λ_min(F)` (the worst direction).
//!
//! The combinatorial problem is relaxed (Joshi & Boyd 2009) by replacing the 0/1 choice by
//! weights `0 ≤ z_i ≤ 1`, `Σ z_i = k`, so that `F(z) = P₀⁻¹ + Σ z_i A_i` and the score is a
//! concave function of `z`. Its maximum bounds every selection from above; the `k` largest
//! weights are the rounded selection, improved by a local search of single swaps. The
//! difference between the bound and the score of the selection is a certified optimality
//! gap.
//!
//! ## Solvers
//! - [`relax`] with [`RelaxationMethod::Barrier`]: a log-barrier Newton method (D and A;
//!   Joshi & Boyd's own method), and a cutting-plane linear program solved by clarabel (E).
//!   No positive-semidefinite cone, so it runs in the default build.
//! - `RelaxationMethod::Conic` (feature `sdp`): the same relaxations as conic programs with
//!   positive-semidefinite (and, for D, exponential) cones, solved by clarabel.
//!
//! ## Reference
//! S. Joshi and S. Boyd, "Sensor selection via convex optimization", IEEE Trans. Signal
//! Processing 57(2), 2009.

mod barrier;
mod cutting_plane;
#[cfg(feature = "sdp")]
mod sdp;
mod search;

pub use search::{exhaustive, local_swaps, round};

use super::{ConvexError, ensure_symmetric};
use crate::linalg::{Cholesky, ensure_finite, ensure_shape};
use nalgebra::{DMatrix, DVector, Dyn};

/// A candidate measurement: rows `H` (`p × n`) with their noise covariance `R` (`p × p`).
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// Measurement sensitivity rows.
    pub h: DMatrix<f64>,
    /// Measurement noise covariance (symmetric positive definite).
    pub r: DMatrix<f64>,
}

/// How a selection is scored (larger is better).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Criterion {
    /// `ln det F`: the log-volume of the information ellipsoid.
    DOptimal,
    /// `−tr F⁻¹`: minus the total posterior variance.
    AOptimal,
    /// `λ_min(F)`: the information in the worst direction.
    EOptimal,
}

/// How the relaxation is solved.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RelaxationMethod {
    /// Log-barrier Newton (D, A) or cutting planes (E): the default build.
    Barrier,
    /// clarabel with positive-semidefinite cones (feature `sdp`).
    #[cfg(feature = "sdp")]
    Conic,
}

/// The solution of the relaxed problem.
#[derive(Debug, Clone, PartialEq)]
pub struct Relaxation {
    /// The weights `z` (`0 ≤ z_i ≤ 1`, `Σ z_i = k`).
    pub weights: DVector<f64>,
    /// The score of `F(z)`.
    pub score: f64,
    /// An upper bound on the relaxed optimum, hence on the score of every selection of `k`.
    pub bound: f64,
}

/// A selection with its certificate.
#[derive(Debug, Clone, PartialEq)]
pub struct Selection {
    /// The chosen candidates (sorted indices).
    pub chosen: Vec<usize>,
    /// The score of the chosen candidates.
    pub score: f64,
    /// The score of the rounded relaxation, before the swap search.
    pub rounded_score: f64,
    /// Number of improving swaps made by the local search.
    pub swaps: usize,
    /// The relaxation (weights, score, bound).
    pub relaxation: Relaxation,
}

impl Selection {
    /// The certified optimality gap `bound − score` (no selection scores more than
    /// `score + gap`).
    pub fn gap(&self) -> f64 {
        self.relaxation.bound - self.score
    }
}

/// A validated sensor-selection problem.
#[derive(Debug, Clone, PartialEq)]
pub struct SelectionProblem {
    prior_information: DMatrix<f64>,
    information: Vec<DMatrix<f64>>,
    count: usize,
}

impl SelectionProblem {
    /// Builds the problem "choose `count` of `candidates`" with prior covariance `P₀`.
    ///
    /// Fails on a non-finite or mis-shaped input, a `P₀` or `R_i` that is not symmetric
    /// positive definite, or `count` outside `1..=m`.
    pub fn new(
        prior_covariance: &DMatrix<f64>,
        candidates: &[Candidate],
        count: usize,
    ) -> Result<Self, ConvexError> {
        let n = prior_covariance.nrows();
        ensure_symmetric("prior covariance P0", prior_covariance, n)?;
        let prior = Cholesky::<f64, Dyn>::new(prior_covariance, "prior covariance P0")?;
        let mut prior_information = DMatrix::identity(n, n);
        prior.solve_mut(&mut prior_information);
        if candidates.is_empty() || count == 0 || count > candidates.len() {
            return Err(crate::EstimationError::InvalidParameter {
                what: "selection count",
                reason: "must be between 1 and the number of candidates",
            }
            .into());
        }
        let information = candidates
            .iter()
            .map(|c| {
                let p = c.h.nrows();
                ensure_shape("candidate H", &c.h, p, n)?;
                ensure_finite("candidate H", &c.h)?;
                ensure_symmetric("candidate R", &c.r, p)?;
                let chol = Cholesky::<f64, Dyn>::new(&c.r, "candidate R")?;
                // A_i = H_iᵀ R_i⁻¹ H_i = (L⁻¹H)ᵀ(L⁻¹H)
                let mut g = c.h.clone();
                chol.solve_lower_mut(&mut g);
                Ok(g.transpose() * g)
            })
            .collect::<Result<Vec<_>, crate::EstimationError>>()?;
        Ok(Self {
            prior_information,
            information,
            count,
        })
    }

    /// Number of candidates `m`.
    pub fn candidates(&self) -> usize {
        self.information.len()
    }

    /// Number to choose `k`.
    pub fn count(&self) -> usize {
        self.count
    }

    /// The prior information `P₀⁻¹`.
    pub fn prior_information(&self) -> &DMatrix<f64> {
        &self.prior_information
    }

    /// The information `A_i = H_iᵀ R_i⁻¹ H_i` of candidate `i`.
    pub fn information(&self, i: usize) -> &DMatrix<f64> {
        &self.information[i]
    }

    /// `F(z) = P₀⁻¹ + Σ z_i A_i`.
    pub fn weighted_information(&self, weights: &DVector<f64>) -> DMatrix<f64> {
        let mut f = self.prior_information.clone();
        for (a, &z) in self.information.iter().zip(weights.iter()) {
            if z != 0.0 {
                f += a * z;
            }
        }
        f
    }

    /// The score of the information matrix `f` (`−∞` if it is not positive definite).
    pub fn score_information(criterion: Criterion, f: &DMatrix<f64>) -> f64 {
        match criterion {
            Criterion::DOptimal => Cholesky::<f64, Dyn>::new(f, "information")
                .map_or(f64::NEG_INFINITY, |c| c.ln_determinant()),
            Criterion::AOptimal => match Cholesky::<f64, Dyn>::new(f, "information") {
                Ok(c) => {
                    let mut w = DMatrix::identity(f.nrows(), f.nrows());
                    c.solve_mut(&mut w);
                    -w.trace()
                }
                Err(_) => f64::NEG_INFINITY,
            },
            Criterion::EOptimal => f.clone().symmetric_eigenvalues().min(),
        }
    }

    /// The score of selecting the candidates `chosen`.
    pub fn score(&self, criterion: Criterion, chosen: &[usize]) -> f64 {
        let mut weights = DVector::zeros(self.candidates());
        for &i in chosen {
            weights[i] = 1.0;
        }
        Self::score_information(criterion, &self.weighted_information(&weights))
    }
}

/// Solves the relaxation of `problem` for `criterion`.
pub fn relax(
    problem: &SelectionProblem,
    criterion: Criterion,
    method: RelaxationMethod,
) -> Result<Relaxation, ConvexError> {
    if problem.count == problem.candidates() {
        // nothing to choose: all weights one, the bound is attained
        let weights = DVector::from_element(problem.count, 1.0);
        let score =
            SelectionProblem::score_information(criterion, &problem.weighted_information(&weights));
        return Ok(Relaxation {
            weights,
            score,
            bound: score,
        });
    }
    match (method, criterion) {
        (RelaxationMethod::Barrier, Criterion::EOptimal) => cutting_plane::solve(problem),
        (RelaxationMethod::Barrier, c) => barrier::solve(problem, c),
        #[cfg(feature = "sdp")]
        (RelaxationMethod::Conic, c) => sdp::solve(problem, c),
    }
}

/// Relaxation, rounding to the `k` largest weights, and the swap search.
pub fn select(
    problem: &SelectionProblem,
    criterion: Criterion,
    method: RelaxationMethod,
) -> Result<Selection, ConvexError> {
    let mut relaxation = relax(problem, criterion, method)?;
    let rounded = round(&relaxation.weights, problem.count);
    let rounded_score = problem.score(criterion, &rounded);
    let (chosen, score, swaps) = local_swaps(problem, criterion, rounded);
    // the relaxed optimum is at least the score of every selection: raising the bound to the
    // selection's score keeps it an upper bound and removes round-off (≈1e-12 relative) below
    // a tight certificate
    relaxation.bound = relaxation.bound.max(score);
    Ok(Selection {
        chosen,
        score,
        rounded_score,
        swaps,
        relaxation,
    })
}

#[cfg(test)]
mod tests;
