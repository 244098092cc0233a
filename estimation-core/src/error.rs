//! The error type of the estimation core.
//!
//! Errors are values: every variant says what went wrong and where. A filter operation that
//! returns an error leaves the filter exactly as it was before the call.

use thiserror::Error;

/// Everything that can go wrong in the estimation core.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum EstimationError {
    /// An input contained NaN or an infinity.
    #[error("{what} is not finite: element {index} (column-major) is {value}")]
    NotFinite {
        /// Which input (e.g. "measurement z", "covariance P").
        what: &'static str,
        /// Column-major index of the first offending element.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// A matrix that must be positive definite is not: its factorization met a
    /// non-positive pivot.
    #[error("{what} is not positive definite: pivot {index} is {pivot:e}")]
    NotPositiveDefinite {
        /// Which matrix (e.g. "innovation covariance S").
        what: &'static str,
        /// Index of the pivot where the factorization failed.
        index: usize,
        /// The value of that pivot.
        pivot: f64,
    },
    /// A matrix that must be symmetric is not.
    #[error("{what} is not symmetric: |a({row},{col}) - a({col},{row})| = {difference:e}")]
    NotSymmetric {
        /// Which matrix.
        what: &'static str,
        /// Row of the largest asymmetry.
        row: usize,
        /// Column of the largest asymmetry.
        col: usize,
        /// The absolute difference.
        difference: f64,
    },
    /// Operand shapes do not agree.
    #[error("dimension mismatch in {what}: expected {expected:?}, found {found:?}")]
    DimensionMismatch {
        /// Which operand.
        what: &'static str,
        /// Expected (rows, columns).
        expected: (usize, usize),
        /// Found (rows, columns).
        found: (usize, usize),
    },
    /// A parameter is outside its valid range.
    #[error("invalid {what}: {reason}")]
    InvalidParameter {
        /// Which parameter.
        what: &'static str,
        /// Why it is invalid.
        reason: &'static str,
    },
    /// A state block name is used twice in a layout.
    #[error("state layout already has a block named `{name}`")]
    DuplicateBlock {
        /// The repeated name.
        name: String,
    },
    /// A state block name is not in the layout.
    #[error("state layout has no block named `{name}`")]
    UnknownBlock {
        /// The requested name.
        name: String,
    },
    /// Time went backwards or did not advance where it must.
    #[error("time must not go backwards: {previous} s followed by {current} s")]
    TimeNotIncreasing {
        /// The previous time.
        previous: f64,
        /// The offending time.
        current: f64,
    },
}
