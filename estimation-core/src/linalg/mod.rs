//! Small dense linear algebra that reports: factorizations say where they fail, checks say
//! which element is bad. One decomposition per file.

mod checks;
mod cholesky;
pub mod dispatch;
mod faer_bridge;
pub mod kernels;
pub mod tiled;
#[cfg(test)]
mod tiled_tests;
pub mod wide;
mod wide_lanes;

pub use checks::{ensure_finite, ensure_shape, max_asymmetry, symmetrize};
pub use cholesky::Cholesky;
pub use faer_bridge::{faer_view, to_dmatrix, to_faer};
