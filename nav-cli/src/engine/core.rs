//! One closed-loop error-state GNSS/INS filter of `N` states: mechanization at the IMU
//! rate, covariance propagation, aiding updates with χ² gating, feedback and reset.

use super::correction::{
    ImuCorrection, InstrumentOffsets, correct_instruments, correct_navigation,
};
use super::error::EngineError;
use super::filter::{ErrorFilter, check_variances};
use super::propagation::CovariancePropagator;
use super::settings::{EngineSettings, InitialState, InitialUncertainty};
use super::solution::{AidOutcome, Solution};
use aiding_models::{
    Aid, ErrorStateIndex, GeneratedJacobian, GnssPosition, NonHolonomic, ZeroVelocity, linearize_by,
};
use estimation_core::filter::Gate;
use estimation_core::model::Measurement;
use ins_models::attitude::Euler;
use ins_models::error_model::ErrorModel;
use ins_models::mechanization::{ImuIncrement, NavState, Strapdown};
use ins_models::transport_rate::Azimuth;
use nalgebra::{SMatrix, SVector, Vector2, Vector3};

/// A GNSS position fix of the antenna.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PositionFix {
    /// GPS seconds of week.
    pub time: f64,
    /// Latitude, longitude \[rad\], height \[m\].
    pub geodetic: Vector3<f64>,
    /// Standard deviations north, east, down \[m\].
    pub sigma_ned: Vector3<f64>,
}

/// The closed-loop integration filter with an `N`-state error model.
#[derive(Debug, Clone)]
pub struct Engine<const N: usize> {
    ins: Strapdown,
    filter: ErrorFilter<N>,
    propagator: CovariancePropagator<N>,
    correction: ImuCorrection,
    index: ErrorStateIndex,
    instruments: InstrumentOffsets,
    settings: EngineSettings,
    time: f64,
    rejected_in_a_row: usize,
    last_rates: (Vector3<f64>, Vector3<f64>),
}

fn offset(model_layout: &estimation_core::StateLayout, name: &str) -> Option<usize> {
    model_layout.range(name).ok().map(|r| r.start)
}

impl<const N: usize> Engine<N> {
    /// A filter at `time` with the initial state and uncertainty.
    pub fn new(
        model: ErrorModel<N>,
        time: f64,
        init: &InitialState,
        sigma: &InitialUncertainty,
        settings: EngineSettings,
    ) -> Result<Self, EngineError> {
        let at = |source| EngineError::Filter {
            time,
            stage: "start",
            source,
        };
        let layout = model.layout().clone();
        let index = ErrorStateIndex::from_layout(&layout).map_err(at)?;
        let instruments = InstrumentOffsets {
            gyro_bias: offset(&layout, "gyro_bias"),
            accel_bias: offset(&layout, "accel_bias"),
            gyro_scale_factor: offset(&layout, "gyro_scale_factor"),
            accel_scale_factor: offset(&layout, "accel_scale_factor"),
        };
        let ned_to_enu = |v: &Vector3<f64>| Vector3::new(v[1], v[0], v[2]);
        let mut sd = SVector::<f64, N>::zeros();
        let mut put = |start: Option<usize>, v: Vector3<f64>| {
            if let Some(i) = start {
                sd.fixed_rows_mut::<3>(i).copy_from(&v);
            }
        };
        put(Some(index.position), ned_to_enu(&sigma.position_ned));
        put(Some(index.velocity), ned_to_enu(&sigma.velocity_ned));
        put(Some(index.attitude), ned_to_enu(&sigma.attitude));
        put(instruments.gyro_bias, sigma.gyro_bias);
        put(instruments.accel_bias, sigma.accel_bias);
        put(instruments.gyro_scale_factor, sigma.gyro_scale_factor);
        put(instruments.accel_scale_factor, sigma.accel_scale_factor);
        check_variances("initial standard deviation", &sd).map_err(at)?;
        let p0 = SMatrix::<f64, N, N>::from_diagonal(&sd.component_mul(&sd));
        let filter = ErrorFilter::new(settings.filter, p0).map_err(at)?;
        let g = &init.geodetic;
        let v = &init.velocity_ned;
        let a = &init.attitude;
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
            propagator: CovariancePropagator::with_jacobian(
                model,
                settings.covariance_interval,
                settings.jacobian,
            ),
            correction: init.correction,
            index,
            instruments,
            settings,
            time,
            rejected_in_a_row: 0,
            last_rates: (Vector3::zeros(), Vector3::zeros()),
        })
    }

    /// Time of the current state \[s of week\].
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The navigation state.
    pub fn navigation(&self) -> &NavState {
        &self.ins.state
    }

    /// The instrument corrections.
    pub fn correction(&self) -> &ImuCorrection {
        &self.correction
    }

    /// The error filter.
    pub fn filter(&self) -> &ErrorFilter<N> {
        &self.filter
    }

    /// The settings.
    pub fn settings(&self) -> &EngineSettings {
        &self.settings
    }

    /// Mechanizes one raw IMU increment ending at `time` (the interval is
    /// `time − self.time()`); propagates the covariance when its interval is complete.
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
        let raw = ImuIncrement {
            dt,
            dtheta: *dtheta,
            dv: *dv,
        };
        let imu = self.correction.apply(&raw);
        self.ins
            .step(&imu, None)
            .map_err(|source| EngineError::Mechanization { time, source })?;
        self.time = time;
        self.last_rates = (imu.dtheta / dt, imu.dv / dt);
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

    fn gate(&self) -> Gate<f64> {
        let s = &self.settings;
        if self.rejected_in_a_row >= s.gate_reopen_after {
            return Gate::None;
        }
        match (s.gate_nis, s.gate_probability) {
            (Some(t), _) => Gate::Threshold(t),
            (None, Some(p)) => Gate::Probability(p),
            (None, None) => Gate::None,
        }
    }

    /// Linearizes `aid` (`H` by the configured Jacobian method: generated by default),
    /// updates with gating, feeds the estimate back and resets it.
    fn update<A, const M: usize>(
        &mut self,
        aid: &A,
        gate: Gate<f64>,
        stage: &'static str,
    ) -> Result<AidOutcome, EngineError>
    where
        A: Measurement<N, M> + Aid<M> + GeneratedJacobian<N, M>,
    {
        self.flush_covariance()?;
        let time = self.time;
        let lin = linearize_by::<A, N, M>(aid, self.settings.jacobian);
        let report = self
            .filter
            .correct(&lin.innovation, &lin.h, &lin.r, gate)
            .map_err(|source| EngineError::Filter {
                time,
                stage,
                source,
            })?;
        if report.accepted {
            self.feed_back().map_err(|source| EngineError::Filter {
                time,
                stage,
                source,
            })?;
        }
        Ok(AidOutcome::new(A::NAME, time, &report))
    }

    /// Closed loop: the estimated errors go into the whole state and the instrument
    /// corrections, and the error estimate returns to zero.
    fn feed_back(&mut self) -> estimation_core::Result<()> {
        let dx = *self.filter.state();
        self.ins.state = correct_navigation(&self.ins.state, &dx);
        correct_instruments(&mut self.correction, &self.instruments, &dx);
        self.filter.reset_state()
    }

    /// GNSS position update at the current time (the caller mechanizes to the fix time).
    pub fn update_position(&mut self, fix: &PositionFix) -> Result<AidOutcome, EngineError> {
        let nav = &self.ins.state;
        let (lat, lon, _) = nav.lat_lon_wander();
        let s = &self.settings;
        let sigma = fix
            .sigma_ned
            .map(|x| (x * s.gnss_sigma_scale).max(s.gnss_sigma_floor));
        let aid = GnssPosition {
            ins_geodetic: Vector3::new(lat, lon, nav.h),
            c_b_l: nav.c_b_l,
            lever_arm_b: s.lever_arm_b,
            fix_geodetic: fix.geodetic,
            sigma_enu: Vector3::new(sigma[1], sigma[0], sigma[2]),
            index: self.index,
        };
        let outcome = self.update::<GnssPosition, 3>(&aid, self.gate(), "update gnss_position")?;
        self.rejected_in_a_row = if outcome.accepted {
            0
        } else {
            self.rejected_in_a_row + 1
        };
        Ok(outcome)
    }

    /// Non-holonomic constraint at the current time, if configured and moving.
    pub fn update_nhc(&mut self) -> Result<Option<AidOutcome>, EngineError> {
        let Some(nhc) = self.settings.nhc else {
            return Ok(None);
        };
        let nav = &self.ins.state;
        if nav.v_l.norm() < nhc.min_speed {
            return Ok(None);
        }
        let aid = NonHolonomic {
            ins_velocity_enu: nav.v_l,
            c_b_l: nav.c_b_l,
            sigma: Vector2::new(nhc.sigma[0], nhc.sigma[1]),
            index: self.index,
        };
        self.update::<NonHolonomic, 2>(&aid, Gate::None, "update nhc")
            .map(Some)
    }

    /// Zero-velocity update at the current time, if configured and the static detector
    /// fires on the last sample's corrected rates.
    pub fn update_zupt(&mut self) -> Result<Option<AidOutcome>, EngineError> {
        let Some(z) = self.settings.zupt else {
            return Ok(None);
        };
        let (omega, force) = self.last_rates;
        let (lat, _, _) = self.ins.state.lat_lon_wander();
        let g = ins_models::earth::normal_gravity(lat, self.ins.state.h);
        if omega.norm() > z.gyro_tolerance || (force.norm() - g).abs() > z.accel_tolerance {
            return Ok(None);
        }
        let aid = ZeroVelocity {
            ins_velocity_enu: self.ins.state.v_l,
            sigma: z.sigma,
            index: self.index,
        };
        self.update::<ZeroVelocity, 3>(&aid, Gate::None, "update zupt")
            .map(Some)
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
