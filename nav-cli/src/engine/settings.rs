//! What the engine is told: initial state and uncertainty, lever arm, gating, constraints.

use super::correction::ImuCorrection;
use super::filter::FilterChoice;
use nalgebra::{Vector2, Vector3};

/// Initial navigation state and instrument corrections.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InitialState {
    /// Latitude, longitude \[rad\], ellipsoidal height \[m\] of the IMU.
    pub geodetic: Vector3<f64>,
    /// Velocity north, east, down \[m/s\].
    pub velocity_ned: Vector3<f64>,
    /// Roll, pitch, yaw of the body FRD frame relative to NED \[rad\].
    pub attitude: Vector3<f64>,
    /// Initial instrument corrections.
    pub correction: ImuCorrection,
}

/// Initial standard deviations of the error states (blocks absent from the model are
/// ignored).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InitialUncertainty {
    /// Position north, east, down \[m\].
    pub position_ned: Vector3<f64>,
    /// Velocity north, east, down \[m/s\].
    pub velocity_ned: Vector3<f64>,
    /// Attitude roll, pitch, yaw \[rad\] (taken as ψ_N, ψ_E, ψ_U: level and heading).
    pub attitude: Vector3<f64>,
    /// Gyro bias \[rad/s\].
    pub gyro_bias: Vector3<f64>,
    /// Accelerometer bias \[m/s²\].
    pub accel_bias: Vector3<f64>,
    /// Gyro scale factor \[–\].
    pub gyro_scale_factor: Vector3<f64>,
    /// Accelerometer scale factor \[–\].
    pub accel_scale_factor: Vector3<f64>,
}

/// The non-holonomic constraint: applied every `interval` seconds while the vehicle moves
/// faster than `min_speed`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NhcSettings {
    /// Standard deviation of the lateral and vertical body velocity \[m/s\].
    pub sigma: Vector2<f64>,
    /// Seconds between two applications.
    pub interval: f64,
    /// Speed below which the constraint is not applied \[m/s\].
    pub min_speed: f64,
}

/// Zero-velocity updates while a static detector fires: the specific force within
/// `accel_tolerance` of gravity and the angular rate below `gyro_tolerance`, both averaged
/// over the covariance interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZuptSettings {
    /// Standard deviation of each velocity component at rest \[m/s\].
    pub sigma: f64,
    /// Seconds between two applications.
    pub interval: f64,
    /// Angular-rate threshold \[rad/s\].
    pub gyro_tolerance: f64,
    /// Specific-force threshold about gravity \[m/s²\].
    pub accel_tolerance: f64,
}

/// How the engine runs.
#[derive(Debug, Clone, PartialEq)]
pub struct EngineSettings {
    /// The measurement-update form.
    pub filter: FilterChoice,
    /// IMU samples per covariance propagation step (1 = every sample).
    pub covariance_interval: usize,
    /// GNSS antenna lever arm from the IMU, body front, right, down \[m\].
    pub lever_arm_b: Vector3<f64>,
    /// χ² gate probability of the GNSS updates (`None`: no gate).
    pub gate_probability: Option<f64>,
    /// A fixed NIS threshold instead of the probability gate (for inputs whose standard
    /// deviations are known to be optimistic).
    pub gate_nis: Option<f64>,
    /// After this many consecutive rejected GNSS fixes the next one is used ungated, so a
    /// filter that has drifted cannot lock itself out.
    pub gate_reopen_after: usize,
    /// Scale on the GNSS position standard deviations of the input file.
    pub gnss_sigma_scale: f64,
    /// Lower bound on the GNSS position standard deviations \[m\].
    pub gnss_sigma_floor: f64,
    /// Non-holonomic constraint, if used.
    pub nhc: Option<NhcSettings>,
    /// Zero-velocity updates, if used.
    pub zupt: Option<ZuptSettings>,
}

impl Default for EngineSettings {
    fn default() -> Self {
        Self {
            filter: FilterChoice::Joseph,
            covariance_interval: 1,
            lever_arm_b: Vector3::zeros(),
            gate_probability: Some(0.9999),
            gate_nis: None,
            gate_reopen_after: 8,
            gnss_sigma_scale: 1.0,
            gnss_sigma_floor: 0.0,
            nhc: None,
            zupt: None,
        }
    }
}
