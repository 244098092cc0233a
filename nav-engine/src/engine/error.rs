//! The error type of the integration engine.

use crate::io::IoError;
use estimation_core::EstimationError;
use ins_models::InsError;
use ins_models::error_model::ErrorModelError;

/// What can go wrong while integrating; every variant says when (GPS seconds of week) or
/// which input.
#[derive(Debug, thiserror::Error)]
pub enum EngineError {
    /// An input file is malformed (file, line and field are in the message).
    #[error(transparent)]
    Input(#[from] IoError),
    /// The error model could not be built from the configuration.
    #[error("error model: {0}")]
    Model(#[from] ErrorModelError),
    /// A setting is invalid.
    #[error("invalid setting `{what}`: {reason}")]
    Setting {
        /// The setting.
        what: &'static str,
        /// Why it is invalid.
        reason: String,
    },
    /// The filter failed (non-finite input, loss of positive definiteness, …); the filter
    /// state is unchanged by the failed step.
    #[error("t = {time:.3} s: {stage} failed")]
    Filter {
        /// GPS seconds of week.
        time: f64,
        /// `"start"` or `"propagate"`.
        stage: &'static str,
        /// The estimation error.
        #[source]
        source: EstimationError,
    },
    /// An aid's update failed (non-finite innovation, singular `S`, …); the filter and the
    /// navigation state are unchanged by it.
    #[error("t = {time:.3} s: update {aid} failed")]
    Update {
        /// GPS seconds of week.
        time: f64,
        /// The outcome name of the aid (`gnss_position`, `nhc`, …).
        aid: &'static str,
        /// The estimation error.
        #[source]
        source: EstimationError,
    },
    /// The mechanization rejected an IMU sample.
    #[error("t = {time:.6} s: IMU sample rejected")]
    Mechanization {
        /// GPS seconds of week of the sample.
        time: f64,
        /// The mechanization error.
        #[source]
        source: InsError,
    },
    /// An input's time does not increase.
    #[error("{what}: time goes backwards: {time} after {previous}")]
    TimeBackwards {
        /// Which input.
        what: &'static str,
        /// The offending time.
        time: f64,
        /// The time before it.
        previous: f64,
    },
    /// The IMU samples have a gap longer than the configured limit (and no bridge).
    #[error("IMU gap of {:.3} s before the sample at {time:.3} s of week (the limit is {max:.3} s)", time - previous)]
    ImuGap {
        /// GPS seconds of week of the sample after the gap.
        time: f64,
        /// Of the sample before it.
        previous: f64,
        /// The limit \[s\].
        max: f64,
    },
    /// The IMU data ended before the start time (or is empty).
    #[error("no IMU data after the start time {start}")]
    NoImuData {
        /// The configured start \[s of week\].
        start: f64,
    },
}
