//! # nav-engine
//!
//! Sextant's GNSS/INS integration as a library: the closed-loop error-state engine
//! ([`engine`]), the data readers and writers ([`io`]: KF-GINS text files, RTKLIB `.pos`, raw
//! IMU CSV with RTKLIB `.tag` time tags), the evaluation protocol ([`evaluate`]) and the
//! registry by which a configuration names its aids ([`registry`]). A run from a
//! configuration, with the built-in aids, is the `nav-run` crate's.
//!
//! The key design choices: a run is a stream — readers yield time-ordered records, the
//! engine mechanizes every IMU sample and updates at every aiding epoch, and each solution
//! epoch goes to a [`Sink`](engine::Sink) (the output files, and any observer a caller adds:
//! the command line's figures are one). Memory does not grow with the length of the data,
//! and nothing here prints, parses arguments or draws: the `nav` command (`nav-cli`) does.
//! And the engine knows its aids only as plug-ins: a list of
//! [`Sensor`](engine::Sensor)s, each bringing its readings, its model and its states; no
//! file here names a particular aid (the built-in ones are `nav_run::sensors`, each in one
//! file).
#![warn(missing_docs)]

pub mod checked;
pub mod engine;
pub mod evaluate;
pub mod io;
pub mod registry;
