//! One test binary for the crate's integration tests: each file in this folder is a
//! module here (one link of the dependencies instead of one per file). A new test
//! file must be added below; `.ci/run` checks that none is left out.

mod aid_jacobians;
mod differentiation;
mod exercises;
mod generated_vs_num_dual;
mod no_drift;
mod snapshots;
mod user_model;
