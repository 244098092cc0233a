//! A simulation scenario as data (TOML), and the seeded free-inertial Monte Carlo.
//!
//! ```toml
//! name = "square"
//! imu_rate_hz = 100.0
//! seed = 1
//! azimuth = "wander_azimuth"
//! [initial]
//! lat_deg = 30.5
//! lon_deg = 114.3
//! height_m = 20.0
//! [imu]
//! grade = "tactical"
//! [[segments]]
//! kind = "static"
//! duration_s = 60.0
//! [[segments]]
//! kind = "accelerate"
//! duration_s = 20.0
//! speed_change_m_s = 20.0
//! ```
//!
//! or, instead of `segments`, waypoints (see [`Trajectory::from_waypoints`]):
//!
//! ```toml
//! [initial]
//! lat_deg = 30.5
//! lon_deg = 114.3
//! height_m = 500.0
//! speed_m_s = 100.0
//! [waypoint_options]
//! turn_rate_deg_s = 3.0
//! [[waypoints]]
//! lat_deg = 30.55
//! lon_deg = 114.35
//! height_m = 800.0
//! speed_m_s = 120.0
//! ```

use super::trajectory::{InitialState, Segment, Trajectory};
use super::truth::{ImuSimulator, TruthSample};
use super::waypoints::{Waypoint, WaypointOptions};
use crate::error::{InsError, Result};
use crate::imu_errors::{ImuErrorInjector, ImuErrorModel, ImuGrade};
use crate::mechanization::{ImuIncrement, NavState, Strapdown, VerticalChannel};
use crate::transport_rate::Azimuth;
use serde::{Deserialize, Serialize};

/// The instrument errors of a scenario: a grade preset, or a full model (SI units) that
/// replaces it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImuSpec {
    /// Preset grade.
    #[serde(default = "default_grade")]
    pub grade: ImuGrade,
    /// Full error model; overrides `grade` when present.
    #[serde(default)]
    pub model: Option<ImuErrorModel>,
}

fn default_grade() -> ImuGrade {
    ImuGrade::Perfect
}

impl Default for ImuSpec {
    fn default() -> Self {
        Self {
            grade: ImuGrade::Perfect,
            model: None,
        }
    }
}

impl ImuSpec {
    /// The error model to inject.
    pub fn error_model(&self) -> ImuErrorModel {
        self.model.unwrap_or_else(|| self.grade.model())
    }
}

fn default_rate() -> f64 {
    100.0
}
fn default_substeps() -> usize {
    4
}
fn default_runs() -> u32 {
    1
}

/// A scenario: trajectory, IMU rate and errors, mechanization choices, seed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Name for reports.
    #[serde(default)]
    pub name: String,
    /// IMU sample rate \[Hz\].
    #[serde(default = "default_rate")]
    pub imu_rate_hz: f64,
    /// RK4 steps per IMU interval for the truth and the ideal increments.
    #[serde(default = "default_substeps")]
    pub substeps: usize,
    /// Seed of the instrument-error generator (run `i` of a Monte Carlo uses `seed + i`).
    #[serde(default)]
    pub seed: u64,
    /// Number of Monte Carlo runs.
    #[serde(default = "default_runs")]
    pub monte_carlo_runs: u32,
    /// GPS week of the start (for the KF-GINS text files).
    #[serde(default)]
    pub gps_week: u32,
    /// GPS seconds of week at the start.
    #[serde(default)]
    pub start_seconds_of_week: f64,
    /// Azimuth mode of the free-inertial mechanization.
    #[serde(default)]
    pub azimuth: Azimuth,
    /// Vertical channel of the free-inertial mechanization (damped with the true height
    /// as the aid when not `undamped`).
    #[serde(default)]
    pub vertical_channel: VerticalChannel,
    /// Start of the trajectory.
    pub initial: InitialState,
    /// Instrument errors.
    #[serde(default)]
    pub imu: ImuSpec,
    /// The trajectory's segments (empty when `waypoints` are given).
    #[serde(default)]
    pub segments: Vec<Segment>,
    /// Waypoints to fly through instead of `segments`.
    #[serde(default)]
    pub waypoints: Vec<Waypoint>,
    /// How the waypoint legs are flown.
    #[serde(default)]
    pub waypoint_options: WaypointOptions,
}

impl Scenario {
    /// Parses TOML text.
    pub fn from_toml(text: &str) -> Result<Self> {
        toml::from_str(text).map_err(|e| InsError::InvalidParameter {
            what: "scenario (TOML)".into(),
            reason: e.to_string(),
        })
    }
    /// The compiled trajectory: from the waypoints if there are any, else from the
    /// segments (giving both is an error).
    pub fn trajectory(&self) -> Result<Trajectory> {
        if self.waypoints.is_empty() {
            return Trajectory::new(self.initial, &self.segments);
        }
        if !self.segments.is_empty() {
            return Err(InsError::InvalidParameter {
                what: "scenario".into(),
                reason: "give either segments or waypoints, not both".into(),
            });
        }
        Trajectory::from_waypoints(self.initial, &self.waypoints, &self.waypoint_options)
    }
    /// The truth/IMU generator.
    pub fn simulator(&self) -> Result<ImuSimulator> {
        if !(self.imu_rate_hz > 0.0 && self.imu_rate_hz.is_finite()) {
            return Err(InsError::InvalidParameter {
                what: "imu_rate_hz".into(),
                reason: "must be a positive number".into(),
            });
        }
        ImuSimulator::new(self.trajectory()?, 1.0 / self.imu_rate_hz, self.substeps)
    }
    /// The free-inertial mechanization started at the truth.
    pub fn strapdown(&self, truth: &TruthSample) -> Strapdown {
        let alpha = 0.0;
        Strapdown::new(truth.nav_state(alpha), self.azimuth)
            .with_vertical_channel(self.vertical_channel)
    }
}

/// Errors at the end of one free-inertial run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RunSummary {
    /// Seed of the run.
    pub seed: u64,
    /// Duration \[s\].
    pub duration_s: f64,
    /// Final horizontal position error \[m\].
    pub horizontal_error_m: f64,
    /// Final height error \[m\].
    pub height_error_m: f64,
    /// Final velocity error norm \[m/s\].
    pub velocity_error_m_s: f64,
    /// Final attitude error norm \[rad\].
    pub attitude_error_rad: f64,
}

/// One free-inertial run: simulate, inject the scenario's instrument errors with `seed`,
/// mechanize, and compare with the truth. `on_sample` sees each (truth, ideal, measured,
/// solution) for writers.
pub fn free_inertial_run(
    scenario: &Scenario,
    seed: u64,
    mut on_sample: impl FnMut(&TruthSample, &ImuIncrement, &ImuIncrement, &NavState),
) -> Result<RunSummary> {
    let mut sim = scenario.simulator()?;
    let mut injector = ImuErrorInjector::new(scenario.imu.error_model(), seed)?;
    let first = sim.truth();
    let mut ins = scenario.strapdown(&first);
    let damped = scenario.vertical_channel != VerticalChannel::Undamped;
    let mut last = first;
    for _ in 0..sim.len() {
        let (ideal, truth) = sim.advance();
        let measured = injector.corrupt(&ideal);
        let aid = if damped { Some(last.h) } else { None };
        ins.step(&measured, aid)?;
        on_sample(&truth, &ideal, &measured, &ins.state);
        last = truth;
    }
    let x = ins.state;
    let t = last.nav_state(0.0);
    let dp = x.position_error_enu(&t);
    Ok(RunSummary {
        seed,
        duration_s: last.t,
        horizontal_error_m: (dp[0] * dp[0] + dp[1] * dp[1]).sqrt(),
        height_error_m: dp[2],
        velocity_error_m_s: (x.v_enu() - t.v_enu()).norm(),
        attitude_error_rad: x.attitude_error_enu(&t).norm(),
    })
}

/// Seeded Monte Carlo: `scenario.monte_carlo_runs` free-inertial runs with seeds
/// `scenario.seed + i`.
pub fn monte_carlo(scenario: &Scenario) -> Result<Vec<RunSummary>> {
    (0..scenario.monte_carlo_runs as u64)
        .map(|i| free_inertial_run(scenario, scenario.seed + i, |_, _, _, _| {}))
        .collect()
}

/// Root-mean-square of the final horizontal errors.
pub fn rms_horizontal(runs: &[RunSummary]) -> f64 {
    if runs.is_empty() {
        return 0.0;
    }
    (runs
        .iter()
        .map(|r| r.horizontal_error_m.powi(2))
        .sum::<f64>()
        / runs.len() as f64)
        .sqrt()
}
