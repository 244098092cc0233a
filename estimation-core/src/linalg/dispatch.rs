//! Runtime CPU dispatch of the covariance filter's dense steps (the fast path behind
//! [`steps`](super::steps), for `f32` and `f64`).
//!
//! A plain `cargo build --release` targets baseline x86-64 (SSE2, no FMA). The functions
//! here are compiled once per SIMD target with the [`multiversion`] crate (AVX-512, AVX2 +
//! FMA, and the build's own target) and the best one the CPU supports is chosen at run time,
//! so a generic build runs the same vector code as `-C target-cpu=native`. Dispatch is
//! coarse: one call is a whole `O(n³)` time update or an `O(n² m)` measurement update, never
//! one dot product; the selection is cached, a call costs one atomic load.
//!
//! Two compilations of the same kernels, chosen by the build profile:
//! - [`by_size`], generic over the nalgebra dimensions: in each SIMD clone the sizes of a
//!   `Const<N>` filter are constants (loops over the measurement dimension unroll, no index
//!   is checked at run time). Optimized builds (no `debug_assertions`) use it; each size a
//!   program uses compiles the tiled code and its three clones once more.
//! - [`by_type`], compiled once per float type (`f32`, `f64`, through the sealed
//!   [`DenseKernels`](by_type::DenseKernels)) on slices with run-time sizes: the test profile
//!   (`debug_assertions`) uses it, because there the compile time of hundreds of filter
//!   instantiations matters and their speed does not. Measured on the peers' problem, a
//!   release build of `by_type` takes 20–55 % longer per Joseph step than `by_size`
//!   (`examples/joseph_step.rs`), and the workspace's test build with `by_size` takes
//!   2.3× as long (6.0 against 2.6 minutes on two cores).
//!
//! Both run the same operations in the same order: they give the same bits (tested in
//! `tiled_tests`).
//!
//! The clones differ in vector width only, never in arithmetic: every clone multiplies and
//! adds as the build does ([`FMA_STATIC`](super::tiled::FMA_STATIC): unfused in a plain
//! build, fused with `-C target-cpu=native` on an FMA machine), in the untiled kernels'
//! order. So one build gives the same bits on every x86-64 CPU, and the recorded round-off
//! outcomes of the ill-conditioned tests do not depend on the machine that runs them.
//!
//! The crate-private macro `simd_dispatch!` applies the same target list to any function
//! item (`crate::linalg::dispatch::simd_dispatch! { fn … }`); inside it,
//! `multiversion::target::match_target!` picks per-clone constants.

/// Compiles a function item once per SIMD target of this crate's dispatch (x86-64 AVX-512
/// with FMA, x86-64 AVX2 with FMA, and the build's baseline) and selects the best one the
/// CPU supports at run time (cached after the first call).
///
/// Apply it to a function that does a whole `O(n²)`–`O(n³)` step (the dispatch is a call
/// through a cached selection, not free in an inner loop). The body sees the clone's target
/// features, so `#[inline(always)]` kernels inlined into it use that instruction set; use
/// `multiversion::target::match_target!` in the body for per-clone constants (e.g. the FMA
/// flag of [`tiled`](crate::linalg::tiled)).
macro_rules! simd_dispatch {
    ($($item:tt)*) => {
        #[::multiversion::multiversion(targets(
            "x86_64+avx512f+avx512vl+avx2+fma",
            "x86_64+avx2+fma",
        ))]
        // a build for a CPU with these features (`-C target-cpu=native` here) calls the
        // best clone directly, and the other clones are then never used
        #[cfg_attr(target_feature = "avx2", allow(dead_code))]
        $($item)*
    };
}
#[allow(unused_imports)] // for the UD entry points
pub(crate) use simd_dispatch;

pub mod by_size;
pub mod by_type;

// The test profile compiles the kernels once per float type, optimized builds once per size:
// the same source, the same operations in the same order, the same bits (`tiled_tests`).
#[cfg(not(debug_assertions))]
pub use by_size::{cholesky_gain, congruence_plus, innovation_terms, joseph_update};
#[cfg(debug_assertions)]
pub use by_type::{cholesky_gain, congruence_plus, innovation_terms, joseph_update};
