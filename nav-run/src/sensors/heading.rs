//! A heading sensor (compass) with an optional bias state: the [`Heading`] aid, closed loop
//! (the reading corrected by the bias estimate, `z' = z − b̂`).

use aiding_models::{ErrorStateIndex, Heading};
use ins_models::error_model::StochasticModel;
use nalgebra::Matrix3;
use nav_engine::engine::{Appended, Due, EngineError, Fuse, Fusion, Readings, Sensor, Timed};
use nav_engine::registry::{
    AidConfig, AidContext, BoxedSensor, ErrorStateConfig, default_gate, gate, gate_probability,
};
use serde::Deserialize;
use std::path::PathBuf;

/// `[[aid]] kind = "heading"`: a heading sensor (compass) with an optional bias state.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HeadingConfig {
    /// Readings file `sow heading_deg` (see [`nav_engine::io::aid_text`]).
    pub file: PathBuf,
    /// Standard deviation of a reading \[deg\].
    #[serde(deserialize_with = "nav_engine::checked::positive")]
    pub sigma_deg: f64,
    /// Bias \[deg\] (absent: no bias state).
    pub bias_deg: Option<ErrorStateConfig>,
    /// χ² gate probability (0 disables the gate).
    #[serde(default = "default_gate")]
    #[serde(deserialize_with = "nav_engine::checked::probability")]
    pub gate_probability: Option<f64>,
}

impl AidConfig for HeadingConfig {
    const KIND: &'static str = "heading";
    const ABOUT: &'static str = "heading of the body x axis (`sow heading_deg`), optional bias";

    fn sensor(self, context: &AidContext) -> Result<BoxedSensor, EngineError> {
        let r = context.columns(&self.file, ["time", "heading_deg"])?;
        let readings = Readings::new(r.map(|v| {
            v.map(|v| HeadingReading {
                time: v[0],
                heading: v[1].to_radians(),
            })
        }));
        let deg = 1f64.to_radians();
        let settings = HeadingSettings {
            sigma: self.sigma_deg * deg,
            bias: self.bias_deg.map(|b| (b.model(deg), b.sigma * deg)),
            gate_probability: gate_probability(self.gate_probability),
        };
        Ok(Box::new(HeadingSensor::new(readings, settings)))
    }
}

/// A heading reading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeadingReading {
    /// GPS seconds of week.
    pub time: f64,
    /// Heading of the body x axis, clockwise from north \[rad\].
    pub heading: f64,
}

impl Timed for HeadingReading {
    fn time(&self) -> f64 {
        self.time
    }
}

/// A heading sensor and its optional bias state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeadingSettings {
    /// Measurement standard deviation \[rad\].
    pub sigma: f64,
    /// Stochastic model of the bias, and its initial standard deviation \[rad\] (`None`: no
    /// bias state).
    pub bias: Option<(StochasticModel, f64)>,
    /// χ² gate probability (`None`: no gate).
    pub gate_probability: Option<f64>,
}

fn template<const BIAS: bool>(sigma: f64, bias: StochasticModel) -> Heading<BIAS> {
    Heading {
        c_b_l: Matrix3::identity(),
        heading: 0.0,
        sigma,
        index: ErrorStateIndex::NINE,
        state: 0,
        bias,
    }
}

/// The heading sensor.
#[derive(Debug)]
pub struct HeadingSensor<'s> {
    readings: Readings<'s, HeadingReading>,
    settings: HeadingSettings,
}

impl<'s> HeadingSensor<'s> {
    /// A sensor of these readings.
    pub fn new(readings: Readings<'s, HeadingReading>, settings: HeadingSettings) -> Self {
        Self { readings, settings }
    }
}

impl Sensor for HeadingSensor<'_> {
    fn name(&self) -> &'static str {
        "heading"
    }

    fn appended(&self) -> Appended {
        match self.settings.bias {
            Some((model, sigma)) => {
                Appended::of_aid::<1, _>(&template::<true>(self.settings.sigma, model), vec![sigma])
            }
            None => Appended::default(),
        }
    }

    fn next(&mut self) -> Result<Option<Due>, EngineError> {
        self.readings.due()
    }

    fn skip(&mut self) {
        let _ = self.readings.take();
    }
}

impl<const A: usize> Fuse<A> for HeadingSensor<'_> {
    fn update(&mut self, fusion: &mut Fusion<'_, A>) -> Result<(), EngineError> {
        let Some(r) = self.readings.take()? else {
            return Ok(());
        };
        let h = self.settings;
        let c_b_l = fusion.navigation().c_b_l;
        let index = fusion.index();
        let g = gate(h.gate_probability);
        match h.bias {
            Some((model, _)) => {
                let aid = Heading::<true> {
                    c_b_l,
                    heading: r.heading - fusion.estimates()[0],
                    index,
                    state: fusion.first_state(),
                    ..template(h.sigma, model)
                };
                fusion.fuse::<_, 1>(&aid, g).map(|_| ())
            }
            None => {
                let aid = Heading::<false> {
                    c_b_l,
                    heading: r.heading,
                    index,
                    ..template(h.sigma, StochasticModel::RandomConstant)
                };
                fusion.fuse::<_, 1>(&aid, g).map(|_| ())
            }
        }
    }
}
