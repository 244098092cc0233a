//! `nav run --plots DIR`: an observer of the run ([`RunObserver`]) that keeps what the
//! figures need — the errors at the reference epochs ([`ReferenceErrorCollector`], memory
//! follows the 4 Hz reference, not the IMU rate) and the NIS of every update — and writes
//! the figures ([`write_run_figures`]) when the run ends.

use crate::plot::{
    NisSeries, PlotError, ReferenceErrorCollector, SolutionPoint, write_run_figures,
};
use nalgebra::Vector3;
use nav_engine::engine::{AidOutcome, EngineError, RunPlan, Sink, Solution, StateModel};
use nav_engine::evaluate::Reference;
use nav_engine::io::kfgins_nav::NavRecord;
use nav_run::run::config::RunConfig;
use nav_run::run::{RunError, RunObserver};
use std::collections::BTreeMap;
use std::path::PathBuf;

/// The NIS of one aid, by name: times, values, dimension.
type NisColumns = (Vec<f64>, Vec<f64>, usize);

/// What the figures of one run collect.
struct Collecting {
    errors: ReferenceErrorCollector,
    nis: BTreeMap<&'static str, NisColumns>,
    label: String,
    outages: Vec<(f64, f64)>,
}

/// The figures of a run (track, errors with ±3σ, NIS), written into a folder.
pub struct RunFigures {
    dir: PathBuf,
    run: Option<Collecting>,
}

impl RunFigures {
    /// Figures into `dir`.
    pub fn new(dir: impl Into<PathBuf>) -> Self {
        Self {
            dir: dir.into(),
            run: None,
        }
    }
}

fn plot_error(e: PlotError) -> RunError {
    RunError::Observer {
        what: "cannot draw the run's figures".into(),
        source: Box::new(e),
    }
}

impl RunObserver for RunFigures {
    fn start(&mut self, c: &RunConfig, plan: &RunPlan) -> Result<(), RunError> {
        let (reference, lever_arm) = plot_reference(c)?;
        self.run = Some(Collecting {
            errors: ReferenceErrorCollector::new(reference.epochs, lever_arm),
            nis: BTreeMap::new(),
            label: run_label(c),
            outages: plan.outages.clone(),
        });
        Ok(())
    }

    fn finish(&mut self) -> Result<Vec<PathBuf>, RunError> {
        let Some(run) = self.run.take() else {
            return Ok(Vec::new());
        };
        let errors = run.errors.finish();
        let series: Vec<NisSeries<'_>> = run
            .nis
            .iter()
            .map(|(name, (time, nis, dof))| NisSeries {
                name,
                time,
                nis,
                dof: *dof,
            })
            .collect();
        write_run_figures(&self.dir, &run.label, &errors, &series, &run.outages).map_err(plot_error)
    }
}

/// A solution epoch as the figures take it.
pub fn solution_point(s: &Solution) -> SolutionPoint {
    SolutionPoint {
        nav: NavRecord {
            week: 0,
            time: s.time,
            latitude_deg: s.latitude_deg,
            longitude_deg: s.longitude_deg,
            height: s.height,
            velocity_north: s.velocity_north,
            velocity_east: s.velocity_east,
            velocity_down: s.velocity_down,
            roll_deg: s.roll_deg,
            pitch_deg: s.pitch_deg,
            yaw_deg: s.yaw_deg,
        },
        sd_position_ned: Vector3::new(s.sd_north, s.sd_east, s.sd_down),
        sd_velocity_ned: Vector3::new(s.sd_velocity_north, s.sd_velocity_east, s.sd_velocity_down),
    }
}

impl Sink for RunFigures {
    fn epoch(&mut self, solution: &Solution) -> Result<(), EngineError> {
        if let Some(run) = &mut self.run {
            run.errors.push(&solution_point(solution));
        }
        Ok(())
    }

    fn aid(&mut self, outcome: &AidOutcome) -> Result<(), EngineError> {
        if let Some(run) = &mut self.run {
            let entry = run
                .nis
                .entry(outcome.aid)
                .or_insert((Vec::new(), Vec::new(), outcome.dim));
            entry.0.push(outcome.time);
            entry.1.push(outcome.nis);
        }
        Ok(())
    }
}

/// The reference of a run's `[evaluation]` table and the antenna lever arm, for the figures.
pub fn plot_reference(c: &RunConfig) -> Result<(Reference, Vector3<f64>), RunError> {
    let e = c.evaluation.as_ref().ok_or_else(|| {
        plot_error(PlotError::InvalidParameter {
            plot: "run figures".to_string(),
            what: "reference",
            reason: "--plots needs an [evaluation] reference in the configuration".to_string(),
        })
    })?;
    let reference = Reference::from_file(&e.reference)?;
    let l = c.filter.lever_arm;
    Ok((reference, Vector3::new(l[0], l[1], l[2])))
}

/// The figures' title: the filter form and the state model.
pub fn run_label(c: &RunConfig) -> String {
    let states = match c.filter.states {
        StateModel::Fifteen => 15,
        StateModel::TwentyOne => 21,
    };
    format!("{} filter, {states} states", c.filter.kind.name())
}
