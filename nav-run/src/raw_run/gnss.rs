//! RTKLIB `.pos` epochs as the engine's GNSS fixes: north/east/down velocity, standard
//! deviations north/east/down, a quality filter.

use nalgebra::Vector3;
use nav_engine::io::IoError;
use nav_engine::io::kfgins_gnss::{GnssFix, GnssVelocity};
use nav_engine::io::rtklib_pos::{PosReader, PosRecord};
use std::path::Path;

/// The fix of one `.pos` epoch. The file's north/east/**up** velocity becomes
/// north/east/down; the standard deviation of "up" is that of "down". Seconds of week are
/// exact (the `.pos` calendar time, without the +72 ns of `info.json`).
pub fn fix_from_pos(record: &PosRecord) -> GnssFix {
    GnssFix {
        time: record.time.seconds_of_week,
        latitude_deg: record.latitude_deg,
        longitude_deg: record.longitude_deg,
        height: record.height,
        std_ned: record.std_neu,
        quality: Some(record.quality),
        velocity: record.velocity.map(|v| GnssVelocity {
            velocity_ned: v.velocity_ned(),
            std_ned: v.std_neu,
        }),
    }
}

/// Streaming fixes of a `.pos` file with quality `Q ≤ max_quality` (1: fixed only, 2: fixed
/// and float, ...); epochs of worse quality are skipped, errors are passed on (located by
/// the reader, `file:line: field ...`).
pub struct PosFixes {
    reader: PosReader,
    max_quality: u8,
}

impl PosFixes {
    /// Opens `path` (plain or gzip).
    pub fn open(path: impl AsRef<Path>, max_quality: u8) -> Result<Self, IoError> {
        Ok(Self {
            reader: PosReader::open(path)?,
            max_quality,
        })
    }
}

impl Iterator for PosFixes {
    type Item = Result<GnssFix, IoError>;

    fn next(&mut self) -> Option<Self::Item> {
        loop {
            match self.reader.next()? {
                Ok(r) if r.quality == 0 || r.quality > self.max_quality => continue,
                Ok(r) => return Some(Ok(fix_from_pos(&r))),
                Err(e) => return Some(Err(e)),
            }
        }
    }
}

/// Horizontal speed \[m/s\] of a fix with velocity.
pub fn horizontal_speed(fix: &GnssFix) -> Option<f64> {
    fix.velocity.map(|v| {
        let v: Vector3<f64> = v.velocity_ned;
        v.x.hypot(v.y)
    })
}
