#![allow(dead_code)] // each benchmark, example and test uses part of the fixture
//! The seeded linear benchmark problem shared with the peer baselines (a fixture of the
//! benchmarks, examples and tests, not part of the library).
//!
//! The peers of `peers/` (`common.py` for Python/numpy and filterpy, `eigen_kf.cpp` for
//! C++/Eigen) build the same dense linear Kalman problem from one splitmix64 stream, so every
//! implementation runs bit-identical `F, Q, H, R, z` and can cross-check `trace(P)` and
//! `sum(x)` after [`CHECK_STEPS`] steps. The Rust benchmarks (`benches/kalman.rs`) time the
//! same problem and the checksum test (`tests/peer_checksum.rs`) proves it is the same
//! problem.
//!
//! The problem for state size `n` and measurement size `m` (seed `12345 + 1000 n + m`):
//!
//! - draw, in this order and each filled **row by row** (numpy's order): `A` (`n × n`),
//!   `B` (`n × n`), `H` (`m × n`), `C` (`m × m`), and [`NZ`] measurement vectors of size `m`
//!   (one row each of an `NZ × m` matrix), all uniform in `[−1, 1)`;
//! - `F = 0.95 I + (0.02 / √n) A` (a stable, dense transition matrix),
//! - `Q = 10⁻⁴ (I + B Bᵀ / n)` and `R = 10⁻² (I + C Cᵀ / m)` (symmetric positive definite).
//!
//! Step `k` of a run is `predict(F, Q)` then `update(z[k mod NZ], H, R)`, from `x₀ = 0`,
//! `P₀ = I`.

use estimation_core::random::SplitMix64;
use nalgebra::{Const, DefaultAllocator, Dim, Dyn, OMatrix, OVector, allocator::Allocator};

/// Number of distinct measurement vectors; step `k` uses `z[k & (NZ − 1)]`.
pub const NZ: usize = 1024;

/// Number of steps after which the peers print their checksums `trace(P)` and `sum(x)`.
pub const CHECK_STEPS: usize = 1000;

/// The peers' problem: transition `phi` (`F` in `common.py`), process noise `q`, measurement
/// matrix `h`, measurement noise `r` and the [`NZ`] measurements `z`.
#[derive(Debug, Clone, PartialEq)]
pub struct PeerProblem<N: Dim, M: Dim>
where
    DefaultAllocator: Allocator<N, N> + Allocator<M, N> + Allocator<M, M> + Allocator<M>,
{
    /// State transition matrix `F = 0.95 I + (0.02/√n) A`.
    pub phi: OMatrix<f64, N, N>,
    /// Process noise covariance `Q = 10⁻⁴ (I + B Bᵀ / n)`.
    pub q: OMatrix<f64, N, N>,
    /// Measurement matrix `H`.
    pub h: OMatrix<f64, M, N>,
    /// Measurement noise covariance `R = 10⁻² (I + C Cᵀ / m)`.
    pub r: OMatrix<f64, M, M>,
    /// The [`NZ`] measurement vectors, cycled.
    pub z: Vec<OVector<f64, M>>,
}

/// The problem for sizes given as nalgebra dimensions (`Const<N>` or `Dyn`).
pub fn peer_problem_generic<N: Dim, M: Dim>(n: N, m: M) -> PeerProblem<N, M>
where
    DefaultAllocator: Allocator<N, N> + Allocator<M, N> + Allocator<M, M> + Allocator<M>,
{
    let (nn, mm) = (n.value(), m.value());
    let mut g = SplitMix64::new(12345 + 1000 * nn as u64 + mm as u64);
    let a = g.matrix(n, n);
    let b = g.matrix(n, n);
    let h = g.matrix(m, n);
    let c = g.matrix(m, m);
    let z: Vec<OVector<f64, M>> = (0..NZ)
        .map(|_| OVector::<f64, M>::from_fn_generic(m, Const::<1>, |_, _| g.uniform()))
        .collect();
    let scale = 0.02 / (nn as f64).sqrt();
    let phi = OMatrix::<f64, N, N>::from_fn_generic(n, n, |i, j| {
        let eye = if i == j { 0.95 } else { 0.0 };
        eye + scale * a[(i, j)]
    });
    let q = (OMatrix::<f64, N, N>::identity_generic(n, n) + gram(&b) / nn as f64) * 1e-4;
    let r = (OMatrix::<f64, M, M>::identity_generic(m, m) + gram(&c) / mm as f64) * 1e-2;
    PeerProblem { phi, q, h, r, z }
}

/// `A Aᵀ` summed in one fixed order, so that the static and dynamic problems are
/// bit-identical (nalgebra picks different product kernels for the two).
fn gram<N: Dim>(a: &OMatrix<f64, N, N>) -> OMatrix<f64, N, N>
where
    DefaultAllocator: Allocator<N, N>,
{
    let (n, _) = a.shape_generic();
    OMatrix::<f64, N, N>::from_fn_generic(n, n, |i, j| {
        (0..n.value()).map(|k| a[(i, k)] * a[(j, k)]).sum()
    })
}

/// The problem with run-time sizes.
pub fn peer_problem(n: usize, m: usize) -> PeerProblem<Dyn, Dyn> {
    peer_problem_generic(Dyn(n), Dyn(m))
}

/// The problem with compile-time sizes (the benchmarks' `Kalman<f64, Const<N>, _>`).
pub fn peer_problem_static<const N: usize, const M: usize>() -> PeerProblem<Const<N>, Const<M>> {
    peer_problem_generic(Const::<N>, Const::<M>)
}

/// Floating-point operations of one dense predict plus Joseph-form update as the peers count
/// them (`common.py`'s `kf_flops`; one multiply-add is two flops). This is the numerator of
/// the "flop limit" the benchmark script reports.
pub fn kf_flops(n: usize, m: usize) -> usize {
    8 * n.pow(3)
        + 6 * n * n * m
        + 6 * n * m * m
        + 2 * m.pow(3)
        + 5 * n * n
        + 4 * m * n
        + m * m
        + m
        + n
}
