//! A heading sensor (compass) with an optional bias state: the [`Heading`] aid, closed loop
//! (the reading corrected by the bias estimate, `z' = z − b̂`).

use super::appended::{block_of, gate};
use crate::engine::{Appended, Due, EngineError, Fuse, Fusion, Readings, Sensor, Timed};
use aiding_models::{ErrorStateIndex, Heading};
use ins_models::error_model::StochasticModel;
use nalgebra::Matrix3;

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
                block_of::<1, _>(&template::<true>(self.settings.sigma, model), vec![sigma])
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
