//! The engine with its state model chosen at run time: each variant is a monomorphized
//! [`Engine<N>`] (fully unrolled, allocation-free `N × N` algebra).

use super::aided::{BarometerReading, DopplerReading, HeadingReading};
use super::appended::AugmentedSettings;
use super::core::{Engine, PositionFix};
use super::error::EngineError;
use super::settings::{EngineSettings, InitialState, InitialUncertainty};
use super::solution::{AidOutcome, Solution};
use super::tight::{AppendedEstimate, AugmentedEngine};
use aiding_models::pseudorange_simulator::SatelliteObservation;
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

/// The most states a run appends after the INS states: clock 2, Doppler 3 + 3 + 3,
/// barometer 1, heading 1. The augmented engines have this fixed size (unused states are
/// held at zero with zero variance), so two monomorphizations serve every configuration.
pub const APPENDED_STATES: usize = 13;

/// An [`Engine`] of one of the [`StateModel`] sizes, or an [`AugmentedEngine`] of one of
/// them with [`APPENDED_STATES`] appended.
#[derive(Debug, Clone)]
pub enum AnyEngine {
    /// 15 states.
    Fifteen(Box<Engine<FIFTEEN_STATES>>),
    /// 21 states.
    TwentyOne(Box<Engine<TWENTY_ONE_STATES>>),
    /// 15 INS states and the appended ones.
    Augmented15(Box<AugmentedEngine<FIFTEEN_STATES, { FIFTEEN_STATES + APPENDED_STATES }>>),
    /// 21 INS states and the appended ones.
    Augmented21(Box<AugmentedEngine<TWENTY_ONE_STATES, { TWENTY_ONE_STATES + APPENDED_STATES }>>),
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

/// One aiding input of a run, in time order with the others.
#[derive(Debug, Clone, PartialEq)]
pub enum Aiding {
    /// A GNSS position fix (loosely coupled).
    Position(PositionFix),
    /// One epoch of pseudoranges and rates (tightly coupled).
    Satellites {
        /// GPS seconds of week.
        time: f64,
        /// The tracked satellites.
        observations: Vec<SatelliteObservation>,
    },
    /// A Doppler velocity.
    Doppler(DopplerReading),
    /// A barometric height.
    Barometer(BarometerReading),
    /// A heading.
    Heading(HeadingReading),
}

impl Aiding {
    /// Its time \[s of week\].
    pub fn time(&self) -> f64 {
        match self {
            Aiding::Position(f) => f.time,
            Aiding::Satellites { time, .. } => *time,
            Aiding::Doppler(r) => r.time,
            Aiding::Barometer(r) => r.time,
            Aiding::Heading(r) => r.time,
        }
    }

    /// Whether it is GNSS (and so skipped inside an outage window).
    pub fn is_gnss(&self) -> bool {
        matches!(self, Aiding::Position(_) | Aiding::Satellites { .. })
    }
}

fn unconfigured(what: &'static str) -> EngineError {
    EngineError::Setting {
        what,
        reason: "this input needs the augmented engine (configure the sensor)".into(),
    }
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
        let (t, i, s) = (time, init, sigma);
        Ok(match spec.states {
            StateModel::Fifteen => {
                Self::Fifteen(Box::new(Engine::new(spec.model()?, t, i, s, settings)?))
            }
            StateModel::TwentyOne => {
                Self::TwentyOne(Box::new(Engine::new(spec.model()?, t, i, s, settings)?))
            }
        })
    }

    /// An augmented engine of the model `spec` at `time` (clock and sensor states as
    /// configured in `settings`).
    pub fn augmented(
        spec: &ModelSpec,
        time: f64,
        init: &InitialState,
        sigma: &InitialUncertainty,
        settings: AugmentedSettings,
    ) -> Result<Self, EngineError> {
        let (t, i, s) = (time, init, sigma);
        Ok(match spec.states {
            StateModel::Fifteen => Self::Augmented15(Box::new(AugmentedEngine::new(
                spec.model()?,
                t,
                i,
                s,
                settings,
            )?)),
            StateModel::TwentyOne => Self::Augmented21(Box::new(AugmentedEngine::new(
                spec.model()?,
                t,
                i,
                s,
                settings,
            )?)),
        })
    }

    /// Updates with one aiding input at the current time (the caller mechanizes to its
    /// time); every outcome goes to `out`.
    pub fn update_aiding(
        &mut self,
        aiding: &Aiding,
        out: &mut Vec<AidOutcome>,
    ) -> Result<(), EngineError> {
        macro_rules! augmented {
            ($self:ident, $e:ident => $body:expr) => {
                match $self {
                    AnyEngine::Augmented15($e) => $body,
                    AnyEngine::Augmented21($e) => $body,
                    _ => return Err(unconfigured("aiding input")),
                }
            };
        }
        match aiding {
            Aiding::Position(fix) => out.push(self.update_position(fix)?),
            Aiding::Satellites { observations, .. } => {
                let outcomes = augmented!(self, e => {
                    let constellation = e
                        .settings()
                        .clock
                        .as_ref()
                        .and_then(|c| c.constellation.clone())
                        .ok_or_else(|| unconfigured("pseudorange"))?;
                    e.update_satellites(&constellation, observations)?
                });
                out.extend(outcomes);
            }
            Aiding::Doppler(r) => out.push(augmented!(self, e => e.update_doppler(r)?)),
            Aiding::Barometer(r) => out.push(augmented!(self, e => e.update_barometer(r)?)),
            Aiding::Heading(r) => out.push(augmented!(self, e => e.update_heading(r)?)),
        }
        Ok(())
    }

    /// The appended states' estimates (empty for the INS-only engines).
    pub fn appended_estimates(&self) -> Vec<AppendedEstimate> {
        match self {
            AnyEngine::Augmented15(e) => e.appended_estimates(),
            AnyEngine::Augmented21(e) => e.appended_estimates(),
            _ => Vec::new(),
        }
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
        match self {
            AnyEngine::Fifteen(e) => e.settings(),
            AnyEngine::TwentyOne(e) => e.settings(),
            AnyEngine::Augmented15(e) => &e.settings().engine,
            AnyEngine::Augmented21(e) => &e.settings().engine,
        }
    }
}
