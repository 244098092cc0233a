//! Zero-velocity updates while a rest detector fires ([`ZeroVelocity`]).

use aiding_models::ZeroVelocity;
use estimation_core::filter::Gate;
use ins_models::alignment::{RestConfig, RestDetector};
use ins_models::mechanization::ImuIncrement;
use nav_engine::engine::{Due, EngineError, Fuse, Fusion, Sensor};
use nav_engine::registry::{AidConfig, AidContext, BoxedSensor};
use serde::Deserialize;

fn one() -> usize {
    1
}

/// `[[aid]] kind = "zupt"`: zero-velocity updates with a static detector.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ZuptConfig {
    /// Std of each velocity component \[m/s\].
    pub sigma: f64,
    /// Seconds between applications.
    pub interval: f64,
    /// Angular-rate threshold \[deg/s\].
    pub gyro_tolerance_dps: f64,
    /// Specific-force threshold about gravity \[m/s²\].
    pub accel_tolerance: f64,
    /// IMU samples in the rest detector's sliding window (1: the last sample alone).
    #[serde(default = "one")]
    pub window: usize,
    /// Largest standard deviation of the specific-force magnitude over the window
    /// \[m/s²\] (absent: no test).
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
            window: self.window.max(1),
            accel_std: self.accel_std.unwrap_or(f64::INFINITY),
        })))
    }
}

/// Zero-velocity updates while the rest detector fires over the last `window` IMU samples
/// ([`RestDetector`]): mean angular-rate magnitude below `gyro_tolerance`, mean specific
/// force within `accel_tolerance` of gravity, spread of the specific-force magnitude below
/// `accel_std` (`window` 1: the last sample alone).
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
    /// IMU samples in the detector's window (at least 1).
    pub window: usize,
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
    /// The update with these settings.
    pub fn new(settings: ZuptSettings) -> Self {
        let detector = RestDetector::new(RestConfig {
            window: settings.window,
            gyro_tolerance: settings.gyro_tolerance,
            accel_tolerance: settings.accel_tolerance,
            accel_std: settings.accel_std,
        });
        Self {
            settings,
            detector,
            due: f64::INFINITY,
        }
    }
}

impl Sensor for ZuptSensor {
    fn name(&self) -> &'static str {
        "zupt"
    }

    fn start(&mut self, time: f64) {
        self.due = time + self.settings.interval;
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
