//! Workspace-level scenario tests live in `tests/`; this library holds what they share: the
//! error-state filter [`harness`] of the aids.
#![warn(missing_docs)]

pub mod harness;
