//! The INS cases of `nav observability`: an error model of `ins-models` (eqs. (25)–(27)
//! with random-constant instrument errors), an aiding measurement, and a simulated
//! trajectory, turned into the epochs `(Φ_k, H_k, R_k)` and the piecewise-constant segments
//! the analysis needs.
//!
//! Linearization: the trajectory is sampled at the middle of each epoch interval
//! `[t_k, t_k + Δt]`; there `F_k = ∂f/∂δx` ([`ErrorModel::dynamics_matrix`], exact by
//! num-dual) and `Φ_k = e^{F_k Δt}` (Van Loan, [`discretize_van_loan`]). The aiding
//! measurement at `t_k` sees the position error (`H = [I₃ 0 …]`) or the velocity error
//! (`H = [0 I₃ 0 …]`) in local level.

use super::ObservabilityCliError;
use clap::ValueEnum;
use estimation_core::StateLayout;
use estimation_core::observability::{Epoch, Segment};
use ins_models::error_model::{
    ErrorModel, FifteenStateModel, NavPoint, NineStateModel, StochasticModel, TwentyOneStateModel,
    WhiteNoise, discretize_van_loan,
};
use ins_models::simulator::{ImuSimulator, InitialState, Segment as Leg, Trajectory};
use nalgebra::{DMatrix, SMatrix};

/// Which error model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum InsModel {
    /// ΔR, δv, ψ (9 states).
    Ins9,
    /// Plus gyro and accelerometer biases (15 states).
    Ins15,
    /// Plus gyro and accelerometer scale factors (21 states).
    Ins21,
}

/// Which aiding measurement.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Aid {
    /// GNSS position: `z = ΔR + v`, σ = 1 m per axis.
    GnssPosition,
    /// GNSS velocity: `z = δv + v`, σ = 0.05 m/s per axis.
    GnssVelocity,
}

/// Which trajectory.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum TrajectoryKind {
    /// At rest, level, heading north, for 300 s.
    Static,
    /// At rest 120 s, accelerate to 10 m/s in 60 s, turn 90° right in 60 s, cruise 60 s.
    Turns,
}

/// Latitude, longitude and height of the INS cases.
pub const START: InitialState = InitialState {
    lat_deg: 30.0,
    lon_deg: 114.0,
    height_m: 20.0,
    speed_m_s: 0.0,
    heading_deg: 0.0,
    flight_path_deg: 0.0,
};

impl TrajectoryKind {
    /// The trajectory's legs (`ins-models` simulator segments).
    pub fn legs(self) -> Vec<Leg> {
        match self {
            TrajectoryKind::Static => vec![Leg::Static { duration_s: 300.0 }],
            TrajectoryKind::Turns => vec![
                Leg::Static { duration_s: 120.0 },
                Leg::Accelerate {
                    duration_s: 60.0,
                    speed_change_m_s: 10.0,
                },
                Leg::Turn {
                    duration_s: 60.0,
                    heading_change_deg: 90.0,
                },
                Leg::Cruise { duration_s: 60.0 },
            ],
        }
    }
}

/// A leg's kind and duration, for reports.
pub fn leg_name(leg: &Leg) -> (&'static str, f64) {
    match *leg {
        Leg::Static { duration_s } => ("static", duration_s),
        Leg::Cruise { duration_s } => ("cruise", duration_s),
        Leg::Accelerate { duration_s, .. } => ("accelerate", duration_s),
        Leg::Turn { duration_s, .. } => ("turn", duration_s),
        Leg::Climb { duration_s, .. } => ("climb", duration_s),
        Leg::Transition { duration_s, .. } => ("transition", duration_s),
    }
}

/// Prior standard deviations of the INS cases (the state scaling of `--scale prior`):
/// position 10 m, velocity 0.1 m/s, tilts 1 mrad, heading 10 mrad, gyro bias 1 °/h,
/// accelerometer bias 1 mg, scale factors 300 ppm (tactical grade, Groves 2013, Tables
/// 4.1–4.2, as `ins_models::imu_errors::ImuGrade::Tactical`).
pub fn prior_std(n: usize) -> Vec<f64> {
    let deg_per_hour = 1f64.to_radians() / 3600.0;
    let mg = 9.806_65e-3;
    let mut s = vec![
        10.0, 10.0, 10.0, 0.1, 0.1, 0.1, 1e-3, 1e-3, 1e-2, // ΔR, δv, ψ
    ];
    if n > 9 {
        s.extend([deg_per_hour; 3]);
        s.extend([mg; 3]);
    }
    if n > 15 {
        s.extend([3e-4; 6]);
    }
    s
}

/// One INS case, ready for the analysis.
#[derive(Debug, Clone)]
pub struct InsCase {
    /// The model.
    pub model: InsModel,
    /// The aiding measurement.
    pub aid: Aid,
    /// The trajectory.
    pub trajectory: TrajectoryKind,
    /// Epoch interval Δt \[s\].
    pub interval: f64,
    /// State names.
    pub layout: StateLayout,
    /// `(Φ_k, H_k, R_k)` for every epoch.
    pub epochs: Vec<Epoch>,
    /// The epoch times `t_k` \[s\].
    pub times: Vec<f64>,
    /// The leg of each epoch (index into `legs`).
    pub leg_of_epoch: Vec<usize>,
    /// The trajectory's legs.
    pub legs: Vec<Leg>,
    /// One constant segment per leg: `Φ` at the leg's middle, `H`, the leg's epoch count.
    pub segments: Vec<Segment>,
    /// The prior covariance `P0 = diag(σ²)`.
    pub p0: DMatrix<f64>,
}

fn dynamic<const N: usize>(m: &SMatrix<f64, N, N>) -> DMatrix<f64> {
    DMatrix::from_column_slice(N, N, m.as_slice())
}

/// `Φ = e^{FΔt}` of `model` at `nav`.
fn transition<const N: usize>(
    model: &ErrorModel<N>,
    nav: &NavPoint<f64>,
    dt: f64,
) -> Result<DMatrix<f64>, ObservabilityCliError> {
    let f = model.dynamics_matrix(nav);
    let (phi, _) = discretize_van_loan(&f, &SMatrix::<f64, N, N>::zeros(), dt)?;
    Ok(dynamic(&phi))
}

/// The nav points of the truth at `t = i · step`, `i = 0 … count` (also used by
/// `nav select-sensors`).
pub fn nav_points(
    legs: &[Leg],
    step: f64,
    count: usize,
) -> Result<Vec<NavPoint<f64>>, ObservabilityCliError> {
    let trajectory = Trajectory::new(START, legs)?;
    let mut sim = ImuSimulator::new(trajectory, step, 4)?;
    let mut points = Vec::with_capacity(count + 1);
    let mut truth = sim.truth();
    for _ in 0..=count {
        points.push(NavPoint::wgs84(
            truth.lat,
            truth.h,
            truth.v_enu,
            truth.euler.to_dcm_enu(),
            truth.f_b,
            truth.omega_ib_b,
        ));
        truth = sim.advance().1;
    }
    Ok(points)
}

impl Aid {
    /// `H` (`3 × n`) and `R` (`3 × 3`).
    pub fn matrices(self, n: usize) -> (DMatrix<f64>, DMatrix<f64>) {
        let (offset, sigma) = match self {
            Aid::GnssPosition => (0, 1.0),
            Aid::GnssVelocity => (3, 0.05),
        };
        let mut h = DMatrix::zeros(3, n);
        for i in 0..3 {
            h[(i, offset + i)] = 1.0;
        }
        (h, DMatrix::identity(3, 3) * (sigma * sigma))
    }
}

impl InsCase {
    /// Builds the case: simulates the trajectory and linearizes the model along it.
    pub fn new(
        model: InsModel,
        aid: Aid,
        trajectory: TrajectoryKind,
        interval: f64,
    ) -> Result<Self, ObservabilityCliError> {
        let legs = trajectory.legs();
        let duration: f64 = legs.iter().map(|l| leg_name(l).1).sum();
        if !(interval.is_finite() && interval > 0.0 && interval <= duration / 10.0) {
            return Err(ObservabilityCliError::Option {
                option: "interval",
                reason: format!(
                    "{interval} s: must be positive and at most a tenth of the trajectory ({duration} s)"
                ),
            });
        }
        let noise = WhiteNoise::default();
        let rc = StochasticModel::RandomConstant;
        match model {
            InsModel::Ins9 => Self::build(
                &NineStateModel::canonical(noise)?,
                model,
                aid,
                trajectory,
                interval,
                legs,
            ),
            InsModel::Ins15 => Self::build(
                &FifteenStateModel::with_biases(noise, rc, rc)?,
                model,
                aid,
                trajectory,
                interval,
                legs,
            ),
            InsModel::Ins21 => Self::build(
                &TwentyOneStateModel::with_biases_and_scale_factors(noise, rc, rc, rc)?,
                model,
                aid,
                trajectory,
                interval,
                legs,
            ),
        }
    }

    fn build<const N: usize>(
        error_model: &ErrorModel<N>,
        model: InsModel,
        aid: Aid,
        trajectory: TrajectoryKind,
        interval: f64,
        legs: Vec<Leg>,
    ) -> Result<Self, ObservabilityCliError> {
        let duration: f64 = legs.iter().map(|l| leg_name(l).1).sum();
        let count = (duration / interval).floor() as usize;
        // samples every Δt/2: odd samples are the middles of the epoch intervals
        let points = nav_points(&legs, 0.5 * interval, 2 * count)?;
        let (h, r) = aid.matrices(N);
        let mut ends = Vec::with_capacity(legs.len());
        let mut t_end = 0.0;
        for l in &legs {
            t_end += leg_name(l).1;
            ends.push(t_end);
        }
        let leg_at = |t: f64| ends.iter().position(|&e| t < e).unwrap_or(legs.len() - 1);
        let mut epochs = Vec::with_capacity(count);
        let mut times = Vec::with_capacity(count);
        let mut leg_of_epoch = Vec::with_capacity(count);
        for k in 0..count {
            let phi = transition(error_model, &points[2 * k + 1], interval)?;
            epochs.push(Epoch::new(phi, h.clone()).with_measurement_noise(r.clone()));
            let t = k as f64 * interval;
            times.push(t);
            leg_of_epoch.push(leg_at(t));
        }
        let mut segments = Vec::with_capacity(legs.len());
        let mut start = 0.0;
        for (j, l) in legs.iter().enumerate() {
            let mid = start + 0.5 * leg_name(l).1;
            let index = ((mid / (0.5 * interval)).round() as usize).min(points.len() - 1);
            let phi = transition(error_model, &points[index], interval)?;
            let steps = leg_of_epoch.iter().filter(|&&i| i == j).count();
            segments.push(Segment {
                phi,
                h: h.clone(),
                steps,
            });
            start = ends[j];
        }
        let sigma = prior_std(N);
        let p0 = DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(
            N,
            sigma.iter().map(|s| s * s),
        ));
        Ok(Self {
            model,
            aid,
            trajectory,
            interval,
            layout: error_model.layout().clone(),
            epochs,
            times,
            leg_of_epoch,
            legs,
            segments,
            p0,
        })
    }
}
