//! Sextant's `nav` command as a library: what the command adds to the integration engine
//! of `nav-engine` — the `nav run` command ([`run_cmd`]), the `nav evaluate` command
//! ([`evaluate_cmd`]), the `nav allan` command ([`allan_cmd`]), the SVG figures ([`plot`]) and progress bars ([`progress`]).
#![warn(missing_docs)]

pub mod allan_cmd;
pub mod evaluate_cmd;
pub mod plot;
pub mod progress;
pub mod run_cmd;
