//! Zero angular-rate updates while a rest detector fires ([`ZeroAngularRate`]): the mean
//! corrected gyro output over the detector's window, compared with the earth rate.
//!
//! The window's samples were corrected with the gyro bias estimate of their time; after an
//! update changes that estimate they no longer are the rates of the current correction, so
//! the sensor starts a new window after each update (an update at most once per window).

use aiding_models::ZeroAngularRate;
use estimation_core::filter::Gate;
use ins_models::alignment::{RestConfig, RestDetector};
use ins_models::mechanization::ImuIncrement;
use nalgebra::Vector3;
use nav_engine::engine::{Due, EngineError, Fuse, Fusion, RunStart, Sensor};
use nav_engine::registry::{AidConfig, AidContext, BoxedSensor};
use serde::Deserialize;
use std::collections::VecDeque;

/// `[[aid]] kind = "zaru"`: zero angular-rate updates with a static detector.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ZaruConfig {
    /// Standard deviation of the window's mean rate about the earth rate, each axis
    /// \\[deg/s\\] (the gyro's angle random walk over the window, `ARW/√T`, and the
    /// vibration of the body at rest).
    #[serde(deserialize_with = "nav_engine::checked::positive")]
    pub sigma_dps: f64,
    /// Seconds between tries.
    #[serde(deserialize_with = "nav_engine::checked::non_negative")]
    pub interval: f64,
    /// Angular-rate threshold of the detector \\[deg/s\\].
    #[serde(deserialize_with = "nav_engine::checked::positive")]
    pub gyro_tolerance_dps: f64,
    /// Specific-force threshold about gravity \\[m/s²\\].
    #[serde(deserialize_with = "nav_engine::checked::positive")]
    pub accel_tolerance: f64,
    /// The detector's window and the averaging of the rate \\[s\\] (in IMU samples at the
    /// measured rate; at least one).
    #[serde(deserialize_with = "nav_engine::checked::non_negative")]
    pub window_s: f64,
    /// Largest standard deviation of the specific-force magnitude over the window
    /// \\[m/s²\\] (absent: no test).
    #[serde(default, deserialize_with = "nav_engine::checked::positive_option")]
    pub accel_std: Option<f64>,
}

impl AidConfig for ZaruConfig {
    const KIND: &'static str = "zaru";
    const ABOUT: &'static str = "zero angular-rate update while a rest detector fires";

    fn sensor(self, _: &AidContext) -> Result<BoxedSensor, EngineError> {
        Ok(Box::new(ZaruSensor::new(self)))
    }
}

/// The zero angular-rate update as a sensor.
#[derive(Debug, Clone)]
pub struct ZaruSensor {
    config: ZaruConfig,
    detector: RestDetector,
    window: usize,
    rates: VecDeque<Vector3<f64>>,
    due: f64,
}

impl ZaruSensor {
    /// The update with these settings (its window set at the start).
    pub fn new(config: ZaruConfig) -> Self {
        Self {
            detector: Self::detector(&config, 1),
            config,
            window: 1,
            rates: VecDeque::new(),
            due: f64::INFINITY,
        }
    }

    fn detector(c: &ZaruConfig, window: usize) -> RestDetector {
        RestDetector::new(RestConfig {
            window,
            gyro_tolerance: c.gyro_tolerance_dps.to_radians(),
            accel_tolerance: c.accel_tolerance,
            accel_std: c.accel_std.unwrap_or(f64::INFINITY),
        })
    }
}

impl Sensor for ZaruSensor {
    fn name(&self) -> &'static str {
        "zaru"
    }

    fn start(&mut self, start: &RunStart) {
        self.due = start.time + self.config.interval;
        self.window = start.samples(self.config.window_s);
        self.detector = Self::detector(&self.config, self.window);
        self.rates = VecDeque::with_capacity(self.window);
    }

    fn next(&mut self) -> Result<Option<Due>, EngineError> {
        Ok(Some(Due::Epoch(self.due)))
    }

    fn skip(&mut self) {}

    fn advance(&mut self, imu: &ImuIncrement, _: &mut [f64]) {
        let rate = imu.dtheta / imu.dt;
        self.detector.push(&rate, &(imu.dv / imu.dt));
        if self.rates.len() == self.window {
            self.rates.pop_front();
        }
        self.rates.push_back(rate);
    }
}

impl<const A: usize> Fuse<A> for ZaruSensor {
    fn update(&mut self, fusion: &mut Fusion<'_, A>) -> Result<(), EngineError> {
        self.due = (self.due + self.config.interval).max(fusion.time());
        let nav = fusion.navigation();
        let (lat, _, _) = nav.lat_lon_wander();
        let g = ins_models::earth::normal_gravity(lat, nav.h);
        if self.rates.len() < self.window || !self.detector.at_rest(g) {
            return Ok(());
        }
        let mean = self.rates.iter().sum::<Vector3<f64>>() / self.rates.len() as f64;
        let aid = ZeroAngularRate {
            ins_latitude: lat,
            c_b_l: nav.c_b_l,
            omega_ib_b: mean,
            sigma: Vector3::repeat(self.config.sigma_dps.to_radians()),
            index: fusion.index(),
        };
        fusion.fuse::<_, 3>(&aid, Gate::None)?;
        self.rates.clear();
        Ok(())
    }
}
