//! Raw IMU log as recorded for drive_0708: comma separated, no header, one sample per line,
//! `ax,ay,az,gx,gy,gz,counter` — specific force \[g\], angular rate \[deg/s\] in the sensor
//! frame, and the sensor's free-running millisecond counter.
//!
//! The counter is unwrapped: a drop by more than half the counter modulus is a wrap (the
//! modulus is 2³² by default, configurable for loggers with narrower counters); any other
//! drop, or a repeated value, is time going backwards and an error.

use std::path::Path;

use nalgebra::Vector3;

use super::IoError;
use super::text::{Fields, split_into};
use super::{RecordFormat, Records};

/// One raw sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RawImuRow {
    /// 1-based line number in the file.
    pub line: u64,
    /// Specific force \[g\], sensor frame.
    pub accel_g: Vector3<f64>,
    /// Angular rate \[deg/s\], sensor frame.
    pub gyro_deg_s: Vector3<f64>,
    /// Millisecond counter, unwrapped (monotone).
    pub counter_ms: u64,
}

const NAMES: [&str; 7] = [
    "accel_x", "accel_y", "accel_z", "gyro_x", "gyro_y", "gyro_z", "counter",
];

/// Default counter modulus (a `u32` millisecond counter).
pub const DEFAULT_COUNTER_MODULUS: u64 = 1 << 32;

/// The raw IMU CSV format (a [`RecordFormat`]): the millisecond counter is unwrapped at
/// its modulus and must increase.
#[derive(Debug, Clone, Copy)]
pub struct RawImu {
    modulus: u64,
    previous_raw: Option<u64>,
    offset: u64,
}

/// Streaming reader of the raw IMU CSV.
pub type RawImuReader = Records<RawImu>;

impl RawImuReader {
    /// Opens `path` with the default counter modulus 2³².
    pub fn open(path: impl AsRef<Path>) -> Result<Self, IoError> {
        Self::open_with_modulus(path, DEFAULT_COUNTER_MODULUS)
    }

    /// Opens `path` with a counter that wraps at `modulus` (e.g. 2¹⁶ for a 16-bit counter).
    pub fn open_with_modulus(path: impl AsRef<Path>, modulus: u64) -> Result<Self, IoError> {
        let format = RawImu {
            modulus: modulus.max(2),
            previous_raw: None,
            offset: 0,
        };
        Records::read(path, format)
    }
}

impl RecordFormat for RawImu {
    type Record = RawImuRow;

    fn time(_: &RawImuRow) -> Option<f64> {
        None // the counter is checked in `parse`
    }

    fn parse(&mut self, path: &Path, line: u64, text: &str) -> Result<RawImuRow, IoError> {
        let mut buf = [""; 8];
        let n = split_into(text.split(',').map(str::trim), &mut buf);
        let fields = Fields {
            path,
            line,
            fields: &buf[..n.min(buf.len())],
        };
        if n != 7 {
            return Err(fields.count_error("7"));
        }
        let mut v = [0.0; 6];
        for (i, x) in v.iter_mut().enumerate() {
            *x = fields.float(i, NAMES[i])?;
        }
        let raw: u64 = buf[6]
            .parse()
            .map_err(|_| fields.error(6, NAMES[6], "invalid unsigned integer", buf[6]))?;
        if raw >= self.modulus {
            return Err(fields.error(6, NAMES[6], "counter not below its modulus", buf[6]));
        }
        if let Some(p) = self.previous_raw {
            let mut next = raw + self.offset;
            if next <= p {
                if p - next > self.modulus / 2 {
                    self.offset += self.modulus;
                    next += self.modulus;
                } else {
                    return Err(IoError::TimeBackwards {
                        path: path.to_path_buf(),
                        line,
                        previous: p as f64 / 1000.0,
                        current: next as f64 / 1000.0,
                    });
                }
            }
            self.previous_raw = Some(next);
        } else {
            self.previous_raw = Some(raw);
        }
        Ok(RawImuRow {
            line,
            accel_g: Vector3::new(v[0], v[1], v[2]),
            gyro_deg_s: Vector3::new(v[3], v[4], v[5]),
            counter_ms: raw + self.offset,
        })
    }
}
