//! Sextant's `nav` command as a library: data readers and writers ([`io`]), the GNSS/INS
//! integration engine ([`engine`]), the evaluation
//! protocol ([`evaluate`]), the `nav evaluate` command ([`evaluate_cmd`]) and the demo's
//! simulated flight with truth ([`flight`]).
#![warn(missing_docs)]

pub mod engine;
pub mod evaluate;
pub mod evaluate_cmd;
pub mod flight;
pub mod io;
pub mod plot;
pub mod progress;
pub mod raw_run;
pub mod run;
