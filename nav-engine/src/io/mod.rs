//! Readers and writers of navigation data files.
//!
//! One format per file. Every reader is a streaming iterator over `Result<record, IoError>`:
//! memory does not grow with the length of the data. Every error names the file, the line
//! (or byte offset for binary files) and, for a bad value, the field number and name, e.g.
//! `imu_kfgins.txt:1234: field 5 (dv_x): invalid float 'abc'`. Time going backwards is an
//! error. Writers write to a temporary file beside the target and rename it only when
//! [`finish`](kfgins_nav::NavResultWriter::finish) succeeds, so a failed or interrupted run
//! never leaves a half-written file under the final name.
//!
//! | format | module |
//! |---|---|
//! | KF-GINS IMU text (Δθ, Δv) | [`kfgins_imu`] |
//! | KF-GINS GNSS text (7 or 13 columns) | [`kfgins_gnss`] |
//! | KF-GINS navigation result | [`kfgins_nav`] |
//! | RTKLIB `.pos` solution | [`rtklib_pos`] |
//! | RTKLIB `.tag` time-tag file | [`rtklib_tag`] |
//! | raw IMU CSV (g, deg/s, ms counter) | [`raw_imu`] |
//! | raw IMU + tag → GPS-timed samples | [`raw_convert`] |
//! | CSV solutions (serde records) | [`solution_csv`] |
//! | any reader, in a second thread | [`read_ahead`] |
//! | Doppler, barometer, heading, pseudorange text | [`aid_text`] |

pub mod aid_text;
mod atomic;
mod error;
pub mod kfgins_gnss;
pub mod kfgins_imu;
pub mod kfgins_nav;
pub mod raw_convert;
pub mod raw_imu;
pub mod read_ahead;
pub mod rtklib_pos;
pub mod rtklib_tag;
pub mod solution_csv;
mod text;
pub mod time;

pub use atomic::AtomicFile;
pub use error::IoError;
pub use text::{RecordFormat, Records, open_text};
