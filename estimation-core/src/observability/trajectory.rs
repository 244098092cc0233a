//! Rank along a trajectory: how observability grows epoch by epoch.
//!
//! Given the `(Φ_k, H_k)` of a run (a linearized or extended filter's Jacobians), the
//! window `0 … k` is analysed after every epoch from the QR-compressed stack
//! ([`StackedObservability`]): its rank, its weakest observable direction, its
//! unobservable directions in state names, and for every state the first epoch from which it
//! is observable on its own (e.g. the heading error once the vehicle turns).

use super::basis::NamedDirection;
use super::epochs::{Epoch, StackedObservability, check_epochs};
use super::report::{Analyzer, ObservabilityReport};
use crate::{EstimationError, Result};

/// The window `0 … epoch` at one epoch.
#[derive(Debug, Clone, PartialEq)]
pub struct EpochRank {
    /// Epoch index `k`.
    pub epoch: usize,
    /// Numerical rank of the stack over `0 … k`.
    pub rank: usize,
    /// The singular values (scaled), descending.
    pub singular_values: Vec<f64>,
    /// The weakest observable direction and its `σ/σ_max`, if any direction is observable.
    pub weakest: Option<(f64, NamedDirection)>,
    /// A readable basis of the unobservable subspace.
    pub unobservable: Vec<NamedDirection>,
}

/// Observability along a trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectoryObservability {
    /// One entry per analysed epoch.
    pub history: Vec<EpochRank>,
    /// For each state, the first analysed epoch from which it stays observable on its own
    /// (`None`: not observable by the end).
    pub observable_from: Vec<(String, Option<usize>)>,
    /// The full report for the whole window.
    pub last: ObservabilityReport,
}

impl TrajectoryObservability {
    /// The epochs at which the rank changed, with the new rank.
    pub fn rank_changes(&self) -> Vec<(usize, usize)> {
        let mut out = Vec::new();
        let mut prev = None;
        for h in &self.history {
            if prev != Some(h.rank) {
                out.push((h.epoch, h.rank));
                prev = Some(h.rank);
            }
        }
        out
    }
}

impl Analyzer {
    /// Analyses the growing window over `epochs`, recording every `every`-th epoch and the
    /// last one (`every ≥ 1`).
    pub fn along_trajectory(
        &self,
        epochs: &[Epoch],
        every: usize,
    ) -> Result<TrajectoryObservability> {
        if every == 0 {
            return Err(EstimationError::InvalidParameter {
                what: "analysis interval",
                reason: "must be at least one epoch",
            });
        }
        let n = check_epochs(epochs)?;
        let mut stack = StackedObservability::new(n, self.scaling().clone())?;
        let mut history = Vec::new();
        let mut observable_from: Vec<Option<usize>> = vec![None; n];
        let mut last = None;
        for (k, e) in epochs.iter().enumerate() {
            stack.push(e)?;
            if k % every != 0 && k + 1 != epochs.len() {
                continue;
            }
            let report = self.analyze_scaled(stack.factor(), stack.stacked_rows().max(1))?;
            for (i, s) in report.states.iter().enumerate() {
                match (s.is_observable(), observable_from[i]) {
                    (true, None) => observable_from[i] = Some(k),
                    (false, Some(_)) => observable_from[i] = None,
                    _ => {}
                }
            }
            history.push(EpochRank {
                epoch: k,
                rank: report.rank(),
                singular_values: report.singular_values().to_vec(),
                weakest: report
                    .weakest_observable(1)
                    .first()
                    .map(|d| (d.relative, d.direction.clone())),
                unobservable: report.unobservable.clone(),
            });
            last = Some(report);
        }
        let last = last.ok_or(EstimationError::InvalidParameter {
            what: "epochs",
            reason: "at least one epoch is needed",
        })?;
        let observable_from = last
            .states
            .iter()
            .zip(observable_from)
            .map(|(s, k)| (s.name.clone(), k))
            .collect();
        Ok(TrajectoryObservability {
            history,
            observable_from,
            last,
        })
    }
}
