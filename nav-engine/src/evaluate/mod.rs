//! The evaluation protocol of `data/drive_0708` (the one the KF-GINS peer figures use).
//!
//! - **Reference**: RTK-fixed GNSS epochs — the Q = 1 epochs of an RTKLIB `.pos` file, or
//!   every epoch of a KF-GINS GNSS file (which has no quality flag).
//! - **Compared point**: the antenna, `r_ant = r_imu + C_b^n l^b` with the lever arm
//!   `l^b = [0, −0.05, 0]` m (vehicle frame) and `C_b^n` from the solution's roll/pitch/yaw
//!   ([`antenna`]), computed at every solution epoch and interpolated linearly in time to each
//!   reference epoch inside the solution's span.
//! - **Errors**: north/east/down differences in metres on the reference's meridian and prime
//!   vertical radii; horizontal `H = √(δN² + δE²)`, vertical `V = |δD|`, 3-D velocity error
//!   against the reference velocity when the reference has one.
//! - **Figures** ([`protocol`]): RMS and maximum of H and V over all epochs from 100 s after the
//!   first reference epoch; for each outage window (from `info.json`) the maximum H and V inside
//!   it (all epochs, the 100 s skip does not apply), the RMS over outages of those maxima,
//!   their maximum, and the RMS of H and V over all in-outage epochs.
//!
//! Window and skip boundaries are compared with a 1 ms tolerance, because `info.json` stores
//! them as seconds of week computed through an `f64` count of seconds since 1980 (they carry
//! a +72 ns error; see [`TIME_TOLERANCE`]).

pub mod antenna;
pub mod outages;
pub mod protocol;
pub mod reference;
pub mod tap;

pub use outages::{OutageSchedule, Outages};
pub use protocol::{
    ErrorSummary, Evaluation, EvaluationConfig, OutageResult, OutageSummary, SolutionEpoch,
    evaluate,
};
pub use reference::{Reference, ReferenceEpoch};
pub use tap::EvaluationTap;

use std::path::PathBuf;

use crate::io::IoError;

/// Boundary tolerance \[s\] for outage windows and the initial skip.
pub const TIME_TOLERANCE: f64 = 1e-3;

/// Why an evaluation could not be made.
#[derive(Debug, thiserror::Error)]
pub enum EvaluationError {
    /// Reading an input failed.
    #[error(transparent)]
    Io(#[from] IoError),
    /// The outage file is not valid.
    #[error("{}: {problem}", path.display())]
    Outages {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        problem: String,
    },
    /// No reference epoch falls inside the solution's time span (after the skip).
    #[error("no reference epoch inside the solution's time span {first}..{last} s")]
    NoOverlap {
        /// First solution time \[s of week\].
        first: f64,
        /// Last solution time \[s of week\].
        last: f64,
    },
    /// A command-line argument is invalid.
    #[error("{0}")]
    BadArgument(String),
    /// The solution has fewer than two epochs.
    #[error("the solution has fewer than two epochs")]
    TooShort,
}
