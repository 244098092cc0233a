//! # estimation-core
//!
//! Trait-based state estimation for navigation: **models describe, filters act.**
//!
//! A process or measurement model is written once, generic over the [`Scalar`] trait. The
//! same function is evaluated with `f64` or `f32` to propagate and predict, with
//! [`num_dual`] dual numbers to obtain exact Jacobians ([`jacobian`]), and (in the `codegen`
//! crate) with a symbolic scalar that emits straight-line Jacobian code and LaTeX. A filter
//! never knows where its Jacobian came from, and a model never knows which filter uses it.
//!
//! The key design choice is the split between the model scalar ([`Scalar`], which needs only
//! arithmetic and elementary functions, so that dual numbers and symbols fit) and the filter
//! float ([`Real`], `f32` or `f64`, which needs the full linear algebra). Filters are generic
//! over the state dimension through nalgebra's [`Dim`](nalgebra::Dim): `Const<N>` gives fully
//! unrolled, allocation-free 15- or 21-state filters; `Dyn` serves states assembled at run
//! time (a JSON problem file, an INS state augmented by aiding-sensor blocks).
//!
//! Every filter implements the one [`Filter`](filter::Filter) trait: propagation with a
//! transition matrix and process noise, and a measurement update that returns an
//! [`UpdateReport`](filter::UpdateReport) (innovation, its covariance, NIS, gating) or a typed
//! [`EstimationError`], in which case the filter is left exactly as it was.
#![warn(missing_docs)]

pub mod consistency;
pub mod convex;
pub mod error;
pub mod filter;
pub mod health;
pub mod jacobian;
pub mod layout;
pub mod linalg;
pub mod model;
pub mod observability;
pub mod random;
pub mod scalar;
pub mod ud;

pub use error::EstimationError;
pub use layout::{Block, StateLayout};
pub use scalar::{AutodiffReal, Real, Scalar};

/// Result type of this crate.
pub type Result<T, E = EstimationError> = std::result::Result<T, E>;
