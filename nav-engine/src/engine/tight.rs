//! The closed-loop error-state filter of `N` INS states (15 or 21) augmented by appended
//! states (`A ≥ N` in all; layout in [`super::appended`]): the receiver clock bias and drift
//! for tightly coupled GNSS — each satellite's pseudorange and pseudorange rate is one
//! scalar update gated by χ² with one degree of freedom (Groves 2013, §14.3.2 and §14.4) —
//! and the error states of Doppler, barometer and heading sensors (`aided.rs`).
//!
//! Unlike the loosely coupled [`super::Engine`], which needs a position fix (four or more
//! satellites) before it can update, every tracked satellite contributes, so with two or
//! three satellites the position error stays bounded along their lines of sight.

use super::appended::{AppendedLayout, AugmentedSettings, ClockSettings, stacked_dynamics};
use super::augmented::AugmentedPropagator;
use super::correction::InstrumentOffsets;
use super::error::EngineError;
use super::filter::ErrorFilter;
use super::settings::{EngineSettings, InitialState, InitialUncertainty};
use super::solution::{AidOutcome, Solution};
use super::start::{self, Inertial};
use aiding_models::pseudorange_simulator::SatelliteObservation;
use aiding_models::{
    Aid, Constellation, ErrorStateIndex, Linearized, Pseudorange, PseudorangeRate, Receiver,
    ReceiverClock, linearize_by,
};
use estimation_core::filter::Gate;
use estimation_core::model::Measurement;
use ins_models::error_model::ErrorModel;
use ins_models::mechanization::NavState;
use nalgebra::{SVector, Vector2, Vector3};

/// The tightly coupled settings beyond the engine's (the clock only; see
/// [`AugmentedSettings`] for sensors as well).
#[derive(Debug, Clone, PartialEq)]
pub struct TightSettings {
    /// Filter form, covariance interval, lever arm, gate probability (per measurement).
    pub engine: EngineSettings,
    /// The receiver oscillator.
    pub clock: ReceiverClock,
    /// Initial clock bias \[m\] and drift \[m/s\] estimates.
    pub initial_clock: Vector2<f64>,
    /// Their standard deviations.
    pub initial_clock_sigma: Vector2<f64>,
    /// Pseudorange standard deviation \[m\].
    pub sigma_pseudorange: f64,
    /// Pseudorange-rate standard deviation \[m/s\].
    pub sigma_pseudorange_rate: f64,
}

impl From<TightSettings> for AugmentedSettings {
    fn from(t: TightSettings) -> Self {
        Self {
            engine: t.engine,
            clock: Some(ClockSettings {
                clock: t.clock,
                initial: t.initial_clock,
                initial_sigma: t.initial_clock_sigma,
                sigma_pseudorange: t.sigma_pseudorange,
                sigma_pseudorange_rate: t.sigma_pseudorange_rate,
                constellation: None,
            }),
            doppler: None,
            barometer: None,
            heading: None,
        }
    }
}

/// One appended state's estimate at the end of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct AppendedEstimate {
    /// The component's name (`b_dx`, `k_d`, `μ_x`, `b_h`, `b_ψ`, `clock_bias`, …).
    pub name: String,
    /// Total estimate (units of the state).
    pub estimate: f64,
    /// Its standard deviation.
    pub sigma: f64,
}

/// The closed-loop filter of `N` INS error states and `A − N` appended states.
#[derive(Debug, Clone)]
pub struct AugmentedEngine<const N: usize, const A: usize> {
    pub(super) inertial: Inertial,
    pub(super) filter: ErrorFilter<A>,
    propagator: AugmentedPropagator<N, A>,
    pub(super) index: ErrorStateIndex,
    instruments: InstrumentOffsets,
    pub(super) layout: AppendedLayout,
    /// Total estimates of the appended states (entries below `N` unused, zero).
    pub(super) appended: SVector<f64, A>,
    names: Vec<String>,
    pub(super) settings: AugmentedSettings,
    pub(super) omega_ib_b: Vector3<f64>,
    pub(super) rejected_in_a_row: usize,
}

/// The tightly coupled engine: INS states and the receiver clock.
pub type TightEngine<const N: usize, const A: usize> = AugmentedEngine<N, A>;

impl<const N: usize, const A: usize> AugmentedEngine<N, A> {
    /// A filter at `time` with the initial state and uncertainty; `A` must hold the `N` INS
    /// states and every configured appended block (unused states at the end are held at
    /// zero with zero variance).
    pub fn new(
        model: ErrorModel<N>,
        time: f64,
        init: &InitialState,
        sigma: &InitialUncertainty,
        settings: impl Into<AugmentedSettings>,
    ) -> Result<Self, EngineError> {
        let settings = settings.into();
        let (layout, blocks) = settings.blocks(N);
        if layout.end > A {
            return Err(EngineError::Setting {
                what: "augmented state size",
                reason: format!(
                    "{A} states for an {N}-state INS model and {} appended states",
                    layout.end - N
                ),
            });
        }
        let (index, instruments) = start::offsets(model.layout(), time)?;
        let mut sd = start::ins_sigma::<A>(&index, &instruments, sigma);
        let mut names = Vec::new();
        let mut at = N;
        for b in &blocks {
            for (name, s) in b.names.iter().zip(&b.sigma) {
                sd[at] = *s;
                names.push(name.clone());
                at += 1;
            }
        }
        let filter = start::initial_filter(settings.engine.filter, &sd, time)?;
        let mut appended = SVector::<f64, A>::zeros();
        if let (Some(i), Some(c)) = (layout.clock, &settings.clock) {
            appended.fixed_rows_mut::<2>(i).copy_from(&c.initial);
        }
        Ok(Self {
            inertial: Inertial::new(init, time, &settings.engine),
            filter,
            propagator: AugmentedPropagator::new(
                model,
                stacked_dynamics(&blocks, A - N),
                settings.engine.covariance_interval,
            ),
            index,
            instruments,
            layout,
            appended,
            names,
            settings,
            omega_ib_b: Vector3::zeros(),
            rejected_in_a_row: 0,
        })
    }

    /// Time of the current state \[s\].
    pub fn time(&self) -> f64 {
        self.inertial.time
    }

    /// The navigation state.
    pub fn navigation(&self) -> &NavState {
        &self.inertial.ins.state
    }

    /// The error filter (INS states, then the appended states).
    pub fn filter(&self) -> &ErrorFilter<A> {
        &self.filter
    }

    /// The settings.
    pub fn settings(&self) -> &AugmentedSettings {
        &self.settings
    }

    /// Where the appended blocks sit.
    pub fn layout(&self) -> &AppendedLayout {
        &self.layout
    }

    /// The estimated clock bias \[m\] and drift \[m/s\], and their standard deviations
    /// (zeros without a clock).
    pub fn clock(&self) -> (Vector2<f64>, Vector2<f64>) {
        let Some(i) = self.layout.clock else {
            return (Vector2::zeros(), Vector2::zeros());
        };
        let sd = self.filter.standard_deviations();
        (
            Vector2::new(self.appended[i], self.appended[i + 1]),
            Vector2::new(sd[i], sd[i + 1]),
        )
    }

    /// Every appended state's total estimate and standard deviation, in layout order.
    pub fn appended_estimates(&self) -> Vec<AppendedEstimate> {
        let sd = self.filter.standard_deviations();
        self.names
            .iter()
            .enumerate()
            .map(|(k, name)| AppendedEstimate {
                name: name.clone(),
                estimate: self.appended[N + k],
                sigma: sd[N + k],
            })
            .collect()
    }

    /// Mechanizes one raw IMU increment ending at `time`, advances the clock estimate
    /// (`b̂ ← b̂ + d̂ Δt`), and propagates the covariance when its interval is complete.
    pub fn propagate(
        &mut self,
        time: f64,
        dtheta: &Vector3<f64>,
        dv: &Vector3<f64>,
    ) -> Result<(), EngineError> {
        let imu = self.inertial.step(time, dtheta, dv)?;
        let dt = imu.dt;
        if let Some(i) = self.layout.clock {
            self.appended[i] += self.appended[i + 1] * dt;
        }
        self.omega_ib_b = imu.dtheta / dt;
        if self.propagator.add(&imu) {
            self.flush_covariance()?;
        }
        Ok(())
    }

    pub(super) fn flush_covariance(&mut self) -> Result<(), EngineError> {
        self.propagator
            .flush(&self.inertial.ins.state, &mut self.filter)
            .map_err(start::filter_error(self.inertial.time, "propagate"))
    }

    fn receiver(&self, clock: &ClockSettings, at: usize) -> Receiver {
        let nav = &self.inertial.ins.state;
        let (lat, lon, _) = nav.lat_lon_wander();
        Receiver {
            ins_geodetic: Vector3::new(lat, lon, nav.h),
            ins_velocity_enu: nav.v_l,
            c_b_l: nav.c_b_l,
            omega_ib_b: self.omega_ib_b,
            lever_arm_b: self.settings.engine.lever_arm_b,
            clock: Vector2::new(self.appended[at], self.appended[at + 1]),
            clock_model: clock.clock,
            index: self.index,
            clock_index: at,
        }
    }

    /// An update with a linearized measurement and a gate, then feedback of the INS and
    /// appended estimates and reset (the covariance is flushed first).
    pub(super) fn apply<const M: usize>(
        &mut self,
        name: &'static str,
        lin: &Linearized<A, M>,
        gate: Gate<f64>,
        stage: &'static str,
    ) -> Result<AidOutcome, EngineError> {
        self.flush_covariance()?;
        let (outcome, fed_back) = start::update(
            &mut self.filter,
            &mut self.inertial,
            &self.instruments,
            name,
            lin,
            gate,
            stage,
        )?;
        if let Some(dx) = fed_back {
            for i in N..A {
                self.appended[i] += dx[i];
            }
        }
        Ok(outcome)
    }

    fn update<T>(&mut self, aid: &T, stage: &'static str) -> Result<AidOutcome, EngineError>
    where
        T: Measurement<A, 1> + Aid<1>,
    {
        let gate = self
            .settings
            .engine
            .gate_probability
            .map_or(Gate::None, Gate::Probability);
        let lin = linearize_by::<T, A, 1>(aid, self.settings.engine.jacobian);
        self.apply(T::NAME, &lin, gate, stage)
    }

    /// Updates with every satellite's pseudorange, then every rate, at the current time (the
    /// caller mechanizes to the epoch). The satellite positions come from `constellation`
    /// by the light-time equation from the INS antenna position. Unknown satellites are
    /// skipped. An error if the engine has no clock.
    pub fn update_satellites(
        &mut self,
        constellation: &Constellation,
        observations: &[SatelliteObservation],
    ) -> Result<Vec<AidOutcome>, EngineError> {
        let (Some(at), Some(clock)) = (self.layout.clock, self.settings.clock.clone()) else {
            return Err(EngineError::Setting {
                what: "pseudorange",
                reason: "no receiver clock configured (loosely coupled run)".into(),
            });
        };
        self.flush_covariance()?;
        let mut outcomes = Vec::with_capacity(2 * observations.len());
        for ranges in [true, false] {
            for obs in observations {
                let rx = self.receiver(&clock, at);
                let r_a = rx.antenna_position(&SVector::<f64, A>::zeros());
                let Some(satellite) =
                    constellation.transmission(obs.satellite, self.inertial.time, &r_a)
                else {
                    continue;
                };
                let outcome = if ranges {
                    let aid = Pseudorange {
                        receiver: rx,
                        satellite,
                        pseudorange: obs.pseudorange,
                        sigma: clock.sigma_pseudorange,
                    };
                    self.update(&aid, "update pseudorange")?
                } else {
                    let aid = PseudorangeRate {
                        receiver: rx,
                        satellite,
                        rate: obs.pseudorange_rate,
                        sigma: clock.sigma_pseudorange_rate,
                    };
                    self.update(&aid, "update pseudorange_rate")?
                };
                outcomes.push(outcome);
            }
        }
        Ok(outcomes)
    }

    /// The solution at the current time.
    pub fn solution(&self) -> Solution {
        self.inertial
            .solution(&self.filter.standard_deviations(), &self.index)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::ImuCorrection;
    use ins_models::error_model::{StochasticModel, WhiteNoise};

    fn model() -> ErrorModel<15> {
        let rc = StochasticModel::RandomConstant;
        ErrorModel::with_biases(WhiteNoise::default(), rc, rc).unwrap()
    }

    fn start() -> (InitialState, InitialUncertainty, TightSettings) {
        let init = InitialState {
            geodetic: Vector3::new(0.8, 0.1, 200.0),
            velocity_ned: Vector3::zeros(),
            attitude: Vector3::zeros(),
            correction: ImuCorrection::default(),
        };
        let sigma = InitialUncertainty {
            position_ned: Vector3::repeat(1.0),
            velocity_ned: Vector3::repeat(0.1),
            attitude: Vector3::repeat(1e-3),
            gyro_bias: Vector3::repeat(1e-5),
            accel_bias: Vector3::repeat(1e-3),
            gyro_scale_factor: Vector3::zeros(),
            accel_scale_factor: Vector3::zeros(),
        };
        let settings = TightSettings {
            engine: EngineSettings::default(),
            clock: ReceiverClock::TCXO,
            initial_clock: Vector2::new(10.0, 0.5),
            initial_clock_sigma: Vector2::new(100.0, 1.0),
            sigma_pseudorange: 2.0,
            sigma_pseudorange_rate: 0.05,
        };
        (init, sigma, settings)
    }

    #[test]
    fn bad_sizes_and_bad_inputs_are_errors_that_leave_the_state_unchanged() {
        let (init, sigma, settings) = start();
        let wrong = TightEngine::<15, 16>::new(model(), 0.0, &init, &sigma, settings.clone());
        assert!(matches!(wrong, Err(EngineError::Setting { .. })));
        let mut bad = settings.clone();
        bad.initial_clock_sigma[1] = f64::NAN;
        let nan = TightEngine::<15, 17>::new(model(), 0.0, &init, &sigma, bad);
        assert!(matches!(
            nan,
            Err(EngineError::Filter { stage: "start", .. })
        ));
        let mut e = TightEngine::<15, 17>::new(model(), 0.0, &init, &sigma, settings).unwrap();
        let (clock0, sd0) = e.clock();
        assert_eq!(clock0, Vector2::new(10.0, 0.5));
        assert_eq!(sd0, Vector2::new(100.0, 1.0));
        let dv = Vector3::new(0.0, 0.0, -9.8 * 0.01);
        e.propagate(0.01, &Vector3::zeros(), &dv).unwrap();
        // the clock estimate runs with its drift, b̂ ← b̂ + d̂ Δt
        assert!((e.clock().0[0] - 10.005).abs() < 1e-12);
        let before = (e.time(), *e.navigation(), e.clock());
        let back = e.propagate(0.005, &Vector3::zeros(), &dv);
        assert!(matches!(back, Err(EngineError::TimeBackwards { .. })));
        assert_eq!((e.time(), *e.navigation(), e.clock()), before);
    }
}
