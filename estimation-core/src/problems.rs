//! The seeded linear benchmark problem shared with the peer baselines.
//!
//! `../shared/peers/common.py` (Python/numpy, filterpy) and `eigen_kf.cpp` (C++/Eigen) build
//! the same dense linear Kalman problem from one splitmix64 stream, so every implementation
//! runs bit-identical `F, Q, H, R, z` and can cross-check `trace(P)` and `sum(x)` after
//! [`CHECK_STEPS`] steps. This module reimplements that generator exactly, so the Rust
//! benchmarks (`benches/kalman.rs`) time the same problem and the checksum test
//! (`tests/peer_checksum.rs`) proves it is the same problem.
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

use nalgebra::{Const, DefaultAllocator, Dim, Dyn, OMatrix, OVector, allocator::Allocator};

/// Number of distinct measurement vectors; step `k` uses `z[k & (NZ − 1)]`.
pub const NZ: usize = 1024;

/// Number of steps after which the peers print their checksums `trace(P)` and `sum(x)`.
pub const CHECK_STEPS: usize = 1000;

/// The splitmix64 pseudo-random generator (Steele, Lea & Flood 2014), exactly as in the
/// peers' `common.py` and `eigen_kf.cpp`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator with the given seed.
    pub fn new(seed: u64) -> Self {
        Self { state: seed }
    }

    /// The next 64-bit output.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[−1, 1)`: the top 53 bits scaled by `2 / 2⁵³`, minus one.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (2.0 / 9_007_199_254_740_992.0) - 1.0
    }

    /// Uniform in the open interval `(0, 1)`: `(top 53 bits + ½) / 2⁵³` (never 0, so its
    /// logarithm is finite).
    pub fn unit_open(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 0.5) / 9_007_199_254_740_992.0
    }

    /// A standard normal sample by the Box–Muller transform of two [`unit_open`]
    /// draws (the cosine branch; Box & Muller 1958).
    ///
    /// [`unit_open`]: SplitMix64::unit_open
    pub fn normal(&mut self) -> f64 {
        let (u1, u2) = (self.unit_open(), self.unit_open());
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }

    /// A well-conditioned symmetric positive definite `n × n` matrix `A Aᵀ / n + floor I`
    /// from an [`matrix`](SplitMix64::matrix) of uniforms (exactly symmetric).
    pub fn spd(&mut self, n: usize, floor: f64) -> nalgebra::DMatrix<f64> {
        let a = self.matrix(Dyn(n), Dyn(n));
        let m = &a * a.transpose() / n as f64 + nalgebra::DMatrix::identity(n, n) * floor;
        (&m + m.transpose()) * 0.5
    }

    /// An `r × c` matrix of uniforms, filled row by row (numpy's and the C++ peer's order).
    pub fn matrix<R: Dim, C: Dim>(&mut self, r: R, c: C) -> OMatrix<f64, R, C>
    where
        DefaultAllocator: Allocator<R, C>,
    {
        let mut a = OMatrix::<f64, R, C>::zeros_generic(r, c);
        for i in 0..r.value() {
            for j in 0..c.value() {
                a[(i, j)] = self.uniform();
            }
        }
        a
    }
}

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix64_matches_the_published_reference_stream() {
        // splitmix64 with seed 0 (Vigna's reference splitmix64.c): first outputs
        let mut g = SplitMix64::new(0);
        assert_eq!(g.next_u64(), 0xE220_A839_7B1D_CDAF);
        assert_eq!(g.next_u64(), 0x6E78_9E6A_A1B9_65F4);
        assert_eq!(g.next_u64(), 0x06C4_5D18_8009_454F);
    }

    #[test]
    fn static_and_dynamic_problems_are_identical() {
        let s = peer_problem_static::<9, 3>();
        let d = peer_problem(9, 3);
        assert_eq!(s.phi.as_slice(), d.phi.as_slice());
        assert_eq!(s.q.as_slice(), d.q.as_slice());
        assert_eq!(s.h.as_slice(), d.h.as_slice());
        assert_eq!(s.r.as_slice(), d.r.as_slice());
        assert_eq!(s.z[1023].as_slice(), d.z[1023].as_slice());
        // row-major fill: H's first row holds consecutive draws after A and B
        let mut g = SplitMix64::new(12345 + 9000 + 3);
        for _ in 0..2 * 81 {
            g.uniform();
        }
        assert_eq!(d.h[(0, 1)], {
            g.uniform();
            g.uniform()
        });
    }
}
