//! Deterministic test cases shared by the aids' tests: computed INS states and error states.

use estimation_core::random::SplitMix64;
use ins_models::alignment::body_to_enu;
use nalgebra::{Matrix3, SVector, Vector3};

/// One computed INS state and the IMU output at it.
pub struct Case {
    /// Latitude, longitude \[rad\], height \[m\].
    pub geodetic: Vector3<f64>,
    /// ENU velocity \[m/s\].
    pub v_enu: Vector3<f64>,
    /// `Ĉ_B^L`.
    pub c_b_l: Matrix3<f64>,
    /// Gyro output \[rad/s\].
    pub omega_ib_b: Vector3<f64>,
    /// Lever arm \[m\].
    pub lever_arm_b: Vector3<f64>,
    seed: u64,
}

fn vector(rng: &mut SplitMix64, scale: f64) -> Vector3<f64> {
    Vector3::new(rng.uniform(), rng.uniform(), rng.uniform()) * scale
}

impl Case {
    /// A 15-state error (ΔR ≈ 2 m, δv ≈ 0.3 m/s, ψ ≈ 3 mrad, gyro bias ≈ 1e-4 rad/s,
    /// accelerometer bias ≈ 0.05 m/s²).
    pub fn error_15(&self) -> SVector<f64, 15> {
        self.error_21().fixed_rows::<15>(0).into_owned()
    }

    /// A 21-state error (the 15 above plus scale factors ≈ 1e-3).
    pub fn error_21(&self) -> SVector<f64, 21> {
        let mut s = SplitMix64::new(self.seed ^ 0xABCD);
        let scales = [2.0, 0.3, 3e-3, 1e-4, 0.05, 1e-3, 1e-3];
        SVector::from_fn(|i, _| s.uniform() * scales[i / 3])
    }
}

/// Twelve fixed cases: latitudes from −70° to 80°, headings all round, speeds to 30 m/s,
/// turn rates to 1 rad/s, lever arms to 2 m.
pub fn cases() -> Vec<Case> {
    (0..12u64)
        .map(|k| {
            let mut s = SplitMix64::new(1000 + k);
            let lat = (-70.0 + 150.0 * k as f64 / 11.0).to_radians();
            let att = vector(&mut s, 1.0);
            Case {
                geodetic: Vector3::new(lat, s.uniform() * 3.0, 100.0 + 500.0 * s.uniform()),
                v_enu: vector(&mut s, 30.0),
                c_b_l: body_to_enu(0.3 * att[0], 0.3 * att[1], std::f64::consts::PI * att[2]),
                omega_ib_b: vector(&mut s, 1.0),
                lever_arm_b: vector(&mut s, 2.0),
                seed: s.next_u64(),
            }
        })
        .collect()
}
