//! Sextant's `nav` command as a library: data readers and writers ([`io`]), the GNSS/INS
//! integration engine ([`engine`]), the evaluation
//! protocol ([`evaluate`]) and the `nav evaluate` command ([`evaluate_cmd`]).
#![warn(missing_docs)]

pub mod engine;
pub mod evaluate;
pub mod evaluate_cmd;
pub mod io;
pub mod plot;
pub mod progress;
pub mod raw_run;
pub mod run;
