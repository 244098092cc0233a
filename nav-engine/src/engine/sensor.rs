//! The engine's plug-in interface: an aid of a run is a [`Sensor`] (its name, the source of
//! its readings, the error states it appends and their stochastic model) and a [`Fuse`]
//! (how one reading updates the filter, through a [`Fusion`]).
//!
//! The engine holds a list of sensors and knows nothing else of them: it builds the state
//! layout from the blocks they append (INS states first, then each sensor's block in list
//! order), asks each when its next reading is due, hands it a [`Fusion`] at that time, and
//! counts the outcomes by the names the sensor reports. A new aid is one type implementing
//! the two traits; its measurement model is an [`aiding_models::Aid`], linearized by
//! [`Fusion::fuse`] with the generated `H` where the aid has one and num-dual otherwise.
//!
//! [`Fuse`] is generic over the engine's state size `A` because the aid's model is
//! (`Measurement<A, M>`): write it once, `impl<const A: usize> Fuse<A> for MyAid`, and it
//! serves every engine size.

use super::correction::InstrumentOffsets;
use super::error::EngineError;
use super::filter::ErrorFilter;
use super::propagation::Flush;
use super::settings::{EngineSettings, RunStart};
use super::solution::AidOutcome;
use super::start::{self, Inertial};
use crate::io::IoError;
use aiding_models::{Aid, AppendedDynamics, ErrorStateIndex, Linearized, linearize_by};
use estimation_core::filter::Gate;
use estimation_core::model::Measurement;
use ins_models::error_model::JacobianMethod;
use ins_models::mechanization::{ImuIncrement, NavState};
use nalgebra::{SVector, Vector3};
use std::cell::RefCell;
use std::collections::VecDeque;
use std::ops::Range;
use std::rc::Rc;

/// When a sensor's next reading is due.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Due {
    /// A reading at its own time \[s of week\]: the engine splits the IMU increment that
    /// spans it and updates at that time.
    At(f64),
    /// A constraint (no reading of its own: NHC, ZUPT): applied after the first IMU sample
    /// at or after this time.
    Epoch(f64),
}

/// The error states a sensor appends after the INS states, with their stochastic model.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Appended {
    /// One name per state (`b_h`, `k_d`, `clock_bias`, …).
    pub names: Vec<String>,
    /// Continuous dynamics `F_a`, `Q_c,a` of the block (square, of the block's size).
    pub dynamics: AppendedDynamics,
    /// Initial total estimates (units of each state).
    pub initial: Vec<f64>,
    /// Initial standard deviations.
    pub sigma: Vec<f64>,
}

impl Appended {
    /// Number of states.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// Whether the sensor appends nothing.
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// The block of an aid model's own states: the names of its
    /// [`Aid::appended_states`], its [`Aid::appended_dynamics`], zero initial estimates, and
    /// these initial standard deviations.
    pub fn of_aid<const M: usize, T: Aid<M>>(aid: &T, sigma: Vec<f64>) -> Self {
        let names: Vec<String> = T::appended_states()
            .iter()
            .flat_map(|(_, components)| components.iter().map(|c| (*c).to_string()))
            .collect();
        Self {
            initial: vec![0.0; names.len()],
            names,
            dynamics: aid.appended_dynamics(),
            sigma,
        }
    }

    /// An error if the names, estimates, standard deviations and dynamics disagree in size.
    pub(crate) fn check(&self, sensor: &'static str) -> Result<(), EngineError> {
        let n = self.len();
        let d = self.dynamics.dim();
        if self.initial.len() != n || self.sigma.len() != n || d != n {
            return Err(EngineError::Setting {
                what: sensor,
                reason: format!(
                    "appended block of {n} names, {} estimates, {} standard deviations and \
                     {d}-state dynamics",
                    self.initial.len(),
                    self.sigma.len()
                ),
            });
        }
        Ok(())
    }
}

/// What the engine needs of an aid besides its update: its name, its readings, its states.
pub trait Sensor {
    /// The sensor's name (errors and settings name it).
    fn name(&self) -> &'static str;

    /// The names of the outcomes its updates report ([`AidOutcome::aid`]; the run's counts
    /// are keyed by them): its own name by default.
    fn outcome_names(&self) -> Vec<&'static str> {
        vec![self.name()]
    }

    /// The error states it appends (none by default).
    fn appended(&self) -> Appended {
        Appended::default()
    }

    /// Whether its readings are GNSS (skipped inside a run's outage windows).
    fn is_gnss(&self) -> bool {
        false
    }

    /// Told the start (time, IMU rate) once, before anything else; durations in seconds
    /// become samples with [`RunStart::samples`].
    fn start(&mut self, _start: &RunStart) {}

    /// When its next reading is due (`None`: no more). Reads ahead; asking again without an
    /// update or [`skip`](Self::skip) gives the same answer.
    fn next(&mut self) -> Result<Option<Due>, EngineError>;

    /// Drops the next reading unused.
    fn skip(&mut self);

    /// Sees every corrected IMU increment the engine mechanizes, with the sensor's own
    /// total estimates (a clock's bias runs with its drift; a rest detector listens).
    fn advance(&mut self, _imu: &ImuIncrement, _estimates: &mut [f64]) {}
}

/// How a sensor's next reading updates an engine of `A` error states.
pub trait Fuse<const A: usize>: Sensor {
    /// Updates with the next reading at the fusion's time (the engine has mechanized to it);
    /// a constraint may decide not to apply. Every update goes through
    /// [`Fusion::fuse`] or [`Fusion::fuse_linearized`].
    fn update(&mut self, fusion: &mut Fusion<'_, A>) -> Result<(), EngineError>;
}

/// The engine as one sensor's update sees it: the navigation state to linearize about, the
/// sensor's own states, and the filter to update.
pub struct Fusion<'a, const A: usize> {
    pub(crate) inertial: &'a mut Inertial,
    pub(crate) filter: &'a mut ErrorFilter<A>,
    pub(crate) propagator: &'a mut dyn Flush<A>,
    pub(crate) instruments: &'a InstrumentOffsets,
    pub(crate) settings: &'a EngineSettings,
    pub(crate) estimates: &'a mut SVector<f64, A>,
    pub(crate) ins_states: usize,
    pub(crate) index: ErrorStateIndex,
    pub(crate) angular_rate: Vector3<f64>,
    pub(crate) block: Range<usize>,
    pub(crate) outcomes: &'a mut Vec<AidOutcome>,
}

impl<const A: usize> Fusion<'_, A> {
    /// Time of the state \[s of week\].
    pub fn time(&self) -> f64 {
        self.inertial.time
    }

    /// The navigation state (corrected by every update so far).
    pub fn navigation(&self) -> &NavState {
        &self.inertial.ins.state
    }

    /// The corrected angular rate `ω_ib^b` of the last IMU increment \[rad/s\].
    pub fn angular_rate(&self) -> Vector3<f64> {
        self.angular_rate
    }

    /// Where the INS blocks sit in the error state.
    pub fn index(&self) -> ErrorStateIndex {
        self.index
    }

    /// The first of the sensor's own states in the error state.
    pub fn first_state(&self) -> usize {
        self.block.start
    }

    /// The sensor's own total estimates, in the order of its [`Appended`] block.
    pub fn estimates(&self) -> &[f64] {
        &self.estimates.as_slice()[self.block.clone()]
    }

    /// How `H` is computed (the run's setting).
    pub fn jacobian(&self) -> JacobianMethod {
        self.settings.jacobian
    }

    /// Linearizes `aid` about the current state (generated `H` where it has one, else
    /// num-dual, as configured), updates through `gate`, feeds the estimate back into the
    /// navigation state, the instrument corrections and the appended estimates, and
    /// resets it. The outcome is reported and returned. On an error nothing changes.
    pub fn fuse<T, const M: usize>(
        &mut self,
        aid: &T,
        gate: Gate<f64>,
    ) -> Result<AidOutcome, EngineError>
    where
        T: Measurement<A, M> + Aid<M>,
    {
        let lin = linearize_by::<T, A, M>(aid, self.settings.jacobian);
        self.fuse_linearized(T::NAME, &lin, gate)
    }

    /// [`fuse`](Self::fuse) with a measurement already linearized; `name` keys the outcome.
    pub fn fuse_linearized<const M: usize>(
        &mut self,
        name: &'static str,
        lin: &Linearized<A, M>,
        gate: Gate<f64>,
    ) -> Result<AidOutcome, EngineError> {
        self.propagator
            .flush(&self.inertial.ins.state, self.filter)
            .map_err(start::filter_error(self.inertial.time, "propagate"))?;
        let (outcome, fed_back) = start::update(
            self.filter,
            self.inertial,
            self.instruments,
            name,
            lin,
            gate,
        )?;
        if let Some(dx) = fed_back {
            for i in self.ins_states..A {
                self.estimates[i] += dx[i];
            }
        }
        self.outcomes.push(outcome);
        Ok(outcome)
    }
}

/// A reading with a time.
pub trait Timed {
    /// GPS seconds of week.
    fn time(&self) -> f64;
}

/// The readings of a sensor, read one ahead: any stream of timed readings (a file reader,
/// a simulator, a [`Feed`]).
pub struct Readings<'s, T> {
    source: Box<dyn Iterator<Item = Result<T, IoError>> + 's>,
    next: Option<T>,
}

impl<T> std::fmt::Debug for Readings<'_, T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Readings").finish_non_exhaustive()
    }
}

impl<'s, T: Timed> Readings<'s, T> {
    /// Readings from a stream (in time order).
    pub fn new(source: impl IntoIterator<Item = Result<T, IoError>, IntoIter: 's>) -> Self {
        Self {
            source: Box::new(source.into_iter()),
            next: None,
        }
    }

    /// Readings pushed by hand through the returned [`Feed`] (a step-by-step run).
    pub fn feed() -> (Self, Feed<T>)
    where
        T: 's,
    {
        let queue = Rc::new(RefCell::new(VecDeque::new()));
        let feed = Feed(Rc::clone(&queue));
        let source = std::iter::from_fn(move || queue.borrow_mut().pop_front().map(Ok));
        (Self::new(source), feed)
    }

    /// The time of the next reading (`None`: none now).
    pub fn time(&mut self) -> Result<Option<f64>, IoError> {
        if self.next.is_none() {
            self.next = self.source.next().transpose()?;
        }
        Ok(self.next.as_ref().map(Timed::time))
    }

    /// [`time`](Self::time) as a [`Due::At`].
    pub fn due(&mut self) -> Result<Option<Due>, EngineError> {
        Ok(self.time()?.map(Due::At))
    }

    /// Takes the next reading.
    pub fn take(&mut self) -> Result<Option<T>, IoError> {
        self.time()?;
        Ok(self.next.take())
    }
}

/// The pushing end of [`Readings::feed`].
#[derive(Debug)]
pub struct Feed<T>(Rc<RefCell<VecDeque<T>>>);

impl<T> Feed<T> {
    /// Queues a reading.
    pub fn push(&self, reading: T) {
        self.0.borrow_mut().push_back(reading);
    }
}
