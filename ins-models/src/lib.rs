//! # ins-models
//!
//! Frames, the WGS-84 earth, strapdown mechanization, inertial instrument error models and
//! the psi-angle error-state models, written once, generic over the scalar.
#![warn(missing_docs)]

pub mod alignment;
pub mod earth;
pub mod error_model;
