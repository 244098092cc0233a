//! Observability analysis that reports in state names.
//!
//! The notes (Day 3, Segment 1: "examine the H matrix"; Segment 4: structural observability,
//! the rank of `[Hᵀ ΦᵀHᵀ … (Φᵀ)ⁿ⁻¹Hᵀ]`) ask whether the measurements determine every state.
//! This module answers with numbers an engineer can act on:
//!
//! - [`observability_matrix`]: `𝒪 = [H; HΦ; …; HΦⁿ⁻¹]` for any number of measurement rows;
//! - [`SvdRank`] / [`numerical_rank`]: singular values (faer) and the numerical rank with a
//!   documented [`Tolerance`];
//! - [`StateScaling`]: analysis in comparable units (prior σ or user units);
//! - [`Analyzer`] → [`ObservabilityReport`]: rank, singular values, and the unobservable
//!   subspace in a [readable basis](readable_basis) of [named directions](NamedDirection),
//!   e.g. `unobservable: 0.71·ψ_E − 0.71·b_ay`;
//! - piecewise-constant systems: [`total_observability_matrix`],
//!   [`stripped_observability_matrix`] and the premise of their equivalence
//!   ([`stripping_condition`]), after Goshen-Meskin & Bar-Itzhack (1992);
//! - time-varying systems: [`Epoch`]s, the QR-compressed stack [`StackedObservability`],
//!   the [`observability_gramian`], the [rank along a trajectory](Analyzer::along_trajectory);
//! - degree of observability per state and per direction, from the singular values
//!   ([`StateObservability`], [`DirectionObservability`]) and from a Kalman filter run
//!   ([`filter_observability`]).
//!
//! All of it takes `(Φ_k, H_k)` plus a [`StateLayout`](crate::StateLayout): any error-state
//! model (an INS error model, an aiding sensor's states) plugs in without changes here.
//! Everything is `f64`: the dense decompositions are faer's.

mod basis;
mod degree;
mod epochs;
mod matrix;
mod piecewise;
mod rank;
mod report;
mod scaling;
mod subspace;
mod trajectory;
mod triangular;

pub use basis::{NamedDirection, TERM_THRESHOLD, readable_basis};
pub use degree::{
    DirectionObservability, FilterObservability, OBSERVABLE_STATE_TOL, StateObservability,
    filter_observability,
};
pub use epochs::{
    Epoch, StackedObservability, observability_gramian, stacked_observability_matrix,
};
pub use matrix::{observability_matrix, observability_matrix_blocks};
pub use piecewise::{
    Segment, StrippingCheck, stripped_observability_matrix, stripping_condition,
    total_observability_matrix,
};
pub use rank::{SvdRank, Tolerance, numerical_rank, singular_values};
pub use report::{Analyzer, ObservabilityReport};
pub use scaling::{ScalingKind, StateScaling};
pub use subspace::largest_principal_angle;
pub use trajectory::{EpochRank, TrajectoryObservability};
pub use triangular::triangular_factor;
