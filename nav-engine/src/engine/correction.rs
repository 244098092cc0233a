//! Closed-loop feedback: the estimated errors are removed from the mechanization's whole
//! state and accumulated into the instrument corrections, after which the error state is
//! zero again (Groves 2013, §14.1.1 and §14.2.7; the architecture's "error state, closed
//! loop").

use ins_models::attitude::rotation_matrix;
use ins_models::earth::{meridian_radius, prime_vertical_radius};
use ins_models::frames::c_local_to_ecef;
use ins_models::mechanization::{ImuIncrement, NavState};
use nalgebra::{SVector, Vector3};

/// The instrument corrections applied to every IMU increment, in the vehicle frame:
/// `corrected = (raw − b dt) ⊘ (1 + s)` component-wise (the instrument error equations of the
/// notes, Day 3 Segment 2, `raw = (1 + s) ⊙ true + b`, solved for the true value).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ImuCorrection {
    /// Gyro bias \[rad/s\].
    pub gyro_bias: Vector3<f64>,
    /// Accelerometer bias \[m/s²\].
    pub accel_bias: Vector3<f64>,
    /// Gyro scale-factor error \[–\].
    pub gyro_scale_factor: Vector3<f64>,
    /// Accelerometer scale-factor error \[–\].
    pub accel_scale_factor: Vector3<f64>,
}

impl ImuCorrection {
    /// The corrected increment of a raw one.
    pub fn apply(&self, raw: &ImuIncrement) -> ImuIncrement {
        let one = Vector3::repeat(1.0);
        ImuIncrement {
            dt: raw.dt,
            dtheta: (raw.dtheta - self.gyro_bias * raw.dt)
                .component_div(&(one + self.gyro_scale_factor)),
            dv: (raw.dv - self.accel_bias * raw.dt).component_div(&(one + self.accel_scale_factor)),
        }
    }
}

/// Offsets of the instrument blocks in the error state (absent blocks are `None`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct InstrumentOffsets {
    /// Gyro bias block.
    pub gyro_bias: Option<usize>,
    /// Accelerometer bias block.
    pub accel_bias: Option<usize>,
    /// Gyro scale-factor block.
    pub gyro_scale_factor: Option<usize>,
    /// Accelerometer scale-factor block.
    pub accel_scale_factor: Option<usize>,
}

fn block<const N: usize>(dx: &SVector<f64, N>, i: usize) -> Vector3<f64> {
    Vector3::new(dx[i], dx[i + 1], dx[i + 2])
}

/// Removes the estimated INS errors `(ΔR, δv, ψ)` (the first nine states, ENU, psi-angle
/// form, `δA = Â − A`) from a geographic-frame navigation state.
///
/// Position: `φ ← φ̂ − ΔR_N/(M + h)`, `λ ← λ̂ − ΔR_E/((N + h) cos φ)`, `h ← ĥ − ΔR_U` (eqs.
/// (12)–(15) of the notes over a small displacement). Attitude and velocity are first
/// corrected in the computer frame L̂ — `C_B^L̂ = exp([ψ×]) Ĉ_B^L̂` (`Ĉ = (I − [ψ×]) C`),
/// `v^L̂ = v̂ − δv` — and then re-expressed in the corrected local level L by
/// `C_L̂^L = (C_L^E)ᵀ C_L̂^E`, which is the `φ = ψ + e` of eq. (23) done exactly.
pub fn correct_navigation<const N: usize>(nav: &NavState, dx: &SVector<f64, N>) -> NavState {
    let (lat, lon, _) = nav.lat_lon_wander();
    let h = nav.h;
    let dr = block(dx, 0);
    let lat_new = lat - dr[1] / (meridian_radius(lat) + h);
    let lon_new = lon - dr[0] / ((prime_vertical_radius(lat) + h) * lat.cos());
    let c_l_e = *c_local_to_ecef(lat_new, lon_new, 0.0).matrix();
    let c_old_new = c_l_e.transpose() * nav.c_l_e;
    NavState {
        c_b_l: c_old_new * rotation_matrix(&block(dx, 6)) * nav.c_b_l,
        v_l: c_old_new * (nav.v_l - block(dx, 3)),
        c_l_e,
        h: h - dr[2],
    }
}

/// Accumulates the estimated residual instrument errors into the corrections: the error
/// state is what remains in the corrected output (`δb = b − b̂`, `δs = s − ŝ` to first
/// order), so `b̂ ← b̂ + δb̂`, `ŝ ← ŝ + δŝ`.
pub fn correct_instruments<const N: usize>(
    c: &mut ImuCorrection,
    offsets: &InstrumentOffsets,
    dx: &SVector<f64, N>,
) {
    let pairs: [(Option<usize>, &mut Vector3<f64>); 4] = [
        (offsets.gyro_bias, &mut c.gyro_bias),
        (offsets.accel_bias, &mut c.accel_bias),
        (offsets.gyro_scale_factor, &mut c.gyro_scale_factor),
        (offsets.accel_scale_factor, &mut c.accel_scale_factor),
    ];
    for (offset, value) in pairs {
        if let Some(i) = offset {
            *value += block(dx, i);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn correcting_a_perturbed_state_recovers_the_truth_to_second_order() {
        let truth = NavState::from_geodetic(
            0.7,
            -1.8,
            1600.0,
            0.0,
            &Vector3::new(3.0, -12.0, 0.2),
            &ins_models::attitude::Euler::new(0.02, -0.03, 2.5),
        );
        // computed state: position off by ΔR (ENU), velocity by δv, attitude by ψ
        let dx = SVector::<f64, 9>::from_column_slice(&[
            1.5, -2.0, 0.7, 0.05, -0.03, 0.02, 2e-3, -1e-3, 4e-3,
        ]);
        let (lat, lon, _) = truth.lat_lon_wander();
        let r = truth.position_ecef()
            + ins_models::earth::c_enu_to_ecef(lat, lon) * Vector3::new(1.5, -2.0, 0.7);
        let (la, lo, h) = ins_models::earth::ecef_to_geodetic(&r);
        let c_l_e = *c_local_to_ecef(la, lo, 0.0).matrix();
        let c_b_e_truth = truth.c_l_e * truth.c_b_l;
        // Ĉ_B^L̂ = (I − [ψ×]) C_B^L̂ with C_B^L̂ the true body attitude in computer axes
        let c_true_in_computed = c_l_e.transpose() * c_b_e_truth;
        let computed = NavState {
            c_b_l: rotation_matrix(&(-block(&dx, 6))) * c_true_in_computed,
            v_l: c_l_e.transpose() * truth.c_l_e * truth.v_l + block(&dx, 3),
            c_l_e,
            h,
        };
        let corrected = correct_navigation(&computed, &dx);
        assert!(corrected.position_error_enu(&truth).norm() < 1e-6);
        assert!((corrected.v_l - truth.v_l).norm() < 1e-9);
        assert!(corrected.attitude_error_enu(&truth).norm() < 1e-12);
    }

    #[test]
    fn instrument_corrections_invert_the_error_equation() {
        let c = ImuCorrection {
            gyro_bias: Vector3::new(1e-3, -2e-3, 5e-4),
            accel_bias: Vector3::new(0.1, -0.05, 0.02),
            gyro_scale_factor: Vector3::new(1e-3, -2e-3, 3e-3),
            accel_scale_factor: Vector3::new(-1e-3, 2e-3, 5e-4),
        };
        let (w, f, dt) = (
            Vector3::new(0.1, -0.2, 0.3),
            Vector3::new(0.5, 0.2, -9.8),
            0.01,
        );
        let one = Vector3::repeat(1.0);
        let raw = ImuIncrement {
            dt,
            dtheta: (w.component_mul(&(one + c.gyro_scale_factor)) + c.gyro_bias) * dt,
            dv: (f.component_mul(&(one + c.accel_scale_factor)) + c.accel_bias) * dt,
        };
        let out = c.apply(&raw);
        assert!((out.dtheta - w * dt).norm() < 1e-16);
        assert!((out.dv - f * dt).norm() < 1e-15);
        let mut acc = ImuCorrection::default();
        let offsets = InstrumentOffsets {
            gyro_bias: Some(9),
            accel_bias: Some(12),
            gyro_scale_factor: None,
            accel_scale_factor: Some(15),
        };
        let dx = SVector::<f64, 18>::from_fn(|i, _| i as f64);
        correct_instruments(&mut acc, &offsets, &dx);
        assert_eq!(acc.gyro_bias, Vector3::new(9.0, 10.0, 11.0));
        assert_eq!(acc.accel_bias, Vector3::new(12.0, 13.0, 14.0));
        assert_eq!(acc.gyro_scale_factor, Vector3::zeros());
        assert_eq!(acc.accel_scale_factor, Vector3::new(15.0, 16.0, 17.0));
    }
}
