//! Coarse leveling: the time average of the accelerometer outputs, scaled by `1/g`, is the
//! third row of `C_B^L` (the notes' "yields third row of DCM to begin fine alignment").
//!
//! Stationary, `a_sf^B = −C_L^B g^L = C_L^B (0, 0, g)`, so `a_sf^B / g = (C_B^L)_{3,·}ᵀ =
//! (sin θ, −sin φ cos θ, −cos φ cos θ)` for an FRD body in ENU: roll
//! `φ = atan2(−a_y, −a_z)`, pitch `θ = atan2(a_x, √(a_y² + a_z²))`.

use super::AlignmentError;
use nalgebra::Vector3;

/// Result of coarse leveling.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Leveling {
    /// Roll \[rad\].
    pub roll: f64,
    /// Pitch \[rad\].
    pub pitch: f64,
    /// The third row of `C_B^L`, `ā_sf^B / |ā_sf^B|` (unit up vector in body axes).
    pub third_row: Vector3<f64>,
    /// The mean specific force \[m/s²\].
    pub mean_specific_force: Vector3<f64>,
}

/// The mean of a sequence of vectors; typed errors for an empty or non-finite input.
pub fn mean_vector(
    samples: &[Vector3<f64>],
    what: &'static str,
) -> Result<Vector3<f64>, AlignmentError> {
    if samples.is_empty() {
        return Err(AlignmentError::NoSamples { what });
    }
    let mut sum = Vector3::zeros();
    for (index, s) in samples.iter().enumerate() {
        if !s.iter().all(|x| x.is_finite()) {
            return Err(AlignmentError::NotFinite { what, index });
        }
        sum += s;
    }
    Ok(sum / samples.len() as f64)
}

/// Roll and pitch from the mean specific force. `gravity` is the expected local gravity;
/// a mean more than 5 % away from it is refused (not stationary).
pub fn coarse_level(
    mean_specific_force: &Vector3<f64>,
    gravity: f64,
) -> Result<Leveling, AlignmentError> {
    if !mean_specific_force.iter().all(|x| x.is_finite()) {
        return Err(AlignmentError::NotFinite {
            what: "mean specific force",
            index: 0,
        });
    }
    let norm = mean_specific_force.norm();
    if !(gravity.is_finite() && gravity > 0.0) || (norm - gravity).abs() > 0.05 * gravity {
        return Err(AlignmentError::NotStationary { norm, gravity });
    }
    let a = mean_specific_force;
    Ok(Leveling {
        roll: (-a[1]).atan2(-a[2]),
        pitch: a[0].atan2((a[1] * a[1] + a[2] * a[2]).sqrt()),
        third_row: a / norm,
        mean_specific_force: *a,
    })
}
