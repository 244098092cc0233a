//! One test binary for the crate's integration tests: each file in this folder is a
//! module here (one link of the dependencies instead of one per file). A new test
//! file must be added below; `.ci/run` checks that none is left out.

mod aids_convergence;
mod aids_monte_carlo;
mod book_derivations;
mod exercises;
mod notes_errata_book;
mod rest_updates;
mod stationary_ins_filters;
mod tight_window;
