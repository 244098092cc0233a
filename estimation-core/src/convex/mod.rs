//! Convex tools: sensor selection, constrained state estimates, noise identification.
//!
//! The course notes open with "theory vs. reality": which sensors to fit to the states, and
//! the assumption that the noise covariances are known. Three tools answer with convex
//! optimization, solved by Newton methods or by the conic solver clarabel:
//!
//! - [`selection`]: choose `k` of `m` candidate measurements maximizing the posterior
//!   information (D-, A-, E-optimal; Joshi & Boyd 2009), with a certified optimality gap;
//! - [`constrained`]: project an estimate onto linear equality or inequality constraints in
//!   the metric of `P⁻¹` (Simon 2010), with a documented covariance treatment;
//! - [`noise`]: estimate `Q` and `R` from the innovations of a running filter by
//!   autocovariance least squares (Odelson, Rajamani & Rawlings 2006).
//!
//! ## Build features
//! Everything here runs in the default build: the D- and A-optimal relaxations by a barrier
//! Newton method, the E-optimal one by cutting planes (linear programs), projections as
//! quadratic programs, and noise identification with diagonal `Q` and `R` (nonnegativity is
//! positive semidefiniteness for a diagonal matrix). The feature `sdp` adds clarabel's
//! positive-semidefinite cones, which need a system BLAS and LAPACK (Debian:
//! `libopenblas-dev`, `libgfortran-12-dev`): the relaxations as conic programs (a check of
//! the Newton solutions) and noise identification with full `Q` and `R` constrained to be
//! positive semidefinite.
//!
//! All computations are in `f64` on dynamically sized nalgebra matrices: these are design
//! and tuning tools, run once, not inside the filter loop.

#[cfg(feature = "sdp")]
mod openblas;

pub mod conic;
pub mod constrained;
mod error;
pub mod noise;
pub mod selection;

pub use error::ConvexError;

use crate::EstimationError;
use crate::linalg::{ensure_finite, ensure_shape, max_asymmetry};
use nalgebra::DMatrix;

/// Checks that `m` is a finite, symmetric `n × n` matrix (relative asymmetry at most 1e-12).
pub(crate) fn ensure_symmetric(
    what: &'static str,
    m: &DMatrix<f64>,
    n: usize,
) -> Result<(), EstimationError> {
    ensure_shape(what, m, n, n)?;
    ensure_finite(what, m)?;
    let (difference, row, col) = max_asymmetry(m);
    if difference > 1e-12 * m.abs().max().max(f64::MIN_POSITIVE) {
        return Err(EstimationError::NotSymmetric {
            what,
            row,
            col,
            difference,
        });
    }
    Ok(())
}
