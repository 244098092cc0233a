//! One test binary for the crate's integration tests: each file in this folder is a
//! module here (one link of the dependencies instead of one per file). A new test
//! file must be added below; `.ci/run` checks that none is left out.

mod alignment_stationary;
mod error_model_discretize;
mod error_model_f_matrix;
mod error_model_nonlinear;
mod error_model_physics;
mod error_model_strapdown;
mod error_model_written_out;
mod jacobian_method;
