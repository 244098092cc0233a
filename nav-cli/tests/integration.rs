//! One test binary for the crate's integration tests: each file in this folder is a
//! module here (one link of the dependencies instead of one per file). A new test
//! file must be added below; `.ci/run` checks that none is left out.

mod allan;
mod common;
mod convex_tools;
mod demo;
mod io_evaluate;
mod io_fast_writers;
mod io_malformed;
mod io_raw_convert;
mod io_roundtrip;
mod io_vendored;
mod lkf;
mod lkf_errors;
mod observability_ins;
mod raw_alignment;
mod raw_inputs;
mod run_drive_0708;
mod run_jacobian;
mod seed_errata;
