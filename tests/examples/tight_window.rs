//! The tightly vs loosely coupled experiment of the book chapter `tightly-coupled.md`:
//! seeds × IMU grades × satellites in the 60 s window, one table row each.
//!
//! `cargo run --release -p scenario-tests --example tight_window -- [SEEDS]`

use aiding_models::ReceiverClock;
use ins_models::imu_errors::ImuGrade;
use scenario_tests::tight_scenario::{TightScenario, run};

fn main() {
    let seeds: u64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(10);
    println!(
        "| grade | clock | sats | runs | tight max (mean / worst) [m] | loose max (mean / worst) [m] | clock bias worst z | clock drift worst z | epochs with clock inside 3σ (worst run) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    let grades = [
        ("tactical", ImuGrade::Tactical),
        ("consumer", ImuGrade::Consumer),
    ];
    let clocks = [("TCXO", ReceiverClock::TCXO), ("OCXO", ReceiverClock::OCXO)];
    for (gname, grade) in grades {
        for (cname, clock) in clocks {
            for sats in [2, 3] {
                let reports: Vec<_> = (0..seeds)
                    .map(|seed| {
                        run(&TightScenario {
                            seed: 100 + seed,
                            grade,
                            clock,
                            window_satellites: sats,
                            ..TightScenario::default()
                        })
                    })
                    .collect();
                let n = reports.len() as f64;
                let mean = |f: &dyn Fn(&scenario_tests::tight_scenario::WindowReport) -> f64| {
                    reports.iter().map(f).sum::<f64>() / n
                };
                let worst = |f: &dyn Fn(&scenario_tests::tight_scenario::WindowReport) -> f64| {
                    reports.iter().map(f).fold(0.0, f64::max)
                };
                println!(
                    "| {gname} | {cname} | {sats} | {seeds} | {:.2} / {:.2} | {:.2} / {:.2} | {:.2} | {:.2} | {:.1} % |",
                    mean(&|r| r.tight_max),
                    worst(&|r| r.tight_max),
                    mean(&|r| r.loose_max),
                    worst(&|r| r.loose_max),
                    worst(&|r| r.clock_bias_worst_z),
                    worst(&|r| r.clock_drift_worst_z),
                    100.0
                        * reports
                            .iter()
                            .map(|r| r.clock_within_3_sigma)
                            .fold(1.0, f64::min),
                );
            }
        }
    }
}
