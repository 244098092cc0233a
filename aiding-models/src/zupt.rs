//! Zero-velocity update: the vehicle is at rest, `v = 0` (Groves 2013, §15.3.1).
//!
//! $$ h(\delta x) = \hat v - \delta v, \qquad z = 0, \qquad H = [0,\ -I,\ 0] $$

use crate::aid::Aid;
use crate::error_state::{block3, diagonal_variance};
use crate::index::ErrorStateIndex;
use estimation_core::Scalar;
use estimation_core::model::Measurement;
use nalgebra::{SMatrix, SVector, Vector3};

/// A pseudo-measurement of zero velocity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZeroVelocity {
    /// INS velocity `v̂^L` (ENU) \[m/s\].
    pub ins_velocity_enu: Vector3<f64>,
    /// Standard deviation of each velocity component at rest \[m/s\].
    pub sigma: f64,
    /// Where the INS blocks sit in the error state.
    pub index: ErrorStateIndex,
}

impl<const N: usize> Measurement<N, 3> for ZeroVelocity {
    fn predict<S: Scalar>(&self, x: &SVector<S, N>) -> SVector<S, 3> {
        self.ins_velocity_enu.map(S::from_f64) - block3(x, self.index.velocity)
    }

    fn noise_covariance(&self) -> SMatrix<f64, 3, 3> {
        diagonal_variance(&Vector3::repeat(self.sigma))
    }
}

impl Aid<3> for ZeroVelocity {
    fn generated_h<const N: usize>(&self) -> Option<SMatrix<f64, 3, N>> {
        crate::generated_h::zupt(self)
    }

    const NAME: &'static str = "zupt";

    fn measured(&self) -> SVector<f64, 3> {
        Vector3::zeros()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aid::linearize;
    use crate::testing::cases;
    use estimation_core::jacobian::central_difference;
    use nalgebra::Matrix3;

    #[test]
    fn jacobian_is_minus_identity_on_velocity_and_the_innovation_is_minus_the_velocity() {
        for c in cases() {
            let a = ZeroVelocity {
                ins_velocity_enu: c.v_enu,
                sigma: 0.02,
                index: ErrorStateIndex::NINE,
            };
            let x = c.error_15();
            let fd = central_difference(|x| a.predict(x), &x, 1e-6);
            let lin: crate::Linearized<15, 3> = linearize(&a);
            assert!((lin.h - fd).abs().max() < 1e-7);
            assert_eq!(lin.h.fixed_view::<3, 3>(0, 3), -Matrix3::identity());
            assert_eq!(lin.innovation, -c.v_enu);
            // whole state: the true velocity v̂ − δv is zero when v̂ = δv
            let at_rest = ZeroVelocity {
                ins_velocity_enu: Vector3::new(x[3], x[4], x[5]),
                ..a
            };
            assert_eq!(at_rest.predict(&x), Vector3::zeros());
        }
    }
}
