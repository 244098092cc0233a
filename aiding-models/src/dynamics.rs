//! The stochastic model of the error states an aid appends: the continuous blocks `F_a`,
//! `Q_c,a` of `ẋ_a = F_a x_a + w_a`.
//!
//! Per component, the models of [`StochasticModel`] (Gelb 1974, §3.8, table 3.8-1):
//!
//! | model | `ẋ` | `F` | `Q_c` |
//! |---|---|---|---|
//! | random constant | `0` | `0` | `0` |
//! | random walk | `w` | `0` | `q` |
//! | first-order Gauss–Markov | `−x/τ + w` | `−1/τ` | `2σ²/τ` |
//!
//! Aids whose states are coupled (a receiver clock: bias driven by drift) build the blocks
//! directly with [`AppendedDynamics::new`].

use ins_models::error_model::StochasticModel;
use nalgebra::DMatrix;

/// `F_a` and `Q_c,a` of an aid's appended states (square, of the appended dimension).
#[derive(Debug, Clone, PartialEq)]
pub struct AppendedDynamics {
    /// Continuous dynamics block `F_a`.
    pub f: DMatrix<f64>,
    /// Continuous driving-noise density `Q_c,a` (symmetric, positive semi-definite).
    pub qc: DMatrix<f64>,
}

impl Default for AppendedDynamics {
    /// No appended states (0 × 0 blocks).
    fn default() -> Self {
        Self {
            f: DMatrix::zeros(0, 0),
            qc: DMatrix::zeros(0, 0),
        }
    }
}

impl AppendedDynamics {
    /// General blocks (the caller guarantees both are `n × n`).
    pub fn new(f: DMatrix<f64>, qc: DMatrix<f64>) -> Self {
        Self { f, qc }
    }

    /// Independent components, one [`StochasticModel`] each: `F = diag(decay)`,
    /// `Q_c = diag(psd)`.
    pub fn diagonal(models: &[StochasticModel]) -> Self {
        let n = models.len();
        let f = DMatrix::from_fn(
            n,
            n,
            |i, j| {
                if i == j { models[i].decay_rate() } else { 0.0 }
            },
        );
        let qc = DMatrix::from_fn(n, n, |i, j| {
            if i == j {
                models[i].noise_density()
            } else {
                0.0
            }
        });
        Self { f, qc }
    }

    /// Number of states.
    pub fn dim(&self) -> usize {
        self.f.nrows()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn diagonal_blocks_are_the_models_decay_and_density() {
        let d = AppendedDynamics::diagonal(&[
            StochasticModel::RandomConstant,
            StochasticModel::RandomWalk { psd: 0.5 },
            StochasticModel::GaussMarkov {
                sigma: 2.0,
                correlation_time: 100.0,
            },
        ]);
        assert_eq!(d.dim(), 3);
        assert_eq!(d.f[(2, 2)], -0.01);
        assert_eq!(d.qc[(1, 1)], 0.5);
        assert_eq!(d.qc[(2, 2)], 2.0 * 4.0 / 100.0);
        assert_eq!(d.f.sum() + 0.01, 0.0);
        assert_eq!(AppendedDynamics::default().dim(), 0);
    }
}
