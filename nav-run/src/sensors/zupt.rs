//! Zero-velocity updates while a rest detector fires ([`ZeroVelocity`]).

use aiding_models::ZeroVelocity;
use estimation_core::filter::Gate;
use ins_models::alignment::{RestConfig, RestDetector};
use ins_models::mechanization::ImuIncrement;
use nav_engine::engine::{Due, EngineError, Fuse, Fusion, RunStart, Sensor};
use nav_engine::registry::{AidConfig, AidContext, BoxedSensor};
use serde::Deserialize;

/// `[[aid]] kind = "zupt"`: zero-velocity updates with a static detector.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ZuptConfig {
    /// Std of each velocity component \[m/s\].
    #[serde(deserialize_with = "nav_engine::checked::positive")]
    pub sigma: f64,
    /// Seconds between applications.
    #[serde(deserialize_with = "nav_engine::checked::non_negative")]
    pub interval: f64,
    /// Angular-rate threshold \[deg/s\].
    #[serde(deserialize_with = "nav_engine::checked::positive")]
    pub gyro_tolerance_dps: f64,
    /// Specific-force threshold about gravity \[m/s²\].
    #[serde(deserialize_with = "nav_engine::checked::positive")]
    pub accel_tolerance: f64,
    /// Length of the rest detector's sliding window \[s\], in IMU samples at the measured
    /// rate (0, the default: the last sample alone).
    #[serde(default)]
    #[serde(deserialize_with = "nav_engine::checked::non_negative")]
    pub window_s: f64,
    /// Largest standard deviation of the specific-force magnitude over the window
    /// \[m/s²\] (absent: no test).
    #[serde(deserialize_with = "nav_engine::checked::positive_option")]
    #[serde(default)]
    pub accel_std: Option<f64>,
}

impl AidConfig for ZuptConfig {
    const KIND: &'static str = "zupt";
    const ABOUT: &'static str = "zero-velocity update while a rest detector fires";

    fn sensor(self, _: &AidContext) -> Result<BoxedSensor, EngineError> {
        Ok(Box::new(ZuptSensor::new(ZuptSettings {
            sigma: self.sigma,
            interval: self.interval,
            gyro_tolerance: self.gyro_tolerance_dps.to_radians(),
            accel_tolerance: self.accel_tolerance,
            window_s: self.window_s,
            accel_std: self.accel_std.unwrap_or(f64::INFINITY),
        })))
    }
}

/// Zero-velocity updates while the rest detector fires over the last `window_s` seconds of
/// IMU samples ([`RestDetector`]): mean angular-rate magnitude below `gyro_tolerance`, mean
/// specific force within `accel_tolerance` of gravity, spread of the specific-force
/// magnitude below `accel_std` (a window shorter than two samples: the last sample alone).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZuptSettings {
    /// Standard deviation of each velocity component at rest \[m/s\].
    pub sigma: f64,
    /// Seconds between two applications.
    pub interval: f64,
    /// Angular-rate threshold \[rad/s\].
    pub gyro_tolerance: f64,
    /// Specific-force threshold about gravity \[m/s²\].
    pub accel_tolerance: f64,
    /// The detector's window \[s\] (converted to samples, at least 1, at the run's start).
    pub window_s: f64,
    /// Largest standard deviation of the specific-force magnitude over the window
    /// \[m/s²\] (`∞`: no test).
    pub accel_std: f64,
}

/// The zero-velocity update as a sensor: its rest detector listens to every corrected IMU
/// increment; due every `interval`, applied when at rest.
#[derive(Debug, Clone)]
pub struct ZuptSensor {
    settings: ZuptSettings,
    detector: RestDetector,
    due: f64,
}

impl ZuptSensor {
    /// The update with these settings (its detector's window set at the start).
    pub fn new(settings: ZuptSettings) -> Self {
        Self {
            settings,
            detector: Self::detector(&settings, 1),
            due: f64::INFINITY,
        }
    }

    fn detector(s: &ZuptSettings, window: usize) -> RestDetector {
        RestDetector::new(RestConfig {
            window,
            gyro_tolerance: s.gyro_tolerance,
            accel_tolerance: s.accel_tolerance,
            accel_std: s.accel_std,
        })
    }
}

impl Sensor for ZuptSensor {
    fn name(&self) -> &'static str {
        "zupt"
    }

    fn start(&mut self, start: &RunStart) {
        self.due = start.time + self.settings.interval;
        self.detector = Self::detector(&self.settings, start.samples(self.settings.window_s));
    }

    fn next(&mut self) -> Result<Option<Due>, EngineError> {
        Ok(Some(Due::Epoch(self.due)))
    }

    fn skip(&mut self) {}

    fn advance(&mut self, imu: &ImuIncrement, _: &mut [f64]) {
        self.detector
            .push(&(imu.dtheta / imu.dt), &(imu.dv / imu.dt));
    }
}

impl<const A: usize> Fuse<A> for ZuptSensor {
    fn update(&mut self, fusion: &mut Fusion<'_, A>) -> Result<(), EngineError> {
        self.due = (self.due + self.settings.interval).max(fusion.time());
        let nav = fusion.navigation();
        let (lat, _, _) = nav.lat_lon_wander();
        if !self
            .detector
            .at_rest(ins_models::earth::normal_gravity(lat, nav.h))
        {
            return Ok(());
        }
        let aid = ZeroVelocity {
            ins_velocity_enu: nav.v_l,
            sigma: self.settings.sigma,
            index: fusion.index(),
        };
        fusion.fuse::<_, 3>(&aid, Gate::None).map(|_| ())
    }
}
