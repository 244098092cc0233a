//! The solution epochs the evaluation needs, kept while the run writes them: the first and
//! last epoch and the two epochs around every reference time. [`evaluate`](super::evaluate)
//! interpolates each reference epoch between the solution epochs just before and at or
//! after it, so on these epochs it gives exactly the figures of the whole solution file,
//! without reading the file back; memory is bounded by the reference (two epochs each).

use super::protocol::SolutionEpoch;
use crate::io::kfgins_nav::NavRecord;
use nalgebra::Vector3;

/// Collects the evaluation's solution epochs from a stream of records.
#[derive(Debug, Clone, PartialEq)]
pub struct EvaluationTap {
    reference_times: Vec<f64>,
    next: usize,
    last: Option<(SolutionEpoch, bool)>,
    kept: Vec<SolutionEpoch>,
    count: usize,
}

impl EvaluationTap {
    /// A tap for the reference epochs at `reference_times` (ascending).
    pub fn new(reference_times: Vec<f64>) -> Self {
        let capacity = 2 * reference_times.len() + 2;
        Self {
            reference_times,
            next: 0,
            last: None,
            kept: Vec::with_capacity(capacity),
            count: 0,
        }
    }

    fn skip_reached(&mut self, time: f64) -> bool {
        let start = self.next;
        while self
            .reference_times
            .get(self.next)
            .is_some_and(|&t| t <= time)
        {
            self.next += 1;
        }
        self.next > start
    }

    /// Sees the next solution epoch (times increasing) and its position σ north, east,
    /// down, if known.
    pub fn record(&mut self, r: &NavRecord, sigma_ned: Option<Vector3<f64>>) {
        let epoch = SolutionEpoch {
            record: *r,
            sigma_ned,
        };
        self.count += 1;
        let keep = match self.last {
            None => {
                self.skip_reached(r.time);
                true
            }
            Some((previous, previous_kept)) => {
                let bracket = self.skip_reached(r.time);
                if bracket && !previous_kept {
                    self.kept.push(previous);
                }
                bracket
            }
        };
        if keep {
            self.kept.push(epoch);
        }
        self.last = Some((epoch, keep));
    }

    /// Number of epochs seen.
    pub fn count(&self) -> usize {
        self.count
    }

    /// The kept epochs, in time order, the last epoch included.
    pub fn into_records(mut self) -> Vec<SolutionEpoch> {
        if let Some((last, false)) = self.last {
            self.kept.push(last);
        }
        self.kept
    }
}
