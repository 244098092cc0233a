//! Monte Carlo consistency of the 15- and 21-state filters with GNSS position, GNSS
//! velocity, barometer (Gauss–Markov bias) and heading (bias) aiding on the simulated
//! flight of the harness (Bar-Shalom, Li & Kirubarajan 2001, §5.4.2):
//!
//! - the run-averaged NEES at checkpoints every 10 s inside the 95 % χ² band at ≥ 2/3 of
//!   the checkpoints, and its time average inside the same band (the checkpoints of one
//!   set of runs are strongly correlated through the random-constant biases, so the count
//!   inside is not binomial: 16 runs of the 21-state filter gave 17/24, 60 runs 23/24);
//! - each aid's run-averaged NIS inside its 95 % band at ≥ 85 % of the epochs, and the
//!   grand average over runs and epochs (thousands of white innovations, a band a few
//!   per cent wide) inside the 99 % band: eight such checks at 95 % would fail together
//!   one time in three for a consistent filter.

use aiding_models::simulate::{BarometerSensor, HeadingSensor, SensorErrors};
use aiding_models::{AppendedDynamics, Barometer, Heading};
use ins_models::error_model::StochasticModel;
use nalgebra::{SVector, Vector3};
use scenario_tests::harness::{
    Plan, chi_square_band, flight, gnss_updates, ins_model, ins_sigma, receiver,
};

const DT: f64 = 1.0;
const CHECK_EVERY: usize = 10;
const BARO_BIAS: StochasticModel = StochasticModel::GaussMarkov {
    sigma: 5.0,
    correlation_time: 300.0,
};
const HEADING_BIAS: StochasticModel = StochasticModel::RandomConstant;

/// Run-averaged NEES per checkpoint, and per aid the run-averaged NIS per epoch and its
/// degrees of freedom.
struct Statistics {
    nees: Vec<f64>,
    nis: [(Vec<f64>, usize); 4],
}

fn monte_carlo<const NI: usize, const N: usize>(runs: usize) -> Statistics {
    let plan = Plan::<NI, N>::new(
        &ins_model::<NI>(),
        &[
            AppendedDynamics::diagonal(&[BARO_BIAS]),
            AppendedDynamics::diagonal(&[HEADING_BIAS]),
        ],
        flight(DT),
        DT,
    );
    let (baro_at, heading_at) = (NI, NI + 1);
    let prior = |i: usize| match i {
        i if i == baro_at => 5.0,
        i if i == heading_at => 0.02,
        i => ins_sigma(i),
    };
    let sd = SVector::<f64, N>::from_fn(|i, _| prior(i));
    let mut nees = Vec::new();
    let epochs = plan.truth.len();
    let mut nis = [3, 3, 1, 1].map(|dof| (vec![0.0; epochs], dof));
    for r in 0..runs {
        let seed = 1000 * r as u64;
        let mut rng = estimation_core::problems::SplitMix64::new(seed + 1);
        let mut gnss = receiver(seed + 2);
        let mut baro = BarometerSensor::new(
            Vector3::new(-1.0, 0.0, 0.2),
            0.3,
            BARO_BIAS,
            5.0 * rng.normal(),
            seed + 4,
        );
        let mut compass = HeadingSensor::new(0.005, HEADING_BIAS, 0.02 * rng.normal(), seed + 5);
        let mut run = plan.start(&sd, seed);
        let mut checkpoint = 0;
        loop {
            run.set_true_states(baro_at, &baro.true_states());
            run.set_true_states(heading_at, &compass.true_states());
            if run.epoch().is_multiple_of(CHECK_EVERY) {
                if nees.len() <= checkpoint {
                    nees.push(0.0);
                }
                nees[checkpoint] += run.nees() / runs as f64;
                checkpoint += 1;
            }
            let (p, v) = gnss_updates(&mut run, &mut gnss);
            let c = run.computed();
            let t = *run.truth();
            let b = Barometer {
                ins_height: c.geodetic[2],
                c_b_l: c.c_b_l,
                lever_arm_b: baro.lever_arm_b,
                height: baro.measure(&t),
                sigma: baro.sigma,
                index: plan.index,
                state: baro_at,
                bias: BARO_BIAS,
            };
            let h = Heading::<true> {
                c_b_l: c.c_b_l,
                heading: compass.measure(&t),
                sigma: compass.sigma,
                index: plan.index,
                state: heading_at,
                bias: HEADING_BIAS,
            };
            let values = [p, v, run.update(&b), run.update(&h)];
            for (acc, value) in nis.iter_mut().zip(values) {
                acc.0[run.epoch()] += value / runs as f64;
            }
            if !run.has_next() {
                break;
            }
            run.propagate();
            baro.advance(DT);
            compass.advance(DT);
        }
    }
    Statistics { nees, nis }
}

fn assert_consistent<const N: usize>(s: &Statistics, runs: usize, label: &str) {
    let (lo, hi) = chi_square_band(N, runs, 0.95);
    let inside = s.nees.iter().filter(|&&v| v > lo && v < hi).count();
    let mean = s.nees.iter().sum::<f64>() / s.nees.len() as f64;
    println!(
        "{label}: NEES band [{lo:.2}, {hi:.2}], {inside}/{} checkpoints inside, mean {mean:.2}",
        s.nees.len()
    );
    // checkpoints correlated in time (random constants): require two thirds inside
    assert!(inside * 3 >= s.nees.len() * 2, "{label}: NEES {:?}", s.nees);
    assert!(mean > lo && mean < hi, "{label}: mean NEES {mean}");
    let names = ["gnss_position", "gnss_velocity", "barometer", "heading"];
    for (name, (per_epoch, dof)) in names.iter().zip(&s.nis) {
        let (lo, hi) = chi_square_band(*dof, runs, 0.95);
        let inside = per_epoch.iter().filter(|&&v| v > lo && v < hi).count();
        let count = per_epoch.len() * runs;
        let avg = per_epoch.iter().sum::<f64>() / per_epoch.len() as f64;
        let (lo95, hi95) = chi_square_band(*dof, count, 0.95);
        let (lo99, hi99) = chi_square_band(*dof, count, 0.99);
        println!(
            "{label}: NIS {name}: {inside}/{} epochs in [{lo:.3}, {hi:.3}]; average {avg:.4} (95 % [{lo95:.4}, {hi95:.4}], 99 % [{lo99:.4}, {hi99:.4}], {count} updates)",
            per_epoch.len()
        );
        assert!(
            inside * 20 >= per_epoch.len() * 17,
            "{label}: NIS {name} per epoch {per_epoch:?}"
        );
        assert!(
            avg > lo99 && avg < hi99,
            "{label}: NIS {name} {avg} outside [{lo99}, {hi99}]"
        );
    }
}

#[test]
fn fifteen_and_twenty_one_state_filters_are_consistent_over_sixteen_runs() {
    let runs = 16;
    assert_consistent::<17>(&monte_carlo::<15, 17>(runs), runs, "15-state");
    assert_consistent::<23>(&monte_carlo::<21, 23>(runs), runs, "21-state");
}

/// The ≥ 50-run version of the same check (`cargo test -p scenario-tests --test
/// aids_monte_carlo -- --ignored --nocapture`).
#[test]
#[ignore = "60 runs per filter; the 16-run version above runs by default"]
fn fifteen_and_twenty_one_state_filters_are_consistent_over_sixty_runs() {
    let runs = 60;
    assert_consistent::<17>(&monte_carlo::<15, 17>(runs), runs, "15-state");
    assert_consistent::<23>(&monte_carlo::<21, 23>(runs), runs, "21-state");
}
