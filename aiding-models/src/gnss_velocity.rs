//! GNSS velocity of the antenna, with the lever arm and its rotation term `ω × l`.
//!
//! The antenna at `r_a = r + C_B^E l^B` moves relative to the earth with
//! `ṙ_a = v + C_B^L (ω_EB^B × l^B)`, `ω_EB^B = ω_IB^B − C_L^B ω_IE^L` (Groves 2013, §14.3.1,
//! eq. 14.111; the earth rate (11) of the notes). With the error-state relations
//! `v̂ = v + δv`, `ω̂_IB = ω_IB + δω` (eq. (18)), `δω` from the gyro error equations (bias and
//! scale factor, the notes' Day 3 Segment 2), and `C_B^L = exp([ψ×]) Ĉ_B^L`:
//!
//! $$ h(\delta x) = (\hat v - \delta v) + C_B^L\big((\hat\omega_{IB} - \delta\omega - C_L^B\omega_{IE}^L)\times l^B\big) $$
//!
//! The measurement `z` is the GNSS velocity in ENU.

use super::kinematics::body_rate_over_earth;
use crate::aid::Aid;
use crate::error_state::{block3, diagonal_variance, true_attitude};
use crate::index::ErrorStateIndex;
use estimation_core::Scalar;
use estimation_core::model::Measurement;
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

/// A GNSS velocity and the INS state it is compared with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GnssVelocity {
    /// INS latitude \[rad\] (for the earth rate).
    pub ins_latitude: f64,
    /// INS velocity `v̂^L` (ENU) \[m/s\].
    pub ins_velocity_enu: Vector3<f64>,
    /// INS attitude `Ĉ_B^L`.
    pub c_b_l: Matrix3<f64>,
    /// Corrected gyro output `ω̂_IB^B` \[rad/s\].
    pub omega_ib_b: Vector3<f64>,
    /// Antenna lever arm, body axes \[m\].
    pub lever_arm_b: Vector3<f64>,
    /// GNSS velocity, ENU \[m/s\].
    pub velocity_enu: Vector3<f64>,
    /// Its standard deviations, ENU \[m/s\].
    pub sigma_enu: Vector3<f64>,
    /// Where the INS blocks sit in the error state.
    pub index: ErrorStateIndex,
}

impl<const N: usize> Measurement<N, 3> for GnssVelocity {
    fn predict<S: Scalar>(&self, x: &SVector<S, N>) -> SVector<S, 3> {
        let c = |v: &Vector3<f64>| v.map(S::from_f64);
        let i = &self.index;
        let dv = block3(x, i.velocity);
        let c_b_l = true_attitude(&self.c_b_l, &block3(x, i.attitude));
        let w_eb_b = body_rate_over_earth(x, i, &self.omega_ib_b, self.ins_latitude, &c_b_l);
        (c(&self.ins_velocity_enu) - dv) + c_b_l * w_eb_b.cross(&c(&self.lever_arm_b))
    }

    fn noise_covariance(&self) -> SMatrix<f64, 3, 3> {
        diagonal_variance(&self.sigma_enu)
    }
}

impl Aid<3> for GnssVelocity {
    fn generated_h<const N: usize>(&self) -> Option<SMatrix<f64, 3, N>> {
        crate::generated_h::gnss_velocity(self)
    }

    const NAME: &'static str = "gnss_velocity";

    fn measured(&self) -> SVector<f64, 3> {
        self.velocity_enu
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aid::linearize;
    use crate::error_state::true_attitude;
    use crate::testing::{Case, cases};
    use estimation_core::jacobian::{central_difference, measurement_jacobian};
    use ins_models::attitude::skew;
    use ins_models::earth::earth_rate_enu;

    fn aid(c: &Case) -> GnssVelocity {
        GnssVelocity {
            ins_latitude: c.geodetic[0],
            ins_velocity_enu: c.v_enu,
            c_b_l: c.c_b_l,
            omega_ib_b: c.omega_ib_b,
            lever_arm_b: c.lever_arm_b,
            velocity_enu: c.v_enu,
            sigma_enu: Vector3::new(0.05, 0.05, 0.1),
            index: ErrorStateIndex {
                gyro_bias: Some(9),
                gyro_scale_factor: Some(15),
                ..ErrorStateIndex::NINE
            },
        }
    }

    #[test]
    fn jacobian_matches_central_differences_and_the_closed_form() {
        for c in cases() {
            let a = aid(&c);
            let lin: crate::Linearized<21, 3> = linearize(&a);
            let x = c.error_21();
            let fd = central_difference(|x| a.predict(x), &x, 1e-6);
            let at_x = measurement_jacobian(&a, &x).1;
            assert!(
                (at_x - fd).abs().max() < 1e-7,
                "{}",
                (at_x - fd).abs().max()
            );
            // closed form at δx = 0: −I on δv; −[(Ĉ (ω_EB × l))×] on ψ (rotation of the
            // lever-arm velocity) plus Ĉ [l×] C_L^B... on ψ through ω_EB; Ĉ [l×] on δω.
            let l_x = skew(&c.lever_arm_b);
            let dw = c.c_b_l * l_x; // ∂/∂δω of −Ĉ (δω × l) = Ĉ [l×]
            let h = lin.h;
            assert!(
                (h.fixed_view::<3, 3>(0, 3) + Matrix3::identity())
                    .abs()
                    .max()
                    < 1e-15
            );
            assert!((h.fixed_view::<3, 3>(0, 9) - dw).abs().max() < 1e-14);
            let diag_w = Matrix3::from_diagonal(&c.omega_ib_b);
            assert!((h.fixed_view::<3, 3>(0, 15) - dw * diag_w).abs().max() < 1e-14);
            assert_eq!(h.fixed_view::<3, 3>(0, 0), Matrix3::zeros());
            assert_eq!(h.fixed_view::<3, 3>(0, 12), Matrix3::zeros());
        }
    }

    /// The true state from the computed one and an error state (true velocity, attitude and
    /// gyro rate), the antenna velocity by finite differences of the antenna position over a
    /// short interval, against h(δx).
    #[test]
    fn whole_state_perturbation_gives_the_predicted_measurement() {
        for c in cases() {
            let dx = c.error_21();
            let v_true = c.v_enu - Vector3::new(dx[3], dx[4], dx[5]);
            let c_true = true_attitude(&c.c_b_l, &Vector3::new(dx[6], dx[7], dx[8]));
            let bias = Vector3::new(dx[9], dx[10], dx[11]);
            let scale = Vector3::new(dx[15], dx[16], dx[17]);
            let w_true = c.omega_ib_b - bias - scale.component_mul(&c.omega_ib_b);
            // the lever arm turns with the body relative to the earth: rotate C_B^L over ±dt
            // by the body rate relative to the (earth-fixed, locally) level frame
            let w_ie = earth_rate_enu(c.geodetic[0]);
            let w_eb = w_true - c_true.transpose() * w_ie;
            let dt = 1e-4;
            let turn = |s: f64| {
                ins_models::attitude::rotation_matrix(&(-w_ie * s))
                    * c_true
                    * ins_models::attitude::rotation_matrix(&(w_true * s))
            };
            let rate = (turn(dt) - turn(-dt)) * c.lever_arm_b / (2.0 * dt);
            let mut a = aid(&c);
            a.velocity_enu = v_true + rate;
            let z = a.measured();
            let predicted = a.predict(&dx);
            assert!(
                (z - predicted).abs().max() < 1e-8,
                "{}",
                (z - predicted).abs().max()
            );
            // and the rotation term is the ω_EB × l of the model
            assert!((rate - c_true * w_eb.cross(&c.lever_arm_b)).abs().max() < 1e-8);
        }
    }
}
