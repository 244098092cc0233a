//! The streaming loop: IMU samples and the sensors' readings in time order through the
//! engine, one sample in memory at a time.
//!
//! A reading between two IMU samples splits the later sample's increments linearly at the
//! reading's time (as KF-GINS does), so the update happens at the reading's own time;
//! readings of equal time update in sensor order. Constraints (NHC, ZUPT) apply after the
//! IMU sample at which they fall due. GNSS readings inside a configured outage window are
//! skipped.

use super::any::AnyEngine;
use super::error::EngineError;
use super::sensor::Due;
use super::settings::RunStart;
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
    /// What an IMU gap is.
    pub imu_gap: ImuGapPolicy,
}

/// An IMU gap — a sample interval longer than `max_gap_s` — is an error naming it, or is
/// bridged: over the gap the body is taken to keep its velocity and attitude
/// ([`Engine::coast`](super::Engine::coast); the sample after the gap is not used, its
/// increments cover an unknown part of the gap), and the velocity and attitude variances
/// grow by `(accel_sigma T)²` and `(gyro_sigma T)²` for the motion the bridge does not
/// know. Every bridged gap is in the run summary, with its time and length.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ImuGapPolicy {
    /// The longest interval that is not a gap \[s\] (`None`: five nominal intervals).
    pub max_gap_s: Option<f64>,
    /// How a gap is bridged (`None`: a gap is an error).
    pub bridge: Option<GapBridge>,
}

/// The uncertainty a bridged IMU gap adds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GapBridge {
    /// Standard deviation of the specific force's change over a gap, each axis \[m/s²\].
    pub accel_sigma: f64,
    /// Standard deviation of the angular rate's change over a gap, each axis \[rad/s\].
    pub gyro_sigma: f64,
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

/// IMU sample intervals after the start over which the IMU rate is measured.
pub const RATE_SAMPLES: usize = 100;

/// Counts of what happened.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RunSummary {
    /// The IMU rate measured at the start \[Hz\].
    pub imu_rate_hz: f64,
    /// IMU samples mechanized.
    pub imu_samples: u64,
    /// GNSS readings skipped for a configured outage.
    pub gnss_in_outage: u64,
    /// Updates of each aid, by outcome name, in sensor order.
    pub aids: Vec<(&'static str, AidCount)>,
    /// The IMU gaps bridged: the time of the sample after each \[s of week\] and its
    /// length \[s\].
    pub imu_gaps: Vec<(f64, f64)>,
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
    /// A summary with a zero count for each outcome name.
    pub fn new(names: impl IntoIterator<Item = &'static str>) -> Self {
        let mut s = Self::default();
        for name in names {
            if !s.aids.iter().any(|(n, _)| *n == name) {
                s.aids.push((name, AidCount::default()));
            }
        }
        s
    }

    /// The count of the outcomes named `name` (zero if none).
    pub fn aid(&self, name: &str) -> AidCount {
        self.aids
            .iter()
            .find(|(n, _)| *n == name)
            .map_or_else(AidCount::default, |(_, c)| *c)
    }

    fn count(&mut self, o: &AidOutcome) {
        let k = match self.aids.iter().position(|(n, _)| *n == o.aid) {
            Some(k) => k,
            None => {
                self.aids.push((o.aid, AidCount::default()));
                self.aids.len() - 1
            }
        };
        let c = &mut self.aids[k].1;
        if o.accepted {
            c.accepted += 1;
        } else {
            c.rejected += 1;
        }
    }
}

/// Readings before this are stale: dropped unused.
#[derive(Debug, Clone, Copy)]
struct Floor {
    time: f64,
    /// Whether a reading at `time` itself is stale (at the start: the state is the start).
    strict: bool,
}

impl Floor {
    fn stale(&self, t: f64) -> bool {
        t < self.time || (self.strict && t == self.time)
    }
}

/// The sensor with the earliest reading due at or before `until` (ties: the first
/// sensor), stale readings and GNSS readings in outages dropped on the way.
fn next_reading(
    engine: &mut AnyEngine<'_>,
    until: f64,
    floor: Floor,
    plan: &RunPlan,
    summary: &mut RunSummary,
) -> Result<Option<(usize, f64)>, EngineError> {
    let mut best: Option<(usize, f64)> = None;
    for k in 0..engine.sensor_count() {
        while let Some(Due::At(t)) = engine.due(k)? {
            if floor.stale(t) {
                engine.skip(k);
                continue;
            }
            if engine.is_gnss(k) && plan.in_outage(t) {
                summary.gnss_in_outage += 1;
                engine.skip(k);
                continue;
            }
            if best.is_none_or(|(_, b)| t < b) {
                best = Some((k, t));
            }
            break;
        }
    }
    Ok(best.filter(|&(_, t)| t <= until))
}

/// Runs the loop. `make` builds the engine (with its sensors) at the time of the first IMU
/// sample at or after the start, told the IMU rate measured over the next
/// [`RATE_SAMPLES`] intervals; the solution is reported at that time and after every later
/// sample. The sensors' readings after the start update at their own times (each
/// sensor's times must increase; readings before the last update are dropped); GNSS
/// readings in an outage window are skipped.
pub fn integrate<'s, I, S>(
    make: impl FnOnce(RunStart) -> Result<AnyEngine<'s>, EngineError>,
    imu: I,
    plan: &RunPlan,
    sink: &mut S,
) -> Result<(AnyEngine<'s>, RunSummary), EngineError>
where
    I: IntoIterator<Item = Result<ImuIncrement, IoError>>,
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
    // the IMU rate from the sample intervals after the start (read ahead, then replayed)
    let mut ahead = Vec::with_capacity(RATE_SAMPLES);
    for sample in imu.by_ref().take(RATE_SAMPLES) {
        ahead.push(sample?);
    }
    let times: Vec<f64> = std::iter::once(t0)
        .chain(ahead.iter().map(|s| s.time))
        .collect();
    let start = RunStart {
        time: t0,
        imu_rate_hz: RunStart::measured_rate(&times),
    };
    let mut engine = make(start)?;
    let mut summary = RunSummary::new(engine.outcome_names());
    summary.imu_rate_hz = start.imu_rate_hz;
    sink.epoch(&engine.solution())?;
    let mut floor = Floor {
        time: t0,
        strict: true,
    };
    let nominal = 1.0 / start.imu_rate_hz;
    let max_gap = plan.imu_gap.max_gap_s.unwrap_or(if nominal.is_finite() {
        5.0 * nominal
    } else {
        f64::INFINITY
    });
    let mut outcomes = Vec::new();
    let report = |outcomes: &[AidOutcome], summary: &mut RunSummary, sink: &mut S| {
        for o in outcomes {
            summary.count(o);
            sink.aid(o)?;
        }
        Ok::<(), EngineError>(())
    };
    for sample in ahead.into_iter().map(Ok).chain(imu) {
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
        let gap = dt > max_gap;
        if gap {
            let Some(bridge) = plan.imu_gap.bridge else {
                return Err(EngineError::ImuGap {
                    time: s.time,
                    previous: t_prev,
                    max: max_gap,
                });
            };
            engine.inflate(
                (bridge.accel_sigma * dt).powi(2),
                (bridge.gyro_sigma * dt).powi(2),
            )?;
            summary.imu_gaps.push((s.time, dt));
        }
        let mut used = 0.0;
        while let Some((k, time)) = next_reading(&mut engine, s.time, floor, plan, &mut summary)? {
            let upto = (time - t_prev) / dt;
            if time > engine.time() && gap {
                engine.coast(time)?;
                summary.imu_samples += u64::from(used == 0.0);
                used = upto;
            } else if time > engine.time() {
                let part = upto - used;
                engine.propagate(time, &(s.delta_angle * part), &(s.delta_velocity * part))?;
                summary.imu_samples += u64::from(used == 0.0);
                used = upto;
            }
            outcomes.clear();
            engine.update(k, &mut outcomes)?;
            report(&outcomes, &mut summary, sink)?;
            floor = Floor {
                time,
                strict: false,
            };
        }
        if s.time > engine.time() && gap {
            engine.coast(s.time)?;
            summary.imu_samples += u64::from(used == 0.0);
        } else if s.time > engine.time() {
            let part = 1.0 - used;
            engine.propagate(s.time, &(s.delta_angle * part), &(s.delta_velocity * part))?;
            summary.imu_samples += u64::from(used == 0.0);
        }
        let t = engine.time();
        for k in 0..engine.sensor_count() {
            if let Some(Due::Epoch(due)) = engine.due(k)?
                && t >= due
            {
                outcomes.clear();
                engine.update(k, &mut outcomes)?;
                report(&outcomes, &mut summary, sink)?;
            }
        }
        sink.epoch(&engine.solution())?;
    }
    Ok((engine, summary))
}
