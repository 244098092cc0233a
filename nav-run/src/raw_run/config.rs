//! The configuration of a raw-file run (`configs/drive_0708_raw.toml`): the tables of an
//! ordinary `nav run` configuration ([`RunConfig`]) less `[inputs]` and `[initial]`, plus
//! `[raw]` (the recording and how to read it) and `[alignment]` (how to find the initial
//! state from the data). The initial state is the alignment's; the run starts at the first
//! IMU increment.

use super::{AlignmentOptions, RawInputs};
use crate::run::aid_table::AidTable;
use crate::run::config::{
    ConfigError, EvaluationConfigFile, FilterConfig, GnssConfig, ImuNoise, Initial, InitialStd,
    Inputs, OutageConfig, Output, RunConfig, aid_error, toml_error,
};
use crate::run::{RunError, RunObserver, RunResult, run_streams};
use ins_models::alignment::course::StationaryConfig;
use nalgebra::Vector3;
use nav_engine::io::raw_convert::{RawImuConversion, mounting_rotation};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// `[raw]`: the recording.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSection {
    /// The IMU CSV log.
    pub imu_csv: PathBuf,
    /// Its RTKLIB `.tag` file.
    pub imu_tag: PathBuf,
    /// The RTKLIB `.pos` solution with velocities.
    pub pos: PathBuf,
    /// Logging delay added to every IMU time \[s\].
    #[serde(deserialize_with = "nav_engine::checked::finite")]
    pub logging_delay: f64,
    /// Sensor mounting roll, pitch, yaw \[deg\] (vehicle axes seen from the sensor).
    #[serde(deserialize_with = "nav_engine::checked::finite3")]
    pub mounting_deg: [f64; 3],
    /// Worst accepted `.pos` quality (1 fixed, 2 float).
    #[serde(default = "default_quality")]
    pub max_quality: u8,
}

fn default_quality() -> u8 {
    2
}

/// `[alignment]`: how the initial state is found.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AlignmentSection {
    /// Smallest speed for heading from course \[m/s\].
    #[serde(deserialize_with = "nav_engine::checked::non_negative")]
    pub min_course_speed: f64,
    /// The course must be found within this time of the start \[s\].
    #[serde(default = "default_alignment_time")]
    #[serde(deserialize_with = "nav_engine::checked::positive")]
    pub max_alignment_time: f64,
    /// Length of the stationary detector's window \[s\], in IMU samples at the measured
    /// rate.
    #[serde(default = "default_window")]
    #[serde(deserialize_with = "nav_engine::checked::non_negative")]
    pub window_s: f64,
}

fn default_alignment_time() -> f64 {
    300.0
}

fn default_window() -> f64 {
    1.0
}

/// The whole raw-run configuration.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawRunConfig {
    /// The recording.
    pub raw: RawSection,
    /// The alignment.
    pub alignment: AlignmentSection,
    /// Output files.
    pub output: Output,
    /// Initial standard deviations.
    pub initial_std: InitialStd,
    /// IMU noise model.
    pub imu_noise: ImuNoise,
    /// Filter choices (the lever arm is also the alignment's).
    #[serde(default)]
    pub filter: FilterConfig,
    /// GNSS outages.
    pub outages: Option<OutageConfig>,
    /// Evaluation.
    pub evaluation: Option<EvaluationConfigFile>,
    /// The GNSS velocity and σ policy (as in [`RunConfig::gnss`]).
    pub gnss: Option<GnssConfig>,
    /// The aids beside GNSS (as in [`RunConfig::aid`]).
    #[serde(default)]
    pub aid: Vec<AidTable>,
    /// The configuration file.
    #[serde(skip)]
    pub path: PathBuf,
    /// Its directory.
    #[serde(skip)]
    pub base: PathBuf,
}

/// Whether the TOML file at `path` is a raw-run configuration (has a `[raw]` table).
pub fn is_raw_config(path: &Path) -> Result<bool, ConfigError> {
    let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    Ok(text.lines().any(|l| l.trim() == "[raw]"))
}

impl RawRunConfig {
    /// Reads `path`; relative paths are resolved against its directory. Errors are located
    /// like those of [`RunConfig`].
    pub fn from_file(path: &Path) -> Result<Self, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        let mut c: Self = toml::from_str(&text).map_err(|e| toml_error(&text, path, &e))?;
        let registry = crate::sensors::registry();
        for a in &mut c.aid {
            a.locate(&text);
            registry
                .check(&a.kind, a.table.clone())
                .map_err(|e| aid_error(path, a, &e))?;
        }
        let base = path.parent().unwrap_or(Path::new(""));
        c.path = path.to_path_buf();
        c.base = base.to_path_buf();
        for p in [&mut c.raw.imu_csv, &mut c.raw.imu_tag, &mut c.raw.pos] {
            if p.is_relative() {
                *p = base.join(&*p);
            }
        }
        // the remaining tables are resolved as in an ordinary configuration
        let mut run = c.run_config(&at_rest(), 0.0);
        run.resolve(base);
        c.output = run.output;
        c.outages = run.outages;
        c.evaluation = run.evaluation;
        Ok(c)
    }

    /// The raw inputs.
    pub fn inputs(&self) -> RawInputs {
        let r = &self.raw;
        RawInputs {
            imu_csv: r.imu_csv.clone(),
            imu_tag: r.imu_tag.clone(),
            pos: r.pos.clone(),
            conversion: RawImuConversion {
                c_vehicle_sensor: mounting_rotation(
                    r.mounting_deg[0],
                    r.mounting_deg[1],
                    r.mounting_deg[2],
                ),
                logging_delay: r.logging_delay,
                ..RawImuConversion::drive_0708()
            },
            max_quality: r.max_quality,
        }
    }

    /// The alignment options for an IMU of `imu_rate_hz`.
    pub fn alignment_options(&self, imu_rate_hz: f64) -> AlignmentOptions {
        let a = &self.alignment;
        let l = self.filter.lever_arm;
        let start = nav_engine::engine::RunStart {
            time: 0.0,
            imu_rate_hz,
        };
        AlignmentOptions {
            stationary: StationaryConfig {
                window: start.samples(a.window_s),
                ..StationaryConfig::default()
            },
            min_course_speed: a.min_course_speed,
            max_alignment_time: a.max_alignment_time,
            lever_arm: Vector3::new(l[0], l[1], l[2]),
        }
    }

    /// The ordinary configuration with the given initial state, starting at `start_time`.
    pub fn run_config(&self, initial: &Initial, start_time: f64) -> RunConfig {
        RunConfig {
            inputs: Inputs {
                imu: self.raw.imu_csv.clone(),
                gnss: self.raw.pos.clone(),
                start_time,
                end_time: None,
            },
            output: self.output.clone(),
            initial: initial.clone(),
            initial_std: self.initial_std.clone(),
            imu_noise: self.imu_noise.clone(),
            filter: self.filter.clone(),
            outages: self.outages.clone(),
            evaluation: self.evaluation.clone(),
            tight: None,
            gnss: self.gnss.clone(),
            aid: self.aid.clone(),
            path: self.path.clone(),
            base: self.base.clone(),
        }
    }
}

/// The initial state of the engine from an alignment.
pub fn initial_from_alignment(a: &super::InitialAlignment) -> Initial {
    let dph = |v: f64| (v * 3600.0).to_degrees();
    Initial {
        position: [a.latitude_deg, a.longitude_deg, a.height],
        velocity_ned: [a.velocity_ned.x, a.velocity_ned.y, a.velocity_ned.z],
        attitude_deg: [
            a.roll.to_degrees(),
            a.pitch.to_degrees(),
            a.yaw.to_degrees(),
        ],
        gyro_bias_dph: [dph(a.gyro_bias.x), dph(a.gyro_bias.y), dph(a.gyro_bias.z)],
        accel_bias_mgal: [0.0; 3],
        gyro_scale_ppm: [0.0; 3],
        accel_scale_ppm: [0.0; 3],
    }
}

/// What a raw-file run produced: the run's result and the alignment it started from.
#[derive(Debug, Clone)]
pub struct RawRunResult {
    /// The run.
    pub run: RunResult,
    /// The initial state found from the data.
    pub alignment: super::InitialAlignment,
}

/// Runs a raw-run configuration file: opens the recording, aligns, integrates from the
/// first increment, writes, evaluates, with `observer` fed every epoch.
pub fn run_file(path: &Path, observer: &mut dyn RunObserver) -> Result<RawRunResult, RunError> {
    let c = RawRunConfig::from_file(path)?;
    let run = c.inputs().open()?;
    let alignment = run.align(&c.alignment_options(run.imu_rate()?))?;
    let config = c.run_config(&initial_from_alignment(&alignment), alignment.time);
    let registry = crate::sensors::registry();
    let result = run_streams(
        &config,
        &registry,
        run.increments()?,
        run.fixes()?,
        observer,
    )?;
    Ok(RawRunResult {
        run: result,
        alignment,
    })
}

/// At rest at the origin, level, north: a placeholder before the alignment.
fn at_rest() -> Initial {
    Initial {
        position: [0.0; 3],
        velocity_ned: [0.0; 3],
        attitude_deg: [0.0; 3],
        gyro_bias_dph: [0.0; 3],
        accel_bias_mgal: [0.0; 3],
        gyro_scale_ppm: [0.0; 3],
        accel_scale_ppm: [0.0; 3],
    }
}
