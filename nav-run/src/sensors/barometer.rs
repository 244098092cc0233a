//! A barometric altimeter with a bias state: the [`Barometer`] aid, closed loop (the
//! reading corrected by the bias estimate, `z' = z − b̂`).

use aiding_models::{Barometer, ErrorStateIndex};
use ins_models::error_model::StochasticModel;
use nalgebra::{Matrix3, Vector3};
use nav_engine::engine::{Appended, Due, EngineError, Fuse, Fusion, Readings, Sensor, Timed};
use nav_engine::registry::{
    AidConfig, AidContext, BoxedSensor, ErrorStateConfig, default_gate, gate, gate_probability,
};
use serde::Deserialize;
use std::path::PathBuf;

/// `[[aid]] kind = "barometer"`: a barometric altimeter with a bias state.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BarometerConfig {
    /// Readings file `sow height` (see [`nav_engine::io::aid_text`]).
    pub file: PathBuf,
    /// Standard deviation of a reading \[m\].
    #[serde(deserialize_with = "nav_engine::checked::positive")]
    pub sigma: f64,
    /// Pressure-port lever arm, body front, right, down \[m\].
    #[serde(default)]
    #[serde(deserialize_with = "nav_engine::checked::finite3")]
    pub lever_arm: [f64; 3],
    /// Bias \[m\].
    pub bias: ErrorStateConfig,
    /// χ² gate probability (0 disables the gate).
    #[serde(default = "default_gate")]
    #[serde(deserialize_with = "nav_engine::checked::probability")]
    pub gate_probability: Option<f64>,
}

impl AidConfig for BarometerConfig {
    const KIND: &'static str = "barometer";
    const ABOUT: &'static str = "barometric height (`sow height`), with a bias state";

    fn sensor(self, context: &AidContext) -> Result<BoxedSensor, EngineError> {
        let r = context.columns(&self.file, ["time", "height"])?;
        let readings = Readings::new(r.map(|v| {
            v.map(|v| BarometerReading {
                time: v[0],
                height: v[1],
            })
        }));
        let l = self.lever_arm;
        let settings = BarometerSettings {
            lever_arm_b: Vector3::new(l[0], l[1], l[2]),
            sigma: self.sigma,
            bias: self.bias.model(1.0),
            initial_sigma: self.bias.sigma,
            gate_probability: gate_probability(self.gate_probability),
        };
        Ok(Box::new(BarometerSensor::new(readings, settings)))
    }
}

/// A barometric height reading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BarometerReading {
    /// GPS seconds of week.
    pub time: f64,
    /// Height of the pressure port \[m\] (same datum as the INS height).
    pub height: f64,
}

impl Timed for BarometerReading {
    fn time(&self) -> f64 {
        self.time
    }
}

/// A barometric altimeter and its bias state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BarometerSettings {
    /// Pressure-port lever arm from the IMU, body axes \[m\].
    pub lever_arm_b: Vector3<f64>,
    /// Measurement standard deviation \[m\].
    pub sigma: f64,
    /// Stochastic model of the bias.
    pub bias: StochasticModel,
    /// Initial standard deviation of the bias \[m\].
    pub initial_sigma: f64,
    /// χ² gate probability (`None`: no gate).
    pub gate_probability: Option<f64>,
}

fn template(b: &BarometerSettings) -> Barometer {
    Barometer {
        ins_height: 0.0,
        c_b_l: Matrix3::identity(),
        lever_arm_b: b.lever_arm_b,
        height: 0.0,
        sigma: b.sigma,
        index: ErrorStateIndex::NINE,
        state: 0,
        bias: b.bias,
    }
}

/// The barometer sensor.
#[derive(Debug)]
pub struct BarometerSensor<'s> {
    readings: Readings<'s, BarometerReading>,
    settings: BarometerSettings,
}

impl<'s> BarometerSensor<'s> {
    /// A sensor of these readings.
    pub fn new(readings: Readings<'s, BarometerReading>, settings: BarometerSettings) -> Self {
        Self { readings, settings }
    }
}

impl Sensor for BarometerSensor<'_> {
    fn name(&self) -> &'static str {
        "barometer"
    }

    fn appended(&self) -> Appended {
        Appended::of_aid::<1, _>(&template(&self.settings), vec![self.settings.initial_sigma])
    }

    fn next(&mut self) -> Result<Option<Due>, EngineError> {
        self.readings.due()
    }

    fn skip(&mut self) {
        let _ = self.readings.take();
    }
}

impl<const A: usize> Fuse<A> for BarometerSensor<'_> {
    fn update(&mut self, fusion: &mut Fusion<'_, A>) -> Result<(), EngineError> {
        let Some(r) = self.readings.take()? else {
            return Ok(());
        };
        let nav = fusion.navigation();
        let aid = Barometer {
            ins_height: nav.h,
            c_b_l: nav.c_b_l,
            height: r.height - fusion.estimates()[0],
            index: fusion.index(),
            state: fusion.first_state(),
            ..template(&self.settings)
        };
        fusion
            .fuse::<_, 1>(&aid, gate(self.settings.gate_probability))
            .map(|_| ())
    }
}
