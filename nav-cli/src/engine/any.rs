//! The engine with its state model chosen at run time: each variant is a monomorphized
//! [`Engine<N>`] (fully unrolled, allocation-free `N × N` algebra).

use super::core::{Engine, PositionFix};
use super::error::EngineError;
use super::settings::{EngineSettings, InitialState, InitialUncertainty};
use super::solution::{AidOutcome, Solution};
use ins_models::error_model::{
    Augmentation, ErrorModel, FIFTEEN_STATES, StochasticModel, TWENTY_ONE_STATES, WhiteNoise,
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

/// An [`Engine`] of one of the [`StateModel`] sizes.
#[derive(Debug, Clone)]
pub enum AnyEngine {
    /// 15 states.
    Fifteen(Box<Engine<FIFTEEN_STATES>>),
    /// 21 states.
    TwentyOne(Box<Engine<TWENTY_ONE_STATES>>),
}

macro_rules! dispatch {
    ($self:expr, $e:ident => $body:expr) => {
        match $self {
            AnyEngine::Fifteen($e) => $body,
            AnyEngine::TwentyOne($e) => $body,
        }
    };
}

impl AnyEngine {
    /// An engine of the model `spec` at `time`.
    pub fn new(
        spec: &ModelSpec,
        time: f64,
        init: &InitialState,
        sigma: &InitialUncertainty,
        settings: EngineSettings,
    ) -> Result<Self, EngineError> {
        let aug = spec.augmentation();
        Ok(match spec.states {
            StateModel::Fifteen => Self::Fifteen(Box::new(Engine::new(
                ErrorModel::new(aug, spec.noise)?,
                time,
                init,
                sigma,
                settings,
            )?)),
            StateModel::TwentyOne => Self::TwentyOne(Box::new(Engine::new(
                ErrorModel::new(aug, spec.noise)?,
                time,
                init,
                sigma,
                settings,
            )?)),
        })
    }

    /// Current time \[s of week\].
    pub fn time(&self) -> f64 {
        dispatch!(self, e => e.time())
    }

    /// The navigation state.
    pub fn navigation(&self) -> &NavState {
        dispatch!(self, e => e.navigation())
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

    /// See [`Engine::update_position`].
    pub fn update_position(&mut self, fix: &PositionFix) -> Result<AidOutcome, EngineError> {
        dispatch!(self, e => e.update_position(fix))
    }

    /// See [`Engine::update_nhc`].
    pub fn update_nhc(&mut self) -> Result<Option<AidOutcome>, EngineError> {
        dispatch!(self, e => e.update_nhc())
    }

    /// See [`Engine::update_zupt`].
    pub fn update_zupt(&mut self) -> Result<Option<AidOutcome>, EngineError> {
        dispatch!(self, e => e.update_zupt())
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
