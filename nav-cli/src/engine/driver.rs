//! The streaming loop: IMU samples and GNSS fixes in time order through the engine, one
//! sample in memory at a time.
//!
//! A GNSS epoch between two IMU samples splits the later sample's increments linearly at the
//! fix time (as KF-GINS does), so the update happens at the fix's own time. Fixes inside a
//! configured outage window are skipped.

use super::any::AnyEngine;
use super::core::PositionFix;
use super::error::EngineError;
use super::solution::{AidOutcome, Solution};
use crate::evaluate::TIME_TOLERANCE;
use crate::io::IoError;
use crate::io::kfgins_imu::ImuIncrement;
use std::iter::Peekable;

/// What the loop produces goes here.
pub trait Sink {
    /// A solution epoch (every IMU sample).
    fn epoch(&mut self, solution: &Solution) -> Result<(), EngineError>;
    /// An aiding update.
    fn aid(&mut self, outcome: &AidOutcome) -> Result<(), EngineError>;
}

/// A sink that keeps nothing (for timing and tests that only need the final state).
#[derive(Debug, Default, Clone, Copy)]
pub struct Discard;

impl Sink for Discard {
    fn epoch(&mut self, _: &Solution) -> Result<(), EngineError> {
        Ok(())
    }
    fn aid(&mut self, _: &AidOutcome) -> Result<(), EngineError> {
        Ok(())
    }
}

/// Start, end and GNSS outages of a run.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RunPlan {
    /// First IMU time used \[s of week\] (the engine starts at the first sample at or after it).
    pub start_time: f64,
    /// Last IMU time used, if any.
    pub end_time: Option<f64>,
    /// GNSS outage windows `[start, end)` \[s of week\].
    pub outages: Vec<(f64, f64)>,
}

impl RunPlan {
    /// Whether `t` falls in an outage window, with the evaluation protocol's boundary
    /// tolerance ([`TIME_TOLERANCE`]: the windows of `info.json` carry a +72 ns artefact).
    pub fn in_outage(&self, t: f64) -> bool {
        self.outages
            .iter()
            .any(|&(a, b)| t >= a - TIME_TOLERANCE && t < b - TIME_TOLERANCE)
    }
}

/// Counts of what happened.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RunSummary {
    /// IMU samples mechanized.
    pub imu_samples: u64,
    /// GNSS fixes used.
    pub gnss_accepted: u64,
    /// GNSS fixes rejected by the gate.
    pub gnss_rejected: u64,
    /// GNSS fixes skipped for a configured outage.
    pub gnss_in_outage: u64,
    /// Non-holonomic updates.
    pub nhc_updates: u64,
    /// Zero-velocity updates.
    pub zupt_updates: u64,
}

fn next_fix<G>(
    gnss: &mut Peekable<G>,
    after: f64,
    plan: &RunPlan,
    summary: &mut RunSummary,
) -> Result<Option<PositionFix>, EngineError>
where
    G: Iterator<Item = Result<PositionFix, IoError>>,
{
    for fix in gnss.by_ref() {
        let fix = fix?;
        if fix.time <= after {
            continue;
        }
        if plan.in_outage(fix.time) {
            summary.gnss_in_outage += 1;
            continue;
        }
        return Ok(Some(fix));
    }
    Ok(None)
}

/// Runs the loop. `make` builds the engine at the time of the first IMU sample at or after
/// the start; the solution is reported at that time and after every later sample.
pub fn integrate<I, G, S>(
    make: impl FnOnce(f64) -> Result<AnyEngine, EngineError>,
    imu: I,
    gnss: G,
    plan: &RunPlan,
    sink: &mut S,
) -> Result<(AnyEngine, RunSummary), EngineError>
where
    I: IntoIterator<Item = Result<ImuIncrement, IoError>>,
    G: IntoIterator<Item = Result<PositionFix, IoError>>,
    S: Sink,
{
    let mut imu = imu.into_iter();
    let t0 = loop {
        match imu.next() {
            None => {
                return Err(EngineError::NoImuData {
                    start: plan.start_time,
                });
            }
            Some(sample) => {
                let sample = sample?;
                if sample.time >= plan.start_time {
                    break sample.time;
                }
            }
        }
    };
    let mut engine = make(t0)?;
    let mut summary = RunSummary::default();
    sink.epoch(&engine.solution())?;
    let mut gnss = gnss.into_iter().peekable();
    let mut fix = next_fix(&mut gnss, t0, plan, &mut summary)?;
    let settings = engine.settings().clone();
    let mut next_nhc = settings.nhc.map(|n| t0 + n.interval);
    let mut next_zupt = settings.zupt.map(|z| t0 + z.interval);
    for sample in imu {
        let s = sample?;
        if plan.end_time.is_some_and(|end| s.time > end) {
            break;
        }
        let t_prev = engine.time();
        let dt = s.time - t_prev;
        if dt.is_nan() || dt <= 0.0 {
            return Err(EngineError::TimeBackwards {
                what: "IMU",
                time: s.time,
                previous: t_prev,
            });
        }
        let mut used = 0.0;
        while let Some(f) = fix.filter(|f| f.time <= s.time) {
            let upto = (f.time - t_prev) / dt;
            if f.time > engine.time() {
                let part = upto - used;
                engine.propagate(f.time, &(s.delta_angle * part), &(s.delta_velocity * part))?;
                summary.imu_samples += u64::from(used == 0.0);
                used = upto;
            }
            let outcome = engine.update_position(&f)?;
            if outcome.accepted {
                summary.gnss_accepted += 1;
            } else {
                summary.gnss_rejected += 1;
            }
            sink.aid(&outcome)?;
            fix = next_fix(&mut gnss, f.time, plan, &mut summary)?;
        }
        if s.time > engine.time() {
            let part = 1.0 - used;
            engine.propagate(s.time, &(s.delta_angle * part), &(s.delta_velocity * part))?;
            summary.imu_samples += u64::from(used == 0.0);
        }
        let t = engine.time();
        if let Some(due) = next_nhc.filter(|&due| t >= due) {
            if let Some(o) = engine.update_nhc()? {
                summary.nhc_updates += 1;
                sink.aid(&o)?;
            }
            next_nhc = settings.nhc.map(|n| (due + n.interval).max(t));
        }
        if let Some(due) = next_zupt.filter(|&due| t >= due) {
            if let Some(o) = engine.update_zupt()? {
                summary.zupt_updates += 1;
                sink.aid(&o)?;
            }
            next_zupt = settings.zupt.map(|z| (due + z.interval).max(t));
        }
        sink.epoch(&engine.solution())?;
    }
    Ok((engine, summary))
}
