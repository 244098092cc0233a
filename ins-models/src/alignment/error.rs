//! Errors of the alignment routines.

use estimation_core::EstimationError;
use thiserror::Error;

/// Why an alignment step could not produce an answer.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum AlignmentError {
    /// No samples were given.
    #[error("no {what} samples to average")]
    NoSamples {
        /// Which sensor.
        what: &'static str,
    },
    /// A sample or parameter is NaN or infinite.
    #[error("{what} is not finite at index {index}")]
    NotFinite {
        /// Which input.
        what: &'static str,
        /// Index of the offending sample (or 0 for a parameter).
        index: usize,
    },
    /// The mean specific force is too far from 1 g to be gravity: the vehicle is not
    /// stationary or the accelerometers are wrong.
    #[error("mean specific force {norm} m/s² is not gravity ({gravity} m/s² expected)")]
    NotStationary {
        /// Norm of the mean specific force.
        norm: f64,
        /// Expected gravity.
        gravity: f64,
    },
    /// The horizontal earth rate is not measurable with these gyros: heading is not
    /// observable by gyrocompassing (consumer MEMS, or too close to a pole).
    #[error(
        "heading unobservable: horizontal earth rate {horizontal_earth_rate:.3e} rad/s against gyro uncertainty {gyro_uncertainty:.3e} rad/s (heading σ would be {heading_sigma:.3} rad, limit {limit:.3} rad)"
    )]
    HeadingUnobservable {
        /// `Ω cos φ` \[rad/s\].
        horizontal_earth_rate: f64,
        /// Combined gyro uncertainty `√(σ_b² + N²/T)` \[rad/s\].
        gyro_uncertainty: f64,
        /// The heading standard deviation gyrocompassing would give \[rad\].
        heading_sigma: f64,
        /// The largest acceptable heading standard deviation \[rad\].
        limit: f64,
    },
    /// A configuration value is out of range.
    #[error("invalid {what}: {reason}")]
    InvalidParameter {
        /// Which parameter.
        what: &'static str,
        /// Why.
        reason: &'static str,
    },
    /// The filter or the error model failed.
    #[error("fine alignment filter: {0}")]
    Filter(String),
}

impl From<EstimationError> for AlignmentError {
    fn from(e: EstimationError) -> Self {
        Self::Filter(e.to_string())
    }
}

impl From<crate::error_model::ErrorModelError> for AlignmentError {
    fn from(e: crate::error_model::ErrorModelError) -> Self {
        Self::Filter(e.to_string())
    }
}
