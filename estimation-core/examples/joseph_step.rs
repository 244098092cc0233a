//! One predict + Joseph update of `Kalman<f64, Const<N>, Joseph>` on the peers' seeded problem,
//! repeated: a small, deterministic workload for instruction-count profiles
//! (`valgrind --tool=callgrind`) that do not depend on the machine's load.
//!
//! `cargo run --release -p estimation-core --example joseph_step -- [N M STEPS]` with
//! `(N, M)` one of (9,3) (9,6) (15,3) (15,6) (21,3) (21,6) (default 21 6 20000); prints the
//! wall time per step and the checksum `trace P + Σ x`.

use estimation_core::filter::{Filter, Gate, Joseph, Kalman};
#[path = "../benches/support/peer_problem.rs"]
mod peer_problem;
use nalgebra::{SMatrix, SVector};
use peer_problem::{NZ, peer_problem_static};
use std::time::Instant;

fn run<const N: usize, const M: usize>(steps: usize) -> (f64, f64) {
    let p = peer_problem_static::<N, M>();
    let mut kf =
        Kalman::new(SVector::<f64, N>::zeros(), SMatrix::identity(), Joseph).expect("valid prior");
    let t0 = Instant::now();
    for k in 0..steps {
        let x_pred = p.phi * kf.state();
        kf.propagate(x_pred, &p.phi, &p.q).expect("predict");
        let nu = p.z[k & (NZ - 1)] - p.h * kf.state();
        kf.correct(&nu, &p.h, &p.r, Gate::None).expect("update");
    }
    let ns = t0.elapsed().as_nanos() as f64 / steps as f64;
    (ns, kf.covariance_ref().trace() + kf.state().sum())
}

fn main() {
    let a: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|s| s.parse().ok())
        .collect();
    let (n, m, steps) = match a.as_slice() {
        [n, m, s, ..] => (*n, *m, *s),
        [n, m] => (*n, *m, 20_000),
        _ => (21, 6, 20_000),
    };
    let (ns, check) = match (n, m) {
        (9, 3) => run::<9, 3>(steps),
        (9, 6) => run::<9, 6>(steps),
        (15, 3) => run::<15, 3>(steps),
        (15, 6) => run::<15, 6>(steps),
        (21, 3) => run::<21, 3>(steps),
        (21, 6) => run::<21, 6>(steps),
        _ => {
            eprintln!("(n, m) must be one of (9,3) (9,6) (15,3) (15,6) (21,3) (21,6)");
            return;
        }
    };
    println!("n={n} m={m} steps={steps}: {ns:.0} ns/step wall, checksum {check:.12e}");
}
