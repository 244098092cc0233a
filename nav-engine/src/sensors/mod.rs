//! The aids of a run as engine sensors ([`Sensor`](crate::engine::Sensor) and
//! [`Fuse`](crate::engine::Fuse)), one file each: each takes its readings, its settings
//! and its states, and updates through the aid model of `aiding-models`.

mod appended;
mod barometer;
mod doppler;
mod gnss_position;
mod heading;
mod nhc;
mod satellites;
mod zupt;

pub use barometer::{BarometerReading, BarometerSensor, BarometerSettings};
pub use doppler::{DopplerReading, DopplerSensor, DopplerSettings};
pub use gnss_position::{GnssPositionSensor, GnssPositionSettings, PositionFix};
pub use heading::{HeadingReading, HeadingSensor, HeadingSettings};
pub use nhc::{NhcSensor, NhcSettings};
pub use satellites::{ClockSettings, SatelliteEpoch, SatelliteSensor};
pub use zupt::{ZuptSensor, ZuptSettings};
