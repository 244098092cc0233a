//! KF-GINS GNSS text file: one epoch per line,
//! `sow lat lon h σN σE σD` (7 columns) or, with velocity,
//! `sow lat lon h σN σE σD vN vE vD σvN σvE σvD` (13 columns).
//! Seconds of GPS week; latitude and longitude in degrees; ellipsoidal height \[m\]; standard
//! deviations \[m\] and \[m/s\]; velocity north/east/down \[m/s\].

use std::io::Write;
use std::path::{Path, PathBuf};

use nalgebra::Vector3;

use super::text::{Fields, finite, split_into};
use super::{AtomicFile, IoError};
use super::{RecordFormat, Records};

/// GNSS velocity and its standard deviation, north/east/down.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GnssVelocity {
    /// Velocity north, east, down \[m/s\].
    pub velocity_ned: Vector3<f64>,
    /// Standard deviations \[m/s\].
    pub std_ned: Vector3<f64>,
}

/// One GNSS epoch of a KF-GINS GNSS file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GnssFix {
    /// GPS seconds of week \[s\].
    pub time: f64,
    /// Geodetic latitude \[deg\].
    pub latitude_deg: f64,
    /// Longitude \[deg\].
    pub longitude_deg: f64,
    /// Ellipsoidal height \[m\].
    pub height: f64,
    /// Position standard deviations north, east, down \[m\].
    pub std_ned: Vector3<f64>,
    /// Velocity, in the 13-column variant.
    pub velocity: Option<GnssVelocity>,
    /// The solution's quality flag where the format has one (RTKLIB `Q`: 1 fixed,
    /// 2 float, 3 SBAS, 4 DGPS, 5 single, 6 PPP; `None` in the KF-GINS format).
    pub quality: Option<u8>,
}

const NAMES: [&str; 13] = [
    "time", "lat", "lon", "height", "std_n", "std_e", "std_d", "v_n", "v_e", "v_d", "std_vn",
    "std_ve", "std_vd",
];

/// The KF-GINS GNSS text format (a [`RecordFormat`]): 7 columns, or 13 with velocity, as the
/// first line has them.
#[derive(Debug, Clone, Copy, Default)]
pub struct KfGinsGnss {
    columns: Option<usize>,
}

/// Streaming reader of a KF-GINS GNSS file (plain or gzip). Times must strictly increase;
/// every line must have the column count of the first.
pub type KfGinsGnssReader = Records<KfGinsGnss>;

impl KfGinsGnssReader {
    /// Opens `path`.
    pub fn open(path: impl AsRef<Path>) -> Result<Self, IoError> {
        Records::read(path, KfGinsGnss::default())
    }
}

impl RecordFormat for KfGinsGnss {
    type Record = GnssFix;

    fn parse(&mut self, path: &Path, line: u64, text: &str) -> Result<GnssFix, IoError> {
        let mut buf = [""; 14];
        let n = split_into(text.split_whitespace(), &mut buf);
        let fields = Fields {
            path,
            line,
            fields: &buf[..n.min(buf.len())],
        };
        let expected = match self.columns {
            Some(7) => "7",
            Some(_) => "13",
            None => "7 or 13",
        };
        if !(n == 7 || n == 13) || self.columns.is_some_and(|c| c != n) {
            return Err(IoError::FieldCount {
                path: path.to_path_buf(),
                line,
                expected,
                found: n,
            });
        }
        let mut v = [0.0; 13];
        for (i, x) in v.iter_mut().enumerate().take(n) {
            *x = fields.float(i, NAMES[i])?;
        }
        for i in [4, 5, 6, 10, 11, 12] {
            if i < n && v[i] < 0.0 {
                return Err(fields.error(i, NAMES[i], "negative standard deviation", buf[i]));
            }
        }
        if v[1].abs() > 90.0 {
            return Err(fields.error(1, NAMES[1], "latitude out of range", buf[1]));
        }
        self.columns = Some(n);
        Ok(GnssFix {
            time: v[0],
            latitude_deg: v[1],
            longitude_deg: v[2],
            height: v[3],
            std_ned: Vector3::new(v[4], v[5], v[6]),
            quality: None,
            velocity: (n == 13).then(|| GnssVelocity {
                velocity_ned: Vector3::new(v[7], v[8], v[9]),
                std_ned: Vector3::new(v[10], v[11], v[12]),
            }),
        })
    }

    fn time(record: &GnssFix) -> Option<f64> {
        Some(record.time)
    }
}

/// Streaming writer of a KF-GINS GNSS file (7 columns, or 13 when the fixes carry velocity;
/// all fixes of one file must agree). The file appears only after [`finish`](Self::finish).
pub struct KfGinsGnssWriter {
    file: AtomicFile,
    previous: Option<f64>,
    with_velocity: Option<bool>,
    records: u64,
}

impl KfGinsGnssWriter {
    /// Starts writing `path` (through a temporary file).
    pub fn create(path: impl AsRef<Path>) -> Result<Self, IoError> {
        Ok(Self {
            file: AtomicFile::create(path)?,
            previous: None,
            with_velocity: None,
            records: 0,
        })
    }

    /// Appends one fix: times must strictly increase and every value be finite.
    pub fn write(&mut self, g: &GnssFix) -> Result<(), IoError> {
        let path = self.file.target().to_path_buf();
        let record = self.records + 1;
        let bad = |problem: String| IoError::BadRecord {
            path: path.clone(),
            record,
            problem,
        };
        let mut v = vec![
            g.time,
            g.latitude_deg,
            g.longitude_deg,
            g.height,
            g.std_ned.x,
            g.std_ned.y,
            g.std_ned.z,
        ];
        if let Some(vel) = &g.velocity {
            v.extend(vel.velocity_ned.iter().chain(vel.std_ned.iter()));
        }
        for (x, name) in v.iter().zip(NAMES) {
            finite(&path, record, name, *x)?;
        }
        if *self.with_velocity.get_or_insert(g.velocity.is_some()) != g.velocity.is_some() {
            return Err(bad("velocity present in some fixes only".into()));
        }
        if let Some(p) = self.previous
            && g.time <= p
        {
            return Err(bad(format!("time {} does not follow {}", g.time, p)));
        }
        let text: Vec<String> = v.iter().map(|x| x.to_string()).collect();
        let w = self.file.writer()?;
        writeln!(w, "{}", text.join(" ")).map_err(|source| IoError::Write {
            path: path.clone(),
            source,
        })?;
        self.previous = Some(g.time);
        self.records = record;
        Ok(())
    }

    /// Flushes and moves the file to its final name.
    pub fn finish(self) -> Result<PathBuf, IoError> {
        self.file.commit()
    }
}
