//! Covariance health: the symptoms of a filter that round-off or mistuning has broken.
//!
//! The seed (Day 3, Segment 1, "Kinds of Divergence") lists them: loss of symmetry in `P`,
//! loss of positive definiteness ("negative numbers on the diagonal!"), ill-conditioning
//! (`cond(M) = λmax/λmin`), and "going to sleep" — a covariance so small that the filter no
//! longer believes its measurements. [`CovarianceHealth`] checks one `P`; [`SleepMonitor`]
//! watches a run.

use crate::linalg::{Cholesky, max_asymmetry};
use crate::{EstimationError, Real, Result};
use nalgebra::{DMatrix, DefaultAllocator, Dim, OMatrix, allocator::Allocator};
use std::collections::VecDeque;

/// A health report for one covariance matrix `P`.
#[derive(Debug, Clone, PartialEq)]
pub struct CovarianceHealth<T> {
    /// The largest `|P_ij − P_ji|`.
    pub symmetry_error: T,
    /// Where it occurs, `(i, j)` with `i < j` (`(0, 0)` when `P` is exactly symmetric).
    pub symmetry_error_at: (usize, usize),
    /// The first negative diagonal element, `(index, value)`, if any.
    pub negative_diagonal: Option<(usize, T)>,
    /// `None` when the Cholesky factorization of `P` succeeds (positive definite);
    /// otherwise the index of the failing pivot and its value.
    pub cholesky_failure: Option<(usize, f64)>,
    /// The smallest eigenvalue of the symmetric part `(P + Pᵀ)/2`.
    pub min_eigenvalue: T,
    /// The largest eigenvalue of the symmetric part.
    pub max_eigenvalue: T,
    /// `λmax / λmin` (the seed's `cond(M)`, valid for a symmetric positive definite matrix);
    /// infinite when `λmin ≤ 0`.
    pub condition_number: T,
}

impl<T: Real> CovarianceHealth<T> {
    /// Examines `p` (square; eigenvalues by nalgebra's symmetric QR algorithm).
    pub fn of<N: Dim>(p: &OMatrix<T, N, N>) -> Result<Self>
    where
        DefaultAllocator: Allocator<N, N>,
    {
        let n = p.nrows();
        crate::linalg::ensure_shape("covariance P", p, n, n)?;
        crate::linalg::ensure_finite("covariance P", p)?;
        let (symmetry_error, i, j) = max_asymmetry(p);
        let negative_diagonal = (0..n)
            .find(|&k| p[(k, k)] < T::zero())
            .map(|k| (k, p[(k, k)]));
        let cholesky_failure = match Cholesky::new(p, "covariance P") {
            Ok(_) => None,
            Err(EstimationError::NotPositiveDefinite { index, pivot, .. }) => Some((index, pivot)),
            Err(e) => return Err(e),
        };
        let half = T::of(0.5);
        let sym = DMatrix::from_fn(n, n, |r, c| (p[(r, c)] + p[(c, r)]) * half);
        let eig = sym.symmetric_eigenvalues();
        let (mut lo, mut hi) = (T::zero(), T::zero());
        if n > 0 {
            lo = eig.min();
            hi = eig.max();
        }
        let condition_number = if lo > T::zero() {
            hi / lo
        } else {
            T::of(f64::INFINITY)
        };
        Ok(Self {
            symmetry_error,
            symmetry_error_at: (i, j),
            negative_diagonal,
            cholesky_failure,
            min_eigenvalue: lo,
            max_eigenvalue: hi,
            condition_number,
        })
    }

    /// Positive definite (the factorization succeeded) and no negative diagonal element.
    pub fn is_positive_definite(&self) -> bool {
        self.cholesky_failure.is_none() && self.negative_diagonal.is_none()
    }
}

/// Thresholds of the [`SleepMonitor`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SleepConfig {
    /// Number of updates in the moving window (at least 2).
    pub window: usize,
    /// The windowed average of NIS/m above which innovations count as "too large"
    /// (a consistent filter has an average of 1; e.g. 3).
    pub nis_per_dof: f64,
    /// The ratio `trace P(newest) / trace P(oldest)` in the window at or below which the
    /// covariance counts as shrinking (e.g. 1.0: not growing).
    pub trace_ratio: f64,
}

impl Default for SleepConfig {
    fn default() -> Self {
        Self {
            window: 50,
            nis_per_dof: 3.0,
            trace_ratio: 1.0,
        }
    }
}

/// What the [`SleepMonitor`] concluded after one update.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SleepStatus {
    /// The windowed average of NIS/m (`None` until the window is full).
    pub average_nis_per_dof: Option<f64>,
    /// `trace P(newest) / trace P(oldest)` over the window (`None` until the window is full).
    pub trace_ratio: Option<f64>,
    /// The filter is "going to sleep": the covariance shrinks while the normalized
    /// innovations stay well above their expected value.
    pub asleep: bool,
}

/// Detects the "going to sleep" symptom over a moving window of updates: the trace of `P`
/// shrinking (or not growing) while the average normalized innovation squared per degree of
/// freedom stays well above 1 — the filter trusts its own estimate more than the evidence
/// warrants (typically `Q` set far too small).
#[derive(Debug, Clone, PartialEq)]
pub struct SleepMonitor {
    config: SleepConfig,
    window: VecDeque<(f64, f64)>,
}

impl SleepMonitor {
    /// A monitor with validated thresholds.
    pub fn new(config: SleepConfig) -> Result<Self> {
        if config.window < 2 {
            return Err(EstimationError::InvalidParameter {
                what: "sleep monitor window",
                reason: "must hold at least 2 updates",
            });
        }
        if !(config.nis_per_dof > 0.0 && config.nis_per_dof.is_finite()) {
            return Err(EstimationError::InvalidParameter {
                what: "sleep monitor NIS threshold",
                reason: "must be positive and finite",
            });
        }
        if !(config.trace_ratio > 0.0 && config.trace_ratio.is_finite()) {
            return Err(EstimationError::InvalidParameter {
                what: "sleep monitor trace ratio",
                reason: "must be positive and finite",
            });
        }
        Ok(Self {
            config,
            window: VecDeque::with_capacity(config.window),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &SleepConfig {
        &self.config
    }

    /// Records one update: the trace of `P(+)`, the NIS and the measurement dimension `m`.
    pub fn record<T: Real>(&mut self, trace: T, nis: T, m: usize) -> Result<SleepStatus> {
        let (trace, nis) = (trace.to_f64_lossless(), nis.to_f64_lossless());
        if !trace.is_finite() || !nis.is_finite() || m == 0 {
            return Err(EstimationError::InvalidParameter {
                what: "sleep monitor sample",
                reason: "trace and NIS must be finite and m positive",
            });
        }
        let per_dof = nis / m as f64;
        if self.window.len() == self.config.window {
            self.window.pop_front();
        }
        self.window.push_back((trace, per_dof));
        if self.window.len() < self.config.window {
            return Ok(SleepStatus {
                average_nis_per_dof: None,
                trace_ratio: None,
                asleep: false,
            });
        }
        let average = self.window.iter().map(|w| w.1).sum::<f64>() / self.window.len() as f64;
        let first = self.window.front().map_or(trace, |w| w.0);
        let ratio = if first > 0.0 {
            trace / first
        } else {
            f64::INFINITY
        };
        Ok(SleepStatus {
            average_nis_per_dof: Some(average),
            trace_ratio: Some(ratio),
            asleep: average > self.config.nis_per_dof && ratio <= self.config.trace_ratio,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix2, Matrix3};

    #[test]
    fn reports_asymmetry_negative_diagonal_failing_pivot_and_condition() {
        let p = Matrix3::new(4.0f64, 1.0, 0.0, 1.0 + 1e-9, 2.0, 0.0, 0.0, 0.0, 1.0);
        let h = CovarianceHealth::of(&p).unwrap();
        assert!(h.is_positive_definite());
        assert!((h.symmetry_error - 1e-9).abs() < 1e-15);
        assert_eq!(h.symmetry_error_at, (0, 1));
        // eigenvalues of [[4,1],[1,2]] are 3 ± √2, and 1
        assert!((h.max_eigenvalue - (3.0 + 2f64.sqrt())).abs() < 1e-8);
        assert!((h.min_eigenvalue - 1.0).abs() < 1e-12);
        assert!((h.condition_number - (3.0 + 2f64.sqrt())).abs() < 1e-8);

        let bad = Matrix2::new(1.0f64, 2.0, 2.0, 1.0);
        let h = CovarianceHealth::of(&bad).unwrap();
        assert_eq!(h.cholesky_failure.map(|f| f.0), Some(1));
        assert!(h.negative_diagonal.is_none());
        assert!((h.min_eigenvalue + 1.0).abs() < 1e-12);
        assert!(h.condition_number.is_infinite());
        let neg = Matrix2::new(1.0f64, 0.0, 0.0, -1e-3);
        let h = CovarianceHealth::of(&neg).unwrap();
        assert_eq!(h.negative_diagonal, Some((1, -1e-3)));
        assert!(!h.is_positive_definite());
    }

    #[test]
    fn monitor_validates_its_thresholds() {
        let bad = SleepConfig {
            window: 1,
            ..SleepConfig::default()
        };
        assert!(SleepMonitor::new(bad).is_err());
        let mut m = SleepMonitor::new(SleepConfig::default()).unwrap();
        assert!(m.record(f64::NAN, 1.0, 1).is_err());
    }
}
