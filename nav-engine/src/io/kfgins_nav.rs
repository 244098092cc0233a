//! KF-GINS navigation result: one epoch per line,
//! `week sow lat lon h vN vE vD roll pitch yaw` — GPS week (KF-GINS itself writes 0), seconds
//! of week, latitude and longitude \[deg\], ellipsoidal height \[m\], velocity north/east/down
//! \[m/s\], and the attitude of the vehicle (IMU body) frame with respect to the local NED frame
//! as roll, pitch, yaw \[deg\] (z-y-x Euler angles). Whitespace separated; gzip input accepted.

use std::io::Write;
use std::path::{Path, PathBuf};

use nalgebra::Vector3;

use super::text::{Fields, finite, split_into};
use super::{AtomicFile, IoError};
use super::{RecordFormat, Records};

/// One epoch of a navigation solution in the KF-GINS layout.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct NavRecord {
    /// GPS week (0 when unknown, as KF-GINS writes it).
    pub week: u32,
    /// GPS seconds of week \[s\].
    pub time: f64,
    /// Geodetic latitude \[deg\].
    pub latitude_deg: f64,
    /// Longitude \[deg\].
    pub longitude_deg: f64,
    /// Ellipsoidal height \[m\].
    pub height: f64,
    /// Velocity north \[m/s\].
    pub velocity_north: f64,
    /// Velocity east \[m/s\].
    pub velocity_east: f64,
    /// Velocity down \[m/s\].
    pub velocity_down: f64,
    /// Roll \[deg\].
    pub roll_deg: f64,
    /// Pitch \[deg\].
    pub pitch_deg: f64,
    /// Yaw (heading from north, clockwise) \[deg\].
    pub yaw_deg: f64,
}

impl NavRecord {
    /// Velocity north/east/down \[m/s\].
    pub fn velocity_ned(&self) -> Vector3<f64> {
        Vector3::new(self.velocity_north, self.velocity_east, self.velocity_down)
    }

    fn values(&self) -> [f64; 10] {
        [
            self.time,
            self.latitude_deg,
            self.longitude_deg,
            self.height,
            self.velocity_north,
            self.velocity_east,
            self.velocity_down,
            self.roll_deg,
            self.pitch_deg,
            self.yaw_deg,
        ]
    }
}

const NAMES: [&str; 11] = [
    "week", "time", "lat", "lon", "height", "v_n", "v_e", "v_d", "roll", "pitch", "yaw",
];

/// The KF-GINS navigation-result text format (a [`RecordFormat`]).
#[derive(Debug, Clone, Copy, Default)]
pub struct NavResult;

/// Streaming reader of a KF-GINS navigation result. Times must strictly increase.
pub type NavResultReader = Records<NavResult>;

impl NavResultReader {
    /// Opens `path` (plain or gzip).
    pub fn open(path: impl AsRef<Path>) -> Result<Self, IoError> {
        Records::read(path, NavResult)
    }
}

impl RecordFormat for NavResult {
    type Record = NavRecord;

    fn parse(&mut self, path: &Path, line: u64, text: &str) -> Result<NavRecord, IoError> {
        let mut buf = [""; 12];
        let n = split_into(text.split_whitespace(), &mut buf);
        let fields = Fields {
            path,
            line,
            fields: &buf[..n.min(buf.len())],
        };
        if n != 11 {
            return Err(fields.count_error("11"));
        }
        let week = fields.whole(0, NAMES[0], f64::from(u32::MAX))?;
        let mut v = [0.0; 10];
        for (i, x) in v.iter_mut().enumerate() {
            *x = fields.float(i + 1, NAMES[i + 1])?;
        }
        if v[1].abs() > 90.0 {
            return Err(fields.error(2, NAMES[2], "latitude out of range", buf[2]));
        }
        Ok(NavRecord {
            week,
            time: v[0],
            latitude_deg: v[1],
            longitude_deg: v[2],
            height: v[3],
            velocity_north: v[4],
            velocity_east: v[5],
            velocity_down: v[6],
            roll_deg: v[7],
            pitch_deg: v[8],
            yaw_deg: v[9],
        })
    }

    fn time(record: &NavRecord) -> Option<f64> {
        Some(record.time)
    }
}

/// Streaming writer of a KF-GINS navigation result; the file appears only after
/// [`finish`](Self::finish). Values are written with the shortest text that reads back to the
/// same `f64`, so write → read is exact.
pub struct NavResultWriter {
    file: AtomicFile,
    previous: Option<f64>,
    records: u64,
    line: Vec<u8>,
}

impl NavResultWriter {
    /// Starts writing `path` (through a temporary file).
    pub fn create(path: impl AsRef<Path>) -> Result<Self, IoError> {
        Ok(Self {
            file: AtomicFile::create(path)?,
            previous: None,
            records: 0,
            line: Vec::with_capacity(256),
        })
    }

    /// Appends one epoch: times must strictly increase and every value be finite.
    pub fn write(&mut self, r: &NavRecord) -> Result<(), IoError> {
        let record = self.records + 1;
        let v = r.values();
        for (x, name) in v.iter().zip(&NAMES[1..]) {
            finite(self.file.target(), record, name, *x)?;
        }
        if let Some(p) = self.previous
            && r.time <= p
        {
            return Err(IoError::BadRecord {
                path: self.file.target().to_path_buf(),
                record,
                problem: format!("time {} does not follow {}", r.time, p),
            });
        }
        self.line.clear();
        let mut week = itoa::Buffer::new();
        self.line.extend_from_slice(week.format(r.week).as_bytes());
        let mut text = zmij::Buffer::new();
        for x in v {
            self.line.push(b' ');
            self.line
                .extend_from_slice(text.format_finite(x).as_bytes());
        }
        self.line.push(b'\n');
        let line = &self.line;
        let w = self.file.writer()?;
        if let Err(source) = w.write_all(line) {
            return Err(IoError::Write {
                path: self.file.target().to_path_buf(),
                source,
            });
        }
        self.previous = Some(r.time);
        self.records = record;
        Ok(())
    }

    /// Flushes and moves the file to its final name.
    pub fn finish(self) -> Result<PathBuf, IoError> {
        self.file.commit()
    }
}
