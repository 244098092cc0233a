//! Workspace-level scenario tests live in `tests/`; this library holds what they share with
//! the examples: the error-state filter [`harness`] of the aids, and the tightly vs loosely
//! coupled GNSS/INS scenario with a reduced-tracking window ([`tight_scenario`]).
#![warn(missing_docs)]

pub mod harness;
pub mod tight_scenario;
