//! A run from its configuration (TOML, [`config::RunConfig`]): closed-loop GNSS/INS
//! integration of KF-GINS-format inputs, the solution written in the KF-GINS result format
//! and as CSV, innovations and NIS, and, given a reference, the evaluation of
//! `book/src/data-and-evaluation.md`.

pub mod aid_table;
pub mod aids;
pub mod build;
pub mod config;
pub mod output;

use std::path::PathBuf;

use crate::sensors::{FixVelocity, PositionFix};
use config::{ConfigError, RunConfig};
use nalgebra::Vector3;
use nav_engine::engine::{
    AidOutcome, AnyEngine, AppendedEstimate, Discard, EngineError, GapBridge, ImuGapPolicy,
    Readings, RunPlan, RunSummary, Sink, Solution, integrate,
};
use nav_engine::evaluate::{
    Evaluation, EvaluationConfig, EvaluationError, Outages, Reference, evaluate,
};
use nav_engine::io::IoError;
use nav_engine::io::kfgins_gnss::KfGinsGnssReader;
use nav_engine::io::kfgins_imu::KfGinsImuReader;
use nav_engine::registry::Registry;
use output::RunOutput;

/// Why a run failed.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The configuration is invalid.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The integration failed.
    #[error(transparent)]
    Engine(#[from] EngineError),
    /// Writing or reading a file failed.
    #[error(transparent)]
    Io(#[from] IoError),
    /// The evaluation failed.
    #[error(transparent)]
    Evaluation(#[from] EvaluationError),
    /// An output directory could not be created.
    #[error("cannot create directory `{}`", path.display())]
    CreateDirectory {
        /// The directory.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The alignment from the raw data failed.
    #[error(transparent)]
    Alignment(#[from] crate::raw_run::AlignFromDataError),
    /// An observer of the run failed (the command line's figures, say).
    #[error("{what}")]
    Observer {
        /// What failed.
        what: String,
        /// The observer's error.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// The evaluation needs the navigation result file.
    #[error("[evaluation] needs `output.navresult`")]
    EvaluationNeedsNavresult,
}

/// What a run produced.
#[derive(Debug, Clone)]
pub struct RunResult {
    /// Counts of samples and updates.
    pub summary: RunSummary,
    /// The files written.
    pub files: Vec<PathBuf>,
    /// The evaluation, if a reference was configured.
    pub evaluation: Option<Evaluation>,
    /// The appended states' final estimates and standard deviations (sensor errors, clock).
    pub appended: Vec<AppendedEstimate>,
}

/// The outage windows of a configuration.
///
/// A schedule's windows start from `first_gnss`, the time of the run's first GNSS epoch.
pub fn outage_windows(c: &RunConfig, first_gnss: Option<f64>) -> Result<Vec<(f64, f64)>, RunError> {
    let mut windows = Vec::new();
    if let Some(o) = &c.outages {
        if let Some(f) = &o.file {
            windows.extend(Outages::from_json_file(f)?.windows);
        }
        windows.extend(o.windows.iter().map(|w| (w[0], w[1])));
        if let (Some(rule), Some(origin)) = (&o.schedule, first_gnss) {
            let end = c.inputs.end_time.unwrap_or(f64::INFINITY);
            windows.extend(rule.windows(origin, end, MAX_SCHEDULED));
        }
    }
    windows.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(windows)
}

/// The IMU gap policy of `[filter] imu_gap`.
pub fn imu_gap_policy(c: &RunConfig) -> ImuGapPolicy {
    let g = c.filter.imu_gap;
    ImuGapPolicy {
        max_gap_s: g.and_then(|g| g.max_s),
        bridge: g.and_then(|g| g.bridge).map(|b| GapBridge {
            accel_sigma: b.accel_sigma,
            gyro_sigma: b.gyro_sigma_dps.to_radians(),
        }),
    }
}

/// The most windows a schedule without an end gives (a month of 15 s outages a minute).
const MAX_SCHEDULED: usize = 50_000;

/// What watches a run beside its output files: told the configuration and plan before the
/// first epoch, fed every solution epoch and aiding outcome (a [`Sink`]), and closed after
/// the last; the files it writes are listed with the run's. The command line's figures are
/// one; [`Discard`] is none.
pub trait RunObserver: Sink {
    /// Called once, before the first epoch.
    fn start(&mut self, c: &RunConfig, plan: &RunPlan) -> Result<(), RunError>;
    /// Called once, after the last epoch; returns the files written.
    fn finish(&mut self) -> Result<Vec<PathBuf>, RunError>;
}

impl RunObserver for Discard {
    fn start(&mut self, _: &RunConfig, _: &RunPlan) -> Result<(), RunError> {
        Ok(())
    }
    fn finish(&mut self) -> Result<Vec<PathBuf>, RunError> {
        Ok(Vec::new())
    }
}

/// The run's output files and its observer, fed the same epochs.
struct Tee<'a> {
    out: RunOutput,
    observer: &'a mut dyn RunObserver,
}

impl Sink for Tee<'_> {
    fn epoch(&mut self, solution: &Solution) -> Result<(), EngineError> {
        self.out.epoch(solution)?;
        self.observer.epoch(solution)
    }
    fn aid(&mut self, outcome: &AidOutcome) -> Result<(), EngineError> {
        self.out.aid(outcome)?;
        self.observer.aid(outcome)
    }
}

/// Runs a configuration: integrates, writes, evaluates.
pub fn run_config(c: &RunConfig) -> Result<RunResult, RunError> {
    run_config_observed(c, &mut Discard)
}

/// [`run_config`], with an observer of the run.
pub fn run_config_observed(
    c: &RunConfig,
    observer: &mut dyn RunObserver,
) -> Result<RunResult, RunError> {
    run_config_with(c, &crate::sensors::registry(), observer)
}

/// [`run_config_observed`] with the aids of `registry` (the built-in ones and a program's
/// own: [`nav_engine::registry`]).
pub fn run_config_with(
    c: &RunConfig,
    registry: &Registry,
    observer: &mut dyn RunObserver,
) -> Result<RunResult, RunError> {
    let imu = nav_engine::io::read_ahead::ReadAhead::new(KfGinsImuReader::open(&c.inputs.imu)?);
    // tightly coupled: the pseudoranges of `[tight]` replace the position fixes
    let gnss: Box<dyn Iterator<Item = Result<nav_engine::io::kfgins_gnss::GnssFix, IoError>>> =
        if aids::is_tight(c) {
            Box::new(std::iter::empty())
        } else {
            Box::new(KfGinsGnssReader::open(&c.inputs.gnss)?)
        };
    run_streams(c, registry, imu, gnss, observer)
}

/// The GNSS position fix of a GNSS record.
pub fn position_fix(g: &nav_engine::io::kfgins_gnss::GnssFix) -> PositionFix {
    PositionFix {
        time: g.time,
        geodetic: Vector3::new(
            g.latitude_deg.to_radians(),
            g.longitude_deg.to_radians(),
            g.height,
        ),
        sigma_ned: g.std_ned,
        velocity: g.velocity.map(|v| FixVelocity {
            velocity_ned: v.velocity_ned,
            sigma_ned: v.std_ned,
        }),
        quality: g.quality,
    }
}

/// Runs a configuration on given IMU and GNSS streams (the configuration's input files are
/// not opened) with the aids of `registry`: integrates, writes, evaluates, with `observer`
/// fed every epoch.
pub fn run_streams<'s, I, G>(
    c: &RunConfig,
    registry: &Registry,
    imu: I,
    gnss: G,
    observer: &mut dyn RunObserver,
) -> Result<RunResult, RunError>
where
    I: IntoIterator<Item = Result<nav_engine::io::kfgins_imu::ImuIncrement, IoError>>,
    G: IntoIterator<Item = Result<nav_engine::io::kfgins_gnss::GnssFix, IoError>>,
    G::IntoIter: 's,
{
    let mut gnss = gnss.into_iter().peekable();
    let first_gnss = gnss.peek().and_then(|g| g.as_ref().ok()).map(|g| g.time);
    let plan = RunPlan {
        start_time: c.inputs.start_time,
        end_time: c.inputs.end_time,
        outages: outage_windows(c, first_gnss)?,
        imu_gap: imu_gap_policy(c),
    };
    let spec = build::model_spec(c);
    let init = build::initial_state(c);
    let sigma = build::initial_uncertainty(c);
    let settings = build::settings(c);
    let gnss = Readings::new(gnss.map(|r| r.map(|g| position_fix(&g))));
    let sensors = aids::sensors(c, registry, gnss)?;
    let o = &c.output;
    for path in [&o.navresult, &o.solution_csv, &o.innovations_csv]
        .into_iter()
        .flatten()
    {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|source| RunError::CreateDirectory {
                path: dir.to_path_buf(),
                source,
            })?;
        }
    }
    // the reference is small: read it first, so that the evaluation's solution epochs are
    // kept during the run instead of reading the written file back
    let reference = match &c.evaluation {
        None => None,
        Some(e) => {
            if o.navresult.is_none() {
                return Err(RunError::EvaluationNeedsNavresult);
            }
            Some(Reference::from_file(&e.reference)?)
        }
    };
    let mut out = RunOutput::create(
        o.week,
        o.navresult.as_deref(),
        o.solution_csv.as_deref(),
        o.innovations_csv.as_deref(),
    )?;
    if let Some(r) = &reference {
        out = out.with_evaluation_tap(r.epochs.iter().map(|e| e.time).collect());
    }
    let make = |start| AnyEngine::new(&spec, start, &init, &sigma, settings, sensors);
    observer.start(c, &plan)?;
    let mut tee = Tee { out, observer };
    let (engine, summary) = integrate(make, imu, &plan, &mut tee)?;
    let Tee { out, observer } = tee;
    // the outputs take their final names only when everything has succeeded, the
    // evaluation included: a failed run leaves the files of an earlier one as they were
    let mut writers = out.writers()?;
    let tap = writers.take_tap();
    let evaluation = match (&c.evaluation, reference, tap) {
        (Some(e), Some(reference), Some(tap)) => {
            let mut outages = e
                .outages
                .as_ref()
                .map(Outages::from_json_file)
                .transpose()?;
            if let Some(rule) = &e.outage_schedule {
                let last = reference
                    .epochs
                    .last()
                    .map_or(f64::NEG_INFINITY, |r| r.time);
                let windows = rule.windows(reference.first_time, last, MAX_SCHEDULED);
                outages = Some(outages.unwrap_or_default().merged(windows));
            }
            let f = &c.filter.lever_arm;
            let config = EvaluationConfig {
                lever_arm: Vector3::new(f[0], f[1], f[2]),
                skip: e.skip,
            };
            let epochs = tap.count();
            let mut evaluation = evaluate(
                tap.into_records().into_iter().map(Ok),
                &reference,
                outages.as_ref(),
                &config,
            )?;
            evaluation.n_nav_epochs = epochs;
            Some(evaluation)
        }
        _ => None,
    };
    let mut files = writers.finish()?;
    files.extend(observer.finish()?);
    Ok(RunResult {
        summary,
        files,
        evaluation,
        appended: engine.appended_estimates(),
    })
}
