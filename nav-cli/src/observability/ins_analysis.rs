//! The analysis of an INS case: the whole run as a time-varying system, the rank along the
//! trajectory, the piecewise-constant legs through the stripped observability matrix, and
//! the degree of observability two ways (singular values, filter variance ratio).

use super::ins::{InsCase, leg_name};
use super::json::{direction, finite_or_null, report};
use super::{ObservabilityCliError, Scale};
use clap::ValueEnum;
use estimation_core::observability::{
    Analyzer, FilterObservability, NamedDirection, ObservabilityReport, StateScaling, Tolerance,
    TrajectoryObservability, filter_observability, stripped_observability_matrix,
    stripping_condition, total_observability_matrix,
};
use serde_json::{Value, json};

/// The stripped and total observability matrices of the legs up to one leg.
#[derive(Debug, Clone)]
pub struct LegRank {
    /// Leg kind (`static`, `accelerate`, …).
    pub kind: &'static str,
    /// Start time \[s\].
    pub start: f64,
    /// Duration \[s\].
    pub duration: f64,
    /// Rank of the stripped matrix `[𝒪_1; …; 𝒪_j]` of the legs so far.
    pub stripped_rank: usize,
    /// Rank of the total matrix of the legs so far.
    pub total_rank: usize,
    /// Unobservable directions of the stripped matrix of the legs so far.
    pub unobservable: Vec<NamedDirection>,
    /// Dimension of this leg's own unobservable subspace.
    pub own_null_dimension: usize,
    /// `‖(Φ_j − I) N_j‖` relative: the premise of the stripping theorem (0: holds).
    pub premise_residual: f64,
}

/// A change of the rank along the trajectory.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RankChange {
    /// Epoch index.
    pub epoch: usize,
    /// Epoch time \[s\].
    pub time: f64,
    /// The new rank of the window `0 … epoch`.
    pub rank: usize,
    /// The leg the epoch lies in.
    pub leg: usize,
}

/// Everything `nav observability --model …` reports.
#[derive(Debug, Clone)]
pub struct InsAnalysis {
    /// The case.
    pub case: InsCase,
    /// Rank along the trajectory and the whole-run report.
    pub trajectory: TrajectoryObservability,
    /// Where the rank changed.
    pub rank_changes: Vec<RankChange>,
    /// Piecewise-constant analysis, one entry per leg (cumulative).
    pub legs: Vec<LegRank>,
    /// The filter run (posterior over open-loop variance).
    pub filter: FilterObservability,
}

/// Analyses `case` in the units of `scale` with `tolerance`.
pub fn analyze(
    case: &InsCase,
    scale: Scale,
    tolerance: Tolerance,
) -> Result<InsAnalysis, ObservabilityCliError> {
    let scaling = match scale {
        Scale::Prior => StateScaling::from_prior_covariance(&case.p0)?,
        Scale::None => StateScaling::none(),
    };
    let analyzer = Analyzer::new(case.layout.clone())
        .with_scaling(scaling)?
        .with_tolerance(tolerance)?;
    let trajectory = analyzer.along_trajectory(&case.epochs, 1)?;
    let rank_changes = trajectory
        .rank_changes()
        .into_iter()
        .map(|(epoch, rank)| RankChange {
            epoch,
            time: case.times[epoch],
            rank,
            leg: case.leg_of_epoch[epoch],
        })
        .collect();
    let premise = stripping_condition(&case.segments, tolerance)?;
    let mut legs = Vec::with_capacity(case.legs.len());
    let mut start = 0.0;
    for (j, leg) in case.legs.iter().enumerate() {
        let (kind, duration) = leg_name(leg);
        let stripped: ObservabilityReport =
            analyzer.analyze_matrix(&stripped_observability_matrix(&case.segments[..=j])?)?;
        let total = analyzer.analyze_matrix(&total_observability_matrix(&case.segments[..=j])?)?;
        legs.push(LegRank {
            kind,
            start,
            duration,
            stripped_rank: stripped.rank(),
            total_rank: total.rank(),
            unobservable: stripped.unobservable,
            own_null_dimension: premise[j].null_dimension,
            premise_residual: premise[j].residual,
        });
        start += duration;
    }
    let filter = filter_observability(&case.epochs, &case.p0, &case.layout)?;
    Ok(InsAnalysis {
        case: case.clone(),
        trajectory,
        rank_changes,
        legs,
        filter,
    })
}

/// The command-line spelling of an option value (`ins15`, `gnss-position`, …).
fn value_name<T: ValueEnum>(v: &T) -> String {
    v.to_possible_value()
        .map_or_else(String::new, |p| p.get_name().to_string())
}

fn model_name(a: &InsAnalysis) -> String {
    format!(
        "{} / {} / {}",
        value_name(&a.case.model),
        value_name(&a.case.aid),
        value_name(&a.case.trajectory)
    )
}

impl InsAnalysis {
    /// The whole-run report.
    pub fn report(&self) -> &ObservabilityReport {
        &self.trajectory.last
    }

    /// The analysis as one JSON object.
    pub fn to_json(&self) -> Value {
        let c = &self.case;
        let r = self.report();
        json!({
            "model": value_name(&c.model),
            "aid": value_name(&c.aid),
            "trajectory": value_name(&c.trajectory),
            "interval_s": c.interval,
            "epochs": c.epochs.len(),
            "whole_run": report(r),
            "rank_changes": self.rank_changes.iter().map(|x| json!({
                "epoch": x.epoch, "time_s": x.time, "rank": x.rank,
                "leg": x.leg, "leg_kind": leg_name(&c.legs[x.leg]).0,
            })).collect::<Vec<_>>(),
            "observable_from_s": self.trajectory.observable_from.iter().map(|(s, k)| json!({
                "state": s, "time_s": k.map(|k| c.times[k]),
            })).collect::<Vec<_>>(),
            "legs": self.legs.iter().map(|l| json!({
                "kind": l.kind, "start_s": l.start, "duration_s": l.duration,
                "stripped_rank": l.stripped_rank, "total_rank": l.total_rank,
                "unobservable": l.unobservable.iter().map(direction).collect::<Vec<_>>(),
                "own_null_dimension": l.own_null_dimension,
                "premise_residual": l.premise_residual,
            })).collect::<Vec<_>>(),
            "degree_of_observability": r.states.iter().zip(&self.filter.states).map(|(s, (_, ratio))| json!({
                "state": s.name,
                "unobservable_fraction": s.unobservable_fraction,
                "information_std": finite_or_null(s.information_std),
                "filter_variance_ratio": ratio,
            })).collect::<Vec<_>>(),
        })
    }
}

impl std::fmt::Display for InsAnalysis {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let c = &self.case;
        writeln!(
            f,
            "INS case {}: {} epochs of {} s, lat {}°, prior σ scaling",
            model_name(self),
            c.epochs.len(),
            c.interval,
            super::ins::START.lat_deg
        )?;
        writeln!(f, "-- whole run (time-varying, stacked over all epochs)")?;
        write!(f, "{}", self.report())?;
        writeln!(f, "-- rank along the trajectory (window 0 … t)")?;
        for x in &self.rank_changes {
            writeln!(
                f,
                "t = {:7.1} s ({}): rank {}",
                x.time,
                leg_name(&c.legs[x.leg]).0,
                x.rank
            )?;
        }
        writeln!(
            f,
            "-- piecewise-constant legs (Φ at each leg's middle; ranks of the legs so far)"
        )?;
        for l in &self.legs {
            writeln!(
                f,
                "{:<10} {:6.1}–{:6.1} s: stripped rank {}, total rank {}, premise residual {:.1e}",
                l.kind,
                l.start,
                l.start + l.duration,
                l.stripped_rank,
                l.total_rank,
                l.premise_residual
            )?;
            for d in &l.unobservable {
                writeln!(f, "    unobservable: {d}")?;
            }
        }
        writeln!(
            f,
            "-- degree of observability: SVD (unobservable fraction, σ_info in prior σ) vs filter (P/P̄)"
        )?;
        for (s, (_, ratio)) in self.report().states.iter().zip(&self.filter.states) {
            writeln!(
                f,
                "{:<8} {:9.2e} {:10.3e} {:10.3e}",
                s.name, s.unobservable_fraction, s.information_std, ratio
            )?;
        }
        Ok(())
    }
}
