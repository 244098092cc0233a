//! Errors of the error-state models.

use estimation_core::EstimationError;
use thiserror::Error;

/// What can go wrong when building or discretizing an error-state model.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ErrorModelError {
    /// The augmentation does not have the number of states of the model type.
    #[error("the augmentation has {found} states, but the model type has {expected}")]
    StateCount {
        /// States of the model type (`N`).
        expected: usize,
        /// States of the requested augmentation.
        found: usize,
    },
    /// A stochastic model parameter is not usable.
    #[error("invalid stochastic model for `{block}`: {reason}")]
    InvalidStochasticModel {
        /// The state block.
        block: &'static str,
        /// Why it is invalid.
        reason: &'static str,
    },
    /// A noise density or time step is negative or not finite.
    #[error("invalid {what}: {value} (must be finite and non-negative)")]
    InvalidParameter {
        /// Which parameter.
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// An error from the estimation core (layout, Van Loan discretization).
    #[error(transparent)]
    Estimation(#[from] EstimationError),
}
