//! Workspace-level scenario tests live in `tests/`; this library holds the scenario
//! harnesses they share with the examples.
#![warn(missing_docs)]

// tightly vs loosely coupled GNSS/INS with a reduced-tracking window
pub mod tight_scenario;
