//! Inertial error-state models: the canonical 9 states (ΔR, δv, ψ in local level, in this
//! order) in the psi-angle form (eqs. (25)–(27)), the phi-angle form beside it (eqs. (23),
//! (24)) and the transformation `ψ = φ − e`, instrument-error augmentations to 15, 21 and
//! 33 states, and Φ, Q_d for a step.
//!
//! The error dynamics are written once, [`ErrorModel::rates`], generic over the
//! [`Scalar`](estimation_core::Scalar); the dynamics matrix `F` comes from num-dual
//! ([`ErrorModel::dynamics_matrix`]) and is checked against the independently written-out
//! [`nine_state_dynamics_matrix`] and against the nonlinear strapdown equations (tests
//! `error_model_*`).
//!
//! Conventions: local level ENU, body x nose / y right wing / z down, `C_B^L` maps body to
//! local level, `δA = Â − A` (eq. (18)), `Ĉ_B^L = (I − [ψ×]) C_B^L`, and `[ω×]` the
//! standard cross-product matrix (the notes print its transpose, see [`cross`]).

pub mod cross;
mod discretize;
mod error;
mod explicit;
mod instrument;
mod jacobian_method;
mod model;
mod nav_point;
mod phi;
mod psi;
mod sparse;
mod written_out;

pub use discretize::{SeriesOrder, discretize_series, discretize_van_loan, propagate_covariance};
pub use error::ErrorModelError;
pub use explicit::nine_state_dynamics_matrix;
pub use instrument::{Augmentation, StochasticModel, instrument_error};
pub use jacobian_method::JacobianMethod;
pub use model::{
    ErrorModel, FIFTEEN_STATES, FifteenStateModel, NINE_STATES, NineStateModel,
    THIRTY_THREE_STATES, TWENTY_ONE_STATES, ThirtyThreeStateModel, TwentyOneStateModel, WhiteNoise,
};
pub use nav_point::{EarthShape, NavPoint};
pub use phi::{phi_rates, phi_to_psi, psi_to_phi, transport_rate_error};
pub use psi::{InstrumentErrors, gravity_gradient, psi_rates};
pub use sparse::{FSparsity, SparseStep, propagate_covariance_sparse};
