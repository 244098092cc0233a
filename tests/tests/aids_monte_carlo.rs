//! Monte Carlo consistency of the 15- and 21-state filters with GNSS position, GNSS
//! velocity, barometer (Gauss–Markov bias), heading (bias) and Doppler velocity (bias,
//! one scale factor, boresight: 7 states) aiding on the simulated flight of the harness
//! (Bar-Shalom, Li & Kirubarajan 2001, §5.4.2):
//!
//! - the run-averaged NEES at checkpoints every 10 s inside the 95 % χ² band at ≥ 2/3 of
//!   the checkpoints, and its time average inside the same band (the checkpoints of one
//!   set of runs are strongly correlated through the random-constant biases, so the count
//!   inside is not binomial: 16 runs of the 21-state filter gave 17/24, 60 runs 23/24);
//! - each aid's run-averaged NIS inside its 95 % band at ≥ 85 % of the epochs, and the
//!   grand average over runs and epochs (thousands of white innovations, a band a few
//!   per cent wide) inside the 99 % band: eight such checks at 95 % would fail together
//!   one time in three for a consistent filter.

use aiding_models::simulate::{BarometerSensor, DopplerSensor, HeadingSensor, SensorErrors};
use aiding_models::{AppendedDynamics, Barometer, DopplerErrors, DopplerVelocity, Heading};
use ins_models::error_model::StochasticModel;
use nalgebra::{Matrix3, SVector, Vector3};
use scenario_tests::harness::{
    Plan, chi_square_band, doppler_template, flight, gnss_updates, ins_model, ins_sigma, receiver,
};

const DT: f64 = 1.0;
const CHECK_EVERY: usize = 10;
const BARO_BIAS: StochasticModel = StochasticModel::GaussMarkov {
    sigma: 5.0,
    correlation_time: 300.0,
};
const HEADING_BIAS: StochasticModel = StochasticModel::RandomConstant;
const DOPPLER: DopplerErrors = DopplerErrors {
    bias: StochasticModel::RandomConstant,
    scale_factor: StochasticModel::RandomConstant,
    boresight: StochasticModel::RandomConstant,
};
/// Prior σ of the Doppler bias (3) \[m/s\], scale factor, boresight (3) \[rad\]; the true
/// values of each run are drawn from them.
const DOPPLER_PRIOR: [f64; 7] = [0.1, 0.1, 0.1, 0.02, 0.02, 0.02, 0.02];
/// The aids, in the order of their NIS.
const AIDS: [&str; 5] = [
    "gnss_position",
    "gnss_velocity",
    "barometer",
    "heading",
    "doppler",
];

/// Run-averaged NEES per checkpoint, and per aid the run-averaged NIS per epoch and its
/// degrees of freedom.
struct Statistics {
    nees: Vec<f64>,
    nis: [(Vec<f64>, usize); 5],
}

fn monte_carlo<const NI: usize, const N: usize>(runs: usize) -> Statistics {
    let lever = Vector3::new(1.0, 0.0, 0.5);
    let template = doppler_template(lever, Vector3::repeat(0.02), DOPPLER, NI + 2);
    let plan = Plan::<NI, N>::new(
        &ins_model::<NI>(),
        &[
            AppendedDynamics::diagonal(&[BARO_BIAS]),
            AppendedDynamics::diagonal(&[HEADING_BIAS]),
            aiding_models::Aid::appended_dynamics(&template),
        ],
        flight(DT),
        DT,
    );
    let template = DopplerVelocity {
        index: plan.index,
        ..template
    };
    let (baro_at, heading_at, doppler_at) = (NI, NI + 1, NI + 2);
    let prior = |i: usize| match i {
        i if i == baro_at => 5.0,
        i if i == heading_at => 0.02,
        i if i >= doppler_at => DOPPLER_PRIOR[i - doppler_at],
        i => ins_sigma(i),
    };
    let sd = SVector::<f64, N>::from_fn(|i, _| prior(i));
    let mut nees = Vec::new();
    let epochs = plan.truth.len();
    let mut nis = [3, 3, 1, 1, 3].map(|dof| (vec![0.0; epochs], dof));
    for r in 0..runs {
        let seed = 1000 * r as u64;
        let mut rng = estimation_core::random::SplitMix64::new(seed + 1);
        let mut gnss = receiver(seed + 2);
        let mut baro = BarometerSensor::new(
            Vector3::new(-1.0, 0.0, 0.2),
            0.3,
            BARO_BIAS,
            5.0 * rng.normal(),
            seed + 4,
        );
        let mut compass = HeadingSensor::new(0.005, HEADING_BIAS, 0.02 * rng.normal(), seed + 5);
        let injected = DOPPLER_PRIOR.map(|s| s * rng.normal());
        let mut doppler = DopplerSensor::<1>::new(
            lever,
            Matrix3::identity(),
            template.sigma_s,
            &DOPPLER,
            &injected,
            seed + 6,
        );
        let mut run = plan.start(&sd, seed);
        let mut checkpoint = 0;
        loop {
            run.set_true_states(baro_at, &baro.true_states());
            run.set_true_states(heading_at, &compass.true_states());
            run.set_true_states(doppler_at, &doppler.true_states());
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
            let d = DopplerVelocity {
                ins_latitude: c.geodetic[0],
                ins_velocity_enu: c.velocity_enu,
                c_b_l: c.c_b_l,
                omega_ib_b: c.omega_ib_b,
                velocity_s: doppler.measure(&t),
                ..template
            };
            let values = [p, v, run.update(&b), run.update(&h), run.update(&d)];
            for (acc, value) in nis.iter_mut().zip(values) {
                acc.0[run.epoch()] += value / runs as f64;
            }
            if !run.has_next() {
                break;
            }
            run.propagate();
            baro.advance(DT);
            compass.advance(DT);
            doppler.advance(DT);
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
    for (name, (per_epoch, dof)) in AIDS.iter().zip(&s.nis) {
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
fn fifteen_state_filter_is_consistent_over_sixteen_runs() {
    let runs = 16;
    assert_consistent::<24>(&monte_carlo::<15, 24>(runs), runs, "15-state");
}

#[test]
fn twenty_one_state_filter_is_consistent_over_ten_runs() {
    // ten runs keep the test under 3 s (the 30-state Joseph update is the cost)
    let runs = 10;
    assert_consistent::<30>(&monte_carlo::<21, 30>(runs), runs, "21-state");
}

/// The ≥ 50-run version of the same checks (`cargo test -p scenario-tests --test
/// integration aids_monte_carlo:: -- --ignored --nocapture`).
#[test]
#[ignore = "60 runs per filter; the 16- and 10-run versions above run by default"]
fn fifteen_and_twenty_one_state_filters_are_consistent_over_sixty_runs() {
    let runs = 60;
    assert_consistent::<24>(&monte_carlo::<15, 24>(runs), runs, "15-state");
    assert_consistent::<30>(&monte_carlo::<21, 30>(runs), runs, "21-state");
}
