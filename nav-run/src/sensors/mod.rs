//! The aids of a run as engine sensors ([`Sensor`](nav_engine::engine::Sensor) and
//! [`Fuse`](nav_engine::engine::Fuse)), one file each: each takes its readings, its settings
//! and its states, and updates through the aid model of `aiding-models`; those a
//! configuration names in `[[aid]]` tables also bring their settings type
//! ([`AidConfig`](nav_engine::registry::AidConfig)) and are registered here.

use nav_engine::registry::Registry;

mod barometer;
mod doppler;
mod gnss_position;
mod heading;
mod magnetometer;
mod nhc;
mod satellites;
mod zaru;
mod zupt;

pub use barometer::{BarometerConfig, BarometerReading, BarometerSensor, BarometerSettings};
pub use doppler::{DopplerConfig, DopplerReading, DopplerSensor, DopplerSettings};
pub use gnss_position::{
    FixVelocity, GnssPositionSensor, GnssPositionSettings, JumpTest, PositionFix, SigmaRule,
};
pub use heading::{HeadingConfig, HeadingReading, HeadingSensor, HeadingSettings};
pub use magnetometer::{FieldReading, MagnetometerConfig, MagnetometerSensor};
pub use nhc::{NhcConfig, NhcSensor, NhcSettings};
pub use satellites::{ClockSettings, SatelliteEpoch, SatelliteSensor};
pub use zaru::{ZaruConfig, ZaruSensor};
pub use zupt::{ZuptConfig, ZuptSensor, ZuptSettings};

/// The built-in aids a configuration can name, one line each.
pub fn registry() -> Registry {
    let mut r = Registry::new();
    r.register::<NhcConfig>()
        .register::<ZuptConfig>()
        .register::<ZaruConfig>()
        .register::<DopplerConfig>()
        .register::<BarometerConfig>()
        .register::<HeadingConfig>()
        .register::<MagnetometerConfig>();
    r
}
