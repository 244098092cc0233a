//! KF-GINS IMU text file: one sample per line,
//! `sow  dθx dθy dθz  dvx dvy dvz` — GPS seconds of week, angle increments \[rad\] and velocity
//! increments \[m/s\] over the interval that ends at `sow`, in the vehicle (front-right-down)
//! frame. Whitespace separated; `#` and `%` start comment lines.

use std::io::Write;
use std::path::{Path, PathBuf};

use nalgebra::Vector3;

use super::text::{Fields, finite, split_into};
use super::{AtomicFile, IoError};
use super::{RecordFormat, Records};

/// One IMU sample as increments over `(previous time, time]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImuIncrement {
    /// End of the interval, GPS seconds of week \[s\].
    pub time: f64,
    /// Angle increment Δθ \[rad\].
    pub delta_angle: Vector3<f64>,
    /// Velocity increment Δv \[m/s\].
    pub delta_velocity: Vector3<f64>,
}

const NAMES: [&str; 7] = [
    "time", "dtheta_x", "dtheta_y", "dtheta_z", "dv_x", "dv_y", "dv_z",
];

/// The KF-GINS IMU text format (a [`RecordFormat`]).
#[derive(Debug, Clone, Copy, Default)]
pub struct KfGinsImu;

/// Streaming reader of a KF-GINS IMU file (plain or gzip). Times must strictly increase.
pub type KfGinsImuReader = Records<KfGinsImu>;

impl KfGinsImuReader {
    /// Opens `path` (plain or gzip).
    pub fn open(path: impl AsRef<Path>) -> Result<Self, IoError> {
        Records::read(path, KfGinsImu)
    }
}

impl RecordFormat for KfGinsImu {
    type Record = ImuIncrement;

    fn parse(&mut self, path: &Path, line: u64, text: &str) -> Result<ImuIncrement, IoError> {
        let mut buf = [""; 8];
        let n = split_into(text.split_whitespace(), &mut buf);
        let fields = Fields {
            path,
            line,
            fields: &buf[..n.min(buf.len())],
        };
        if n != 7 {
            return Err(IoError::FieldCount {
                path: path.to_path_buf(),
                line,
                expected: "7",
                found: n,
            });
        }
        let mut v = [0.0; 7];
        for (i, name) in NAMES.iter().enumerate() {
            v[i] = fields.float(i, name)?;
        }
        Ok(ImuIncrement {
            time: v[0],
            delta_angle: Vector3::new(v[1], v[2], v[3]),
            delta_velocity: Vector3::new(v[4], v[5], v[6]),
        })
    }

    fn time(record: &ImuIncrement) -> Option<f64> {
        Some(record.time)
    }
}

/// Streaming writer of a KF-GINS IMU file; the file appears only after [`finish`](Self::finish).
pub struct KfGinsImuWriter {
    file: AtomicFile,
    previous: Option<f64>,
    records: u64,
}

impl KfGinsImuWriter {
    /// Starts writing `path` (through a temporary file).
    pub fn create(path: impl AsRef<Path>) -> Result<Self, IoError> {
        Ok(Self {
            file: AtomicFile::create(path)?,
            previous: None,
            records: 0,
        })
    }

    /// Appends one sample: times must strictly increase and every value be finite.
    pub fn write(&mut self, s: &ImuIncrement) -> Result<(), IoError> {
        let path = self.file.target().to_path_buf();
        let record = self.records + 1;
        let values = [
            s.time,
            s.delta_angle.x,
            s.delta_angle.y,
            s.delta_angle.z,
            s.delta_velocity.x,
            s.delta_velocity.y,
            s.delta_velocity.z,
        ];
        for (v, name) in values.iter().zip(NAMES) {
            finite(&path, record, name, *v)?;
        }
        if let Some(p) = self.previous
            && s.time <= p
        {
            return Err(IoError::BadRecord {
                path,
                record,
                problem: format!("time {} does not follow {}", s.time, p),
            });
        }
        let w = self.file.writer()?;
        // Rust prints the shortest text that parses back to the same f64: exact round trip.
        writeln!(
            w,
            "{} {:e} {:e} {:e} {:e} {:e} {:e}",
            values[0], values[1], values[2], values[3], values[4], values[5], values[6]
        )
        .map_err(|source| IoError::Write { path, source })?;
        self.previous = Some(s.time);
        self.records = record;
        Ok(())
    }

    /// Flushes and moves the file to its final name.
    pub fn finish(self) -> Result<PathBuf, IoError> {
        self.file.commit()
    }
}
