//! The raw-file front end of `nav run`: the IMU log as recorded (CSV + RTKLIB `.tag`) and
//! the RTKLIB `.pos` solution become the two time-ordered streams the integration engine
//! takes — IMU increments in the vehicle frame and GNSS fixes with velocities — plus an
//! initial state aligned from the data ([`align`]).
//!
//! ## Time handling
//!
//! Everything is GPS time, seconds of week of one week (the drive does not cross a week
//! boundary; the IMU clock carries the week in [`CounterClock`](nav_engine::io::raw_convert::CounterClock)).
//!
//! - **IMU.** The tag header gives the GPST of the log's opening and its last entry the
//!   elapsed logging time; the sensor's millisecond counter is mapped linearly onto that
//!   span (absorbing the sensor clock's 292 ppm drift) and the **logging delay** `δ` is added,
//!   `t(c) = t_open + (c − c₁) T/(c_L − c₁) + δ` ([`nav_engine::io::raw_convert`]). δ is the time
//!   by which the logger stamps a sample after it was measured (serial buffering): −0.125 s
//!   for drive_0708, `RawImuConversion::logging_delay`. An increment covers
//!   `(t_{j−1}, t_j]` and is stamped `t_j`, the KF-GINS convention.
//! - **GNSS.** `.pos` epochs are receiver measurement times in GPST (`UTC` files are shifted
//!   by the 18 leap seconds); seconds of week are computed from the calendar time exactly,
//!   without the 72 ns round-off of `info.json`.
//! - Both streams strictly increase in time (the readers refuse anything else, with file and
//!   line); the engine advances the IMU to each GNSS epoch.
//!
//! The result is the same stream as the peer's `kf-gins-format/` files to their printing
//! precision (`nav-cli/tests/io_raw_convert.rs`), but computed here from the recording.

mod alignment;
pub mod config;
mod gnss;

pub use alignment::{AlignFromDataError, AlignmentOptions, InitialAlignment, align};
pub use config::{RawRunConfig, RawRunResult, initial_from_alignment, is_raw_config, run_file};
pub use gnss::{PosFixes, fix_from_pos, horizontal_speed};

use nav_engine::io::IoError;
use nav_engine::io::raw_convert::{IncrementIter, RawImuConversion, RawImuLog};
use std::path::{Path, PathBuf};

/// The three raw files and how to read them.
#[derive(Debug, Clone, PartialEq)]
pub struct RawInputs {
    /// The IMU CSV log.
    pub imu_csv: PathBuf,
    /// Its RTKLIB time-tag file.
    pub imu_tag: PathBuf,
    /// The RTKLIB `.pos` solution (geodetic, with velocities for the course heading).
    pub pos: PathBuf,
    /// Mounting, units, logging delay, tag time system.
    pub conversion: RawImuConversion,
    /// Worst accepted `.pos` quality flag (1 fixed, 2 float, ...).
    pub max_quality: u8,
}

impl RawInputs {
    /// The vendored drive_0708 files under `data_dir` (`data/drive_0708`), fixed and float
    /// epochs (as in the peer's KF-GINS GNSS file).
    pub fn drive_0708(data_dir: impl AsRef<Path>) -> Self {
        let raw = data_dir.as_ref().join("raw");
        Self {
            imu_csv: raw.join("imu_1934.csv"),
            imu_tag: raw.join("imu_1934.csv.tag"),
            pos: raw.join("gnss_1934_sf.pos"),
            conversion: RawImuConversion::drive_0708(),
            max_quality: 2,
        }
    }

    /// Validates the IMU log (every row, the tag file) and returns the opened run.
    pub fn open(&self) -> Result<RawRun, IoError> {
        Ok(RawRun {
            log: RawImuLog::open(&self.imu_csv, &self.imu_tag, self.conversion)?,
            pos: self.pos.clone(),
            max_quality: self.max_quality,
        })
    }
}

/// Opened raw inputs: each stream can be started any number of times.
#[derive(Debug, Clone)]
pub struct RawRun {
    log: RawImuLog,
    pos: PathBuf,
    max_quality: u8,
}

impl RawRun {
    /// The IMU increments, vehicle frame, GPS seconds of week (module doc).
    pub fn increments(&self) -> Result<IncrementIter, IoError> {
        self.log.increments()
    }

    /// The GNSS fixes of quality up to `max_quality`.
    pub fn fixes(&self) -> Result<PosFixes, IoError> {
        PosFixes::open(&self.pos, self.max_quality)
    }

    /// The IMU rate \[Hz\]: the inverse of the median interval of the first
    /// [`RATE_SAMPLES`](nav_engine::engine::RATE_SAMPLES) increments.
    pub fn imu_rate(&self) -> Result<f64, IoError> {
        let mut times = Vec::new();
        for i in self
            .increments()?
            .take(nav_engine::engine::RATE_SAMPLES + 1)
        {
            times.push(i?.time);
        }
        Ok(nav_engine::engine::RunStart::measured_rate(&times))
    }

    /// The IMU log (its clock, for the record).
    pub fn imu_log(&self) -> &RawImuLog {
        &self.log
    }

    /// The initial state aligned from the first minutes of both streams.
    pub fn align(
        &self,
        options: &AlignmentOptions,
    ) -> Result<InitialAlignment, AlignFromDataError> {
        align(self.increments()?, self.fixes()?, options)
    }
}
