//! The closed-loop error-state GNSS/INS integration engine.
//!
//! ```text
//! IMU sample ──► instrument correction ──► strapdown mechanization (IMU rate)
//!                      ▲                         │
//!                      │                         ▼
//!                feedback of δb, δs       covariance propagation (every k samples)
//!                      ▲                         │
//!                      │                         ▼
//!   position, velocity, attitude ◄── update at aiding epochs (χ² gate) ◄── GNSS, NHC, ZUPT
//!   corrected, error state reset to 0
//! ```
//!
//! - [`Engine<N>`]: one filter with an `N`-state error model ([`ins_models::error_model`]),
//!   the error filter chosen by a [`FilterKind`](estimation_core::filter::FilterKind)
//!   (conventional, Joseph, De Vries, sequential, UD); the
//!   aids are the models of [`aiding_models`].
//! - [`AnyEngine`]: the state model (15 or 21 states) chosen at run time.
//! - [`AugmentedEngine<N, A>`] ([`TightEngine`]): the `N` INS states and appended states —
//!   the receiver clock (tightly coupled: updated per satellite with pseudorange and
//!   pseudorange rate) and the error states of Doppler, barometer and heading sensors
//!   ([`appended`]).
//! - [`integrate`]: the streaming loop over IMU and GNSS readers, with outages by
//!   configuration; memory does not grow with the data length.

mod any;
mod core;
mod correction;
mod driver;
mod error;
mod filter;
mod propagation;
mod settings;
mod solution;

pub use any::{APPENDED_STATES, Aiding, AnyEngine, ModelSpec, StateModel};
pub use core::{Engine, PositionFix};
pub use correction::{ImuCorrection, InstrumentOffsets, correct_instruments, correct_navigation};
pub use driver::{AidCount, Discard, RunPlan, RunSummary, Sink, integrate, integrate_aided};
pub use error::EngineError;
pub use filter::{ErrorFilter, kind_by_name};
pub use propagation::CovariancePropagator;
pub use settings::{EngineSettings, InitialState, InitialUncertainty, NhcSettings, ZuptSettings};
pub use solution::{AidOutcome, Solution};

// augmented engine: INS states + receiver clock (tightly coupled: pseudorange and rate
// updates) + the error states of Doppler, barometer and heading sensors
mod aided;
pub mod appended;
mod augmented;
mod start;
mod tight;
pub use aided::{BarometerReading, DopplerReading, HeadingReading};
pub use appended::{
    AppendedLayout, AugmentedSettings, BarometerSettings, ClockSettings, DopplerSettings,
    HeadingSettings,
};
pub use augmented::{AugmentedPropagator, augment};
pub use tight::{AppendedEstimate, AugmentedEngine, TightEngine, TightSettings};
