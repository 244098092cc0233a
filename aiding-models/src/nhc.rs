//! Non-holonomic constraint of a land vehicle: no sideslip, no vertical motion in body axes.
//!
//! A wheeled vehicle that neither skids nor jumps has zero lateral and vertical velocity in
//! its own frame (Sukkarieh 2000; Shin 2001, §5.3; Groves 2013, §15.4.3). With the IMU axes
//! aligned to the vehicle (front, right, down) and `v^B = C_L^B v^L`,
//!
//! $$ h(\delta x) = \big[(C_B^L)^\mathsf{T} (\hat v - \delta v)\big]_{y,z}, \qquad z = [0, 0] $$
//!
//! with `C_B^L = exp([ψ×]) Ĉ_B^L`. The IMU is assumed near the rear axle (a lever arm to
//! the non-holonomic point would add `ω × l`, as in [`GnssVelocity`](crate::GnssVelocity)).

use crate::aid::Aid;
use crate::error_state::{block3, diagonal_variance, true_attitude};
use crate::index::ErrorStateIndex;
use estimation_core::Scalar;
use estimation_core::model::Measurement;
use nalgebra::{Matrix3, SMatrix, SVector, Vector2, Vector3};

/// A pseudo-measurement of zero lateral and vertical body velocity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NonHolonomic {
    /// INS velocity `v̂^L` (ENU) \[m/s\].
    pub ins_velocity_enu: Vector3<f64>,
    /// INS attitude `Ĉ_B^L`.
    pub c_b_l: Matrix3<f64>,
    /// Standard deviations of the lateral and vertical body velocity \[m/s\].
    pub sigma: Vector2<f64>,
    /// Where the INS blocks sit in the error state.
    pub index: ErrorStateIndex,
}

impl<const N: usize> Measurement<N, 2> for NonHolonomic {
    fn predict<S: Scalar>(&self, x: &SVector<S, N>) -> SVector<S, 2> {
        let v = self.ins_velocity_enu.map(S::from_f64) - block3(x, self.index.velocity);
        let c_b_l = true_attitude(&self.c_b_l, &block3(x, self.index.attitude));
        let v_b = c_b_l.transpose() * v;
        Vector2::new(v_b[1], v_b[2])
    }

    fn noise_covariance(&self) -> SMatrix<f64, 2, 2> {
        diagonal_variance(&self.sigma)
    }
}

impl Aid<2> for NonHolonomic {
    fn generated_h<const N: usize>(&self) -> Option<SMatrix<f64, 2, N>> {
        crate::generated_h::nhc(self)
    }

    const NAME: &'static str = "nhc";

    fn measured(&self) -> SVector<f64, 2> {
        Vector2::zeros()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aid::linearize;
    use crate::testing::cases;
    use estimation_core::jacobian::{central_difference, measurement_jacobian};
    use ins_models::attitude::skew;

    fn aid(c: &crate::testing::Case) -> NonHolonomic {
        NonHolonomic {
            ins_velocity_enu: c.v_enu,
            c_b_l: c.c_b_l,
            sigma: Vector2::new(0.1, 0.1),
            index: ErrorStateIndex::NINE,
        }
    }

    #[test]
    fn jacobian_matches_central_differences_and_the_closed_form() {
        for c in cases() {
            let a = aid(&c);
            let x = c.error_15();
            let fd = central_difference(|x| a.predict(x), &x, 1e-6);
            assert!((measurement_jacobian(&a, &x).1 - fd).abs().max() < 1e-7);
            let lin: crate::Linearized<15, 2> = linearize(&a);
            // ∂/∂δv = −C_L^B ; ∂/∂ψ of (exp(ψ×)Ĉ)ᵀ v = Ĉᵀ (I − [ψ×]) v → Ĉᵀ [v×]
            let c_l_b = c.c_b_l.transpose();
            let dpsi = c_l_b * skew(&c.v_enu);
            for r in 0..2 {
                for k in 0..3 {
                    assert!((lin.h[(r, 3 + k)] + c_l_b[(r + 1, k)]).abs() < 1e-14);
                    assert!((lin.h[(r, 6 + k)] - dpsi[(r + 1, k)]).abs() < 1e-12);
                }
            }
            let v_b = c_l_b * c.v_enu;
            assert!((lin.innovation + Vector2::new(v_b[1], v_b[2])).abs().max() < 1e-12);
        }
    }

    /// A vehicle moving along its own x axis satisfies the constraint exactly: the true
    /// state gives h = 0 however the computed state is in error.
    #[test]
    fn whole_state_perturbation_gives_zero_for_a_vehicle_moving_straight() {
        for c in cases() {
            let dx = c.error_15();
            let c_true = true_attitude(&c.c_b_l, &Vector3::new(dx[6], dx[7], dx[8]));
            let v_true = c_true * Vector3::new(12.0, 0.0, 0.0);
            let mut a = aid(&c);
            a.ins_velocity_enu = v_true + Vector3::new(dx[3], dx[4], dx[5]);
            assert!(a.predict(&dx).abs().max() < 1e-12);
        }
    }
}
