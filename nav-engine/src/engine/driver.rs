//! The streaming loop: IMU samples and GNSS fixes in time order through the engine, one
//! sample in memory at a time.
//!
//! A GNSS epoch between two IMU samples splits the later sample's increments linearly at the
//! fix time (as KF-GINS does), so the update happens at the fix's own time. Fixes inside a
//! configured outage window are skipped.

use super::any::{Aiding, AnyEngine};
use super::core::PositionFix;
use super::error::EngineError;
use super::solution::{AidOutcome, Solution};
use crate::evaluate::TIME_TOLERANCE;
use crate::io::IoError;
use crate::io::kfgins_imu::ImuIncrement;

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
    /// Doppler velocity updates.
    pub doppler: AidCount,
    /// Barometer updates.
    pub barometer: AidCount,
    /// Heading updates.
    pub heading: AidCount,
    /// Pseudorange updates (tightly coupled).
    pub pseudorange: AidCount,
    /// Pseudorange-rate updates (tightly coupled).
    pub pseudorange_rate: AidCount,
}

/// Updates of one aid: used, and rejected by its gate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct AidCount {
    /// Used.
    pub accepted: u64,
    /// Rejected by the gate.
    pub rejected: u64,
}

impl RunSummary {
    fn count(&mut self, o: &AidOutcome) {
        let (accepted, rejected) = match o.aid {
            "gnss_position" => (&mut self.gnss_accepted, &mut self.gnss_rejected),
            "doppler" => (&mut self.doppler.accepted, &mut self.doppler.rejected),
            "barometer" => (&mut self.barometer.accepted, &mut self.barometer.rejected),
            "heading" => (&mut self.heading.accepted, &mut self.heading.rejected),
            "pseudorange" => (
                &mut self.pseudorange.accepted,
                &mut self.pseudorange.rejected,
            ),
            "pseudorange_rate" => (
                &mut self.pseudorange_rate.accepted,
                &mut self.pseudorange_rate.rejected,
            ),
            _ => return,
        };
        if o.accepted {
            *accepted += 1;
        } else {
            *rejected += 1;
        }
    }
}

/// The next input at or after `after` (strictly after with `strict`), GNSS in outages
/// skipped and counted.
fn next_input<G>(
    inputs: &mut G,
    after: f64,
    strict: bool,
    plan: &RunPlan,
    summary: &mut RunSummary,
) -> Result<Option<Aiding>, EngineError>
where
    G: Iterator<Item = Result<Aiding, IoError>>,
{
    for input in inputs.by_ref() {
        let input = input?;
        let t = input.time();
        if t < after || (strict && t == after) {
            continue;
        }
        if input.is_gnss() && plan.in_outage(input.time()) {
            summary.gnss_in_outage += 1;
            continue;
        }
        return Ok(Some(input));
    }
    Ok(None)
}

/// Runs the loop over IMU samples and GNSS position fixes (see [`integrate_aided`]).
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
    let inputs = gnss.into_iter().map(|f| f.map(Aiding::Position));
    integrate_aided(make, imu, inputs, plan, sink)
}

/// Runs the loop. `make` builds the engine at the time of the first IMU sample at or after
/// the start; the solution is reported at that time and after every later sample. The
/// aiding inputs (GNSS and sensors, merged in time order; times after the start must
/// increase, equal times are taken in stream order) update at their own times; GNSS inputs
/// in an outage window are skipped.
pub fn integrate_aided<I, G, S>(
    make: impl FnOnce(f64) -> Result<AnyEngine, EngineError>,
    imu: I,
    inputs: G,
    plan: &RunPlan,
    sink: &mut S,
) -> Result<(AnyEngine, RunSummary), EngineError>
where
    I: IntoIterator<Item = Result<ImuIncrement, IoError>>,
    G: IntoIterator<Item = Result<Aiding, IoError>>,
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
    let mut inputs = inputs.into_iter();
    let mut next = next_input(&mut inputs, t0, true, plan, &mut summary)?;
    let mut outcomes = Vec::new();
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
        while let Some(input) = next.take_if(|a| a.time() <= s.time) {
            let time = input.time();
            let upto = (time - t_prev) / dt;
            if time > engine.time() {
                let part = upto - used;
                engine.propagate(time, &(s.delta_angle * part), &(s.delta_velocity * part))?;
                summary.imu_samples += u64::from(used == 0.0);
                used = upto;
            }
            outcomes.clear();
            engine.update_aiding(&input, &mut outcomes)?;
            for o in &outcomes {
                summary.count(o);
                sink.aid(o)?;
            }
            next = next_input(&mut inputs, time, false, plan, &mut summary)?;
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
