//! A short simulated flight with truth through the integration engine: the demo's check
//! that the whole loop (mechanization, covariance propagation, GNSS updates, feedback)
//! reaches the accuracy the simulated sensors allow, and that its standard deviations are
//! honest.
//!
//! - **Trajectory** ([`ins_models::simulator`]): a take-off roll from rest, rotation and
//!   climb, level-off, a right turn, cruise, a left turn back, cruise.
//! - **IMU**: ideal increments by inverse mechanization, corrupted by a seeded
//!   [`ImuErrorInjector`] of a grade preset (tactical by default) without its
//!   misalignments, so that the filter's 21-state model (biases, scale factors) is the
//!   model the errors were drawn from.
//! - **GNSS**: antenna fixes at a lever arm with white ENU noise
//!   ([`aiding_models::simulate::GnssReceiver`]).
//! - **Engine**: [`AnyEngine`] through the same streaming loop as `nav run`
//!   ([`integrate`]), started at the truth plus an error drawn from its initial
//!   standard deviations.
//!
//! Every epoch's solution is compared with the truth ([`errors::FlightErrors`]).

pub mod errors;

use crate::sensors::{GnssPositionSensor, GnssPositionSettings, PositionFix};
use aiding_models::simulate::GnssReceiver;
use errors::{FlightErrors, FlightSink};
use estimation_core::filter::FilterKind;
use estimation_core::random::SplitMix64;
use ins_models::InsError;
use ins_models::error_model::{StochasticModel, WhiteNoise};
use ins_models::imu_errors::{ImuErrorInjector, ImuErrorModel, ImuGrade, TriadErrors};
use ins_models::simulator::{
    ImuSimulator, InitialState as Start, Segment, Trajectory, TruthSample,
};
use nalgebra::Vector3;
use nav_engine::engine::{
    AnyEngine, AnySize, EngineError, EngineSettings, InitialState, InitialUncertainty, ModelSpec,
    Readings, RunPlan, StateModel, integrate,
};
use nav_engine::io::kfgins_imu::ImuIncrement;

/// What to fly and how to filter it.
#[derive(Debug, Clone, PartialEq)]
pub struct FlightSpec {
    /// Seed of the IMU errors (the GNSS noise uses `seed + 1`, the initial error `seed + 2`).
    pub seed: u64,
    /// Factor on every segment's duration (1: the demo's 165 s flight).
    pub time_scale: f64,
    /// IMU rate \[Hz\].
    pub imu_rate_hz: f64,
    /// IMU samples between two GNSS fixes.
    pub samples_per_fix: u64,
    /// Instrument-error preset (its misalignments are left out).
    pub grade: ImuGrade,
    /// GNSS position noise, north, east, down \[m\].
    pub sigma_fix_ned: Vector3<f64>,
    /// Antenna lever arm from the IMU, body axes \[m\].
    pub lever_arm_b: Vector3<f64>,
    /// The measurement-update form.
    pub filter: FilterKind,
    /// Seconds between covariance steps.
    pub covariance_interval_s: f64,
}

impl Default for FlightSpec {
    fn default() -> Self {
        Self {
            seed: 1,
            time_scale: 1.0,
            imu_rate_hz: 100.0,
            samples_per_fix: 100,
            grade: ImuGrade::Tactical,
            sigma_fix_ned: Vector3::new(0.5, 0.5, 1.0),
            lever_arm_b: Vector3::new(1.0, 0.0, -0.8),
            filter: FilterKind::Joseph,
            covariance_interval_s: 0.1,
        }
    }
}

/// Why a flight could not be simulated or filtered.
#[derive(Debug, thiserror::Error)]
pub enum FlightError {
    /// The trajectory, IMU simulator or error injector rejected a parameter.
    #[error("flight simulation: {0}")]
    Simulation(#[from] InsError),
    /// The engine failed.
    #[error(transparent)]
    Engine(#[from] EngineError),
}

/// The flight's segments, each duration multiplied by `scale`.
fn segments(scale: f64) -> Vec<Segment> {
    let d = |s: f64| s * scale;
    vec![
        Segment::Static {
            duration_s: d(10.0),
        },
        // take-off roll to 60 m/s, rotation and climb at 6°
        Segment::Accelerate {
            duration_s: d(25.0),
            speed_change_m_s: 60.0,
        },
        Segment::Climb {
            duration_s: d(5.0),
            flight_path_change_deg: 6.0,
        },
        Segment::Cruise {
            duration_s: d(25.0),
        },
        Segment::Climb {
            duration_s: d(5.0),
            flight_path_change_deg: -6.0,
        },
        Segment::Turn {
            duration_s: d(25.0),
            heading_change_deg: 90.0,
        },
        Segment::Cruise {
            duration_s: d(20.0),
        },
        Segment::Turn {
            duration_s: d(30.0),
            heading_change_deg: -180.0,
        },
        Segment::Cruise {
            duration_s: d(20.0),
        },
    ]
}

/// The flight's trajectory.
pub fn trajectory(spec: &FlightSpec) -> Result<Trajectory, FlightError> {
    let start = Start {
        lat_deg: 47.26,
        lon_deg: 11.34,
        height_m: 580.0,
        speed_m_s: 0.0,
        heading_deg: 80.0,
        flight_path_deg: 0.0,
    };
    Ok(Trajectory::new(start, &segments(spec.time_scale))?)
}

/// The injected IMU errors: the preset without misalignments (not in the filter's model).
pub fn imu_errors(grade: ImuGrade) -> ImuErrorModel {
    let mut m = grade.model();
    m.gyro.misalignment_sigma = 0.0;
    m.accel.misalignment_sigma = 0.0;
    m
}

/// Total bias standard deviation of a triad (turn-on constant and Gauss–Markov together).
fn bias_sigma(t: &TriadErrors) -> f64 {
    t.bias.random_constant.hypot(t.bias.gauss_markov_sigma)
}

/// The filter's error model of the injected errors: biases as one Gauss–Markov process of
/// the total σ, scale factors as random constants.
pub fn model_spec(imu: &ImuErrorModel) -> ModelSpec {
    let bias = |t: &TriadErrors| StochasticModel::GaussMarkov {
        sigma: bias_sigma(t),
        correlation_time: t.bias.gauss_markov_tau.max(1.0),
    };
    ModelSpec {
        states: StateModel::TwentyOne,
        noise: WhiteNoise {
            accel_vrw: imu.accel.noise_density,
            gyro_arw: imu.gyro.noise_density,
        },
        gyro_bias: bias(&imu.gyro),
        accel_bias: bias(&imu.accel),
        gyro_scale_factor: StochasticModel::RandomConstant,
        accel_scale_factor: StochasticModel::RandomConstant,
    }
}

/// The initial standard deviations of the filter.
pub fn initial_uncertainty(spec: &FlightSpec, imu: &ImuErrorModel) -> InitialUncertainty {
    InitialUncertainty {
        position_ned: spec.sigma_fix_ned,
        velocity_ned: Vector3::repeat(0.05),
        attitude: Vector3::new(0.05, 0.05, 0.5).map(f64::to_radians),
        gyro_bias: Vector3::repeat(bias_sigma(&imu.gyro)),
        accel_bias: Vector3::repeat(bias_sigma(&imu.accel)),
        gyro_scale_factor: Vector3::repeat(imu.gyro.scale_factor_sigma),
        accel_scale_factor: Vector3::repeat(imu.accel.scale_factor_sigma),
    }
}

/// The initial state: the truth plus an error drawn from the initial standard deviations.
fn initial_state(first: &TruthSample, sigma: &InitialUncertainty, seed: u64) -> InitialState {
    let mut rng = SplitMix64::new(seed);
    let mut draw = |s: &Vector3<f64>| Vector3::from_fn(|i, _| s[i] * rng.normal());
    let dp = draw(&sigma.position_ned);
    let dv = draw(&sigma.velocity_ned);
    let da = draw(&sigma.attitude);
    let m = ins_models::earth::meridian_radius(first.lat) + first.h;
    let n = (ins_models::earth::prime_vertical_radius(first.lat) + first.h) * first.lat.cos();
    let e = first.euler;
    InitialState {
        geodetic: Vector3::new(
            first.lat + dp[0] / m,
            first.lon + dp[1] / n,
            first.h - dp[2],
        ),
        velocity_ned: Vector3::new(first.v_enu[1], first.v_enu[0], -first.v_enu[2]) + dv,
        attitude: Vector3::new(e.roll, e.pitch, e.yaw) + da,
        correction: Default::default(),
    }
}

/// The simulated data: truth at every IMU time (the first at the start), the IMU samples
/// (the first a start marker without increments) and the GNSS fixes.
struct FlightData {
    truth: Vec<TruthSample>,
    imu: Vec<ImuIncrement>,
    fixes: Vec<PositionFix>,
}

fn simulate(spec: &FlightSpec, imu_model: &ImuErrorModel) -> Result<FlightData, FlightError> {
    let mut sim = ImuSimulator::new(trajectory(spec)?, 1.0 / spec.imu_rate_hz, 4)?;
    let mut injector = ImuErrorInjector::new(*imu_model, spec.seed)?;
    let s = &spec.sigma_fix_ned;
    let mut receiver = GnssReceiver::new(
        spec.lever_arm_b,
        Vector3::new(s[1], s[0], s[2]),
        Vector3::zeros(),
        spec.seed + 1,
    );
    let n = sim.len() as usize;
    let first = sim.truth();
    let mut data = FlightData {
        truth: Vec::with_capacity(n + 1),
        imu: Vec::with_capacity(n + 1),
        fixes: Vec::new(),
    };
    data.imu.push(ImuIncrement {
        time: first.t,
        delta_angle: Vector3::zeros(),
        delta_velocity: Vector3::zeros(),
    });
    data.truth.push(first);
    for k in 1..=n as u64 {
        let (ideal, truth) = sim.advance();
        let measured = injector.corrupt(&ideal);
        data.imu.push(ImuIncrement {
            time: truth.t,
            delta_angle: measured.dtheta,
            delta_velocity: measured.dv,
        });
        if k.is_multiple_of(spec.samples_per_fix.max(1)) {
            data.fixes.push(PositionFix {
                time: truth.t,
                geodetic: receiver.position(&truth),
                sigma_ned: spec.sigma_fix_ned,
                velocity: None,
                quality: None,
            });
        }
        data.truth.push(truth);
    }
    Ok(data)
}

/// What one flight measured.
#[derive(Debug, Clone, PartialEq)]
pub struct FlightReport {
    /// Flight duration \[s\].
    pub duration_s: f64,
    /// IMU samples mechanized.
    pub imu_samples: u64,
    /// GNSS fixes used.
    pub fixes_used: u64,
    /// GNSS fixes rejected by the gate.
    pub fixes_rejected: u64,
    /// The errors against the truth.
    pub errors: FlightErrors,
}

/// Simulates the flight of `spec` and filters it: the errors of every epoch against truth.
pub fn fly(spec: &FlightSpec) -> Result<FlightReport, FlightError> {
    let imu_model = imu_errors(spec.grade);
    let data = simulate(spec, &imu_model)?;
    let model = model_spec(&imu_model);
    let sigma = initial_uncertainty(spec, &imu_model);
    let init = initial_state(&data.truth[0], &sigma, spec.seed + 2);
    let settings = EngineSettings {
        filter: spec.filter,
        covariance_interval_s: spec.covariance_interval_s,
        ..EngineSettings::default()
    };
    let gnss = GnssPositionSensor::new(
        Readings::new(data.fixes.iter().copied().map(Ok)),
        GnssPositionSettings {
            lever_arm_b: spec.lever_arm_b,
            ..GnssPositionSettings::default()
        },
    );
    let sensors: Vec<Box<dyn AnySize + '_>> = vec![Box::new(gnss)];
    let plan = RunPlan {
        start_time: data.truth[0].t,
        ..RunPlan::default()
    };
    let mut sink = FlightSink::new(&data.truth);
    let make = |start| AnyEngine::new(&model, start, &init, &sigma, settings, sensors);
    let (_, summary) = integrate(make, data.imu.iter().copied().map(Ok), &plan, &mut sink)?;
    let fixes = summary.aid("gnss_position");
    Ok(FlightReport {
        duration_s: data.truth.last().map_or(0.0, |t| t.t),
        imu_samples: summary.imu_samples,
        fixes_used: fixes.accepted,
        fixes_rejected: fixes.rejected,
        errors: sink.finish(),
    })
}
