//! Deterministic test cases shared by the aids' tests: computed INS states and error states.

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

fn uniform(state: &mut u64) -> f64 {
    // SplitMix64: a fixed, reproducible sequence in [-1, 1)
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

fn vector(state: &mut u64, scale: f64) -> Vector3<f64> {
    Vector3::new(uniform(state), uniform(state), uniform(state)) * scale
}

impl Case {
    /// A 15-state error (ΔR ≈ 2 m, δv ≈ 0.3 m/s, ψ ≈ 3 mrad, gyro bias ≈ 1e-4 rad/s,
    /// accelerometer bias ≈ 0.05 m/s²).
    pub fn error_15(&self) -> SVector<f64, 15> {
        self.error_21().fixed_rows::<15>(0).into_owned()
    }

    /// A 21-state error (the 15 above plus scale factors ≈ 1e-3).
    pub fn error_21(&self) -> SVector<f64, 21> {
        let mut s = self.seed ^ 0xABCD;
        let scales = [2.0, 0.3, 3e-3, 1e-4, 0.05, 1e-3, 1e-3];
        SVector::from_fn(|i, _| uniform(&mut s) * scales[i / 3])
    }
}

/// Twelve fixed cases: latitudes from −70° to 80°, headings all round, speeds to 30 m/s,
/// turn rates to 1 rad/s, lever arms to 2 m.
pub fn cases() -> Vec<Case> {
    (0..12u64)
        .map(|k| {
            let mut s = 1000 + k;
            let lat = (-70.0 + 150.0 * k as f64 / 11.0).to_radians();
            let att = vector(&mut s, 1.0);
            Case {
                geodetic: Vector3::new(lat, uniform(&mut s) * 3.0, 100.0 + 500.0 * uniform(&mut s)),
                v_enu: vector(&mut s, 30.0),
                c_b_l: body_to_enu(0.3 * att[0], 0.3 * att[1], std::f64::consts::PI * att[2]),
                omega_ib_b: vector(&mut s, 1.0),
                lever_arm_b: vector(&mut s, 2.0),
                seed: s,
            }
        })
        .collect()
}
