//! # ins-models
//!
//! Frames, the WGS-84 earth, strapdown mechanization, inertial instrument error models and
//! the psi-angle error-state models, written once, generic over the scalar.
#![warn(missing_docs)]

pub mod alignment;
pub mod allan;
pub mod attitude;
pub mod earth;
pub mod error;
pub mod error_model;
pub mod frames;
pub mod generated;
pub mod imu_errors;
pub mod mechanization;
pub mod simulator;
pub mod transport_rate;

pub use error::InsError;
