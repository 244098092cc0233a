//! What every engine of this module does the same way: where the INS blocks sit in its
//! error state, its initial covariance, its initial navigation state, one mechanization step
//! of a raw IMU increment, and the closed-loop feedback of the INS error estimate.
//!
//! The [`Engine`](super::Engine) of every size starts and steps through these.

use super::correction::{
    ImuCorrection, InstrumentOffsets, correct_instruments, correct_navigation,
};
use super::error::EngineError;
use super::filter::{ErrorFilter, check_variances};
use super::settings::{InitialState, InitialUncertainty};
use super::solution::{AidOutcome, Solution};
use aiding_models::{ErrorStateIndex, Linearized};
use estimation_core::StateLayout;
use estimation_core::filter::FilterKind;
use estimation_core::filter::Gate;
use ins_models::attitude::Euler;
use ins_models::mechanization::{ImuIncrement, NavState, Strapdown};
use ins_models::transport_rate::Azimuth;
use nalgebra::{SMatrix, SVector, Vector3};

/// The offsets of the INS blocks of an error-model layout.
pub(crate) fn offsets(
    layout: &StateLayout,
    time: f64,
) -> Result<(ErrorStateIndex, InstrumentOffsets), EngineError> {
    let index = ErrorStateIndex::from_layout(layout).map_err(filter_error(time, "start"))?;
    let offset = |name: &str| layout.range(name).ok().map(|r| r.start);
    let instruments = InstrumentOffsets {
        gyro_bias: offset("gyro_bias"),
        accel_bias: offset("accel_bias"),
        gyro_scale_factor: offset("gyro_scale_factor"),
        accel_scale_factor: offset("accel_scale_factor"),
    };
    Ok((index, instruments))
}

/// The initial standard deviations of the INS blocks of an `A`-state error vector (NED
/// inputs to ENU states; every other entry zero).
pub(crate) fn ins_sigma<const A: usize>(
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

/// The error filter with the diagonal initial covariance `diag(sd²)` (checked: finite,
/// non-negative).
pub(crate) fn initial_filter<const A: usize>(
    choice: FilterKind,
    sd: &SVector<f64, A>,
    time: f64,
) -> Result<ErrorFilter<A>, EngineError> {
    check_variances("initial standard deviation", sd).map_err(filter_error(time, "start"))?;
    let p0 = SMatrix::<f64, A, A>::from_diagonal(&sd.component_mul(sd));
    ErrorFilter::new(choice, p0).map_err(filter_error(time, "start"))
}

/// The strapdown mechanization at the initial state (geographic frame).
pub(crate) fn strapdown(init: &InitialState) -> Strapdown {
    let (g, v, a) = (&init.geodetic, &init.velocity_ned, &init.attitude);
    let nav = NavState::from_geodetic(
        g[0],
        g[1],
        g[2],
        0.0,
        &Vector3::new(v[1], v[0], -v[2]),
        &Euler::new(a[0], a[1], a[2]),
    );
    Strapdown::new(nav, Azimuth::Geographic)
}

/// The inertial part of the engine: the mechanization, the instrument corrections and the
/// time of the state.
#[derive(Debug, Clone)]
pub(crate) struct Inertial {
    pub ins: Strapdown,
    pub correction: ImuCorrection,
    pub time: f64,
}

impl Inertial {
    /// At the initial state and time.
    pub fn new(init: &InitialState, time: f64) -> Self {
        Self {
            ins: strapdown(init),
            correction: init.correction,
            time,
        }
    }

    /// Mechanizes one raw increment over `(self.time, time]`, corrected by the instrument
    /// corrections; returns the corrected increment. On
    /// an error (time not after the state's, rejected sample) nothing changes.
    pub fn step(
        &mut self,
        time: f64,
        dtheta: &Vector3<f64>,
        dv: &Vector3<f64>,
    ) -> Result<ImuIncrement, EngineError> {
        let dt = self.interval_to(time)?;
        let imu = self.correction.apply(&ImuIncrement {
            dt,
            dtheta: *dtheta,
            dv: *dv,
        });
        self.mechanize(time, imu)
    }

    /// The interval from the state's time to `time`, an error unless it is positive.
    fn interval_to(&self, time: f64) -> Result<f64, EngineError> {
        let dt = time - self.time;
        if dt.is_nan() || dt <= 0.0 {
            return Err(EngineError::TimeBackwards {
                what: "IMU",
                time,
                previous: self.time,
            });
        }
        Ok(dt)
    }

    /// One mechanization step of a corrected increment ending at `time`; on an error
    /// nothing changes.
    fn mechanize(&mut self, time: f64, imu: ImuIncrement) -> Result<ImuIncrement, EngineError> {
        self.ins
            .step(&imu, None)
            .map_err(|source| EngineError::Mechanization { time, source })?;
        self.time = time;
        Ok(imu)
    }

    /// Mechanizes to `time` as if the body kept its velocity and attitude (no acceleration
    /// over the earth, no rotation over the local level but the earth's): the bridge of an
    /// IMU gap. Returns the increment used (already corrected).
    pub fn coast(&mut self, time: f64) -> Result<ImuIncrement, EngineError> {
        let dt = self.interval_to(time)?;
        let nav = &self.ins.state;
        let (lat, _, _) = nav.lat_lon_wander();
        let c_l_b = nav.c_b_l.transpose();
        let g = ins_models::earth::normal_gravity(lat, nav.h);
        let imu = ImuIncrement {
            dt,
            dtheta: c_l_b * ins_models::earth::earth_rate_enu(lat) * dt,
            dv: c_l_b * Vector3::new(0.0, 0.0, g) * dt,
        };
        self.mechanize(time, imu)
    }

    /// Closed loop for the INS blocks: the estimated errors go into the navigation state
    /// and the instrument corrections (the caller resets the error estimate).
    pub fn feed_back<const A: usize>(
        &mut self,
        instruments: &InstrumentOffsets,
        dx: &SVector<f64, A>,
    ) {
        self.ins.state = correct_navigation(&self.ins.state, dx);
        correct_instruments(&mut self.correction, instruments, dx);
    }

    /// The solution of the current state with the error standard deviations `sd`.
    pub fn solution<const A: usize>(
        &self,
        sd: &SVector<f64, A>,
        index: &ErrorStateIndex,
    ) -> Solution {
        Solution::new(self.time, &self.ins.state, sd, index, &self.correction)
    }
}

/// The error of a filter step at `time`.
pub(crate) fn filter_error(
    time: f64,
    stage: &'static str,
) -> impl Fn(estimation_core::EstimationError) -> EngineError {
    move |source| EngineError::Filter {
        time,
        stage,
        source,
    }
}

/// A measurement update of `filter` with `lin` through `gate`; when accepted, the INS
/// blocks of the estimate are fed back into `inertial` and the error state is reset.
/// Returns the outcome and, when accepted, the whole estimate that was fed back (for the
/// caller's appended states).
pub(crate) fn update<const A: usize, const M: usize>(
    filter: &mut ErrorFilter<A>,
    inertial: &mut Inertial,
    instruments: &InstrumentOffsets,
    name: &'static str,
    lin: &Linearized<A, M>,
    gate: Gate<f64>,
) -> Result<(AidOutcome, Option<SVector<f64, A>>), EngineError> {
    let time = inertial.time;
    let failed = |source| EngineError::Update {
        time,
        aid: name,
        source,
    };
    let report = filter
        .correct(&lin.innovation, &lin.h, &lin.r, gate)
        .map_err(failed)?;
    let fed_back = if report.accepted {
        let dx = *filter.state();
        inertial.feed_back(instruments, &dx);
        filter.reset_state().map_err(failed)?;
        Some(dx)
    } else {
        None
    };
    Ok((AidOutcome::new(name, time, &report), fed_back))
}
