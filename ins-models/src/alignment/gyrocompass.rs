//! Analytic gyrocompassing: heading from the averaged gyros once leveled.
//!
//! Stationary, `ω_IB^B = C_L^B ω_IE^L` with `ω_IE^L = Ω (0, cos φ, sin φ)`: the horizontal
//! part of the mean gyro output points north. With `u^B` the up vector from leveling,
//! `n^B ∝ ω̄ − (ω̄·u) u`, `e^B = n^B × u^B`, and `C_L^B = [e n u]`.
//!
//! Accuracy (Titterton & Weston §10.3; Britting 1971): a gyro error `ε_E` along east gives
//! a heading error `ε_E / (Ω cos φ)`; an east accelerometer bias adds `tan φ · b_E / g`
//! through the tilt. With bias uncertainty `σ_b` and angle random walk `N` averaged over
//! `T`, `σ_ψ ≈ √(σ_b² + N²/T) / (Ω cos φ)`.

use super::{AlignmentError, Leveling};
use crate::attitude::euler_from_body_to_enu;
use crate::earth::EARTH_RATE;
use nalgebra::{Matrix3, Vector3};

/// What the gyros can resolve: bias uncertainty and white noise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GyroUncertainty {
    /// Gyro bias standard deviation (turn-on) \[rad/s\].
    pub bias_sigma: f64,
    /// Angle random walk \[rad/√s\].
    pub angle_random_walk: f64,
}

/// Result of leveling plus gyrocompassing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoarseAlignment {
    /// `C_B^L`.
    pub c_b_l: Matrix3<f64>,
    /// Roll \[rad\].
    pub roll: f64,
    /// Pitch \[rad\].
    pub pitch: f64,
    /// Heading (yaw from north, clockwise) \[rad\].
    pub heading: f64,
    /// Predicted heading standard deviation \[rad\].
    pub heading_sigma: f64,
}

/// Heading by gyrocompassing from the mean gyro output `mean_angular_rate` (rad/s) over
/// `duration` seconds, after `leveling`, at `latitude`.
///
/// Refuses with [`AlignmentError::HeadingUnobservable`] when the predicted heading σ exceeds
/// `max_heading_sigma` (e.g. consumer MEMS, whose bias exceeds the earth rate, or near a
/// pole where `Ω cos φ → 0`).
pub fn gyrocompass(
    leveling: &Leveling,
    mean_angular_rate: &Vector3<f64>,
    latitude: f64,
    duration: f64,
    gyro: &GyroUncertainty,
    max_heading_sigma: f64,
) -> Result<CoarseAlignment, AlignmentError> {
    for (what, v) in [
        ("latitude", latitude),
        ("duration", duration),
        ("gyro bias sigma", gyro.bias_sigma),
        ("gyro angle random walk", gyro.angle_random_walk),
        ("heading sigma limit", max_heading_sigma),
    ] {
        if !v.is_finite() {
            return Err(AlignmentError::NotFinite { what, index: 0 });
        }
    }
    if !mean_angular_rate.iter().all(|x| x.is_finite()) {
        return Err(AlignmentError::NotFinite {
            what: "mean angular rate",
            index: 0,
        });
    }
    if duration <= 0.0 || gyro.bias_sigma < 0.0 || gyro.angle_random_walk < 0.0 {
        return Err(AlignmentError::InvalidParameter {
            what: "gyrocompass input",
            reason: "duration must be positive and gyro uncertainties non-negative",
        });
    }
    let horizontal = EARTH_RATE * latitude.cos().abs();
    let uncertainty = (gyro.bias_sigma.powi(2) + gyro.angle_random_walk.powi(2) / duration).sqrt();
    // small-angle σ; beyond ~1 rad the heading is simply unknown
    let heading_sigma = if horizontal > 0.0 {
        (uncertainty / horizontal).min(std::f64::consts::PI)
    } else {
        std::f64::consts::PI
    };
    if heading_sigma > max_heading_sigma || uncertainty >= 0.5 * horizontal {
        return Err(AlignmentError::HeadingUnobservable {
            horizontal_earth_rate: horizontal,
            gyro_uncertainty: uncertainty,
            heading_sigma,
            limit: max_heading_sigma,
        });
    }
    let up = leveling.third_row;
    let w = mean_angular_rate;
    let north = w - up * up.dot(w);
    let north = north / north.norm();
    let east = north.cross(&up);
    let c_l_b = Matrix3::from_columns(&[east, north, up]);
    let c_b_l = c_l_b.transpose();
    let (roll, pitch, heading) = euler_from_body_to_enu(&c_b_l);
    Ok(CoarseAlignment {
        c_b_l,
        roll,
        pitch,
        heading,
        heading_sigma,
    })
}
