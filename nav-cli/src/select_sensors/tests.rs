//! The INS schedules: selection against exhaustive search on a case small enough to
//! enumerate, and the observability the selection gives against the position-only set.

use super::ins::{AidKind, Schedule};
use super::schedule::{ScheduleRequest, select_schedule};
use crate::observability::{InsModel, TrajectoryKind};
use estimation_core::convex::selection::{
    Criterion, RelaxationMethod, SelectionProblem, exhaustive, select,
};
use estimation_core::observability::Tolerance;

fn request(trajectory: TrajectoryKind, every: f64, budget: usize) -> ScheduleRequest {
    ScheduleRequest {
        model: InsModel::Ins15,
        trajectory,
        interval: 10.0,
        every,
        budget,
        criterion: Criterion::DOptimal,
        method: RelaxationMethod::Barrier,
        tolerance: Tolerance::Default,
    }
}

#[test]
fn candidates_are_every_aid_at_every_candidate_epoch_and_zupt_only_at_rest() {
    let s = Schedule::new(InsModel::Ins15, TrajectoryKind::Turns, 10.0, 100.0).unwrap();
    let listed: Vec<(&str, f64)> = s
        .candidates
        .iter()
        .map(|c| (c.aid.name(), c.time))
        .collect();
    // at rest until 120 s: ZUPT at 0 and 100 s, not at 200 s
    assert_eq!(
        listed,
        [
            ("gnss_position", 0.0),
            ("gnss_velocity", 0.0),
            ("nhc", 0.0),
            ("zupt", 0.0),
            ("gnss_position", 100.0),
            ("gnss_velocity", 100.0),
            ("nhc", 100.0),
            ("zupt", 100.0),
            ("gnss_position", 200.0),
            ("gnss_velocity", 200.0),
            ("nhc", 200.0),
        ]
    );
    // at t = 0 the candidate is the aid's H itself (Φ(0, 0) = I) in prior units: ZUPT
    // sees −δv = −0.1 m/s · y_v
    let zupt = &s.candidates[3].candidate.h;
    assert!((zupt[(0, 3)] + 0.1).abs() < 1e-15);
    assert!((zupt.abs().sum() - 0.3).abs() < 1e-15);
    assert!(Schedule::new(InsModel::Ins15, TrajectoryKind::Turns, 10.0, 25.0).is_err());
}

#[test]
fn on_a_tiny_schedule_the_selection_is_the_exhaustive_optimum() {
    let s = Schedule::new(InsModel::Ins15, TrajectoryKind::Turns, 10.0, 100.0).unwrap();
    for budget in [2, 3] {
        let problem =
            SelectionProblem::new(&s.scaled_prior(), &s.selection_candidates(), budget).unwrap();
        let chosen = select(&problem, Criterion::DOptimal, RelaxationMethod::Barrier).unwrap();
        let (best, best_score) = exhaustive(&problem, Criterion::DOptimal, 1e6).unwrap();
        assert!(
            (chosen.score - best_score).abs() < 1e-9 * best_score.abs(),
            "budget {budget}: {:?} {} vs exhaustive {best:?} {best_score}",
            chosen.chosen,
            chosen.score
        );
        // the relaxation bound holds for the true optimum
        assert!(chosen.relaxation.bound >= best_score - 1e-9 * best_score.abs());
    }
}

#[test]
fn the_selected_schedule_makes_the_turning_ins15_observable_and_static_position_does_not() {
    let turns = select_schedule(request(TrajectoryKind::Turns, 60.0, 10)).unwrap();
    assert_eq!(turns.rank, 15, "{turns}");
    assert!(turns.unobservable.is_empty());
    assert!(turns.selection.gap() >= -1e-9);
    // GNSS position at every candidate epoch of the static trajectory leaves directions
    // unobservable (heading and the biases that mimic it)
    let still = Schedule::new(InsModel::Ins15, TrajectoryKind::Static, 10.0, 30.0).unwrap();
    let position = still.of_kind(AidKind::GnssPosition);
    let report = still.observability(&position, Tolerance::Default).unwrap();
    assert!(
        report.rank() < 15,
        "static position-only rank {}",
        report.rank()
    );
    assert_eq!(turns.position_only_rank, 15.min(turns.position_only_rank));
}

/// The `static` case (issue 9's stalled run) at test size: ZUPT, GNSS velocity and NHC at
/// every epoch of 300 s at rest are nearly the same rank-deficient rows. The selection must
/// finish with a certificate that holds for the exhaustive optimum, a finite score (the prior
/// `I` regularizes `ln det`), and report the directions that stay unobservable at rest.
#[test]
fn the_static_schedule_finishes_with_a_valid_bound_and_names_the_unobservable_directions() {
    let budget = 5;
    let still = select_schedule(request(TrajectoryKind::Static, 60.0, budget)).unwrap();
    let s = &still.selection;
    assert_eq!(still.schedule.candidates.len(), 20);
    // ln det(I + Σ A_i) ≥ 0 whatever the rank of the A_i
    assert!(s.score.is_finite() && s.score >= 0.0, "{still}");
    assert!(s.relaxation.bound >= s.score, "{still}");
    let problem = SelectionProblem::new(
        &still.schedule.scaled_prior(),
        &still.schedule.selection_candidates(),
        budget,
    )
    .unwrap();
    let (_, best) = exhaustive(&problem, Criterion::DOptimal, 1e5).unwrap();
    let tol = 1e-9 * best.abs();
    assert!(
        s.relaxation.bound >= best - tol,
        "{} < {best}",
        s.relaxation.bound
    );
    assert!(s.score <= best + tol);
    // at rest nothing separates heading, and the tilts from the horizontal accelerometer
    // biases: rank 12 of 15 with every candidate, and no more with the chosen five
    assert_eq!(still.all_rank, 12);
    assert!(still.rank <= still.all_rank, "{still}");
    assert_eq!(still.unobservable.len(), 15 - still.rank);
    let named: Vec<String> = still.unobservable.iter().map(|d| d.to_string()).collect();
    for state in ["ψ_U", "ψ_N", "ψ_E", "ΔB_ax", "ΔB_ay"] {
        assert!(
            named.iter().any(|d| d.contains(state)),
            "{state} in {named:?}"
        );
    }
}
