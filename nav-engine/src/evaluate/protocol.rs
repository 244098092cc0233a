//! The figures of the protocol: errors at reference epochs, RMS, maxima, outages.

use ins_models::earth::{meridian_radius, prime_vertical_radius};
use nalgebra::Vector3;
use serde::Serialize;

use super::antenna::{AntennaEpoch, antenna_position};
use super::{EvaluationError, Outages, Reference, TIME_TOLERANCE};
use crate::io::IoError;
use crate::io::kfgins_nav::NavRecord;

/// Settings of the protocol.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EvaluationConfig {
    /// Antenna lever arm in the vehicle frame (forward-right-down) \[m\].
    pub lever_arm: Vector3<f64>,
    /// Epochs earlier than this after the first reference epoch are left out of the
    /// all-epoch figures \[s\].
    pub skip: f64,
}

impl Default for EvaluationConfig {
    /// drive_0708: lever arm \[0, −0.05, 0\] m, skip 100 s.
    fn default() -> Self {
        Self {
            lever_arm: Vector3::new(0.0, -0.05, 0.0),
            skip: 100.0,
        }
    }
}

/// RMS and maxima of a set of epoch errors.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ErrorSummary {
    /// Number of epochs.
    pub n: usize,
    /// RMS horizontal error \[m\].
    #[serde(rename = "rmsH")]
    pub rms_h: f64,
    /// Maximum horizontal error \[m\].
    #[serde(rename = "maxH")]
    pub max_h: f64,
    /// RMS vertical error \[m\].
    #[serde(rename = "rmsV")]
    pub rms_v: f64,
    /// Maximum vertical error \[m\].
    #[serde(rename = "maxV")]
    pub max_v: f64,
    /// RMS of the 3-D velocity error \[m/s\], when the reference has velocity.
    #[serde(rename = "rmsVel3")]
    pub rms_vel3: Option<f64>,
    /// Share of the epochs whose north and east errors are both inside their 3σ, when the
    /// solution carries σ.
    #[serde(rename = "inside3sigmaH")]
    pub inside_3sigma_h: Option<f64>,
}

/// One outage window's figures.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct OutageResult {
    /// Index of the window.
    pub k: usize,
    /// Start, seconds after the first reference epoch.
    pub start: f64,
    /// Number of reference epochs inside.
    pub n: usize,
    /// Maximum horizontal error inside \[m\].
    #[serde(rename = "maxH")]
    pub max_h: f64,
    /// Maximum vertical error inside \[m\].
    #[serde(rename = "maxV")]
    pub max_v: f64,
    /// Horizontal error at the last epoch inside \[m\].
    #[serde(rename = "endH")]
    pub end_h: f64,
    /// Distance travelled inside, Σ |v_H| Δt over the reference epochs with Δt the GNSS
    /// interval \[m\] (when the reference has velocity).
    pub dist: Option<f64>,
    /// The largest horizontal error in units of its 3σ, `max(|e_N|/3σ_N, |e_E|/3σ_E)` over
    /// the epochs inside (≤ 1: every epoch inside its band), when the solution carries σ.
    #[serde(rename = "maxH_over_3sigma")]
    pub max_h_over_3sigma: Option<f64>,
    /// Share of the epochs inside whose north and east errors are both inside their 3σ.
    #[serde(rename = "inside3sigmaH")]
    pub inside_3sigma_h: Option<f64>,
}

/// Figures over a set of outages.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct OutageSummary {
    /// Number of outages with at least one reference epoch.
    pub n: usize,
    /// RMS over outages of the per-outage maximum horizontal error \[m\].
    #[serde(rename = "rms_of_maxH")]
    pub rms_of_max_h: f64,
    /// Largest per-outage maximum horizontal error \[m\].
    #[serde(rename = "max_maxH")]
    pub max_max_h: f64,
    /// RMS over outages of the per-outage maximum vertical error \[m\].
    #[serde(rename = "rms_of_maxV")]
    pub rms_of_max_v: f64,
    /// Largest per-outage maximum vertical error \[m\].
    #[serde(rename = "max_maxV")]
    pub max_max_v: f64,
    /// RMS horizontal error over all in-outage epochs \[m\].
    #[serde(rename = "rmsH_in")]
    pub rms_h_in: f64,
    /// RMS vertical error over all in-outage epochs \[m\].
    #[serde(rename = "rmsV_in")]
    pub rms_v_in: f64,
    /// RMS 3-D velocity error over all in-outage epochs \[m/s\].
    #[serde(rename = "rmsVel3_in")]
    pub rms_vel3_in: Option<f64>,
    /// Share of all in-outage epochs inside the horizontal 3σ (see
    /// [`OutageResult::inside_3sigma_h`]).
    #[serde(rename = "inside3sigmaH_in")]
    pub inside_3sigma_h_in: Option<f64>,
    /// The largest per-outage [`OutageResult::max_h_over_3sigma`].
    #[serde(rename = "max_maxH_over_3sigma")]
    pub max_h_over_3sigma: Option<f64>,
}

/// The result of an evaluation (the layout of `eval_outage.json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Evaluation {
    /// Number of solution epochs read.
    pub n_nav_epochs: usize,
    /// Number of reference epochs inside the solution's span.
    pub n_eval_gnss: usize,
    /// All epochs from the skip on.
    #[serde(rename = "all_after100s")]
    pub all_after_skip: ErrorSummary,
    /// All outages (when windows were given).
    pub outages_all: Option<OutageSummary>,
    /// All outages but the first.
    pub outages_excl_first: Option<OutageSummary>,
    /// Each outage.
    pub per_outage: Vec<OutageResult>,
    /// Epochs from the skip on that are outside every outage.
    #[serde(rename = "gnss_on_after100s")]
    pub gnss_on_after_skip: Option<ErrorSummary>,
}

/// A solution epoch with, where the solution has them, its position standard deviations
/// north, east, down \[m\] (those of the IMU, taken for the antenna's).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolutionEpoch {
    /// The navigation record.
    pub record: NavRecord,
    /// Position σ north, east, down \[m\].
    pub sigma_ned: Option<Vector3<f64>>,
}

impl From<NavRecord> for SolutionEpoch {
    fn from(record: NavRecord) -> Self {
        Self {
            record,
            sigma_ned: None,
        }
    }
}

impl Evaluation {
    /// The evaluation as JSON in the layout of `eval_outage.json`, with the all-epoch keys
    /// named after the skip actually used (`all_after100s` for 100 s, `all_after30s` for
    /// 30 s, …).
    pub fn to_json(&self, skip: f64) -> serde_json::Value {
        let mut v = serde_json::to_value(self).unwrap_or(serde_json::Value::Null);
        let seconds = if skip.fract() == 0.0 {
            format!("{skip:.0}")
        } else {
            format!("{skip}")
        };
        if let Some(map) = v.as_object_mut() {
            for key in ["all_after", "gnss_on_after"] {
                if let Some(value) = map.remove(&format!("{key}100s")) {
                    map.insert(format!("{key}{seconds}s"), value);
                }
            }
        }
        v
    }
}

/// The error at one reference epoch.
#[derive(Debug, Clone, Copy, PartialEq)]
struct EpochError {
    time: f64,
    h: f64,
    v: f64,
    vel3: Option<f64>,
    speed_h: Option<f64>,
    /// `max(|e_N|/3σ_N, |e_E|/3σ_E)`.
    over_3sigma_h: Option<f64>,
}

fn lerp(a: f64, b: f64, u: f64) -> f64 {
    a + (b - a) * u
}

fn error_at(
    (a, sa): &(AntennaEpoch, Option<Vector3<f64>>),
    (b, sb): &(AntennaEpoch, Option<Vector3<f64>>),
    r: &super::ReferenceEpoch,
) -> EpochError {
    let u = if b.time > a.time {
        (r.time - a.time) / (b.time - a.time)
    } else {
        0.0
    };
    let lat = lerp(a.latitude, b.latitude, u);
    let lon = lerp(a.longitude, b.longitude, u);
    let h = lerp(a.height, b.height, u);
    let vel = a.velocity_ned + (b.velocity_ned - a.velocity_ned) * u;
    let m = meridian_radius(r.latitude);
    let n = prime_vertical_radius(r.latitude);
    let d_north = (lat - r.latitude) * (m + r.height);
    let d_east = (lon - r.longitude) * (n + r.height) * r.latitude.cos();
    let d_down = -(h - r.height);
    let sigma = sa.zip(*sb).map(|(sa, sb)| sa + (sb - sa) * u);
    EpochError {
        time: r.time,
        h: d_north.hypot(d_east),
        v: d_down.abs(),
        vel3: r.velocity_ned.map(|v| (vel - v).norm()),
        speed_h: r.velocity_ned.map(|v| v.x.hypot(v.y)),
        over_3sigma_h: sigma
            .map(|s| (d_north.abs() / (3.0 * s[0])).max(d_east.abs() / (3.0 * s[1]))),
    }
}

fn rms(values: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = values.fold((0.0, 0_usize), |(s, n), x| (s + x * x, n + 1));
    if n == 0 {
        f64::NAN
    } else {
        (sum / n as f64).sqrt()
    }
}

/// Every epoch's error over its 3σ (`None` if any lacks σ, or there are none).
fn ratios(errors: &[EpochError]) -> Option<Vec<f64>> {
    let ratios: Option<Vec<f64>> = errors.iter().map(|e| e.over_3sigma_h).collect();
    ratios.filter(|r| !r.is_empty())
}

/// Share of the epochs inside the horizontal 3σ.
fn inside_3sigma(errors: &[EpochError]) -> Option<f64> {
    let r = ratios(errors)?;
    Some(r.iter().filter(|&&x| x <= 1.0).count() as f64 / r.len() as f64)
}

/// The largest ratio of the epochs' errors to their 3σ.
fn max_over_3sigma(errors: &[EpochError]) -> Option<f64> {
    Some(ratios(errors)?.into_iter().fold(f64::NAN, f64::max))
}

fn summary(errors: &[EpochError]) -> ErrorSummary {
    let vel = errors.iter().all(|e| e.vel3.is_some()) && !errors.is_empty();
    ErrorSummary {
        n: errors.len(),
        rms_h: rms(errors.iter().map(|e| e.h)),
        max_h: errors.iter().map(|e| e.h).fold(f64::NAN, f64::max),
        rms_v: rms(errors.iter().map(|e| e.v)),
        max_v: errors.iter().map(|e| e.v).fold(f64::NAN, f64::max),
        rms_vel3: vel.then(|| rms(errors.iter().filter_map(|e| e.vel3))),
        inside_3sigma_h: inside_3sigma(errors),
    }
}

fn outage_summary(results: &[OutageResult], inside: &[EpochError]) -> OutageSummary {
    let vel = inside.iter().all(|e| e.vel3.is_some()) && !inside.is_empty();
    OutageSummary {
        n: results.len(),
        rms_of_max_h: rms(results.iter().map(|o| o.max_h)),
        max_max_h: results.iter().map(|o| o.max_h).fold(f64::NAN, f64::max),
        rms_of_max_v: rms(results.iter().map(|o| o.max_v)),
        max_max_v: results.iter().map(|o| o.max_v).fold(f64::NAN, f64::max),
        rms_h_in: rms(inside.iter().map(|e| e.h)),
        rms_v_in: rms(inside.iter().map(|e| e.v)),
        rms_vel3_in: vel.then(|| rms(inside.iter().filter_map(|e| e.vel3))),
        inside_3sigma_h_in: inside_3sigma(inside),
        max_h_over_3sigma: results
            .iter()
            .map(|o| o.max_h_over_3sigma)
            .collect::<Option<Vec<f64>>>()
            .map(|v| v.into_iter().fold(f64::NAN, f64::max)),
    }
}

fn in_window(t: f64, (start, end): (f64, f64)) -> bool {
    t >= start - TIME_TOLERANCE && t < end - TIME_TOLERANCE
}

/// Evaluates a solution (streamed: one solution epoch is kept at a time) against a reference.
///
/// Reference epochs outside the solution's span are not evaluated. The solution's times must
/// increase (the readers check it).
///
/// The solution's epochs are navigation records, or [`SolutionEpoch`]s that carry the
/// position σ as well; with σ the figures include the share of reference epochs inside the
/// horizontal 3σ and each outage's largest error in units of its 3σ.
pub fn evaluate<I, E>(
    solution: I,
    reference: &Reference,
    outages: Option<&Outages>,
    config: &EvaluationConfig,
) -> Result<Evaluation, EvaluationError>
where
    I: IntoIterator<Item = Result<E, IoError>>,
    E: Into<SolutionEpoch>,
{
    let mut errors: Vec<EpochError> = Vec::with_capacity(reference.epochs.len());
    let mut refs = reference.epochs.iter().peekable();
    let mut previous: Option<(AntennaEpoch, Option<Vector3<f64>>)> = None;
    let mut first_time = None;
    let mut n_nav = 0_usize;
    for epoch in solution {
        let epoch: SolutionEpoch = epoch?.into();
        let current = (
            antenna_position(&epoch.record, &config.lever_arm),
            epoch.sigma_ned,
        );
        let time = current.0.time;
        n_nav += 1;
        first_time.get_or_insert(time);
        // Reference epochs before the solution starts are not evaluated.
        while let Some(r) = refs.peek() {
            if previous.is_none() && r.time < time {
                refs.next();
            } else {
                break;
            }
        }
        if let Some(p) = previous {
            while let Some(r) = refs.peek() {
                if r.time <= time {
                    errors.push(error_at(&p, &current, r));
                    refs.next();
                } else {
                    break;
                }
            }
        } else {
            // An epoch at exactly the first solution time.
            while let Some(r) = refs.peek() {
                if r.time == time {
                    errors.push(error_at(&current, &current, r));
                    refs.next();
                } else {
                    break;
                }
            }
        }
        previous = Some(current);
    }
    let (Some(first), Some(last)) = (first_time, previous) else {
        return Err(EvaluationError::TooShort);
    };
    if n_nav < 2 {
        return Err(EvaluationError::TooShort);
    }
    let origin = reference.first_time;
    let after: Vec<EpochError> = errors
        .iter()
        .copied()
        .filter(|e| e.time - origin >= config.skip - TIME_TOLERANCE)
        .collect();
    if after.is_empty() {
        return Err(EvaluationError::NoOverlap {
            first,
            last: last.0.time,
        });
    }
    let mut per_outage = Vec::new();
    let mut inside_by_outage: Vec<Vec<EpochError>> = Vec::new();
    let mut gnss_on = Vec::new();
    if let Some(outages) = outages {
        for (k, &window) in outages.windows.iter().enumerate() {
            let inside: Vec<EpochError> = errors
                .iter()
                .copied()
                .filter(|e| in_window(e.time, window))
                .collect();
            let Some(end) = inside.last() else { continue };
            let dist = inside
                .iter()
                .map(|e| e.speed_h.map(|s| s * reference.interval))
                .sum::<Option<f64>>();
            per_outage.push(OutageResult {
                k,
                start: window.0 - origin,
                n: inside.len(),
                max_h: inside.iter().map(|e| e.h).fold(f64::NAN, f64::max),
                max_v: inside.iter().map(|e| e.v).fold(f64::NAN, f64::max),
                end_h: end.h,
                dist,
                max_h_over_3sigma: max_over_3sigma(&inside),
                inside_3sigma_h: inside_3sigma(&inside),
            });
            inside_by_outage.push(inside);
        }
        gnss_on = after
            .iter()
            .copied()
            .filter(|e| !outages.windows.iter().any(|&w| in_window(e.time, w)))
            .collect();
    }
    let inside_all = inside_by_outage.concat();
    let later = per_outage.get(1..).unwrap_or(&[]);
    let inside_later = inside_by_outage.get(1..).unwrap_or(&[]).concat();
    Ok(Evaluation {
        n_nav_epochs: n_nav,
        n_eval_gnss: errors.len(),
        all_after_skip: summary(&after),
        outages_all: (!per_outage.is_empty()).then(|| outage_summary(&per_outage, &inside_all)),
        outages_excl_first: (!later.is_empty()).then(|| outage_summary(later, &inside_later)),
        per_outage,
        gnss_on_after_skip: outages.map(|_| summary(&gnss_on)),
    })
}
