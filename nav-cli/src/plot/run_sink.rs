//! `nav run --plots DIR`: a [`Sink`] that passes every epoch and update on to the run's
//! writers and keeps what the figures need — the errors at the reference epochs
//! ([`ReferenceErrorCollector`], memory follows the 4 Hz reference, not the IMU rate) and the
//! NIS of every update — then writes the figures ([`write_run_figures`]).

use crate::engine::{AidOutcome, EngineError, Sink, Solution};
use crate::evaluate::ReferenceEpoch;
use crate::io::kfgins_nav::NavRecord;
use crate::plot::{
    NisSeries, PlotError, ReferenceErrorCollector, SolutionPoint, write_run_figures,
};
use nalgebra::Vector3;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The NIS of one aid, by name: times, values, dimension.
type NisColumns = (Vec<f64>, Vec<f64>, usize);

/// A sink that feeds `inner` and collects the figures' data.
pub struct PlotSink<'a, S> {
    inner: S,
    errors: ReferenceErrorCollector<'a>,
    nis: BTreeMap<&'static str, NisColumns>,
}

impl<'a, S: Sink> PlotSink<'a, S> {
    /// Wraps `inner`; errors against `reference` at the antenna `lever_arm`.
    pub fn new(inner: S, reference: &'a [ReferenceEpoch], lever_arm: Vector3<f64>) -> Self {
        Self {
            inner,
            errors: ReferenceErrorCollector::new(reference, lever_arm),
            nis: BTreeMap::new(),
        }
    }

    /// Writes the figures into `dir`; returns the inner sink and the files.
    pub fn finish(
        self,
        dir: &Path,
        label: &str,
        outages: &[(f64, f64)],
    ) -> Result<(S, Vec<PathBuf>), PlotError> {
        let errors = self.errors.finish();
        let series: Vec<NisSeries<'_>> = self
            .nis
            .iter()
            .map(|(name, (time, nis, dof))| NisSeries {
                name,
                time,
                nis,
                dof: *dof,
            })
            .collect();
        let files = write_run_figures(dir, label, &errors, &series, outages)?;
        Ok((self.inner, files))
    }
}

/// The navigation record and standard deviations of a solution epoch.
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

impl<S: Sink> Sink for PlotSink<'_, S> {
    fn epoch(&mut self, solution: &Solution) -> Result<(), EngineError> {
        self.errors.push(&solution_point(solution));
        self.inner.epoch(solution)
    }

    fn aid(&mut self, outcome: &AidOutcome) -> Result<(), EngineError> {
        let entry = self
            .nis
            .entry(outcome.aid)
            .or_insert((Vec::new(), Vec::new(), outcome.dim));
        entry.0.push(outcome.time);
        entry.1.push(outcome.nis);
        self.inner.aid(outcome)
    }
}

/// The reference of a run's `[evaluation]` table and the antenna lever arm, for the figures.
pub fn plot_reference(
    c: &crate::run::config::RunConfig,
) -> Result<(crate::evaluate::Reference, Vector3<f64>), crate::run::RunError> {
    let e = c
        .evaluation
        .as_ref()
        .ok_or_else(|| PlotError::InvalidParameter {
            plot: "run figures".to_string(),
            what: "reference",
            reason: "--plots needs an [evaluation] reference in the configuration".to_string(),
        })?;
    let reference = crate::evaluate::Reference::from_file(&e.reference)?;
    let l = c.filter.lever_arm;
    Ok((reference, Vector3::new(l[0], l[1], l[2])))
}

/// The figures' title: the filter form and the state model.
pub fn run_label(c: &crate::run::config::RunConfig) -> String {
    let states = match c.filter.states {
        crate::engine::StateModel::Fifteen => 15,
        crate::engine::StateModel::TwentyOne => 21,
    };
    format!("{} filter, {states} states", c.filter.kind.name())
}
