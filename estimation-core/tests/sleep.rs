//! "Going to sleep" (the seed, Day 3, Segment 1): with Q set far too small against a truth
//! that has real process noise, P shrinks like r/k while the innovations keep the size of
//! the accumulated truth motion, so the normalized innovations grow. The monitor flags it;
//! with the right Q it stays quiet on the same data.

use estimation_core::filter::{Filter, Gate, Joseph, Kalman};
use estimation_core::health::{SleepConfig, SleepMonitor};
use estimation_core::random::SplitMix64;
use nalgebra::{Matrix1, Vector1};

/// Runs a scalar random-walk filter with process noise `q_filter` on a truth with
/// `q_true = 1`, `r = 1`; returns (first step flagged asleep, steps flagged, last trace).
fn run(q_filter: f64, seed: u64) -> (Option<usize>, usize, f64) {
    let mut g = SplitMix64::new(seed);
    let (q_true, r) = (1.0f64, 1.0f64);
    let mut truth = 0.0;
    let mut f = Kalman::new(Vector1::new(0.0), Matrix1::new(10.0), Joseph).unwrap();
    let mut monitor = SleepMonitor::new(SleepConfig {
        window: 50,
        nis_per_dof: 3.0,
        trace_ratio: 1.0,
    })
    .unwrap();
    let (mut first, mut count) = (None, 0);
    let one = Matrix1::new(1.0);
    for k in 0..600 {
        truth += q_true.sqrt() * g.normal();
        let z = truth + r.sqrt() * g.normal();
        let xp = *f.state();
        f.propagate(xp, &one, &Matrix1::new(q_filter)).unwrap();
        let report = f
            .correct(
                &Vector1::new(z - f.state()[0]),
                &one,
                &Matrix1::new(r),
                Gate::None,
            )
            .unwrap();
        let status = monitor
            .record(f.covariance().trace(), report.nis, 1)
            .unwrap();
        if status.asleep {
            first.get_or_insert(k);
            count += 1;
        }
    }
    (first, count, f.covariance().trace())
}

#[test]
fn too_small_q_puts_the_filter_to_sleep_and_the_monitor_sees_it() {
    for seed in [1u64, 2, 3, 4] {
        let (first, count, trace) = run(1e-6, seed);
        let first = first.unwrap_or_else(|| panic!("seed {seed}: never flagged"));
        // flagged as soon as the first window is full or shortly after, and for most of the run
        assert!(first < 150, "seed {seed}: first flagged at {first}");
        assert!(count > 400, "seed {seed}: flagged {count} of 600");
        // P has shrunk to about r/k
        assert!(trace < 0.01, "seed {seed}: trace {trace}");
        // the correctly tuned filter on the same data is never flagged
        let (first_ok, count_ok, trace_ok) = run(1.0, seed);
        assert_eq!((first_ok, count_ok), (None, 0), "seed {seed}");
        assert!(trace_ok > 0.5);
    }
}
