//! Initialization: coarse leveling from averaged accelerometers, gyrocompassing for
//! heading, and a fine-alignment Kalman filter on zero velocity (Day 3, Segment 2,
//! "Initialization: alignment").
//!
//! Conventions: body FRD (x nose, y right wing, z down), local level ENU, `C_B^L` maps body
//! to local level; Euler angles are roll `φ`, pitch `θ`, yaw (heading from north, clockwise)
//! `ψ` in the aerospace 3-2-1 sequence.

pub mod course;
mod error;
mod fine;
mod gyrocompass;
mod leveling;
mod rest;

pub use crate::attitude::{body_to_enu, euler_from_body_to_enu};
pub use error::AlignmentError;
pub use fine::{FineAlignment, FineAlignmentConfig, ImuSample};
pub use gyrocompass::{CoarseAlignment, GyroUncertainty, gyrocompass};
pub use leveling::{Leveling, coarse_level, mean_vector};
pub use rest::{RestConfig, RestDetector};
