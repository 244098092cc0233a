//! Reference epochs for the evaluation: RTK-fixed GNSS.

use std::path::Path;

use nalgebra::Vector3;

use crate::io::IoError;
use crate::io::kfgins_gnss::KfGinsGnssReader;
use crate::io::rtklib_pos::{PosReader, Q_FIX};

/// One reference epoch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferenceEpoch {
    /// GPS seconds of week \[s\].
    pub time: f64,
    /// Latitude \[rad\].
    pub latitude: f64,
    /// Longitude \[rad\].
    pub longitude: f64,
    /// Ellipsoidal height \[m\].
    pub height: f64,
    /// Velocity north/east/down \[m/s\], when the reference has velocities.
    pub velocity_ned: Option<Vector3<f64>>,
}

/// The reference of an evaluation (small: a few thousand epochs, kept in memory).
#[derive(Debug, Clone, PartialEq)]
pub struct Reference {
    /// The fixed epochs, in time order.
    pub epochs: Vec<ReferenceEpoch>,
    /// Time of the first epoch of the file, of any quality \[s of week\]: the origin of the
    /// initial skip and of the outage start times.
    pub first_time: f64,
    /// Median spacing of all the file's epochs \[s\] (the GNSS interval).
    pub interval: f64,
}

impl Reference {
    /// Reads a reference: an RTKLIB `.pos` file (by extension, `.pos` or `.pos.gz`; Q = 1
    /// epochs kept) or otherwise a KF-GINS GNSS file (every epoch kept).
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self, IoError> {
        let path = path.as_ref();
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().to_lowercase())
            .unwrap_or_default();
        if name.ends_with(".pos") || name.ends_with(".pos.gz") {
            Self::from_pos(path)
        } else {
            Self::from_kfgins_gnss(path)
        }
    }

    /// The Q = 1 (fixed) epochs of an RTKLIB `.pos` file.
    pub fn from_pos(path: impl AsRef<Path>) -> Result<Self, IoError> {
        let mut epochs = Vec::new();
        let mut times = Vec::new();
        for r in PosReader::open(path)? {
            let r = r?;
            let time = r.time.seconds_of_week;
            times.push(time);
            if r.quality == Q_FIX {
                epochs.push(ReferenceEpoch {
                    time,
                    latitude: r.latitude_deg.to_radians(),
                    longitude: r.longitude_deg.to_radians(),
                    height: r.height,
                    velocity_ned: r.velocity.map(|v| v.velocity_ned()),
                });
            }
        }
        Ok(Self::new(epochs, &times))
    }

    /// Every epoch of a KF-GINS GNSS file.
    pub fn from_kfgins_gnss(path: impl AsRef<Path>) -> Result<Self, IoError> {
        let mut epochs = Vec::new();
        let mut times = Vec::new();
        for r in KfGinsGnssReader::open(path)? {
            let r = r?;
            times.push(r.time);
            epochs.push(ReferenceEpoch {
                time: r.time,
                latitude: r.latitude_deg.to_radians(),
                longitude: r.longitude_deg.to_radians(),
                height: r.height,
                velocity_ned: r.velocity.map(|v| v.velocity_ned),
            });
        }
        Ok(Self::new(epochs, &times))
    }

    fn new(epochs: Vec<ReferenceEpoch>, times: &[f64]) -> Self {
        let mut gaps: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
        gaps.sort_by(f64::total_cmp);
        let interval = gaps.get(gaps.len() / 2).copied().unwrap_or(0.0);
        Self {
            epochs,
            first_time: times.first().copied().unwrap_or(0.0),
            interval,
        }
    }
}
