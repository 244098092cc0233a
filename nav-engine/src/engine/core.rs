//! The closed-loop error-state GNSS/INS filter: `N` INS error states (15 or 21) followed by
//! the states the sensors append, `A` in all. Mechanization at the IMU rate, covariance
//! propagation every few samples, each sensor's updates at its readings' times with its
//! gate, feedback and reset.
//!
//! With no sensor appending states the engine is `Engine<N, N>`; a tightly coupled run is
//! the same engine with the receiver clock's states appended by its sensor.

use super::appended::stacked_dynamics;
use super::correction::{ImuCorrection, InstrumentOffsets};
use super::error::EngineError;
use super::filter::ErrorFilter;
use super::propagation::{CovariancePropagator, Flush};
use super::sensor::{Due, Fuse, Fusion};
use super::settings::{EngineSettings, InitialState, InitialUncertainty, RunStart};
use super::solution::{AidOutcome, Solution};
use super::start::{self, Inertial};
use aiding_models::ErrorStateIndex;
use ins_models::error_model::ErrorModel;
use ins_models::error_model::FSparsity;
use ins_models::mechanization::NavState;
use nalgebra::{SMatrix, SVector, Vector3};
use std::ops::Range;

/// One appended state's estimate.
#[derive(Debug, Clone, PartialEq)]
pub struct AppendedEstimate {
    /// The state's name (`b_dx`, `k_d`, `μ_x`, `b_h`, `b_ψ`, `clock_bias`, …).
    pub name: String,
    /// Total estimate (units of the state).
    pub estimate: f64,
    /// Its standard deviation.
    pub sigma: f64,
}

/// The closed-loop filter of `N` INS error states and `A − N` appended states, with its
/// sensors.
pub struct Engine<'s, const N: usize, const A: usize> {
    inertial: Inertial,
    filter: ErrorFilter<A>,
    propagator: CovariancePropagator<N, A>,
    index: ErrorStateIndex,
    instruments: InstrumentOffsets,
    settings: EngineSettings,
    sensors: Vec<Box<dyn Fuse<A> + 's>>,
    /// Each sensor's states.
    blocks: Vec<Range<usize>>,
    /// Total estimates of the appended states (entries below `N` unused, zero).
    estimates: SVector<f64, A>,
    names: Vec<String>,
    angular_rate: Vector3<f64>,
}

impl<const N: usize, const A: usize> std::fmt::Debug for Engine<'_, N, A> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Engine")
            .field("time", &self.inertial.time)
            .field("navigation", &self.inertial.ins.state)
            .field("filter", &self.filter.kind())
            .field(
                "sensors",
                &self.sensors.iter().map(|s| s.name()).collect::<Vec<_>>(),
            )
            .field("appended", &self.names)
            .finish_non_exhaustive()
    }
}

impl<'s, const N: usize, const A: usize> Engine<'s, N, A> {
    /// A filter at the start with the initial state and uncertainty and the sensors, in the
    /// order they update at equal times. `A` must hold the `N` INS states and every sensor's
    /// appended block (states past the last block are held at zero with zero variance).
    pub fn new(
        model: ErrorModel<N>,
        start: RunStart,
        init: &InitialState,
        sigma: &InitialUncertainty,
        settings: EngineSettings,
        mut sensors: Vec<Box<dyn Fuse<A> + 's>>,
    ) -> Result<Self, EngineError> {
        let mut blocks = Vec::with_capacity(sensors.len());
        let mut appended = Vec::new();
        let mut at = N;
        for s in &sensors {
            let a = s.appended();
            a.check(s.name())?;
            blocks.push(at..at + a.len());
            at += a.len();
            appended.push(a);
        }
        if at > A {
            return Err(EngineError::Setting {
                what: "engine state size",
                reason: format!(
                    "{A} states for an {N}-state INS model and {} appended states",
                    at - N
                ),
            });
        }
        let time = start.time;
        let (index, instruments) = start::offsets(model.layout(), time)?;
        let mut sd = start::ins_sigma::<A>(&index, &instruments, sigma);
        let mut estimates = SVector::<f64, A>::zeros();
        let mut names = Vec::new();
        for (a, block) in appended.iter().zip(&blocks) {
            for (k, i) in block.clone().enumerate() {
                sd[i] = a.sigma[k];
                estimates[i] = a.initial[k];
            }
            names.extend(a.names.iter().cloned());
        }
        let filter = start::initial_filter(settings.filter, &sd, time)?;
        for s in &mut sensors {
            s.start(&start);
        }
        Ok(Self {
            inertial: Inertial::new(init, time),
            filter,
            propagator: CovariancePropagator::new(
                model,
                stacked_dynamics(&appended),
                start.samples(settings.covariance_interval_s),
                settings.jacobian,
            ),
            index,
            instruments,
            settings,
            sensors,
            blocks,
            estimates,
            names,
            angular_rate: Vector3::zeros(),
        })
    }

    /// Time of the current state \[s of week\].
    pub fn time(&self) -> f64 {
        self.inertial.time
    }

    /// The navigation state.
    pub fn navigation(&self) -> &NavState {
        &self.inertial.ins.state
    }

    /// The instrument corrections.
    pub fn correction(&self) -> &ImuCorrection {
        &self.inertial.correction
    }

    /// The error filter (INS states, then the appended states).
    pub fn filter(&self) -> &ErrorFilter<A> {
        &self.filter
    }

    /// The settings.
    pub fn settings(&self) -> &EngineSettings {
        &self.settings
    }

    /// Number of sensors.
    pub fn sensor_count(&self) -> usize {
        self.sensors.len()
    }

    /// The outcome names of every sensor, in sensor order.
    pub fn outcome_names(&self) -> Vec<&'static str> {
        self.sensors
            .iter()
            .flat_map(|s| s.outcome_names())
            .collect()
    }

    /// Every appended state's total estimate and standard deviation, in layout order.
    pub fn appended_estimates(&self) -> Vec<AppendedEstimate> {
        let sd = self.filter.standard_deviations();
        self.names
            .iter()
            .enumerate()
            .map(|(k, name)| AppendedEstimate {
                name: name.clone(),
                estimate: self.estimates[N + k],
                sigma: sd[N + k],
            })
            .collect()
    }

    /// Mechanizes one raw IMU increment ending at `time` (the interval is
    /// `time − self.time()`), shows the corrected increment to every sensor, and
    /// propagates the covariance when its interval is complete.
    pub fn propagate(
        &mut self,
        time: f64,
        dtheta: &Vector3<f64>,
        dv: &Vector3<f64>,
    ) -> Result<(), EngineError> {
        let imu = self.inertial.step(time, dtheta, dv)?;
        self.after_step(&imu)
    }

    /// Mechanizes to `time` keeping the velocity and attitude (the bridge of an IMU gap:
    /// [`ImuGapPolicy`](super::ImuGapPolicy)), shows the increment to the sensors and
    /// propagates the covariance as [`propagate`](Self::propagate) does.
    pub fn coast(&mut self, time: f64) -> Result<(), EngineError> {
        let imu = self.inertial.coast(time)?;
        self.after_step(&imu)
    }

    fn after_step(
        &mut self,
        imu: &ins_models::mechanization::ImuIncrement,
    ) -> Result<(), EngineError> {
        self.angular_rate = imu.dtheta / imu.dt;
        for (s, block) in self.sensors.iter_mut().zip(&self.blocks) {
            s.advance(imu, &mut self.estimates.as_mut_slice()[block.clone()]);
        }
        if self.propagator.add(imu) {
            self.propagator
                .flush(&self.inertial.ins.state, &mut self.filter)
                .map_err(start::filter_error(self.inertial.time, "propagate"))?;
        }
        Ok(())
    }

    /// Adds `velocity_variance` to each velocity state's variance and `attitude_variance` to
    /// each attitude state's (an IMU gap's unknown motion), after flushing the pending
    /// covariance propagation.
    pub fn inflate(
        &mut self,
        velocity_variance: f64,
        attitude_variance: f64,
    ) -> Result<(), EngineError> {
        let time = self.inertial.time;
        self.propagator
            .flush(&self.inertial.ins.state, &mut self.filter)
            .map_err(start::filter_error(time, "propagate"))?;
        let mut q = SMatrix::<f64, A, A>::zeros();
        for k in 0..3 {
            q[(self.index.velocity + k, self.index.velocity + k)] = velocity_variance;
            q[(self.index.attitude + k, self.index.attitude + k)] = attitude_variance;
        }
        self.filter
            .propagate_sparse(&FSparsity::empty(), &SMatrix::zeros(), &q)
            .map_err(start::filter_error(time, "propagate"))
    }

    /// When sensor `k`'s next reading is due (`None`: no more, or no such sensor).
    pub fn due(&mut self, k: usize) -> Result<Option<Due>, EngineError> {
        match self.sensors.get_mut(k) {
            Some(s) => s.next(),
            None => Ok(None),
        }
    }

    /// Whether sensor `k`'s readings are GNSS.
    pub fn is_gnss(&self, k: usize) -> bool {
        self.sensors.get(k).is_some_and(|s| s.is_gnss())
    }

    /// Drops sensor `k`'s next reading unused.
    pub fn skip(&mut self, k: usize) {
        if let Some(s) = self.sensors.get_mut(k) {
            s.skip();
        }
    }

    /// Updates with sensor `k`'s next reading at the current time (the caller mechanizes to
    /// its time); every outcome goes to `out`.
    pub fn update(&mut self, k: usize, out: &mut Vec<AidOutcome>) -> Result<(), EngineError> {
        let Some(sensor) = self.sensors.get_mut(k) else {
            return Ok(());
        };
        let mut fusion = Fusion {
            inertial: &mut self.inertial,
            filter: &mut self.filter,
            propagator: &mut self.propagator,
            instruments: &self.instruments,
            settings: &self.settings,
            estimates: &mut self.estimates,
            ins_states: N,
            index: self.index,
            angular_rate: self.angular_rate,
            block: self.blocks[k].clone(),
            outcomes: out,
        };
        sensor.update(&mut fusion)
    }

    /// Updates with every sensor whose reading or constraint is due at or before the
    /// current time, in sensor order (a step-by-step run: push readings to the sensors'
    /// [`Feed`](super::Feed)s, [`propagate`](Self::propagate), then this).
    pub fn update_due(&mut self, out: &mut Vec<AidOutcome>) -> Result<(), EngineError> {
        for k in 0..self.sensors.len() {
            while let Some(due) = self.due(k)? {
                let t = match due {
                    Due::At(t) | Due::Epoch(t) => t,
                };
                if t > self.time() {
                    break;
                }
                self.update(k, out)?;
                if matches!(due, Due::Epoch(_)) {
                    break;
                }
            }
        }
        Ok(())
    }

    /// The solution at the current time.
    pub fn solution(&self) -> Solution {
        self.inertial
            .solution(&self.filter.standard_deviations(), &self.index)
    }
}
