//! # nav-run
//!
//! A run of Sextant's integration engine ([`nav_engine`]) from its configuration: the
//! built-in aids as engine sensors, one file each, and the registry a configuration's
//! `[[aid]]` tables are built by ([`sensors`]); the `nav run` configuration and its
//! execution — the engine fed from the input readers, the solution written, the evaluation
//! protocol applied ([`run`]); raw-file runs that align from the data ([`raw_run`]); and a
//! simulated flight with truth ([`flight`]).
//!
//! The key design choice is the split from the engine: `nav-engine` knows aids only through
//! its plug-in traits and names none of them; everything that does name an aid — its
//! sensor, its settings table, the configuration that lists it — is here, or in a user's
//! own program, which registers its aids the same way.
#![warn(missing_docs)]

pub mod flight;
pub mod raw_run;
pub mod run;
pub mod sensors;
