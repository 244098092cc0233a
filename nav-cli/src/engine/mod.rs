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
//!   the error filter chosen by [`FilterChoice`] (conventional, Joseph, De Vries, UD); the
//!   aids are the models of [`aiding_models`].
//! - [`AnyEngine`]: the state model (15 or 21 states) chosen at run time.
//! - [`TightEngine<N, A>`]: tightly coupled, the `N` INS states and the receiver clock
//!   (`A = N + 2`), updated per satellite with pseudorange and pseudorange rate.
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

pub use any::{AnyEngine, ModelSpec, StateModel};
pub use core::{Engine, PositionFix};
pub use correction::{ImuCorrection, InstrumentOffsets, correct_instruments, correct_navigation};
pub use driver::{Discard, RunPlan, RunSummary, Sink, integrate};
pub use error::EngineError;
pub use filter::{ErrorFilter, FilterChoice};
pub use propagation::CovariancePropagator;
pub use settings::{EngineSettings, InitialState, InitialUncertainty, NhcSettings, ZuptSettings};
pub use solution::{AidOutcome, Solution};

// tightly coupled integration: INS states + receiver clock, pseudorange and rate updates
mod augmented;
mod tight;
pub use augmented::{AugmentedPropagator, augment};
pub use tight::{TightEngine, TightSettings};
