//! The error-state filter of the engine, chosen by configuration: a covariance-form Kalman
//! filter (conventional, Joseph, De Vries) or the UD filter, at a fixed state size.

use estimation_core::filter::{CovarianceForm, Filter, Gate, Kalman, UpdateReport};
use estimation_core::ud::Ud;
use estimation_core::{EstimationError, Result};
use ins_models::error_model::FSparsity;
use nalgebra::{Const, SMatrix, SVector};
use serde::{Deserialize, Serialize};

/// The measurement-update form of the error-state filter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FilterChoice {
    /// `P(+) = (I − KH) P(−)`.
    Conventional,
    /// Joseph form `(I − KH) P (I − KH)ᵀ + K R Kᵀ`.
    #[default]
    Joseph,
    /// De Vries's symmetric mechanization of the Joseph form (the seed's eqs. (1)–(3)).
    DeVries,
    /// Bierman–Thornton UD factorization.
    Ud,
}

impl FilterChoice {
    /// Every choice, in report order.
    pub const ALL: [FilterChoice; 4] = [
        FilterChoice::Conventional,
        FilterChoice::Joseph,
        FilterChoice::DeVries,
        FilterChoice::Ud,
    ];

    /// The configuration name.
    pub fn name(self) -> &'static str {
        match self {
            FilterChoice::Conventional => "conventional",
            FilterChoice::Joseph => "joseph",
            FilterChoice::DeVries => "devries",
            FilterChoice::Ud => "ud",
        }
    }
}

/// An `N`-state error filter of one of the [`FilterChoice`] kinds.
#[derive(Debug, Clone, PartialEq)]
pub enum ErrorFilter<const N: usize> {
    /// Covariance form.
    Kalman(Kalman<f64, Const<N>, CovarianceForm>),
    /// UD form.
    Ud(Ud<f64, Const<N>>),
}

impl<const N: usize> ErrorFilter<N> {
    /// A filter with a zero error estimate and covariance `p0`.
    pub fn new(choice: FilterChoice, p0: SMatrix<f64, N, N>) -> Result<Self> {
        let x0 = SVector::<f64, N>::zeros();
        let form = match choice {
            FilterChoice::Conventional => CovarianceForm::Conventional,
            FilterChoice::Joseph => CovarianceForm::Joseph,
            FilterChoice::DeVries => CovarianceForm::DeVries,
            FilterChoice::Ud => return Ok(Self::Ud(Ud::new(x0, p0)?)),
        };
        Ok(Self::Kalman(Kalman::new(x0, p0, form)?))
    }

    /// The estimated error state.
    pub fn state(&self) -> &SVector<f64, N> {
        match self {
            Self::Kalman(f) => f.state(),
            Self::Ud(f) => f.state(),
        }
    }

    /// The error covariance `P` (formed from `U D Uᵀ` for the UD filter).
    pub fn covariance(&self) -> SMatrix<f64, N, N> {
        match self {
            Self::Kalman(f) => *f.covariance_ref(),
            Self::Ud(f) => f.covariance(),
        }
    }

    /// The standard deviations `√P_ii` (without forming `P` for the UD filter).
    pub fn standard_deviations(&self) -> SVector<f64, N> {
        match self {
            Self::Kalman(f) => {
                let p = f.covariance_ref();
                SVector::from_fn(|i, _| p[(i, i)].max(0.0).sqrt())
            }
            Self::Ud(f) => {
                // P_ii = Σ_{j ≥ i} U_ij² D_j
                let (u, d) = (f.u(), f.d());
                SVector::from_fn(|i, _| {
                    (i..N)
                        .map(|j| u[(i, j)] * u[(i, j)] * d[j])
                        .sum::<f64>()
                        .max(0.0)
                        .sqrt()
                })
            }
        }
    }

    /// Time update of the error state: `δx = Φ δx`, `P = Φ P Φᵀ + Q_d`.
    pub fn propagate(&mut self, phi: &SMatrix<f64, N, N>, qd: &SMatrix<f64, N, N>) -> Result<()> {
        let x = phi * self.state();
        match self {
            Self::Kalman(f) => f.propagate(x, phi, qd),
            Self::Ud(f) => f.propagate(x, phi, qd),
        }
    }

    /// Time update with `Φ = I + step`, `step` zero outside `pattern`: the sparse
    /// `P = Φ P Φᵀ + Q_d` of [`FSparsity::propagate`] for the covariance forms (equal to
    /// [`propagate`](Self::propagate) to round-off), the dense Thornton step for UD. On an
    /// error nothing changes.
    pub fn propagate_sparse(
        &mut self,
        pattern: &FSparsity<N>,
        step: &SMatrix<f64, N, N>,
        qd: &SMatrix<f64, N, N>,
    ) -> Result<()> {
        let x = self.state() + step * self.state();
        match self {
            Self::Kalman(f) => {
                if let Some(index) = x.iter().position(|v| !v.is_finite()) {
                    return Err(EstimationError::NotFinite {
                        what: "propagated state",
                        index,
                        value: x[index],
                    });
                }
                let mut p = *f.covariance_ref();
                pattern.propagate(&mut p, step, qd, 1.0);
                f.set_covariance(p)?;
                f.set_state(x)
            }
            Self::Ud(f) => {
                let phi = SMatrix::<f64, N, N>::identity() + step;
                f.propagate(x, &phi, qd)
            }
        }
    }

    /// Measurement update with innovation `ν`, sensitivity `H`, noise `R` and a gate.
    pub fn correct<const M: usize>(
        &mut self,
        nu: &SVector<f64, M>,
        h: &SMatrix<f64, M, N>,
        r: &SMatrix<f64, M, M>,
        gate: Gate<f64>,
    ) -> Result<UpdateReport<f64, Const<M>>> {
        match self {
            Self::Kalman(f) => f.correct(nu, h, r, gate),
            Self::Ud(f) => f.correct(nu, h, r, gate),
        }
    }

    /// Resets the error estimate to zero after feedback (closed loop), keeping `P`.
    pub fn reset_state(&mut self) -> Result<()> {
        match self {
            Self::Kalman(f) => f.set_state(SVector::zeros()),
            Self::Ud(f) => f.set_state(SVector::zeros()),
        }
    }
}

/// Checks that a configured covariance diagonal is usable (finite, non-negative).
pub fn check_variances<const N: usize>(
    what: &'static str,
    v: &SVector<f64, N>,
) -> std::result::Result<(), EstimationError> {
    match (0..N).find(|&i| !(v[i].is_finite() && v[i] >= 0.0)) {
        None => Ok(()),
        Some(index) => Err(EstimationError::NotPositiveDefinite {
            what,
            index,
            pivot: v[index],
        }),
    }
}
