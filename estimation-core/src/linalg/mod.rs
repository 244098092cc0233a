//! Small dense linear algebra that reports: factorizations say where they fail, checks say
//! which element is bad. One decomposition per file.

mod checks;
mod cholesky;
pub mod kernels;

pub use checks::{ensure_finite, ensure_shape, max_asymmetry, symmetrize};
pub use cholesky::Cholesky;
