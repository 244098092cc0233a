//! The closed-loop error-state GNSS/INS integration engine.
//!
//! ```text
//! IMU sample ──► instrument correction ──► strapdown mechanization (IMU rate)
//!                      ▲                         │
//!                      │                         ▼
//!                feedback of δb, δs       covariance propagation (every k samples)
//!                      ▲                         │
//!                      │                         ▼
//!   position, velocity, attitude ◄── each sensor's update at its readings' times (gated)
//!   corrected, error state reset to 0
//! ```
//!
//! - [`Engine<N, A>`]: one filter of `N` INS error states ([`ins_models::error_model`])
//!   followed by the states its sensors append, `A` in all; the error filter chosen by a
//!   [`FilterKind`](estimation_core::filter::FilterKind) (conventional, Joseph, De Vries,
//!   sequential, UD).
//! - [`Sensor`] and [`Fuse`]: what an aid is to the engine (its readings, its appended
//!   states, its update through a [`Fusion`]); the built-in ones are in
//!   `nav_run::sensors`.
//! - [`AnyEngine`]: the INS model (15 or 21 states) and the size chosen at run time.
//! - [`integrate`]: the streaming loop over the IMU samples and the sensors' readings, with
//!   outages by configuration; memory does not grow with the data length.

mod any;
pub mod appended;
mod core;
mod correction;
mod driver;
mod error;
mod filter;
mod propagation;
mod sensor;
mod settings;
mod solution;
mod start;

pub use any::{APPENDED_CAPACITY, AnyEngine, AnySize, ModelSpec, StateModel};
pub use core::{AppendedEstimate, Engine};
pub use correction::{ImuCorrection, InstrumentOffsets, correct_instruments, correct_navigation};
pub use driver::{
    AidCount, Discard, GapBridge, ImuGapPolicy, RATE_SAMPLES, RunPlan, RunSummary, Sink, integrate,
};
pub use error::EngineError;
pub use filter::{ErrorFilter, kind_by_name};
pub use propagation::CovariancePropagator;
pub use sensor::{Appended, Due, Feed, Fuse, Fusion, Readings, Sensor, Timed};
pub use settings::{EngineSettings, InitialState, InitialUncertainty, RunStart};
pub use solution::{AidOutcome, Solution};
