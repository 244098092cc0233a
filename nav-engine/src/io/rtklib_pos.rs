//! RTKLIB `.pos` solution file (geodetic output).
//!
//! Header lines start with `%`; the last one names the columns, e.g.
//! `%  GPST  latitude(deg) longitude(deg) height(m) Q ns sdn(m) sde(m) sdu(m) sdne(m) sdeu(m)
//! sdun(m) age(s) ratio \[vn(m/s) ve(m/s) vu(m/s) sdvn sdve sdvu sdvne sdveu sdvun\]`.
//! Time is either `yyyy/mm/dd hh:mm:ss.sss` or `week tow`, in GPST or UTC (named in the
//! header; UTC is converted with GPS − UTC = 18 s). Velocities are north/east/**up** in the
//! file. `sdne`, `sdeu`, `sdun` are signed square roots of the covariances, as RTKLIB writes
//! them. Q: 1 fix, 2 float, 3 SBAS, 4 DGPS, 5 single, 6 PPP.

use std::path::Path;

use nalgebra::Vector3;

use super::IoError;
use super::text::{Fields, split_into};
use super::time::{GPS_MINUS_UTC_SINCE_2017, GpsTime};
use super::{RecordFormat, Records};

/// Solution quality flag Q of an RTKLIB solution.
pub const Q_FIX: u8 = 1;

/// Velocity columns of a `.pos` file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PosVelocity {
    /// Velocity north, east, up \[m/s\], as in the file.
    pub velocity_neu: Vector3<f64>,
    /// Standard deviations north, east, up \[m/s\].
    pub std_neu: Vector3<f64>,
    /// Signed square roots of the covariances ne, eu, un \[m/s\].
    pub cov_root_ne_eu_un: Vector3<f64>,
}

impl PosVelocity {
    /// Velocity north, east, down \[m/s\].
    pub fn velocity_ned(&self) -> Vector3<f64> {
        Vector3::new(
            self.velocity_neu.x,
            self.velocity_neu.y,
            -self.velocity_neu.z,
        )
    }
}

/// One epoch of an RTKLIB solution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PosRecord {
    /// GPS time of the epoch.
    pub time: GpsTime,
    /// Geodetic latitude \[deg\].
    pub latitude_deg: f64,
    /// Longitude \[deg\].
    pub longitude_deg: f64,
    /// Ellipsoidal height \[m\].
    pub height: f64,
    /// Quality flag Q (1 = fix).
    pub quality: u8,
    /// Number of satellites.
    pub satellites: u32,
    /// Position standard deviations north, east, up \[m\].
    pub std_neu: Vector3<f64>,
    /// Signed square roots of the position covariances ne, eu, un \[m\].
    pub cov_root_ne_eu_un: Vector3<f64>,
    /// Age of differential corrections \[s\].
    pub age: f64,
    /// Ambiguity ratio test value.
    pub ratio: f64,
    /// Velocity columns, when the file has them.
    pub velocity: Option<PosVelocity>,
}

const NAMES: [&str; 24] = [
    "date/week",
    "time",
    "lat",
    "lon",
    "height",
    "Q",
    "ns",
    "sdn",
    "sde",
    "sdu",
    "sdne",
    "sdeu",
    "sdun",
    "age",
    "ratio",
    "vn",
    "ve",
    "vu",
    "sdvn",
    "sdve",
    "sdvu",
    "sdvne",
    "sdveu",
    "sdvun",
];

/// The RTKLIB `.pos` format (a [`RecordFormat`]): its `%` header says the time system and
/// whether velocities follow.
#[derive(Debug, Clone, Copy, Default)]
pub struct Pos {
    utc: bool,
    velocity: Option<bool>,
}

/// Streaming reader of an RTKLIB `.pos` file. Times must strictly increase.
pub type PosReader = Records<Pos>;

impl PosReader {
    /// Opens `path` (plain or gzip).
    pub fn open(path: impl AsRef<Path>) -> Result<Self, IoError> {
        Records::read(path, Pos::default())
    }
}

impl RecordFormat for Pos {
    type Record = PosRecord;

    const COMMENTS: &'static [char] = &['%'];

    fn time(record: &PosRecord) -> Option<f64> {
        Some(record.time.total_seconds())
    }

    /// A header line: the column line names the time system and the velocity columns.
    fn comment(&mut self, path: &Path, line: u64, text: &str) -> Result<(), IoError> {
        let body = text.trim_start_matches('%').trim_start();
        if !(body.starts_with("GPST") || body.starts_with("UTC")) {
            return Ok(()); // free-text header line (program, options, reference position)
        }
        if text.contains("x-ecef") || text.contains("e-baseline") {
            return Err(IoError::Header {
                path: path.to_path_buf(),
                line,
                problem: "only geodetic (latitude/longitude/height) output is supported".into(),
            });
        }
        self.utc = body.starts_with("UTC");
        self.velocity = Some(text.contains("vn(m/s)"));
        Ok(())
    }

    fn parse(&mut self, path: &Path, line: u64, text: &str) -> Result<PosRecord, IoError> {
        let mut buf = [""; 25];
        let n = split_into(text.split_whitespace(), &mut buf);
        let fields = Fields {
            path,
            line,
            fields: &buf[..n.min(buf.len())],
        };
        let (expected, ok) = match self.velocity {
            Some(true) => ("24", n == 24),
            Some(false) => ("15", n == 15),
            None => ("15 or 24", n == 15 || n == 24),
        };
        if !ok {
            return Err(fields.count_error(expected));
        }
        let time = self.epoch(&fields, &buf)?;
        let mut v = [0.0; 24];
        for (i, x) in v.iter_mut().enumerate().take(n).skip(2) {
            *x = fields.float(i, NAMES[i])?;
        }
        let quality = fields.whole(5, NAMES[5], 255.0)? as u8;
        let satellites = fields.whole(6, NAMES[6], 1000.0)?;
        if v[2].abs() > 90.0 {
            return Err(fields.error(2, NAMES[2], "latitude out of range", buf[2]));
        }
        for i in [7, 8, 9, 18, 19, 20] {
            if i < n && v[i] < 0.0 {
                return Err(fields.error(i, NAMES[i], "negative standard deviation", buf[i]));
            }
        }
        self.velocity.get_or_insert(n == 24);
        Ok(PosRecord {
            time,
            latitude_deg: v[2],
            longitude_deg: v[3],
            height: v[4],
            quality,
            satellites,
            std_neu: Vector3::new(v[7], v[8], v[9]),
            cov_root_ne_eu_un: Vector3::new(v[10], v[11], v[12]),
            age: v[13],
            ratio: v[14],
            velocity: (n == 24).then(|| PosVelocity {
                velocity_neu: Vector3::new(v[15], v[16], v[17]),
                std_neu: Vector3::new(v[18], v[19], v[20]),
                cov_root_ne_eu_un: Vector3::new(v[21], v[22], v[23]),
            }),
        })
    }
}

impl Pos {
    /// The epoch of a data line: GPS week and seconds, or a calendar date and time (UTC when
    /// the header says so).
    fn epoch(&self, fields: &Fields<'_>, buf: &[&str]) -> Result<GpsTime, IoError> {
        let t = if buf[0].contains('/') {
            let bad_date = || fields.error(0, NAMES[0], "invalid date yyyy/mm/dd", buf[0]);
            let bad_time = || fields.error(1, NAMES[1], "invalid time hh:mm:ss.sss", buf[1]);
            let d: Vec<&str> = buf[0].split('/').collect();
            let c: Vec<&str> = buf[1].split(':').collect();
            if d.len() != 3 {
                return Err(bad_date());
            }
            if c.len() != 3 {
                return Err(bad_time());
            }
            let year: i32 = d[0].parse().map_err(|_| bad_date())?;
            let month: u32 = d[1].parse().map_err(|_| bad_date())?;
            let day: u32 = d[2].parse().map_err(|_| bad_date())?;
            let hour: u32 = c[0].parse().map_err(|_| bad_time())?;
            let minute: u32 = c[1].parse().map_err(|_| bad_time())?;
            let second: f64 = c[2].parse().map_err(|_| bad_time())?;
            if !second.is_finite() {
                return Err(bad_time());
            }
            GpsTime::from_calendar(year, month, day, hour, minute, second).ok_or_else(bad_date)?
        } else {
            let week = fields.whole(0, "week", 1.0e6)?;
            let tow = fields.float(1, "tow")?;
            if !(0.0..604_800.0).contains(&tow) {
                return Err(fields.error(1, "tow", "seconds of week out of range", buf[1]));
            }
            GpsTime {
                week,
                seconds_of_week: tow,
            }
        };
        if self.utc {
            let whole = i64::from(t.week) * 604_800 + GPS_MINUS_UTC_SINCE_2017;
            return GpsTime::from_gps_seconds(whole, t.seconds_of_week)
                .ok_or_else(|| fields.error(0, NAMES[0], "time out of range", buf[0]));
        }
        Ok(t)
    }
}
