//! One predict + update step of `Kalman<f64, Const<N>, Form>` on the peers' seeded problem
//! (`benches/support/peer_problem.rs`, identical to the peers' `peers/common.py`), for
//! n = 9, 15, 21 and m = 3, 6: the Joseph (`O(n² m)` update), De Vries, conventional and
//! explicit-congruence Joseph forms, and the UD filter (`Ud<f64, Const<N>>`, Bierman +
//! Thornton, through the same `Filter` calls with the same full `Q` and `R`). The group
//! `consider` times the two consider (Schmidt–Kalman) filters on the same problem with the
//! last third of the states considered: `Consider` (Joseph) and `UdConsider`.
//!
//! Each iteration is exactly the peers' timed step: `x = F x`, `P = F P Fᵀ + Q`, then the
//! update with `z[k & 1023]`, continuing one long run (as the peers do), so the covariance is
//! in its steady state. Time is the thread's on-CPU time (see [`ThreadClock`]; set
//! `SEXTANT_BENCH_WALL=1` for wall time). Benchmark ids are `kalman_<form>/n<N>m<M>` (`kalman_ud/…` for UD); `scripts/bench_vs_peers.sh`
//! reads `target/criterion/kalman_<form>/n<N>m<M>/new/estimates.json`.

use criterion::measurement::WallTime;
use criterion::{BenchmarkGroup, Criterion, criterion_group, criterion_main};
use estimation_core::filter::{
    Consider, Conventional, CovarianceUpdate, DeVries, Filter, Gate, Joseph, JosephCongruence,
    Kalman,
};
#[path = "support/peer_problem.rs"]
mod peer_problem;
use estimation_core::ud::{Ud, UdConsider};
use nalgebra::{Const, SMatrix, SVector};
use peer_problem::{NZ, peer_problem_static};
use std::hint::black_box;
use std::time::{Duration, Instant};

/// The time this thread spent on a CPU (`clock_gettime(CLOCK_THREAD_CPUTIME_ID)` on Linux),
/// or wall time elsewhere or when `SEXTANT_BENCH_WALL` is set.
///
/// On a shared machine the wall time of a sample includes the time other processes held the
/// core; the thread CPU time does not (the peers' `eigen_kf` reports the same quantity as its
/// `cpu_median_ns`).
enum ThreadClock {
    OnCpu(u64),
    Wall(Instant),
}

#[cfg(target_os = "linux")]
fn on_cpu_ns() -> Option<u64> {
    #[repr(C)]
    struct Timespec {
        tv_sec: i64,
        tv_nsec: i64,
    }
    unsafe extern "C" {
        fn clock_gettime(clock: i32, tp: *mut Timespec) -> i32;
    }
    const CLOCK_THREAD_CPUTIME_ID: i32 = 3;
    let mut t = Timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `t` is a valid, writable timespec (64-bit Linux layout); the C library is linked
    // by std on Linux.
    let rc = unsafe { clock_gettime(CLOCK_THREAD_CPUTIME_ID, &mut t) };
    (rc == 0).then(|| t.tv_sec as u64 * 1_000_000_000 + t.tv_nsec as u64)
}

#[cfg(not(target_os = "linux"))]
fn on_cpu_ns() -> Option<u64> {
    None
}

impl ThreadClock {
    fn start() -> Self {
        match (std::env::var_os("SEXTANT_BENCH_WALL"), on_cpu_ns()) {
            (None, Some(t)) => ThreadClock::OnCpu(t),
            _ => ThreadClock::Wall(Instant::now()),
        }
    }
    fn elapsed(&self) -> Duration {
        match self {
            ThreadClock::OnCpu(t0) => {
                Duration::from_nanos(on_cpu_ns().unwrap_or(*t0).saturating_sub(*t0))
            }
            ThreadClock::Wall(t0) => t0.elapsed(),
        }
    }
}

fn bench_case<const N: usize, const M: usize, Fi: Filter<f64, Const<N>>>(
    g: &mut BenchmarkGroup<'_, WallTime>,
    mut kf: Fi,
) {
    let p = peer_problem_static::<N, M>();
    let mut k = 0usize;
    g.bench_function(format!("n{N}m{M}"), |b| {
        b.iter_custom(|iters| {
            let clock = ThreadClock::start();
            for _ in 0..iters {
                let x_pred = p.phi * kf.state();
                kf.propagate(x_pred, black_box(&p.phi), black_box(&p.q))
                    .expect("predict");
                let nu = p.z[k & (NZ - 1)] - p.h * kf.state();
                let report = kf
                    .correct(&nu, black_box(&p.h), black_box(&p.r), Gate::None)
                    .expect("update");
                k += 1;
                black_box(report.nis);
            }
            clock.elapsed()
        })
    });
    black_box(kf.state().sum());
}

/// The peers' initial belief `x0 = 0`, `P0 = I`.
fn prior<const N: usize>() -> (SVector<f64, N>, SMatrix<f64, N, N>) {
    (SVector::zeros(), SMatrix::identity())
}

fn kalman<const N: usize, F: CovarianceUpdate>(form: F) -> Kalman<f64, Const<N>, F> {
    let (x0, p0) = prior::<N>();
    Kalman::new(x0, p0, form).expect("valid initial belief")
}

fn ud<const N: usize>() -> Ud<f64, Const<N>> {
    let (x0, p0) = prior::<N>();
    Ud::new(x0, p0).expect("valid initial belief")
}

fn sizes<F: CovarianceUpdate + Copy>(c: &mut Criterion, form: F) {
    let mut g = c.benchmark_group(format!("kalman_{}", form.name()));
    bench_case::<9, 3, _>(&mut g, kalman::<9, F>(form));
    bench_case::<9, 6, _>(&mut g, kalman::<9, F>(form));
    bench_case::<15, 3, _>(&mut g, kalman::<15, F>(form));
    bench_case::<15, 6, _>(&mut g, kalman::<15, F>(form));
    bench_case::<21, 3, _>(&mut g, kalman::<21, F>(form));
    bench_case::<21, 6, _>(&mut g, kalman::<21, F>(form));
    g.finish();
}

fn ud_sizes(c: &mut Criterion) {
    let mut g = c.benchmark_group("kalman_ud");
    bench_case::<9, 3, _>(&mut g, ud::<9>());
    bench_case::<9, 6, _>(&mut g, ud::<9>());
    bench_case::<15, 3, _>(&mut g, ud::<15>());
    bench_case::<15, 6, _>(&mut g, ud::<15>());
    bench_case::<21, 3, _>(&mut g, ud::<21>());
    bench_case::<21, 6, _>(&mut g, ud::<21>());
    g.finish();
}

/// The indices of the last third of `n` states (the considered ones of the `consider` group).
fn last_third(n: usize) -> Vec<usize> {
    (n - n / 3..n).collect()
}

fn consider<const N: usize>() -> Consider<f64, Const<N>> {
    let (x0, p0) = prior::<N>();
    Consider::new(x0, p0, &last_third(N)).expect("valid initial belief")
}

fn ud_consider<const N: usize>() -> UdConsider<f64, Const<N>> {
    let (x0, p0) = prior::<N>();
    UdConsider::new(x0, p0, &last_third(N)).expect("valid initial belief")
}

fn consider_sizes(c: &mut Criterion) {
    let mut g = c.benchmark_group("kalman_consider");
    bench_case::<9, 3, _>(&mut g, consider::<9>());
    bench_case::<15, 3, _>(&mut g, consider::<15>());
    bench_case::<15, 6, _>(&mut g, consider::<15>());
    bench_case::<21, 3, _>(&mut g, consider::<21>());
    g.finish();
    let mut g = c.benchmark_group("kalman_ud_consider");
    bench_case::<9, 3, _>(&mut g, ud_consider::<9>());
    bench_case::<15, 3, _>(&mut g, ud_consider::<15>());
    bench_case::<15, 6, _>(&mut g, ud_consider::<15>());
    bench_case::<21, 3, _>(&mut g, ud_consider::<21>());
    g.finish();
}

/// `SEXTANT_BENCH_FORMS` (comma separated, default all) picks the groups to run:
/// `joseph`, `ud`, `devries`, `conventional`, `joseph-congruence`, `consider`.
fn wanted(name: &str) -> bool {
    std::env::var("SEXTANT_BENCH_FORMS")
        .map(|v| v.split(',').any(|f| f.trim() == name))
        .unwrap_or(true)
}

fn all(c: &mut Criterion) {
    if wanted("joseph") {
        sizes(c, Joseph);
    }
    if wanted("ud") {
        ud_sizes(c);
    }
    if wanted("devries") {
        sizes(c, DeVries);
    }
    if wanted("conventional") {
        sizes(c, Conventional);
    }
    if wanted("joseph-congruence") {
        sizes(c, JosephCongruence);
    }
    if wanted("consider") {
        consider_sizes(c);
    }
}

fn config() -> Criterion {
    Criterion::default()
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_millis(1000))
        .sample_size(30)
}

criterion_group! {
    name = benches;
    config = config();
    targets = all
}
criterion_main!(benches);
