//! One test binary for the crate's integration tests: each file in this folder is a
//! module here (one link of the dependencies instead of one per file). A new test
//! file must be added below; `.ci/run` checks that none is left out.

mod conformance;
mod consider;
mod devries;
mod double_double;
mod extended;
mod ill_conditioned;
mod notes_errata;
mod observability_basic;
mod observability_ins;
mod observability_random;
mod observability_time_varying;
mod peer_checksum;
mod psd_property;
mod sleep;
mod ud_common;
mod ud_conformance;
mod ud_consider;
mod ud_factor;
mod ud_ill_conditioned;
mod ud_invariants;
mod ud_long_run;
