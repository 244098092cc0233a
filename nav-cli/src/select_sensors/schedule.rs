//! `nav select-sensors --model ins15 --trajectory turns --budget K`: the selection over an
//! INS candidate schedule ([`Schedule`]), its certificate (bound and gap) and the
//! observability rank of the chosen schedule, against the whole candidate set and against
//! GNSS position alone at every candidate epoch.

use super::ins::{AidKind, Schedule};
use crate::error::CliError;
use crate::observability::{InsModel, TrajectoryKind};
use estimation_core::convex::selection::{
    Criterion, RelaxationMethod, Selection, SelectionProblem, select,
};
use estimation_core::observability::{NamedDirection, Tolerance};
use serde_json::{Value, json};
use std::fmt;

/// What to select: the case, the candidate spacing, the budget and the criterion.
#[derive(Debug, Clone, Copy)]
pub struct ScheduleRequest {
    /// The error model.
    pub model: InsModel,
    /// The trajectory.
    pub trajectory: TrajectoryKind,
    /// Transition interval \[s\].
    pub interval: f64,
    /// Candidate epoch spacing \[s\] (a multiple of `interval`).
    pub every: f64,
    /// How many aid measurements to choose.
    pub budget: usize,
    /// The score.
    pub criterion: Criterion,
    /// The relaxation solver.
    pub method: RelaxationMethod,
    /// Rank tolerance of the observability check.
    pub tolerance: Tolerance,
}

/// The result: the selection, its certificate and the observability it gives.
#[derive(Debug, Clone)]
pub struct ScheduleSelection {
    /// The request.
    pub request: ScheduleRequest,
    /// The candidates.
    pub schedule: Schedule,
    /// The selection (chosen candidate indices, score, relaxation bound).
    pub selection: Selection,
    /// Rank of the chosen schedule's stacked rows.
    pub rank: usize,
    /// Its unobservable directions (prior-scaled states).
    pub unobservable: Vec<NamedDirection>,
    /// Rank with every candidate.
    pub all_rank: usize,
    /// Rank with GNSS position at every candidate epoch (and nothing else).
    pub position_only_rank: usize,
}

/// Runs the selection of `request`.
pub fn select_schedule(request: ScheduleRequest) -> Result<ScheduleSelection, CliError> {
    let r = request;
    let schedule = Schedule::new(r.model, r.trajectory, r.interval, r.every)?;
    let m = schedule.candidates.len();
    if r.budget == 0 || r.budget > m {
        return Err(CliError::Option {
            option: "--budget",
            reason: format!("{}: must be between 1 and the {m} candidates", r.budget),
        });
    }
    let convex = |source| CliError::Convex {
        command: "select-sensors",
        source,
    };
    let problem = SelectionProblem::new(
        &schedule.scaled_prior(),
        &schedule.selection_candidates(),
        r.budget,
    )
    .map_err(convex)?;
    let selection = select(&problem, r.criterion, r.method).map_err(convex)?;
    let report = schedule.observability(&selection.chosen, r.tolerance)?;
    let all: Vec<usize> = (0..m).collect();
    let all_rank = schedule.observability(&all, r.tolerance)?.rank();
    let position = schedule.of_kind(AidKind::GnssPosition);
    let position_only_rank = schedule.observability(&position, r.tolerance)?.rank();
    Ok(ScheduleSelection {
        request,
        rank: report.rank(),
        unobservable: report.unobservable,
        schedule,
        selection,
        all_rank,
        position_only_rank,
    })
}

impl ScheduleSelection {
    /// The chosen aid measurements `(aid, time)`, in time order.
    pub fn chosen(&self) -> Vec<(AidKind, f64)> {
        self.selection
            .chosen
            .iter()
            .map(|&i| {
                let c = &self.schedule.candidates[i];
                (c.aid, c.time)
            })
            .collect()
    }

    /// How many of each aid were chosen, in [`AidKind::ALL`] order.
    pub fn per_aid(&self) -> Vec<(AidKind, usize)> {
        let chosen = self.chosen();
        AidKind::ALL
            .iter()
            .map(|&a| (a, chosen.iter().filter(|(b, _)| *b == a).count()))
            .collect()
    }

    /// The state dimension.
    pub fn states(&self) -> usize {
        self.schedule.case.layout.dim()
    }

    /// The result as one JSON object (format in `book/src/convex-tools.md`).
    pub fn to_json(&self) -> Value {
        let s = &self.selection;
        let per_aid: serde_json::Map<String, Value> = self
            .per_aid()
            .into_iter()
            .map(|(a, k)| (a.name().to_string(), json!(k)))
            .collect();
        json!({
            "model": format!("{:?}", self.request.model).to_lowercase(),
            "trajectory": format!("{:?}", self.request.trajectory).to_lowercase(),
            "interval_s": self.request.interval,
            "every_s": self.request.every,
            "candidates": self.schedule.candidates.len(),
            "budget": self.request.budget,
            "chosen": self.chosen().iter().map(|(a, t)| json!({"aid": a.name(), "time_s": t})).collect::<Vec<_>>(),
            "per_aid": per_aid,
            "score": s.score,
            "rounded_score": s.rounded_score,
            "swaps": s.swaps,
            "bound": s.relaxation.bound,
            "gap": s.gap(),
            "states": self.states(),
            "rank": self.rank,
            "observable": self.rank == self.states(),
            "unobservable": self.unobservable.iter().map(|d| d.to_string()).collect::<Vec<_>>(),
            "rank_all_candidates": self.all_rank,
            "rank_gnss_position_only": self.position_only_rank,
        })
    }
}

impl fmt::Display for ScheduleSelection {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let r = &self.request;
        let s = &self.selection;
        writeln!(
            f,
            "{:?} along {:?}: {} candidates (every {} s), budget {}, {:?}",
            r.model,
            r.trajectory,
            self.schedule.candidates.len(),
            r.every,
            r.budget,
            r.criterion
        )?;
        for (a, t) in self.chosen() {
            writeln!(f, "  t = {t:>6.1} s  {}", a.name())?;
        }
        let counts: Vec<String> = self
            .per_aid()
            .iter()
            .map(|(a, k)| format!("{} {k}", a.name()))
            .collect();
        writeln!(f, "per aid: {}", counts.join(", "))?;
        writeln!(
            f,
            "score {:.6}  rounded {:.6}  bound {:.6}  gap {:.3e}  ({} swaps)",
            s.score,
            s.rounded_score,
            s.relaxation.bound,
            s.gap(),
            s.swaps
        )?;
        writeln!(
            f,
            "observability rank {} of {} (all candidates {}, GNSS position only {})",
            self.rank,
            self.states(),
            self.all_rank,
            self.position_only_rank
        )?;
        for d in &self.unobservable {
            writeln!(f, "  unobservable: {d}")?;
        }
        Ok(())
    }
}
