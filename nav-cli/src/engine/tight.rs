//! Tightly coupled GNSS/INS: the closed-loop error-state filter of `N` INS states (15 or 21)
//! augmented by the receiver clock bias and drift (`A = N + 2` states), updated with each
//! satellite's pseudorange and pseudorange rate (one scalar update per measurement, each
//! gated by χ² with one degree of freedom; Groves 2013, §14.3.2 and §14.4).
//!
//! Unlike the loosely coupled [`super::Engine`], which needs a position fix (four or more
//! satellites) before it can update, every tracked satellite contributes, so with two or
//! three satellites the position error stays bounded along their lines of sight.

use super::augmented::AugmentedPropagator;
use super::correction::{
    ImuCorrection, InstrumentOffsets, correct_instruments, correct_navigation,
};
use super::error::EngineError;
use super::filter::{ErrorFilter, check_variances};
use super::settings::{EngineSettings, InitialState, InitialUncertainty};
use super::solution::{AidOutcome, Solution};
use aiding_models::pseudorange_simulator::SatelliteObservation;
use aiding_models::{
    Aid, Constellation, ErrorStateIndex, Pseudorange, PseudorangeRate, Receiver, ReceiverClock,
    linearize,
};
use estimation_core::filter::Gate;
use estimation_core::model::Measurement;
use ins_models::attitude::Euler;
use ins_models::error_model::ErrorModel;
use ins_models::mechanization::{ImuIncrement, NavState, Strapdown};
use ins_models::transport_rate::Azimuth;
use nalgebra::{SMatrix, SVector, Vector2, Vector3};

/// The tightly coupled settings beyond the engine's.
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

/// The tightly coupled closed-loop filter: `N` INS error states and the clock, `A = N + 2`.
#[derive(Debug, Clone)]
pub struct TightEngine<const N: usize, const A: usize> {
    ins: Strapdown,
    filter: ErrorFilter<A>,
    propagator: AugmentedPropagator<N, A>,
    correction: ImuCorrection,
    index: ErrorStateIndex,
    instruments: InstrumentOffsets,
    clock: Vector2<f64>,
    settings: TightSettings,
    time: f64,
    omega_ib_b: Vector3<f64>,
}

/// The initial standard deviations of the INS blocks of a layout (NED inputs to ENU states).
fn ins_sigma<const A: usize>(
    index: &ErrorStateIndex,
    instruments: &InstrumentOffsets,
    sigma: &InitialUncertainty,
) -> SVector<f64, A> {
    let ned_to_enu = |v: &Vector3<f64>| Vector3::new(v[1], v[0], v[2]);
    let blocks = [
        (Some(index.position), ned_to_enu(&sigma.position_ned)),
        (Some(index.velocity), ned_to_enu(&sigma.velocity_ned)),
        (Some(index.attitude), ned_to_enu(&sigma.attitude)),
        (instruments.gyro_bias, sigma.gyro_bias),
        (instruments.accel_bias, sigma.accel_bias),
        (instruments.gyro_scale_factor, sigma.gyro_scale_factor),
        (instruments.accel_scale_factor, sigma.accel_scale_factor),
    ];
    let mut sd = SVector::<f64, A>::zeros();
    for (start, v) in blocks {
        if let Some(i) = start {
            sd.fixed_rows_mut::<3>(i).copy_from(&v);
        }
    }
    sd
}

impl<const N: usize, const A: usize> TightEngine<N, A> {
    /// A filter at `time` with the initial state and uncertainty; `A` must be `N + 2`.
    pub fn new(
        model: ErrorModel<N>,
        time: f64,
        init: &InitialState,
        sigma: &InitialUncertainty,
        settings: TightSettings,
    ) -> Result<Self, EngineError> {
        if A != N + 2 {
            return Err(EngineError::Setting {
                what: "tightly coupled state size",
                reason: format!("{A} states for an {N}-state INS model (must be N + 2)"),
            });
        }
        let at = |source| EngineError::Filter {
            time,
            stage: "start",
            source,
        };
        let layout = model.layout();
        let index = ErrorStateIndex::from_layout(layout).map_err(at)?;
        let offset = |name: &str| layout.range(name).ok().map(|r| r.start);
        let instruments = InstrumentOffsets {
            gyro_bias: offset("gyro_bias"),
            accel_bias: offset("accel_bias"),
            gyro_scale_factor: offset("gyro_scale_factor"),
            accel_scale_factor: offset("accel_scale_factor"),
        };
        let mut sd = ins_sigma::<A>(&index, &instruments, sigma);
        sd.fixed_rows_mut::<2>(N)
            .copy_from(&settings.initial_clock_sigma);
        check_variances("initial standard deviation", &sd).map_err(at)?;
        let p0 = SMatrix::<f64, A, A>::from_diagonal(&sd.component_mul(&sd));
        let filter = ErrorFilter::new(settings.engine.filter, p0).map_err(at)?;
        let (g, v, a) = (&init.geodetic, &init.velocity_ned, &init.attitude);
        let nav = NavState::from_geodetic(
            g[0],
            g[1],
            g[2],
            0.0,
            &Vector3::new(v[1], v[0], -v[2]),
            &Euler::new(a[0], a[1], a[2]),
        );
        Ok(Self {
            ins: Strapdown::new(nav, Azimuth::Geographic),
            filter,
            propagator: AugmentedPropagator::new(
                model,
                settings.clock,
                settings.engine.covariance_interval,
            ),
            correction: init.correction,
            index,
            instruments,
            clock: settings.initial_clock,
            settings,
            time,
            omega_ib_b: Vector3::zeros(),
        })
    }

    /// Time of the current state \[s\].
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The navigation state.
    pub fn navigation(&self) -> &NavState {
        &self.ins.state
    }

    /// The error filter (INS states, then clock bias and drift).
    pub fn filter(&self) -> &ErrorFilter<A> {
        &self.filter
    }

    /// The estimated clock bias \[m\] and drift \[m/s\], and their standard deviations.
    pub fn clock(&self) -> (Vector2<f64>, Vector2<f64>) {
        let sd = self.filter.standard_deviations();
        (self.clock, Vector2::new(sd[N], sd[N + 1]))
    }

    /// Mechanizes one raw IMU increment ending at `time`, advances the clock estimate
    /// (`b̂ ← b̂ + d̂ Δt`), and propagates the covariance when its interval is complete.
    pub fn propagate(
        &mut self,
        time: f64,
        dtheta: &Vector3<f64>,
        dv: &Vector3<f64>,
    ) -> Result<(), EngineError> {
        let dt = time - self.time;
        if dt.is_nan() || dt <= 0.0 {
            return Err(EngineError::TimeBackwards {
                what: "IMU",
                time,
                previous: self.time,
            });
        }
        let imu = self.correction.apply(&ImuIncrement {
            dt,
            dtheta: *dtheta,
            dv: *dv,
        });
        self.ins
            .step(&imu, None)
            .map_err(|source| EngineError::Mechanization { time, source })?;
        self.time = time;
        self.clock[0] += self.clock[1] * dt;
        self.omega_ib_b = imu.dtheta / dt;
        if self.propagator.add(&imu) {
            self.flush_covariance()?;
        }
        Ok(())
    }

    fn flush_covariance(&mut self) -> Result<(), EngineError> {
        let time = self.time;
        self.propagator
            .flush(&self.ins.state, &mut self.filter)
            .map_err(|source| EngineError::Filter {
                time,
                stage: "propagate",
                source,
            })
    }

    fn receiver(&self) -> Receiver {
        let nav = &self.ins.state;
        let (lat, lon, _) = nav.lat_lon_wander();
        Receiver {
            ins_geodetic: Vector3::new(lat, lon, nav.h),
            ins_velocity_enu: nav.v_l,
            c_b_l: nav.c_b_l,
            omega_ib_b: self.omega_ib_b,
            lever_arm_b: self.settings.engine.lever_arm_b,
            clock: self.clock,
            clock_model: self.settings.clock,
            index: self.index,
            clock_index: N,
        }
    }

    fn gate(&self) -> Gate<f64> {
        self.settings
            .engine
            .gate_probability
            .map_or(Gate::None, Gate::Probability)
    }

    /// One scalar update with gating, then feedback and reset.
    fn update<M>(&mut self, aid: &M, stage: &'static str) -> Result<AidOutcome, EngineError>
    where
        M: Measurement<A, 1> + Aid<1>,
    {
        let time = self.time;
        let at = |source| EngineError::Filter {
            time,
            stage,
            source,
        };
        let lin = linearize::<M, A, 1>(aid);
        let report = self
            .filter
            .correct(&lin.innovation, &lin.h, &lin.r, self.gate())
            .map_err(at)?;
        if report.accepted {
            let dx = *self.filter.state();
            self.ins.state = correct_navigation(&self.ins.state, &dx);
            correct_instruments(&mut self.correction, &self.instruments, &dx);
            self.clock += Vector2::new(dx[N], dx[N + 1]);
            self.filter.reset_state().map_err(at)?;
        }
        Ok(AidOutcome::new(M::NAME, time, &report))
    }

    /// Updates with every satellite's pseudorange, then every rate, at the current time (the
    /// caller mechanizes to the epoch). The satellite positions come from `constellation`
    /// by the light-time equation from the INS antenna position. Unknown satellites are
    /// skipped.
    pub fn update_satellites(
        &mut self,
        constellation: &Constellation,
        observations: &[SatelliteObservation],
    ) -> Result<Vec<AidOutcome>, EngineError> {
        self.flush_covariance()?;
        let mut outcomes = Vec::with_capacity(2 * observations.len());
        for ranges in [true, false] {
            for obs in observations {
                let rx = self.receiver();
                let r_a = rx.antenna_position(&SVector::<f64, A>::zeros());
                let Some(satellite) = constellation.transmission(obs.satellite, self.time, &r_a)
                else {
                    continue;
                };
                let outcome = if ranges {
                    let aid = Pseudorange {
                        receiver: rx,
                        satellite,
                        pseudorange: obs.pseudorange,
                        sigma: self.settings.sigma_pseudorange,
                    };
                    self.update(&aid, "update pseudorange")?
                } else {
                    let aid = PseudorangeRate {
                        receiver: rx,
                        satellite,
                        rate: obs.pseudorange_rate,
                        sigma: self.settings.sigma_pseudorange_rate,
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
        Solution::new(
            self.time,
            &self.ins.state,
            &self.filter.standard_deviations(),
            &self.index,
            &self.correction,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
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
        let wrong = TightEngine::<15, 18>::new(model(), 0.0, &init, &sigma, settings.clone());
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
