//! Workspace-level scenario tests live in `tests/`; this library holds what they share with
//! the examples: the error-state filter [`harness`] of the aids, and the tightly vs loosely
//! coupled GNSS/INS scenario with a reduced-tracking window ([`tight_scenario`]), and the
//! simulated inputs of a `nav run` with Doppler, barometer and heading ([`sensor_run`]).
#![warn(missing_docs)]

pub mod harness;
pub mod sensor_run;
pub mod tight_run;
pub mod tight_scenario;
