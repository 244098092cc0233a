//! The error type of the INS models.

use thiserror::Error;

/// What can go wrong in mechanization, instrument models and the simulator.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum InsError {
    /// An input was NaN or infinite.
    #[error("{what} is not finite ({value})")]
    NotFinite {
        /// Which input.
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A time step was zero, negative or not finite.
    #[error("time step {dt} s is not positive (step {step})")]
    BadTimeStep {
        /// The step \[s\].
        dt: f64,
        /// Index of the step.
        step: u64,
    },
    /// A parameter is outside its valid range.
    #[error("invalid {what}: {reason}")]
    InvalidParameter {
        /// Which parameter.
        what: String,
        /// Why.
        reason: String,
    },
}

/// Result type of this crate.
pub type Result<T, E = InsError> = std::result::Result<T, E>;
