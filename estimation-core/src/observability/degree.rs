//! Degree of observability, per state and per direction, two ways.
//!
//! **From the singular values** of the (scaled, whitened) observability matrix `𝒪̃`: a
//! direction `v_j` (right singular vector) is determined by the measurements with
//! sensitivity `σ_j`; `σ_j/σ_max` compares it with the best-determined direction. Per state,
//! the sine of the angle between `e_i` and the observable subspace says whether the state is
//! observable at all, and with unit measurement noise the measurements alone determine the
//! scaled state `x̃_i` with standard deviation (the Cramér–Rao bound, `𝒪̃ᵀ𝒪̃` the Fisher
//! information)
//!
//! $$ \sigma_i^{\text{info}} = \sqrt{\big[(\tilde{\mathcal O}^\top \tilde{\mathcal O})^{-1}\big]_{ii}}
//!    = \sqrt{\textstyle\sum_j V_{ij}^2/\sigma_j^2 } .$$
//!
//! **From a filter run** (Ham & Brown 1983, "Observability, eigenvalues, and Kalman
//! filtering", IEEE Trans. AES 19(2)): run the Kalman filter's covariance through the
//! epochs and compare the posterior `P` with the covariance `P̄` of the same propagation
//! without measurements: `P_ii/P̄_ii` near 0 is a well-observed state, near 1 a state the
//! measurements did not touch. Per direction: the eigenvalues of the normalized covariance
//! `D⁻¹ P D⁻¹`, `D = diag(√P̄_ii)`. Without process noise the two ways agree through
//! `P = Φ(k,0) (P0⁻¹ + W)⁻¹ Φ(k,0)ᵀ` with `W` the Gramian ([`observability_gramian`](super::observability_gramian)).

use super::basis::NamedDirection;
use super::epochs::{Epoch, check_epochs};
use super::rank::SvdRank;
use crate::filter::{Filter, Gate, Joseph, Kalman};
use crate::linalg::faer_view;
use crate::{EstimationError, Result, StateLayout};
use faer::Side;
use nalgebra::{DMatrix, DVector, Dyn};

/// A state counts as observable when the sine of its angle to the observable subspace is
/// below this.
pub const OBSERVABLE_STATE_TOL: f64 = 1e-6;

/// How well one state is observed, from the singular values.
#[derive(Debug, Clone, PartialEq)]
pub struct StateObservability {
    /// State name.
    pub name: String,
    /// `‖Π_null e_i‖`: the sine of the angle between the state's axis and the observable
    /// subspace (0: observable, 1: entirely unobservable).
    pub unobservable_fraction: f64,
    /// The measurement-only standard deviation of the scaled state (units `s_i`, unit
    /// measurement noise); infinite when the state is not observable.
    pub information_std: f64,
}

impl StateObservability {
    /// Whether the state is observable on its own.
    pub fn is_observable(&self) -> bool {
        self.unobservable_fraction < OBSERVABLE_STATE_TOL
    }
}

/// One right singular direction with its singular value.
#[derive(Debug, Clone, PartialEq)]
pub struct DirectionObservability {
    /// `σ_j`.
    pub singular_value: f64,
    /// `σ_j / σ_max` (0 when the matrix is zero).
    pub relative: f64,
    /// The direction `v_j` (scaled coordinates) with its name.
    pub direction: NamedDirection,
}

/// Per-state and per-direction measures from an SVD; directions weakest first.
pub(crate) fn svd_measures(
    svd: &SvdRank,
    layout: &StateLayout,
) -> (Vec<StateObservability>, Vec<DirectionObservability>) {
    let v = svd.right_singular_vectors();
    let s = svd.singular_values();
    let (n, r) = (v.nrows(), svd.rank());
    let states = (0..n)
        .map(|i| {
            let null2: f64 = (r..n).map(|j| v[(i, j)] * v[(i, j)]).sum();
            let frac = null2.sqrt();
            let info = if frac < OBSERVABLE_STATE_TOL {
                (0..r)
                    .map(|j| (v[(i, j)] / s[j]).powi(2))
                    .sum::<f64>()
                    .sqrt()
            } else {
                f64::INFINITY
            };
            StateObservability {
                name: layout
                    .state_name(i)
                    .map_or_else(|| format!("x{}", i + 1), str::to_string),
                unobservable_fraction: frac,
                information_std: info,
            }
        })
        .collect();
    let smax = s.first().copied().unwrap_or(0.0);
    let directions = (0..n)
        .rev()
        .map(|j| DirectionObservability {
            singular_value: s[j],
            relative: if smax > 0.0 { s[j] / smax } else { 0.0 },
            direction: NamedDirection::new(&v.column(j).into_owned(), layout),
        })
        .collect();
    (states, directions)
}

/// The degree of observability from a filter run.
#[derive(Debug, Clone, PartialEq)]
pub struct FilterObservability {
    /// `(state name, P_ii / P̄_ii)` after the last epoch's update.
    pub states: Vec<(String, f64)>,
    /// Eigenvalues of `D⁻¹ P D⁻¹` (ascending: best-observed first) with their directions.
    pub directions: Vec<(f64, NamedDirection)>,
    /// The filter's posterior covariance `P` after the last update.
    pub posterior: DMatrix<f64>,
    /// The covariance `P̄` propagated through the same epochs with no updates.
    pub open_loop: DMatrix<f64>,
    /// `P_ii / P̄_ii` after each epoch's update.
    pub history: Vec<DVector<f64>>,
}

/// Runs the covariance of a [`Kalman`] filter (Joseph form) through `epochs` from `P0`:
/// at epoch `k` the update with `H_k` (and `R_k`, identity if absent), then, except after
/// the last epoch, the propagation with `Φ_k` (and `Q_k`, zero if absent). The
/// covariance does not depend on the measured values, so the innovations are zero.
pub fn filter_observability(
    epochs: &[Epoch],
    p0: &DMatrix<f64>,
    layout: &StateLayout,
) -> Result<FilterObservability> {
    let n = check_epochs(epochs)?;
    if n != p0.nrows() || n != layout.dim() {
        return Err(EstimationError::DimensionMismatch {
            what: "prior covariance P0 vs. epochs and layout",
            expected: (n, n),
            found: p0.shape(),
        });
    }
    super::scaling::StateScaling::from_prior_covariance(p0)?;
    let mut kf: Kalman<f64, Dyn, Joseph> = Kalman::new(DVector::zeros(n), p0.clone(), Joseph)?;
    let mut open = p0.clone();
    let mut history = Vec::with_capacity(epochs.len());
    let zero = DVector::zeros(n);
    for (k, e) in epochs.iter().enumerate() {
        let m = e.h.nrows();
        if m > 0 {
            let r = e.r.clone().unwrap_or_else(|| DMatrix::identity(m, m));
            kf.correct(&DVector::zeros(m), &e.h, &r, Gate::None)?;
        }
        history.push(ratios(kf.covariance_ref(), &open)?);
        if k + 1 < epochs.len() {
            let q = e.q.clone().unwrap_or_else(|| DMatrix::zeros(n, n));
            kf.propagate(zero.clone(), &e.phi, &q)?;
            open = &e.phi * &open * e.phi.transpose() + q;
        }
    }
    let p = kf.covariance();
    let last = history
        .last()
        .cloned()
        .unwrap_or_else(|| DVector::from_element(n, 1.0));
    let states = (0..n)
        .map(|i| {
            let name = layout
                .state_name(i)
                .map_or_else(|| format!("x{}", i + 1), str::to_string);
            (name, last[i])
        })
        .collect();
    let d_inv = DVector::from_iterator(n, (0..n).map(|i| 1.0 / open[(i, i)].sqrt()));
    let mut normalized = p.clone();
    for i in 0..n {
        for j in 0..n {
            normalized[(i, j)] *= d_inv[i] * d_inv[j];
        }
    }
    let eig = faer_view(&normalized)
        .self_adjoint_eigen(Side::Lower)
        .map_err(|_| EstimationError::InvalidParameter {
            what: "eigen-decomposition of the normalized covariance",
            reason: "did not converge",
        })?;
    let vecs = crate::linalg::to_dmatrix(eig.U());
    let vals: Vec<f64> = eig.S().column_vector().iter().copied().collect();
    let directions = vals
        .iter()
        .enumerate()
        .map(|(j, &l)| (l, NamedDirection::new(&vecs.column(j).into_owned(), layout)))
        .collect();
    Ok(FilterObservability {
        states,
        directions,
        posterior: p,
        open_loop: open,
        history,
    })
}

fn ratios(p: &DMatrix<f64>, open: &DMatrix<f64>) -> Result<DVector<f64>> {
    let n = p.nrows();
    let values = (0..n)
        .map(|i| {
            let d = open[(i, i)];
            if d.is_finite() && d > 0.0 {
                Ok(p[(i, i)] / d)
            } else {
                Err(EstimationError::NotPositiveDefinite {
                    what: "open-loop covariance P̄ (diagonal)",
                    index: i,
                    pivot: d,
                })
            }
        })
        .collect::<Result<Vec<f64>>>()?;
    Ok(DVector::from_vec(values))
}
