//! The non-holonomic constraint of a land vehicle: no lateral or vertical body velocity
//! ([`NonHolonomic`]), applied at intervals while the vehicle moves.

use aiding_models::NonHolonomic;
use estimation_core::filter::Gate;
use nalgebra::Vector2;
use nav_engine::engine::{Due, EngineError, Fuse, Fusion, RunStart, Sensor};
use nav_engine::registry::{AidConfig, AidContext, BoxedSensor};
use serde::Deserialize;

/// `[[aid]] kind = "nhc"`: the non-holonomic constraint.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NhcConfig {
    /// Std of the lateral and vertical body velocity \[m/s\].
    #[serde(deserialize_with = "nav_engine::checked::positive2")]
    pub sigma: [f64; 2],
    /// Seconds between applications.
    #[serde(deserialize_with = "nav_engine::checked::non_negative")]
    pub interval: f64,
    /// Speed below which it is not applied \[m/s\].
    #[serde(deserialize_with = "nav_engine::checked::non_negative")]
    pub min_speed: f64,
}

impl AidConfig for NhcConfig {
    const KIND: &'static str = "nhc";
    const ABOUT: &'static str = "non-holonomic constraint: no lateral or vertical body velocity";

    fn sensor(self, _: &AidContext) -> Result<BoxedSensor, EngineError> {
        Ok(Box::new(NhcSensor::new(NhcSettings {
            sigma: Vector2::new(self.sigma[0], self.sigma[1]),
            interval: self.interval,
            min_speed: self.min_speed,
        })))
    }
}

/// The non-holonomic constraint: applied every `interval` seconds while the vehicle moves
/// faster than `min_speed`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NhcSettings {
    /// Standard deviation of the lateral and vertical body velocity \[m/s\].
    pub sigma: Vector2<f64>,
    /// Seconds between two applications.
    pub interval: f64,
    /// Speed below which the constraint is not applied \[m/s\].
    pub min_speed: f64,
}

/// The constraint as a sensor (no readings: due every `interval`).
#[derive(Debug, Clone)]
pub struct NhcSensor {
    settings: NhcSettings,
    due: f64,
}

impl NhcSensor {
    /// The constraint with these settings.
    pub fn new(settings: NhcSettings) -> Self {
        Self {
            settings,
            due: f64::INFINITY,
        }
    }
}

impl Sensor for NhcSensor {
    fn name(&self) -> &'static str {
        "nhc"
    }

    fn start(&mut self, start: &RunStart) {
        self.due = start.time + self.settings.interval;
    }

    fn next(&mut self) -> Result<Option<Due>, EngineError> {
        Ok(Some(Due::Epoch(self.due)))
    }

    fn skip(&mut self) {}
}

impl<const A: usize> Fuse<A> for NhcSensor {
    fn update(&mut self, fusion: &mut Fusion<'_, A>) -> Result<(), EngineError> {
        let s = self.settings;
        self.due = (self.due + s.interval).max(fusion.time());
        let nav = fusion.navigation();
        if nav.v_l.norm() < s.min_speed {
            return Ok(());
        }
        let aid = NonHolonomic {
            ins_velocity_enu: nav.v_l,
            c_b_l: nav.c_b_l,
            sigma: s.sigma,
            index: fusion.index(),
        };
        fusion.fuse::<_, 2>(&aid, Gate::None).map(|_| ())
    }
}
