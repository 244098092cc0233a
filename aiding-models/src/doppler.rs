//! Doppler velocity sensor (radar, DVL): the velocity of the sensor over the ground, in the
//! sensor's own axes, with bias, scale-factor and boresight-misalignment states.
//!
//! The sensor sits at the lever arm `l^B` and moves relative to the earth with
//! `v_s^B = C_L^B v^L + ω_EB^B × l^B` (Groves 2013, §14.3.1, eq. 14.111 in body axes;
//! `ω_EB^B` as in [`GnssVelocity`](crate::GnssVelocity)). Its nominal mounting is `C_B^S`;
//! the true sensor axes are turned from it by the small boresight angles `μ`,
//! `C_B^S,true = exp(−[μ×]) C_B^S` (a rotation of the axes by `μ`, Groves 2013 §2.2.1), and
//! each beam direction reads with scale factor `1 + k` and bias `b` (Groves 2013, §16.2.1):
//!
//! $$ h(\delta x) = (I + \mathrm{diag}(k))\, \exp(-[\mu\times])\, C_B^S \big(C_L^B (\hat v - \delta v) + \omega_{EB}^B \times l^B\big) + b $$
//!
//! with `C_L^B = (exp([ψ×]) Ĉ_B^L)ᵀ`. `K = 1` estimates one scale factor common to the
//! three axes (a DVL's sound-speed error), `K = 3` one per axis.
//!
//! Appended states, in order: `b` (3) \[m/s\], `k` (K) \[–\], `μ` (3) \[rad\], each with its
//! [`StochasticModel`] (see [`crate::AppendedDynamics`]).

use super::kinematics::body_rate_over_earth;
use crate::aid::{Aid, AppendedBlock};
use crate::dynamics::AppendedDynamics;
use crate::error_state::true_attitude;
use crate::error_state::{block3, diagonal_variance};
use crate::index::ErrorStateIndex;
use estimation_core::Scalar;
use estimation_core::model::Measurement;
use ins_models::attitude::rotation_matrix;
use ins_models::error_model::StochasticModel;
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

/// The stochastic models of the Doppler sensor's error states.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DopplerErrors {
    /// Model of each bias component.
    pub bias: StochasticModel,
    /// Model of each scale-factor component.
    pub scale_factor: StochasticModel,
    /// Model of each boresight angle.
    pub boresight: StochasticModel,
}

/// A Doppler velocity measurement and the INS state it is compared with; `K` (1 or 3) is the
/// number of scale-factor states.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DopplerVelocity<const K: usize> {
    /// INS latitude \[rad\] (for the earth rate).
    pub ins_latitude: f64,
    /// INS velocity `v̂^L` (ENU) \[m/s\].
    pub ins_velocity_enu: Vector3<f64>,
    /// INS attitude `Ĉ_B^L`.
    pub c_b_l: Matrix3<f64>,
    /// Corrected gyro output `ω̂_IB^B` \[rad/s\].
    pub omega_ib_b: Vector3<f64>,
    /// Sensor lever arm from the IMU, body axes \[m\].
    pub lever_arm_b: Vector3<f64>,
    /// Nominal mounting `C_B^S` (body to sensor axes).
    pub c_b_s: Matrix3<f64>,
    /// Measured velocity, sensor axes \[m/s\].
    pub velocity_s: Vector3<f64>,
    /// Its standard deviations \[m/s\].
    pub sigma_s: Vector3<f64>,
    /// Where the INS blocks sit in the error state.
    pub index: ErrorStateIndex,
    /// Index of the first appended state (the bias) in the error state.
    pub states: usize,
    /// Stochastic models of the appended states.
    pub errors: DopplerErrors,
}

impl<const K: usize> DopplerVelocity<K> {
    const ONE_OR_THREE: () = assert!(K == 1 || K == 3, "K must be 1 or 3 scale factors");

    /// Offsets of the scale-factor and boresight blocks.
    fn offsets(&self) -> (usize, usize) {
        (self.states + 3, self.states + 3 + K)
    }
}

// ANCHOR: doppler_predict
impl<const N: usize, const K: usize> Measurement<N, 3> for DopplerVelocity<K> {
    fn predict<S: Scalar>(&self, x: &SVector<S, N>) -> SVector<S, 3> {
        let () = Self::ONE_OR_THREE;
        let c = |v: &Vector3<f64>| v.map(S::from_f64);
        let i = &self.index;
        let (k_at, mu_at) = self.offsets();
        let c_b_l = true_attitude(&self.c_b_l, &block3(x, i.attitude));
        let w_eb_b = body_rate_over_earth(x, i, &self.omega_ib_b, self.ins_latitude, &c_b_l);
        let v = c(&self.ins_velocity_enu) - block3(x, i.velocity);
        let v_sensor_b = c_b_l.transpose() * v + w_eb_b.cross(&c(&self.lever_arm_b));
        let mu = block3(x, mu_at);
        let c_b_s = rotation_matrix(&(-mu)) * self.c_b_s.map(S::from_f64);
        let k = Vector3::from_fn(|r, _| x[k_at + if K == 1 { 0 } else { r }]);
        let one = Vector3::repeat(S::one());
        (c_b_s * v_sensor_b).component_mul(&(one + k)) + block3(x, self.states)
    }

    fn noise_covariance(&self) -> SMatrix<f64, 3, 3> {
        diagonal_variance(&self.sigma_s)
    }
}
// ANCHOR_END: doppler_predict

const BIAS: AppendedBlock = ("doppler_bias", &["b_dx", "b_dy", "b_dz"]);
const BORESIGHT: AppendedBlock = ("doppler_boresight", &["μ_x", "μ_y", "μ_z"]);
const BLOCKS_1: [AppendedBlock; 3] = [BIAS, ("doppler_scale_factor", &["k_d"]), BORESIGHT];
const BLOCKS_3: [AppendedBlock; 3] = [
    BIAS,
    ("doppler_scale_factor", &["k_dx", "k_dy", "k_dz"]),
    BORESIGHT,
];

impl<const K: usize> Aid<3> for DopplerVelocity<K> {
    fn generated_h<const N: usize>(&self) -> Option<SMatrix<f64, 3, N>> {
        crate::generated_h::appended::doppler(self)
    }

    const NAME: &'static str = "doppler";

    fn measured(&self) -> SVector<f64, 3> {
        self.velocity_s
    }

    fn appended_states() -> &'static [AppendedBlock] {
        if K == 1 { &BLOCKS_1 } else { &BLOCKS_3 }
    }

    fn appended_dynamics(&self) -> AppendedDynamics {
        let e = &self.errors;
        let mut models = vec![e.bias; 3];
        models.extend(std::iter::repeat_n(e.scale_factor, K));
        models.extend([e.boresight; 3]);
        AppendedDynamics::diagonal(&models)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aid::linearize;
    use crate::testing::{Case, cases};
    use estimation_core::jacobian::{central_difference, measurement_jacobian};
    use estimation_core::random::SplitMix64;
    use ins_models::attitude::skew;

    fn aid<const K: usize>(c: &Case) -> DopplerVelocity<K> {
        DopplerVelocity {
            ins_latitude: c.geodetic[0],
            ins_velocity_enu: c.v_enu,
            c_b_l: c.c_b_l,
            omega_ib_b: c.omega_ib_b,
            lever_arm_b: c.lever_arm_b,
            c_b_s: rotation_matrix(&Vector3::new(0.1, -0.2, 0.3)),
            velocity_s: Vector3::zeros(),
            sigma_s: Vector3::new(0.02, 0.02, 0.05),
            index: ErrorStateIndex {
                gyro_bias: Some(9),
                gyro_scale_factor: Some(15),
                ..ErrorStateIndex::NINE
            },
            states: 21,
            errors: DopplerErrors {
                bias: StochasticModel::RandomConstant,
                scale_factor: StochasticModel::RandomConstant,
                boresight: StochasticModel::RandomConstant,
            },
        }
    }

    /// The 21 INS states of the case and Doppler errors of realistic size (bias ≈ 0.05
    /// m/s, scale ≈ 1 %, boresight ≈ 10 mrad).
    fn error<const N: usize>(c: &Case, seed: u64) -> SVector<f64, N> {
        let mut r = SplitMix64::new(seed);
        let ins = c.error_21();
        SVector::from_fn(|i, _| match i {
            0..21 => ins[i],
            21..24 => 0.05 * r.uniform(),
            _ if i < N - 3 => 0.01 * r.uniform(),
            _ => 0.01 * r.uniform(),
        })
    }

    #[test]
    fn jacobian_matches_central_differences_for_one_and_three_scale_factors() {
        for (n, c) in cases().iter().enumerate() {
            let a1 = aid::<1>(c);
            let x = error::<28>(c, n as u64);
            let fd = central_difference(|x| a1.predict(x), &x, 1e-6);
            let h = measurement_jacobian(&a1, &x).1;
            assert!((h - fd).abs().max() < 1e-7, "{}", (h - fd).abs().max());
            let a3 = aid::<3>(c);
            let x = error::<30>(c, n as u64);
            let fd = central_difference(|x| a3.predict(x), &x, 1e-6);
            let h = measurement_jacobian(&a3, &x).1;
            assert!((h - fd).abs().max() < 1e-7, "{}", (h - fd).abs().max());
        }
    }

    /// At `δx = 0`: `∂h/∂b = I`, `∂h/∂k = diag(C_B^S v_s^B)`, `∂h/∂μ = [(C_B^S v_s^B)×]`,
    /// `∂h/∂δv = −C_B^S C_L^B`.
    #[test]
    fn jacobian_at_zero_has_the_closed_form_of_the_sensor_blocks() {
        for c in cases() {
            let a = aid::<3>(&c);
            let lin: crate::Linearized<30, 3> = linearize(&a);
            let w_eb = c.omega_ib_b
                - c.c_b_l.transpose() * ins_models::earth::earth_rate_enu(c.geodetic[0]);
            let v_s = a.c_b_s * (c.c_b_l.transpose() * c.v_enu + w_eb.cross(&c.lever_arm_b));
            let h = lin.h;
            assert!(
                (h.fixed_view::<3, 3>(0, 21) - Matrix3::identity())
                    .abs()
                    .max()
                    < 1e-15
            );
            assert!(
                (h.fixed_view::<3, 3>(0, 24) - Matrix3::from_diagonal(&v_s))
                    .abs()
                    .max()
                    < 1e-12
            );
            assert!((h.fixed_view::<3, 3>(0, 27) - skew(&v_s)).abs().max() < 1e-12);
            let dv = -a.c_b_s * c.c_b_l.transpose();
            assert!((h.fixed_view::<3, 3>(0, 3) - dv).abs().max() < 1e-14);
            assert!((lin.innovation + v_s).abs().max() < 1e-12);
        }
    }

    #[test]
    fn appended_layout_and_dynamics_follow_the_scale_factor_count() {
        assert_eq!(DopplerVelocity::<1>::appended_dimension(), 7);
        assert_eq!(DopplerVelocity::<3>::appended_dimension(), 9);
        let mut a = aid::<1>(&cases()[0]);
        a.errors.bias = StochasticModel::GaussMarkov {
            sigma: 0.1,
            correlation_time: 50.0,
        };
        let d = a.appended_dynamics();
        assert_eq!(d.dim(), 7);
        assert_eq!(d.f[(0, 0)], -1.0 / 50.0);
        assert_eq!(d.f[(3, 3)], 0.0);
        assert!((d.qc[(2, 2)] - 2.0 * 0.01 / 50.0).abs() < 1e-18);
        let mut layout = estimation_core::StateLayout::new();
        DopplerVelocity::<3>::append_states(&mut layout).unwrap();
        assert_eq!(layout.dim(), 9);
        assert_eq!(layout.range("doppler_boresight").unwrap(), 6..9);
    }
}
