//! What every engine of this module does the same way: where the INS blocks sit in its
//! error state, its initial covariance, its initial navigation state, one mechanization step
//! of a raw IMU increment, and the closed-loop feedback of the INS error estimate.
//!
//! [`Engine`](super::Engine) (INS states only) and [`AugmentedEngine`](super::AugmentedEngine)
//! (INS states followed by clock and sensor states) both start and step through these, so
//! the two cannot drift apart.

use super::core::PositionFix;
use super::correction::{
    ImuCorrection, InstrumentOffsets, correct_instruments, correct_navigation,
};
use super::error::EngineError;
use super::filter::{ErrorFilter, check_variances};
use super::settings::{EngineSettings, InitialState, InitialUncertainty};
use super::solution::{AidOutcome, Solution};
use aiding_models::{ErrorStateIndex, GnssPosition, Linearized, NonHolonomic, ZeroVelocity};
use estimation_core::StateLayout;
use estimation_core::filter::FilterKind;
use estimation_core::filter::Gate;
use ins_models::alignment::{RestConfig, RestDetector};
use ins_models::attitude::Euler;
use ins_models::mechanization::{ImuIncrement, NavState, Strapdown};
use ins_models::transport_rate::Azimuth;
use nalgebra::{SMatrix, SVector, Vector2, Vector3};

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

/// The inertial part every engine shares: the mechanization, the instrument corrections,
/// the time of the state, and the rest detector of the ZUPT (if configured).
#[derive(Debug, Clone)]
pub(crate) struct Inertial {
    pub ins: Strapdown,
    pub correction: ImuCorrection,
    pub time: f64,
    pub rest: Option<RestDetector>,
}

impl Inertial {
    /// At the initial state and time.
    pub fn new(init: &InitialState, time: f64, s: &EngineSettings) -> Self {
        Self {
            ins: strapdown(init),
            correction: init.correction,
            time,
            rest: rest_detector(s),
        }
    }

    /// Mechanizes one raw increment over `(self.time, time]`, corrected by the instrument
    /// corrections, and feeds it to the rest detector; returns the corrected increment. On
    /// an error (time not after the state's, rejected sample) nothing changes.
    pub fn step(
        &mut self,
        time: f64,
        dtheta: &Vector3<f64>,
        dv: &Vector3<f64>,
    ) -> Result<ImuIncrement, EngineError> {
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
        if let Some(d) = &mut self.rest {
            d.push(&(imu.dtheta / dt), &(imu.dv / dt));
        }
        Ok(imu)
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

    /// Whether the rest detector (if any) says the vehicle is at rest, with the normal
    /// gravity at the navigation state.
    pub fn at_rest(&self) -> bool {
        let nav = &self.ins.state;
        self.rest.as_ref().is_some_and(|d| {
            let (lat, _, _) = nav.lat_lon_wander();
            d.at_rest(ins_models::earth::normal_gravity(lat, nav.h))
        })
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
#[allow(clippy::too_many_arguments)]
pub(crate) fn update<const A: usize, const M: usize>(
    filter: &mut ErrorFilter<A>,
    inertial: &mut Inertial,
    instruments: &InstrumentOffsets,
    name: &'static str,
    lin: &Linearized<A, M>,
    gate: Gate<f64>,
    stage: &'static str,
) -> Result<(AidOutcome, Option<SVector<f64, A>>), EngineError> {
    let time = inertial.time;
    let report = filter
        .correct(&lin.innovation, &lin.h, &lin.r, gate)
        .map_err(filter_error(time, stage))?;
    let fed_back = if report.accepted {
        let dx = *filter.state();
        inertial.feed_back(instruments, &dx);
        filter.reset_state().map_err(filter_error(time, stage))?;
        Some(dx)
    } else {
        None
    };
    Ok((AidOutcome::new(name, time, &report), fed_back))
}

/// The GNSS position aid of a fix at the navigation state (the fix's standard deviations
/// scaled and floored as configured).
pub(crate) fn position_aid(
    nav: &NavState,
    fix: &PositionFix,
    s: &EngineSettings,
    index: ErrorStateIndex,
) -> GnssPosition {
    let (lat, lon, _) = nav.lat_lon_wander();
    let sigma = fix
        .sigma_ned
        .map(|x| (x * s.gnss_sigma_scale).max(s.gnss_sigma_floor));
    GnssPosition {
        ins_geodetic: Vector3::new(lat, lon, nav.h),
        c_b_l: nav.c_b_l,
        lever_arm_b: s.lever_arm_b,
        fix_geodetic: fix.geodetic,
        sigma_enu: Vector3::new(sigma[1], sigma[0], sigma[2]),
        index,
    }
}

/// The gate of the next GNSS position update: open after `rejected_in_a_row` rejections.
pub(crate) fn gnss_gate(s: &EngineSettings, rejected_in_a_row: usize) -> Gate<f64> {
    if rejected_in_a_row >= s.gate_reopen_after {
        return Gate::None;
    }
    match (s.gate_nis, s.gate_probability) {
        (Some(t), _) => Gate::Threshold(t),
        (None, Some(p)) => Gate::Probability(p),
        (None, None) => Gate::None,
    }
}

/// The non-holonomic constraint at the navigation state, if configured and moving.
pub(crate) fn nhc_aid(
    nav: &NavState,
    s: &EngineSettings,
    index: ErrorStateIndex,
) -> Option<NonHolonomic> {
    let nhc = s.nhc?;
    (nav.v_l.norm() >= nhc.min_speed).then(|| NonHolonomic {
        ins_velocity_enu: nav.v_l,
        c_b_l: nav.c_b_l,
        sigma: Vector2::new(nhc.sigma[0], nhc.sigma[1]),
        index,
    })
}

/// The zero-velocity update at the navigation state, if configured and the static
/// detector says the vehicle is at rest.
pub(crate) fn zupt_aid(
    nav: &NavState,
    s: &EngineSettings,
    at_rest: bool,
    index: ErrorStateIndex,
) -> Option<ZeroVelocity> {
    let z = s.zupt?;
    at_rest.then_some(ZeroVelocity {
        ins_velocity_enu: nav.v_l,
        sigma: z.sigma,
        index,
    })
}

/// The rest detector of the ZUPT settings, if configured.
pub(crate) fn rest_detector(s: &EngineSettings) -> Option<RestDetector> {
    s.zupt.map(|z| {
        RestDetector::new(RestConfig {
            window: z.window,
            gyro_tolerance: z.gyro_tolerance,
            accel_tolerance: z.accel_tolerance,
            accel_std: z.accel_std,
        })
    })
}
