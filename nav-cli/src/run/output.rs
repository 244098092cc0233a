//! The files a run writes, all atomically: nothing appears under a final name unless the
//! whole run succeeded.

use crate::engine::{AidOutcome, EngineError, Sink, Solution};
use crate::evaluate::EvaluationTap;
use crate::io::IoError;
use crate::io::kfgins_nav::{NavRecord, NavResultWriter};
use crate::io::solution_csv::{FloatCsvWriter, SolutionCsvWriter};
use std::path::{Path, PathBuf};

/// The writers of one run (each optional).
pub struct RunOutput {
    week: u32,
    navresult: Option<NavResultWriter>,
    solution: Option<FloatCsvWriter>,
    innovations: Option<SolutionCsvWriter>,
    tap: Option<EvaluationTap>,
}

impl RunOutput {
    /// Opens the writers of the files named.
    pub fn create(
        week: u32,
        navresult: Option<&Path>,
        solution: Option<&Path>,
        innovations: Option<&Path>,
    ) -> Result<Self, IoError> {
        Ok(Self {
            week,
            navresult: navresult.map(NavResultWriter::create).transpose()?,
            solution: solution.map(FloatCsvWriter::create).transpose()?,
            innovations: innovations.map(SolutionCsvWriter::create).transpose()?,
            tap: None,
        })
    }

    /// Keeps the solution epochs an evaluation at `reference_times` needs (builder).
    pub fn with_evaluation_tap(mut self, reference_times: Vec<f64>) -> Self {
        self.tap = Some(EvaluationTap::new(reference_times));
        self
    }

    /// Takes the evaluation tap out (before [`finish`](Self::finish)).
    pub fn take_tap(&mut self) -> Option<EvaluationTap> {
        self.tap.take()
    }

    /// Moves every file to its final name; returns the names.
    pub fn finish(self) -> Result<Vec<PathBuf>, IoError> {
        let mut out = Vec::new();
        if let Some(w) = self.navresult {
            out.push(w.finish()?);
        }
        if let Some(w) = self.solution {
            out.push(w.finish()?);
        }
        if let Some(w) = self.innovations {
            out.push(w.finish()?);
        }
        Ok(out)
    }
}

impl Sink for RunOutput {
    fn epoch(&mut self, s: &Solution) -> Result<(), EngineError> {
        if self.navresult.is_some() || self.tap.is_some() {
            let record = NavRecord {
                week: self.week,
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
            };
            if let Some(w) = &mut self.navresult {
                w.write(&record)?;
            }
            if let Some(t) = &mut self.tap {
                t.record(&record);
            }
        }
        if let Some(w) = &mut self.solution {
            w.write(s)?;
        }
        Ok(())
    }

    fn aid(&mut self, o: &AidOutcome) -> Result<(), EngineError> {
        if let Some(w) = &mut self.innovations {
            w.write(o)?;
        }
        Ok(())
    }
}
