//! GNSS position of the antenna, with the antenna lever arm in body axes.
//!
//! The measurement is the GNSS fix expressed as an ENU offset, in metres, from the INS
//! position `(φ̂, λ̂, ĥ)` (the position-rate relations (12)–(15) of the notes integrated over
//! a small displacement, with the WGS-84 radii `M`, `N` of the INS point):
//!
//! $$ z = \big[(\lambda_g - \hat\lambda)(N + \hat h)\cos\hat\varphi,\ (\varphi_g - \hat\varphi)(M + \hat h),\ h_g - \hat h\big] $$
//!
//! The antenna sits at `r_a = r + C_B^L l^B`. With `r̂ = r + ΔR` (eq. (18), `δA = Â − A`)
//! and `C_B^L = exp([ψ×]) Ĉ_B^L`,
//!
//! $$ h(\delta x) = r_a - \hat r = -\Delta R + \exp([\psi\times])\,\hat C_B^L\, l^B, \qquad H = \big[-I,\ 0,\ -[(\hat C_B^L l^B)\times],\ 0\big] $$
//!
//! (Groves 2013, §14.3.1, eq. 14.107, in the psi-angle form.)

use crate::aid::Aid;
use crate::error_state::{block3, diagonal_variance, true_attitude};
use crate::index::ErrorStateIndex;
use estimation_core::Scalar;
use estimation_core::model::Measurement;
use ins_models::earth::{meridian_radius, prime_vertical_radius};
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

/// A GNSS position fix and the INS state it is compared with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GnssPosition {
    /// INS latitude, longitude \[rad\] and height \[m\] (of the IMU).
    pub ins_geodetic: Vector3<f64>,
    /// INS attitude `Ĉ_B^L` (body to ENU).
    pub c_b_l: Matrix3<f64>,
    /// Antenna lever arm from the IMU, body axes (front, right, down) \[m\].
    pub lever_arm_b: Vector3<f64>,
    /// GNSS latitude, longitude \[rad\] and height \[m\] of the antenna.
    pub fix_geodetic: Vector3<f64>,
    /// Standard deviations of the fix, east, north, up \[m\].
    pub sigma_enu: Vector3<f64>,
    /// Where the INS blocks sit in the error state.
    pub index: ErrorStateIndex,
}

impl<const N: usize> Measurement<N, 3> for GnssPosition {
    fn predict<S: Scalar>(&self, x: &SVector<S, N>) -> SVector<S, 3> {
        let dr = block3(x, self.index.position);
        let psi = block3(x, self.index.attitude);
        let lever = self.lever_arm_b.map(S::from_f64);
        true_attitude(&self.c_b_l, &psi) * lever - dr
    }

    fn noise_covariance(&self) -> SMatrix<f64, 3, 3> {
        diagonal_variance(&self.sigma_enu)
    }
}

impl Aid<3> for GnssPosition {
    fn generated_h<const N: usize>(&self) -> Option<SMatrix<f64, 3, N>> {
        crate::generated_h::gnss_position(self)
    }

    const NAME: &'static str = "gnss_position";

    fn measured(&self) -> SVector<f64, 3> {
        let [lat, lon, h] = [
            self.ins_geodetic[0],
            self.ins_geodetic[1],
            self.ins_geodetic[2],
        ];
        let m = meridian_radius(lat) + h;
        let n = prime_vertical_radius(lat) + h;
        Vector3::new(
            (self.fix_geodetic[1] - lon) * n * lat.cos(),
            (self.fix_geodetic[0] - lat) * m,
            self.fix_geodetic[2] - h,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aid::linearize;
    use crate::error_state::true_attitude;
    use crate::testing::{Case, cases};
    use estimation_core::jacobian::central_difference;
    use ins_models::attitude::skew;
    use ins_models::earth::{ecef_to_geodetic, geodetic_to_ecef};

    fn aid(c: &Case) -> GnssPosition {
        GnssPosition {
            ins_geodetic: c.geodetic,
            c_b_l: c.c_b_l,
            lever_arm_b: c.lever_arm_b,
            fix_geodetic: c.geodetic,
            sigma_enu: Vector3::new(0.01, 0.02, 0.03),
            index: ErrorStateIndex::NINE,
        }
    }

    #[test]
    fn jacobian_matches_central_differences_and_the_closed_form() {
        for c in cases() {
            let a = aid(&c);
            let lin: crate::Linearized<15, 3> = linearize(&a);
            let fd = central_difference(|x| a.predict(x), &c.error_15(), 1e-6);
            let at_x = estimation_core::jacobian::measurement_jacobian(&a, &c.error_15()).1;
            assert!(
                (at_x - fd).abs().max() < 1e-7,
                "{}",
                (at_x - fd).abs().max()
            );
            let mut closed = SMatrix::<f64, 3, 15>::zeros();
            closed
                .fixed_view_mut::<3, 3>(0, 0)
                .copy_from(&(-Matrix3::identity()));
            closed
                .fixed_view_mut::<3, 3>(0, 6)
                .copy_from(&(-skew(&(c.c_b_l * c.lever_arm_b))));
            assert!((lin.h - closed).abs().max() < 1e-15);
            assert_eq!(
                lin.r,
                Matrix3::from_diagonal(&Vector3::new(1e-4, 4e-4, 9e-4))
            );
        }
    }

    /// Builds the true state from the computed one and an error state, with exact ECEF
    /// geometry, places the antenna, and checks that the measurement formed from that
    /// antenna position equals h(δx) to second order in δx.
    #[test]
    fn whole_state_perturbation_gives_the_predicted_measurement() {
        for c in cases() {
            let dx = c.error_15();
            let (lat, lon, h) = (c.geodetic[0], c.geodetic[1], c.geodetic[2]);
            let c_enu_e = ins_models::earth::c_enu_to_ecef(lat, lon);
            let r_ins = geodetic_to_ecef(lat, lon, h);
            let dr = Vector3::new(dx[0], dx[1], dx[2]);
            let psi = Vector3::new(dx[6], dx[7], dx[8]);
            let r_true = r_ins - c_enu_e * dr;
            let c_b_e_true = c_enu_e * true_attitude(&c.c_b_l, &psi);
            let (la, lo, ha) = ecef_to_geodetic(&(r_true + c_b_e_true * c.lever_arm_b));
            let mut a = aid(&c);
            a.fix_geodetic = Vector3::new(la, lo, ha);
            let predicted = a.predict(&dx);
            let z = a.measured();
            // second-order terms of the curvilinear offset: ≈ |ΔR + l|²/R (R ≈ 6.4e6 m),
            // a few µm for the metre-sized offsets here
            let bound = 2.0 * (dr.norm() + c.lever_arm_b.norm()).powi(2) / 6.3e6;
            let worst = (z - predicted).abs().max();
            assert!(worst < bound, "{worst} > {bound}");
        }
    }
}
