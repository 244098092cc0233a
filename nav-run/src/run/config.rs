//! The `nav run` configuration file (TOML). Units are those of KF-GINS's configuration
//! (degrees, deg/√h, m/s/√h, deg/h, mGal, ppm, hours) so a KF-GINS YAML translates line by
//! line; every table rejects unknown keys, and a bad file gets an error naming the file,
//! line, column and key.
//!
//! Paths are relative to the directory of the configuration file.

use serde::Deserialize;
use std::path::{Path, PathBuf};

use super::aid_table::{AidTable, line_column};
use estimation_core::filter::FilterKind;
use nav_engine::engine::EngineError;
use nav_engine::engine::{StateModel, kind_by_name};
use nav_engine::registry::{AidError, Registry, default_gate};

/// The whole configuration.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunConfig {
    /// Input files and time span.
    pub inputs: Inputs,
    /// Output files.
    pub output: Output,
    /// Initial state.
    pub initial: Initial,
    /// Initial standard deviations.
    pub initial_std: InitialStd,
    /// IMU noise model.
    pub imu_noise: ImuNoise,
    /// Filter choices.
    #[serde(default)]
    pub filter: FilterConfig,
    /// GNSS outages (absent: none).
    pub outages: Option<OutageConfig>,
    /// Evaluation against a reference (absent: none).
    pub evaluation: Option<EvaluationConfigFile>,
    /// Tightly coupled GNSS: pseudoranges, receiver clock (needed by
    /// `[filter] coupling = "tight"`).
    pub tight: Option<TightConfig>,
    /// How the GNSS fixes are used beyond `[filter]`: their velocity, and σ by solution
    /// quality (absent: position only, the file's σ as `[filter]` scales them).
    pub gnss: Option<GnssConfig>,
    /// The aids beside GNSS, one `[[aid]]` table each (`kind = "nhc"`, `"zupt"`,
    /// `"doppler"`, `"barometer"`, `"heading"`, or a kind a program registers), in the
    /// order they update at equal times.
    #[serde(default)]
    pub aid: Vec<AidTable>,
    /// The configuration file (errors name it; empty for a configuration made in code).
    #[serde(skip)]
    pub path: PathBuf,
    /// The directory the aids' relative paths are resolved against.
    #[serde(skip)]
    pub base: PathBuf,
}

/// Inputs.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Inputs {
    /// KF-GINS IMU file (plain or gzip).
    pub imu: PathBuf,
    /// KF-GINS GNSS file (7 or 13 columns).
    pub gnss: PathBuf,
    /// First IMU time used \[s of week\].
    #[serde(deserialize_with = "nav_engine::checked::finite")]
    pub start_time: f64,
    /// Last IMU time used \[s of week\] (absent: to the end).
    pub end_time: Option<f64>,
}

/// Outputs (each optional file is written only if named).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Output {
    /// Navigation result in the KF-GINS format.
    pub navresult: Option<PathBuf>,
    /// CSV solution with standard deviations and instrument errors.
    pub solution_csv: Option<PathBuf>,
    /// CSV of every aiding update: innovation, its standard deviation, NIS, accepted.
    pub innovations_csv: Option<PathBuf>,
    /// GPS week written in the navigation result (KF-GINS writes 0).
    #[serde(default)]
    pub week: u32,
}

/// Initial state (KF-GINS's `initpos`, `initvel`, `initatt`, `initgyrbias`, …).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Initial {
    /// Latitude \[deg\], longitude \[deg\], height \[m\].
    #[serde(deserialize_with = "nav_engine::checked::finite3")]
    pub position: [f64; 3],
    /// Velocity north, east, down \[m/s\].
    #[serde(deserialize_with = "nav_engine::checked::finite3")]
    pub velocity_ned: [f64; 3],
    /// Roll, pitch, yaw \[deg\].
    #[serde(deserialize_with = "nav_engine::checked::finite3")]
    pub attitude_deg: [f64; 3],
    /// Gyro bias \[deg/h\].
    #[serde(default)]
    #[serde(deserialize_with = "nav_engine::checked::finite3")]
    pub gyro_bias_dph: [f64; 3],
    /// Accelerometer bias \[mGal\].
    #[serde(default)]
    #[serde(deserialize_with = "nav_engine::checked::finite3")]
    pub accel_bias_mgal: [f64; 3],
    /// Gyro scale factor \[ppm\].
    #[serde(default)]
    #[serde(deserialize_with = "nav_engine::checked::finite3")]
    pub gyro_scale_ppm: [f64; 3],
    /// Accelerometer scale factor \[ppm\].
    #[serde(default)]
    #[serde(deserialize_with = "nav_engine::checked::finite3")]
    pub accel_scale_ppm: [f64; 3],
}

/// Initial standard deviations.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialStd {
    /// Position north, east, down \[m\].
    #[serde(deserialize_with = "nav_engine::checked::non_negative3")]
    pub position_ned: [f64; 3],
    /// Velocity north, east, down \[m/s\].
    #[serde(deserialize_with = "nav_engine::checked::non_negative3")]
    pub velocity_ned: [f64; 3],
    /// Roll, pitch, yaw \[deg\].
    #[serde(deserialize_with = "nav_engine::checked::non_negative3")]
    pub attitude_deg: [f64; 3],
    /// Gyro bias \[deg/h\].
    #[serde(deserialize_with = "nav_engine::checked::non_negative3")]
    pub gyro_bias_dph: [f64; 3],
    /// Accelerometer bias \[mGal\].
    #[serde(deserialize_with = "nav_engine::checked::non_negative3")]
    pub accel_bias_mgal: [f64; 3],
    /// Gyro scale factor \[ppm\].
    #[serde(deserialize_with = "nav_engine::checked::non_negative3")]
    pub gyro_scale_ppm: [f64; 3],
    /// Accelerometer scale factor \[ppm\].
    #[serde(deserialize_with = "nav_engine::checked::non_negative3")]
    pub accel_scale_ppm: [f64; 3],
}

/// IMU noise (KF-GINS's `imunoise`): white noise and first-order Gauss–Markov instrument
/// errors with one correlation time.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImuNoise {
    /// Angle random walk \[deg/√h\].
    #[serde(deserialize_with = "nav_engine::checked::non_negative")]
    pub arw: f64,
    /// Velocity random walk \[m/s/√h\].
    #[serde(deserialize_with = "nav_engine::checked::non_negative")]
    pub vrw: f64,
    /// Gyro bias steady-state std \[deg/h\].
    #[serde(deserialize_with = "nav_engine::checked::non_negative")]
    pub gyro_bias_std: f64,
    /// Accelerometer bias steady-state std \[mGal\].
    #[serde(deserialize_with = "nav_engine::checked::non_negative")]
    pub accel_bias_std: f64,
    /// Gyro scale-factor steady-state std \[ppm\].
    #[serde(deserialize_with = "nav_engine::checked::non_negative")]
    pub gyro_scale_std: f64,
    /// Accelerometer scale-factor steady-state std \[ppm\].
    #[serde(deserialize_with = "nav_engine::checked::non_negative")]
    pub accel_scale_std: f64,
    /// Correlation time \[h\].
    #[serde(deserialize_with = "nav_engine::checked::positive")]
    pub correlation_time: f64,
}

fn default_reopen() -> usize {
    8
}

/// The Joseph form unless a configuration says otherwise.
fn default_kind() -> FilterKind {
    FilterKind::Joseph
}

fn default_scale() -> f64 {
    1.0
}

/// Filter choices.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FilterConfig {
    /// `conventional`, `joseph`, `devries`, `sequential` or `ud`.
    #[serde(default = "default_kind", with = "kind_by_name")]
    pub kind: FilterKind,
    /// `"15"` or `"21"`.
    #[serde(default)]
    pub states: StateModel,
    /// Seconds between covariance propagation steps, in IMU samples at the measured rate
    /// (0, the default: every sample).
    #[serde(default)]
    #[serde(deserialize_with = "nav_engine::checked::non_negative")]
    pub covariance_interval_s: f64,
    /// How `F` is computed: `generated` (default), `written-out` or `num-dual`.
    #[serde(default)]
    pub jacobian: ins_models::error_model::JacobianMethod,
    /// χ² gate probability of the GNSS updates (0 disables the gate).
    #[serde(default = "default_gate")]
    #[serde(deserialize_with = "nav_engine::checked::probability")]
    pub gate_probability: Option<f64>,
    /// Fixed NIS threshold instead of the probability gate.
    #[serde(deserialize_with = "nav_engine::checked::positive_option")]
    #[serde(default)]
    pub gate_nis: Option<f64>,
    /// Consecutive rejections after which the next fix is used ungated.
    #[serde(default = "default_reopen")]
    pub gate_reopen_after: usize,
    /// Antenna lever arm, body front, right, down \[m\].
    #[serde(default)]
    #[serde(deserialize_with = "nav_engine::checked::finite3")]
    pub lever_arm: [f64; 3],
    /// Scale on the GNSS standard deviations of the input file.
    #[serde(default = "default_scale")]
    #[serde(deserialize_with = "nav_engine::checked::positive")]
    pub gnss_sigma_scale: f64,
    /// Lower bound on the GNSS standard deviations \[m\].
    #[serde(default)]
    #[serde(deserialize_with = "nav_engine::checked::non_negative")]
    pub gnss_sigma_floor: f64,
    /// IMU gaps (absent: an interval longer than five nominal ones is an error).
    pub imu_gap: Option<ImuGapConfig>,
    /// `loose` (GNSS position fixes of `inputs.gnss`) or `tight` (pseudoranges and rates
    /// of `[tight]`, `inputs.gnss` unused).
    #[serde(default)]
    pub coupling: Coupling,
}

/// `[filter] imu_gap`: what an IMU gap is.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImuGapConfig {
    /// The longest sample interval that is not a gap \[s\] (absent: five nominal
    /// intervals at the measured rate).
    #[serde(default, deserialize_with = "nav_engine::checked::positive_option")]
    pub max_s: Option<f64>,
    /// Bridge a gap instead of stopping the run (absent: a gap is an error).
    pub bridge: Option<GapBridgeConfig>,
}

/// The motion a bridged gap does not know, as the standard deviations of the change of the
/// specific force and of the angular rate over it. Measured on drive_0708 with a 5 s hole
/// in the IMU samples and the 4 Hz RTK fixes running through it: 0.05 m/s² and 0.02 °/s
/// give a largest horizontal error of 0.52 m (0.77 m with the hole mechanized as one
/// sample, 0.35 m with no inflation); 0.3 m/s² and 0.1 °/s give 5.0 m: the fixes inside
/// the hole then turn the attitude more than they should.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GapBridgeConfig {
    /// Specific force \[m/s²\].
    #[serde(deserialize_with = "nav_engine::checked::positive")]
    pub accel_sigma: f64,
    /// Angular rate \[deg/s\].
    #[serde(deserialize_with = "nav_engine::checked::positive")]
    pub gyro_sigma_dps: f64,
}

/// How GNSS aids the INS.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Coupling {
    /// Position fixes.
    #[default]
    Loose,
    /// Pseudoranges and pseudorange rates, with the receiver clock states.
    Tight,
}

/// The receiver oscillator of a tightly coupled run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ClockPreset {
    /// Temperature-compensated crystal.
    Tcxo,
    /// Oven-controlled crystal.
    Ocxo,
    /// Rubidium.
    Rubidium,
}

/// Tightly coupled GNSS.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TightConfig {
    /// Pseudorange file `sow satellite pseudorange pseudorange_rate`, one satellite a line
    /// (see `nav_engine::io::aid_text`).
    pub pseudoranges: PathBuf,
    /// The receiver oscillator (its Allan-variance parameters h₀, h₋₂).
    pub clock: ClockPreset,
    /// Initial clock bias \[m\] and drift \[m/s\].
    #[serde(default)]
    pub initial_clock: [f64; 2],
    /// Their standard deviations.
    #[serde(deserialize_with = "nav_engine::checked::positive2")]
    pub initial_clock_sigma: [f64; 2],
    /// Pseudorange standard deviation \[m\].
    #[serde(deserialize_with = "nav_engine::checked::positive")]
    pub sigma_pseudorange: f64,
    /// Pseudorange-rate standard deviation \[m/s\].
    #[serde(deserialize_with = "nav_engine::checked::positive")]
    pub sigma_pseudorange_rate: f64,
}

impl Default for FilterConfig {
    fn default() -> Self {
        Self {
            kind: default_kind(),
            states: StateModel::default(),
            covariance_interval_s: 0.0,
            jacobian: Default::default(),
            gate_probability: default_gate(),
            gate_nis: None,
            gate_reopen_after: default_reopen(),
            lever_arm: [0.0; 3],
            gnss_sigma_scale: default_scale(),
            gnss_sigma_floor: 0.0,
            imu_gap: None,
            coupling: Coupling::Loose,
        }
    }
}

fn one() -> f64 {
    1.0
}

/// `[gnss]`: the fixes' velocity and the σ policy by solution quality.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GnssConfig {
    /// Whether each fix's velocity (RTKLIB `.pos` velocity columns, the 13-column KF-GINS
    /// file) updates with its position.
    #[serde(default)]
    pub velocity: bool,
    /// Scale on the velocity standard deviations of the file.
    #[serde(default = "one")]
    #[serde(deserialize_with = "nav_engine::checked::positive")]
    pub velocity_sigma_scale: f64,
    /// Lower bound on the velocity standard deviations \[m/s\].
    #[serde(default)]
    #[serde(deserialize_with = "nav_engine::checked::non_negative")]
    pub velocity_sigma_floor: f64,
    /// σ rules by the solution quality `Q` of RTKLIB (a quality without a rule: the
    /// `[filter]` scale and floor and the velocity ones above).
    #[serde(default)]
    pub quality: QualityConfig,
    /// A GNSS jump: the fixes' displacement differs from the INS's by more than
    /// `jump_sigmas` times their combined σ plus `jump_speed` times the interval; a run of
    /// rejections that begins with one is a fault, and the gate does not reopen on it.
    #[serde(default = "six", deserialize_with = "nav_engine::checked::positive")]
    pub jump_sigmas: f64,
    /// The INS velocity error the jump test allows for \[m/s\].
    #[serde(default = "one", deserialize_with = "nav_engine::checked::positive")]
    pub jump_speed: f64,
}

fn six() -> f64 {
    6.0
}

impl Default for GnssConfig {
    fn default() -> Self {
        Self {
            velocity: false,
            velocity_sigma_scale: 1.0,
            velocity_sigma_floor: 0.0,
            quality: QualityConfig::default(),
            jump_sigmas: six(),
            jump_speed: one(),
        }
    }
}

/// The σ rule of each RTKLIB solution quality.
#[derive(Debug, Clone, Copy, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QualityConfig {
    /// `Q = 1`, ambiguities fixed.
    pub fixed: Option<SigmaRuleConfig>,
    /// `Q = 2`, float ambiguities.
    pub float: Option<SigmaRuleConfig>,
    /// `Q = 3`, SBAS.
    pub sbas: Option<SigmaRuleConfig>,
    /// `Q = 4`, differential code.
    pub dgps: Option<SigmaRuleConfig>,
    /// `Q = 5`, single point.
    pub single: Option<SigmaRuleConfig>,
    /// `Q = 6`, precise point positioning.
    pub ppp: Option<SigmaRuleConfig>,
}

/// A fix's σ used as the file's σ times a scale, at least a floor.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SigmaRuleConfig {
    /// Scale on the position σ.
    #[serde(default = "one")]
    #[serde(deserialize_with = "nav_engine::checked::positive")]
    pub sigma_scale: f64,
    /// Lower bound on the position σ \[m\].
    #[serde(default)]
    #[serde(deserialize_with = "nav_engine::checked::non_negative")]
    pub sigma_floor: f64,
    /// Scale on the velocity σ.
    #[serde(default = "one")]
    #[serde(deserialize_with = "nav_engine::checked::positive")]
    pub velocity_sigma_scale: f64,
    /// Lower bound on the velocity σ \[m/s\].
    #[serde(default)]
    #[serde(deserialize_with = "nav_engine::checked::non_negative")]
    pub velocity_sigma_floor: f64,
}

/// GNSS outages: windows given here, or the `outages` array of a JSON file (`info.json`).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutageConfig {
    /// JSON file with an `outages` array.
    pub file: Option<PathBuf>,
    /// Windows `[start, end]` \[s of week\].
    #[serde(default)]
    pub windows: Vec<[f64; 2]>,
    /// Windows by a rule, from the first GNSS epoch of the run (the end margin from
    /// `[inputs] end_time`, when given).
    pub schedule: Option<nav_engine::evaluate::OutageSchedule>,
}

/// Evaluation against RTK-fixed GNSS (the protocol of `book/src/data-and-evaluation.md`).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EvaluationConfigFile {
    /// RTKLIB `.pos` (Q = 1 epochs) or KF-GINS GNSS file.
    pub reference: PathBuf,
    /// JSON file with the outage windows to evaluate (`info.json`).
    pub outages: Option<PathBuf>,
    /// Outage windows to evaluate by a rule, from the first reference epoch to the last.
    pub outage_schedule: Option<nav_engine::evaluate::OutageSchedule>,
    /// Seconds after the first reference epoch left out of the all-epoch figures.
    #[serde(default = "default_skip")]
    #[serde(deserialize_with = "nav_engine::checked::non_negative")]
    pub skip: f64,
}

fn default_skip() -> f64 {
    100.0
}

/// A configuration error: the file and the parser's located message.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("cannot read configuration `{}`", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The file is not valid (syntax, unknown key, wrong type, missing key).
    #[error("{}:{line}:{column}: {message}", path.display())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// The parser's message (names the key).
        message: String,
    },
}

impl RunConfig {
    /// Reads and parses `path`; relative paths inside are resolved against its directory.
    pub fn from_file(path: &Path) -> Result<Self, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        let mut config = Self::parse(&text, path)?;
        let base = path.parent().unwrap_or(Path::new(""));
        config.resolve(base);
        Ok(config)
    }

    /// [`from_file`](Self::from_file) with the aids of `registry` (the built-in ones and a
    /// program's own).
    pub fn from_file_with(path: &Path, registry: &Registry) -> Result<Self, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        let mut config = Self::parse_with(&text, path, registry)?;
        let base = path.parent().unwrap_or(Path::new(""));
        config.resolve(base);
        Ok(config)
    }

    /// Parses configuration text (`path` only names it in errors), every `[[aid]]` table
    /// checked against the built-in aids ([`crate::sensors::registry`]).
    pub fn parse(text: &str, path: &Path) -> Result<Self, ConfigError> {
        Self::parse_with(text, path, &crate::sensors::registry())
    }

    /// [`parse`](Self::parse) with the aids of `registry`.
    pub fn parse_with(text: &str, path: &Path, registry: &Registry) -> Result<Self, ConfigError> {
        let mut config: Self = toml::from_str(text).map_err(|e| toml_error(text, path, &e))?;
        for a in &mut config.aid {
            a.locate(text);
            registry
                .check(&a.kind, a.table.clone())
                .map_err(|e| aid_error(path, a, &e))?;
        }
        config.path = path.to_path_buf();
        Ok(config)
    }

    pub(crate) fn resolve(&mut self, base: &Path) {
        self.base = base.to_path_buf();
        let join = |p: &mut PathBuf| {
            if p.is_relative() {
                *p = base.join(&*p);
            }
        };
        join(&mut self.inputs.imu);
        join(&mut self.inputs.gnss);
        for p in [
            &mut self.output.navresult,
            &mut self.output.solution_csv,
            &mut self.output.innovations_csv,
        ]
        .into_iter()
        .flatten()
        {
            join(p);
        }
        if let Some(o) = &mut self.outages
            && let Some(f) = &mut o.file
        {
            join(f);
        }
        if let Some(t) = &mut self.tight {
            join(&mut t.pseudoranges);
        }
        if let Some(e) = &mut self.evaluation {
            join(&mut e.reference);
            if let Some(f) = &mut e.outages {
                join(f);
            }
        }
    }
}

/// The located error of the TOML text of the file `path` (0:0 if the parser gives no
/// place).
pub(crate) fn toml_error(text: &str, path: &Path, e: &toml::de::Error) -> ConfigError {
    let (line, column) = e
        .span()
        .map(|s| line_column(text, s.start))
        .unwrap_or((0, 0));
    ConfigError::Invalid {
        path: path.to_path_buf(),
        line,
        column,
        message: e.message().to_owned(),
    }
}

/// A located configuration error of an `[[aid]]` table of the file `path`: at the key it is
/// about (the `file` key for a readings file that cannot be read), else at the table's
/// header; the message carries the whole chain of causes.
pub(crate) fn aid_error(path: &Path, table: &AidTable, e: &AidError) -> ConfigError {
    let at = match e {
        AidError::UnknownKind { .. } => table.kind_position(),
        AidError::Settings { error, .. } => match e.key() {
            Some(key) => table.position(&key, !error.message().starts_with("unknown field")),
            None => table.header(),
        },
        AidError::Sensor {
            source: EngineError::Input(_),
            ..
        } => table.position("file", true),
        AidError::Sensor { .. } => table.header(),
    };
    let mut message = e.to_string();
    let mut source = std::error::Error::source(e);
    while let Some(s) = source {
        message = format!("{message}: {s}");
        source = s.source();
    }
    ConfigError::Invalid {
        path: path.to_path_buf(),
        line: at.line,
        column: at.column,
        message,
    }
}
