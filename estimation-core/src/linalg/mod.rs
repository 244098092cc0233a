//! Small dense linear algebra that reports: factorizations say where they fail, checks say
//! which element is bad. One decomposition per file.
//!
//! The covariance filters' dense steps go through one interface, [`steps`]: the fast kernels
//! (`dispatch`, `tiled`, `wide`: register tiles, explicit SIMD, run-time CPU dispatch; private
//! to this module) for `f32` and `f64`, and [`reference`](mod@reference), the plain nalgebra expressions,
//! for any other [`Real`](crate::Real).

mod checks;
mod cholesky;
pub(crate) mod dispatch;
mod faer_bridge;
pub mod kernels;
pub mod reference;
pub(crate) mod same_type;
pub mod steps;
pub(crate) mod tiled;
#[cfg(test)]
mod tiled_tests;
pub(crate) mod wide;
mod wide_lanes;

pub use checks::{ensure_finite, ensure_shape, max_asymmetry, symmetrize};
pub use cholesky::Cholesky;
pub use faer_bridge::{faer_view, to_dmatrix, to_faer};
