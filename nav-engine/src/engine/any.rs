//! The engine with its state model and size chosen at run time: each variant is a
//! monomorphized [`Engine<N, A>`] (fully unrolled, allocation-free `A × A` algebra), picked
//! from the INS model and the number of states the configured sensors append.

use super::core::{AppendedEstimate, Engine};
use super::error::EngineError;
use super::sensor::{Due, Fuse};
use super::settings::{EngineSettings, InitialState, InitialUncertainty, RunStart};
use super::solution::{AidOutcome, Solution};
use ins_models::error_model::{
    Augmentation, ErrorModel, ErrorModelError, FIFTEEN_STATES, StochasticModel, TWENTY_ONE_STATES,
    WhiteNoise,
};
use ins_models::mechanization::NavState;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Which error-state model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum StateModel {
    /// Position, velocity, attitude, gyro and accelerometer biases.
    #[serde(rename = "15")]
    Fifteen,
    /// The 15 states plus gyro and accelerometer scale factors (KF-GINS's model).
    #[default]
    #[serde(rename = "21")]
    TwentyOne,
}

/// The error model: state model, white sensor noise, and the instrument-error processes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelSpec {
    /// Which states.
    pub states: StateModel,
    /// Angle and velocity random walk.
    pub noise: WhiteNoise,
    /// Gyro bias process.
    pub gyro_bias: StochasticModel,
    /// Accelerometer bias process.
    pub accel_bias: StochasticModel,
    /// Gyro scale-factor process (21 states only).
    pub gyro_scale_factor: StochasticModel,
    /// Accelerometer scale-factor process (21 states only).
    pub accel_scale_factor: StochasticModel,
}

impl ModelSpec {
    /// The error model of `N` states (`N` must match [`states`](Self::states)).
    fn model<const N: usize>(&self) -> Result<ErrorModel<N>, ErrorModelError> {
        ErrorModel::new(self.augmentation(), self.noise)
    }

    fn augmentation(&self) -> Augmentation {
        let scale = self.states == StateModel::TwentyOne;
        Augmentation {
            gyro_bias: Some(self.gyro_bias),
            accel_bias: Some(self.accel_bias),
            gyro_scale_factor: scale.then_some(self.gyro_scale_factor),
            accel_scale_factor: scale.then_some(self.accel_scale_factor),
            ..Augmentation::default()
        }
    }
}

/// The most states the sensors of one run may append together: the size of the engines
/// with appended states is `N + APPENDED_CAPACITY` (unused states are held at zero with
/// zero variance), so that two sizes per INS model serve every configuration. A receiver
/// clock (2), a Doppler sensor with three scale factors (9), a barometer (1), a heading
/// bias (1) and three more fit.
pub const APPENDED_CAPACITY: usize = 16;

const S15: usize = FIFTEEN_STATES;
const S21: usize = TWENTY_ONE_STATES;
const A15: usize = FIFTEEN_STATES + APPENDED_CAPACITY;
const A21: usize = TWENTY_ONE_STATES + APPENDED_CAPACITY;

/// A sensor that updates an engine of every size [`AnyEngine`] builds: any type with
/// `impl<const A: usize> Fuse<A>` is one.
pub trait AnySize: Fuse<S15> + Fuse<S21> + Fuse<A15> + Fuse<A21> {}

impl<T: Fuse<S15> + Fuse<S21> + Fuse<A15> + Fuse<A21>> AnySize for T {}

/// An [`Engine`] of one of the [`StateModel`] sizes, without or with appended states.
#[derive(Debug)]
pub enum AnyEngine<'s> {
    /// 15 states.
    Fifteen(Box<Engine<'s, S15, S15>>),
    /// 21 states.
    TwentyOne(Box<Engine<'s, S21, S21>>),
    /// 15 INS states and the appended ones.
    Augmented15(Box<Engine<'s, S15, A15>>),
    /// 21 INS states and the appended ones.
    Augmented21(Box<Engine<'s, S21, A21>>),
}

macro_rules! dispatch {
    ($self:expr, $e:ident => $body:expr) => {
        match $self {
            AnyEngine::Fifteen($e) => $body,
            AnyEngine::TwentyOne($e) => $body,
            AnyEngine::Augmented15($e) => $body,
            AnyEngine::Augmented21($e) => $body,
        }
    };
}

/// The sensors as sensors of an engine of `A` states (trait upcasting: `Fuse<A>` is a
/// supertrait of [`AnySize`] for each size built).
macro_rules! upcast {
    ($sensors:expr, $a:expr) => {
        $sensors
            .into_iter()
            .map(|s| -> Box<dyn Fuse<{ $a }> + 's> { s })
            .collect()
    };
}

impl<'s> AnyEngine<'s> {
    /// An engine of the model `spec` at the start with `sensors` (in the order they update at
    /// equal times): INS states only if no sensor appends states, else with
    /// [`APPENDED_CAPACITY`] appended states.
    pub fn new(
        spec: &ModelSpec,
        start: RunStart,
        init: &InitialState,
        sigma: &InitialUncertainty,
        settings: EngineSettings,
        sensors: Vec<Box<dyn AnySize + 's>>,
    ) -> Result<Self, EngineError> {
        let appended: usize = sensors.iter().map(|s| s.appended().len()).sum();
        if appended > APPENDED_CAPACITY {
            return Err(EngineError::Setting {
                what: "sensors",
                reason: format!(
                    "{appended} appended states; an engine holds at most {APPENDED_CAPACITY}"
                ),
            });
        }
        let (t, i, s) = (start, init, sigma);
        Ok(match (spec.states, appended > 0) {
            (StateModel::Fifteen, false) => Self::Fifteen(Box::new(Engine::new(
                spec.model()?,
                t,
                i,
                s,
                settings,
                upcast!(sensors, S15),
            )?)),
            (StateModel::TwentyOne, false) => Self::TwentyOne(Box::new(Engine::new(
                spec.model()?,
                t,
                i,
                s,
                settings,
                upcast!(sensors, S21),
            )?)),
            (StateModel::Fifteen, true) => Self::Augmented15(Box::new(Engine::new(
                spec.model()?,
                t,
                i,
                s,
                settings,
                upcast!(sensors, A15),
            )?)),
            (StateModel::TwentyOne, true) => Self::Augmented21(Box::new(Engine::new(
                spec.model()?,
                t,
                i,
                s,
                settings,
                upcast!(sensors, A21),
            )?)),
        })
    }

    /// See [`Engine::propagate`].
    pub fn propagate(
        &mut self,
        time: f64,
        dtheta: &Vector3<f64>,
        dv: &Vector3<f64>,
    ) -> Result<(), EngineError> {
        dispatch!(self, e => e.propagate(time, dtheta, dv))
    }

    /// See [`Engine::coast`].
    pub fn coast(&mut self, time: f64) -> Result<(), EngineError> {
        dispatch!(self, e => e.coast(time))
    }

    /// See [`Engine::inflate`].
    pub fn inflate(
        &mut self,
        velocity_variance: f64,
        attitude_variance: f64,
    ) -> Result<(), EngineError> {
        dispatch!(self, e => e.inflate(velocity_variance, attitude_variance))
    }

    /// See [`Engine::sensor_count`].
    pub fn sensor_count(&self) -> usize {
        dispatch!(self, e => e.sensor_count())
    }

    /// See [`Engine::due`].
    pub fn due(&mut self, k: usize) -> Result<Option<Due>, EngineError> {
        dispatch!(self, e => e.due(k))
    }

    /// See [`Engine::is_gnss`].
    pub fn is_gnss(&self, k: usize) -> bool {
        dispatch!(self, e => e.is_gnss(k))
    }

    /// See [`Engine::skip`].
    pub fn skip(&mut self, k: usize) {
        dispatch!(self, e => e.skip(k))
    }

    /// See [`Engine::update`].
    pub fn update(&mut self, k: usize, out: &mut Vec<AidOutcome>) -> Result<(), EngineError> {
        dispatch!(self, e => e.update(k, out))
    }

    /// See [`Engine::update_due`].
    pub fn update_due(&mut self, out: &mut Vec<AidOutcome>) -> Result<(), EngineError> {
        dispatch!(self, e => e.update_due(out))
    }

    /// See [`Engine::outcome_names`].
    pub fn outcome_names(&self) -> Vec<&'static str> {
        dispatch!(self, e => e.outcome_names())
    }

    /// See [`Engine::appended_estimates`].
    pub fn appended_estimates(&self) -> Vec<AppendedEstimate> {
        dispatch!(self, e => e.appended_estimates())
    }

    /// Current time \[s of week\].
    pub fn time(&self) -> f64 {
        dispatch!(self, e => e.time())
    }

    /// The navigation state.
    pub fn navigation(&self) -> &NavState {
        dispatch!(self, e => e.navigation())
    }

    /// See [`Engine::solution`].
    pub fn solution(&self) -> Solution {
        dispatch!(self, e => e.solution())
    }

    /// The settings.
    pub fn settings(&self) -> &EngineSettings {
        dispatch!(self, e => e.settings())
    }
}
