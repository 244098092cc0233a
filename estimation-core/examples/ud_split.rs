//! Where the UD filter's time goes on the peers' problem: thread-CPU time per call of each
//! part of one predict + update step (`Ud<f64, Const<N>>`), in the steady state: the 4th
//! smallest of 61 batches of 300 calls (a low order statistic, robust on a loaded machine).
//! `thornton` is `thornton_update` alone (a scratch allocated per call; in parentheses the
//! same update through a kept [`ThorntonWorkspace`]), `propagate` the whole
//! `Filter::propagate` (cached `Q` factors), `correct` the whole `Filter::correct` (m scalar Bierman updates, the
//! decorrelation of `R`, the report's `S`), `one bierman` one `bierman_update`, `factor(Q)` what a changing `Q` would add;
//! then whole steps of UD and of `Kalman<Joseph>` with the same statistic, in the same run;
//! then Joseph's `propagate` and `correct` timed as UD's are, and whole steps of
//! `Kalman<JosephCongruence>` (the textbook congruence `(I − KH) P (I − KH)ᵀ + K R Kᵀ` that
//! the peers implement and `kf_flops` counts).
//!
//! Each line ends with a fingerprint of the belief's bits after the warm-up (equal across two
//! builds: the same arithmetic). `UD_SPLIT_PROFILE=ud` (or `joseph`) only runs whole steps
//! (`thornton`: the time update alone, through a kept workspace),
//! for a profiler (`UD_SPLIT_SIZE=21x3`, `UD_SPLIT_STEPS=400000` by default).
//!
//! `RUSTFLAGS="-C target-cpu=native" cargo run --release -p estimation-core --example ud_split`

use estimation_core::filter::{Filter, Gate, Joseph, JosephCongruence, Kalman};
#[path = "../benches/support/peer_problem.rs"]
mod peer_problem;
use estimation_core::ud::{ThorntonWorkspace, Ud, UdFactors, bierman_update, thornton_update};
use nalgebra::{Const, SMatrix, SVector};
use peer_problem::{NZ, PeerProblem, peer_problem_static};
use std::hint::black_box;

/// This thread's on-CPU time in ns (`clock_gettime(CLOCK_THREAD_CPUTIME_ID)`, Linux).
fn cpu_ns() -> u64 {
    #[repr(C)]
    struct Timespec {
        tv_sec: i64,
        tv_nsec: i64,
    }
    unsafe extern "C" {
        fn clock_gettime(clock: i32, tp: *mut Timespec) -> i32;
    }
    let mut t = Timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: a valid, writable timespec; the C library is linked by std on Linux.
    unsafe { clock_gettime(3, &mut t) };
    t.tv_sec as u64 * 1_000_000_000 + t.tv_nsec as u64
}

fn median_ns(mut f: impl FnMut(), iters: usize) -> f64 {
    let mut v: Vec<f64> = (0..61)
        .map(|_| {
            let t = cpu_ns();
            for _ in 0..iters {
                f();
            }
            (cpu_ns() - t) as f64 / iters as f64
        })
        .collect();
    v.sort_by(|a, b| a.total_cmp(b));
    v[3]
}

/// One predict + update of the benchmark's step (`z[k mod NZ]`, then `k += 1`).
fn step<const N: usize, const M: usize>(
    kf: &mut impl Filter<f64, Const<N>>,
    p: &PeerProblem<Const<N>, Const<M>>,
    k: &mut usize,
) {
    let xp = p.phi * kf.state();
    kf.propagate(xp, black_box(&p.phi), black_box(&p.q))
        .unwrap();
    let nu = p.z[*k & (NZ - 1)] - p.h * kf.state();
    *k += 1;
    black_box(
        kf.correct(&nu, black_box(&p.h), black_box(&p.r), Gate::None)
            .unwrap(),
    );
}

/// `kf` after 2000 steps of the benchmark: the steady state in which every part is timed.
fn steady_state<const N: usize, const M: usize, F: Filter<f64, Const<N>>>(
    mut kf: F,
    p: &PeerProblem<Const<N>, Const<M>>,
    k: &mut usize,
) -> F {
    (0..2000).for_each(|_| step(&mut kf, p, k));
    kf
}

/// `Filter::propagate` (with the step's `Φ x̂`) on a copy of `kf`, per call.
fn propagate_ns<const N: usize, const M: usize, F: Filter<f64, Const<N>> + Clone>(
    kf: &F,
    p: &PeerProblem<Const<N>, Const<M>>,
    iters: usize,
) -> f64 {
    let mut kf = kf.clone();
    median_ns(
        || {
            let xp = p.phi * kf.state();
            kf.propagate(xp, black_box(&p.phi), black_box(&p.q))
                .unwrap();
        },
        iters,
    )
}

/// `Filter::correct` (with the step's innovation) from the belief `kf`, restored before each
/// call, per call: the time of the restore (`clone_from`) is taken off.
fn correct_ns<const N: usize, const M: usize, F: Filter<f64, Const<N>> + Clone>(
    kf: &F,
    p: &PeerProblem<Const<N>, Const<M>>,
    k: &mut usize,
    iters: usize,
) -> f64 {
    let mut work = kf.clone();
    let t = median_ns(
        || {
            work.clone_from(kf);
            let nu = p.z[*k & (NZ - 1)] - p.h * work.state();
            *k += 1;
            black_box(
                work.correct(&nu, black_box(&p.h), black_box(&p.r), Gate::None)
                    .unwrap(),
            );
        },
        iters,
    );
    t - median_ns(|| work.clone_from(black_box(kf)), iters)
}

fn split<const N: usize, const M: usize>() {
    let p = peer_problem_static::<N, M>();
    let mut k = 0usize;
    let kf = Ud::new(SVector::<f64, N>::zeros(), SMatrix::<f64, N, N>::identity()).unwrap();
    let kf = steady_state(kf, &p, &mut k);
    // the bits of the belief after the warm-up (equal fingerprints: equal arithmetic)
    let fingerprint = kf
        .state()
        .iter()
        .chain(kf.u().iter())
        .chain(kf.d().iter())
        .fold(0xcbf2_9ce4_8422_2325u64, |h, v| {
            (h ^ v.to_bits()).wrapping_mul(0x0100_0000_01b3)
        });
    let qf = UdFactors::factor(&p.q, "Q").unwrap();
    let (u, d) = (*kf.u(), *kf.d());
    let iters = 300;
    let t_thornton = median_ns(
        || {
            black_box(
                thornton_update(
                    black_box(&p.phi),
                    black_box(&u),
                    black_box(&d),
                    black_box(&qf.u),
                    black_box(&qf.d),
                )
                .unwrap(),
            );
        },
        iters,
    );
    // the same update with a kept workspace (no allocation per call)
    let mut thornton_work = ThorntonWorkspace::new();
    let (mut uw, mut dw) = (u, d);
    let t_thornton_kept = median_ns(
        || {
            uw.copy_from(&u);
            dw.copy_from(&d);
            thornton_work
                .update(
                    &mut uw,
                    &mut dw,
                    black_box(&p.phi),
                    black_box(&qf.u),
                    black_box(&qf.d),
                )
                .unwrap();
            black_box((&uw, &dw));
        },
        iters,
    );
    let t_factor = median_ns(
        || {
            black_box(UdFactors::factor(black_box(&p.q), "Q").unwrap());
        },
        iters,
    );
    let t_prop = propagate_ns(&kf, &p, iters);
    let t_corr = correct_ns(&kf, &p, &mut k, iters);
    let h_row = p.h.transpose().column(0).into_owned();
    let (mut x, mut uu, mut dd) = (SVector::<f64, N>::zeros(), u, d);
    let t_bierman = median_ns(
        || {
            uu.copy_from(&u);
            dd.copy_from(&d);
            black_box(
                bierman_update(&mut x, &mut uu, &mut dd, black_box(&h_row), 0.01, 0.1).unwrap(),
            );
        },
        iters,
    );
    // whole steps, UD and Joseph, with the same statistic in the same run
    let joseph = Kalman::new(SVector::<f64, N>::zeros(), SMatrix::identity(), Joseph).unwrap();
    let mut joseph = steady_state(joseph, &p, &mut k);
    let mut kf4 = kf.clone();
    let t_step_ud = median_ns(|| step(&mut kf4, &p, &mut k), iters);
    let t_step_joseph = median_ns(|| step(&mut joseph, &p, &mut k), iters);
    // Joseph's two halves, timed as UD's are
    let t_prop_joseph = propagate_ns(&joseph, &p, iters);
    let t_corr_joseph = correct_ns(&joseph, &p, &mut k, iters);
    // the textbook Joseph congruence `(I − KH) P (I − KH)ᵀ + K R Kᵀ`, as the peers compute it
    let congruence = Kalman::new(
        SVector::<f64, N>::zeros(),
        SMatrix::identity(),
        JosephCongruence,
    )
    .unwrap();
    let mut congruence = steady_state(congruence, &p, &mut k);
    let t_step_congruence = median_ns(|| step(&mut congruence, &p, &mut k), iters);
    println!(
        "n {N:2} m {M}: thornton {t_thornton:6.0} (kept workspace {t_thornton_kept:6.0})  propagate {t_prop:6.0}  correct {:6.0}  one bierman {t_bierman:5.0}  factor(Q) {t_factor:5.0}  | step: UD {t_step_ud:6.0}  Joseph {t_step_joseph:6.0}  UD/Joseph {:.2}  | Joseph propagate {t_prop_joseph:6.0}  correct {:6.0}  | Joseph congruence step {t_step_congruence:6.0}  UD/that {:.2}  (ns)  bits {fingerprint:016x}",
        t_corr,
        t_step_ud / t_step_joseph,
        t_corr_joseph,
        t_step_ud / t_step_congruence
    );
}

/// `UD_SPLIT_PROFILE=ud|joseph|thornton`: only whole steps (or the time update alone) at `UD_SPLIT_N` × `UD_SPLIT_M` (21 × 3 by
/// default) for about three seconds, for a profiler (`perf record`, `valgrind`).
fn profile<const N: usize, const M: usize>(form: &str) {
    let p = peer_problem_static::<N, M>();
    let mut k = 0usize;
    let steps: usize = std::env::var("UD_SPLIT_STEPS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(400_000);
    if form == "joseph" {
        let mut kf = Kalman::new(SVector::<f64, N>::zeros(), SMatrix::identity(), Joseph).unwrap();
        (0..steps).for_each(|_| step(&mut kf, &p, &mut k));
    } else if form == "thornton" {
        // the time update alone through a kept workspace, from a steady-state belief
        let kf = Ud::new(SVector::<f64, N>::zeros(), SMatrix::identity()).unwrap();
        let kf = steady_state(kf, &p, &mut k);
        let qf = UdFactors::factor(&p.q, "Q").unwrap();
        let mut work = ThorntonWorkspace::new();
        let (mut u, mut d) = (*kf.u(), *kf.d());
        for _ in 0..steps {
            u.copy_from(kf.u());
            d.copy_from(kf.d());
            work.update(&mut u, &mut d, black_box(&p.phi), &qf.u, &qf.d)
                .unwrap();
            black_box((&u, &d));
        }
    } else {
        let mut kf = Ud::new(SVector::<f64, N>::zeros(), SMatrix::identity()).unwrap();
        (0..steps).for_each(|_| step(&mut kf, &p, &mut k));
    }
}

fn main() {
    if let Ok(form) = std::env::var("UD_SPLIT_PROFILE") {
        let size = std::env::var("UD_SPLIT_SIZE").unwrap_or_else(|_| "21x3".into());
        match size.as_str() {
            "9x3" => profile::<9, 3>(&form),
            "9x6" => profile::<9, 6>(&form),
            "15x3" => profile::<15, 3>(&form),
            "15x6" => profile::<15, 6>(&form),
            "21x6" => profile::<21, 6>(&form),
            _ => profile::<21, 3>(&form),
        }
        return;
    }
    split::<9, 3>();
    split::<9, 6>();
    split::<15, 3>();
    split::<15, 6>();
    split::<21, 3>();
    split::<21, 6>();
}
