//! GNSS pseudorange and pseudorange rate of one satellite, for tightly coupled integration,
//! with the receiver clock bias and drift as appended error states.
//!
//! The antenna sits at `r_a = r + C_L^E C_B^L l^B`; with `r̂ = r + ΔR` (ENU, eq. (18) of the
//! notes, `δA = Â − A`) and `C_B^L = exp([ψ×]) Ĉ_B^L` (the psi-angle definition):
//!
//! $$ r_a^E(\delta x) = \hat r^E + C_L^E\big(\exp([\psi\times])\hat C_B^L l^B - \Delta R\big) $$
//!
//! With the satellite at `r_s^E` (ECEF at the transmission time), the pseudorange is the
//! geometric range, the Sagnac correction for the earth's rotation during the signal's
//! travel, and the receiver clock bias `b = b̂ + δb` (the clock error state is what remains
//! in the corrected pseudorange, `δb = b − b̂`, like the instrument states) (Groves 2013,
//! chs. 8–9, the Sagnac correction and the navigation processor's pseudo-range model, and
//! §14.3.2, the tightly coupled measurement model):
//!
//! $$ \rho = |r_s - r_a| + \frac{\omega_{ie}}{c}\,(x_s y_a - y_s x_a) + b $$
//!
//! and the pseudorange rate is the line-of-sight relative velocity, the rate of the Sagnac
//! term, and the clock drift `d = d̂ + δd`, with `u = (r_s − r_a)/|r_s − r_a|` and the
//! antenna velocity `v_a^E = C_L^E v_a^L` of [`crate::GnssVelocity`] (lever arm `ω × l`):
//!
//! $$ \dot\rho = u^\top (v_s - v_a) + \frac{\omega_{ie}}{c}\,(v_{s,x} y_a + x_s v_{a,y} - v_{s,y} x_a - y_s v_{a,x}) + d $$
//!
//! `H` comes from num-dual; to first order `∂ρ/∂ΔR = u^T C_L^E`, `∂ρ/∂δb = 1`,
//! `∂ρ̇/∂δv = u^T C_L^E`, `∂ρ̇/∂δd = 1` (signs from `δA = Â − A`).

use super::GnssVelocity;
use crate::aid::{Aid, AppendedBlock};
use crate::clock::{CLOCK_BLOCK, ReceiverClock, SPEED_OF_LIGHT};
use crate::constellation::Transmission;
use crate::dynamics::AppendedDynamics;
use crate::error_state::{block3, true_attitude};
use crate::index::ErrorStateIndex;
use estimation_core::Scalar;
use estimation_core::model::Measurement;
use ins_models::earth::{EARTH_RATE, c_enu_to_ecef, geodetic_to_ecef};
use nalgebra::{Matrix3, SMatrix, SVector, Vector2, Vector3};

/// The INS state a satellite measurement is compared with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Receiver {
    /// INS latitude, longitude \[rad\] and height \[m\] (of the IMU).
    pub ins_geodetic: Vector3<f64>,
    /// INS velocity `v̂^L` (ENU) \[m/s\].
    pub ins_velocity_enu: Vector3<f64>,
    /// INS attitude `Ĉ_B^L`.
    pub c_b_l: Matrix3<f64>,
    /// Corrected gyro output `ω̂_IB^B` \[rad/s\] (for the lever-arm velocity).
    pub omega_ib_b: Vector3<f64>,
    /// Antenna lever arm from the IMU, body axes \[m\].
    pub lever_arm_b: Vector3<f64>,
    /// Estimated clock bias `b̂` \[m\] and drift `d̂` \[m/s\].
    pub clock: Vector2<f64>,
    /// The receiver oscillator (the clock block's dynamics).
    pub clock_model: ReceiverClock,
    /// Where the INS blocks sit in the error state.
    pub index: ErrorStateIndex,
    /// Offset of the clock block (bias, drift) in the error state.
    pub clock_index: usize,
}

impl Receiver {
    /// `C_L^E` at the INS point (ENU to ECEF).
    fn c_l_e(&self) -> Matrix3<f64> {
        c_enu_to_ecef(self.ins_geodetic[0], self.ins_geodetic[1])
    }

    /// The antenna's ECEF position `r_a^E(δx)` (module doc).
    pub fn antenna_position<S: Scalar, const N: usize>(&self, x: &SVector<S, N>) -> Vector3<S> {
        let g = &self.ins_geodetic;
        let r_imu = geodetic_to_ecef(g[0], g[1], g[2]).map(S::from_f64);
        let dr = block3(x, self.index.position);
        let psi = block3(x, self.index.attitude);
        let offset = true_attitude(&self.c_b_l, &psi) * self.lever_arm_b.map(S::from_f64) - dr;
        r_imu + self.c_l_e().map(S::from_f64) * offset
    }

    /// The antenna's ECEF velocity `v_a^E(δx)` (the lever-arm model of [`GnssVelocity`]).
    pub fn antenna_velocity<S: Scalar, const N: usize>(&self, x: &SVector<S, N>) -> Vector3<S> {
        let v = GnssVelocity {
            ins_latitude: self.ins_geodetic[0],
            ins_velocity_enu: self.ins_velocity_enu,
            c_b_l: self.c_b_l,
            omega_ib_b: self.omega_ib_b,
            lever_arm_b: self.lever_arm_b,
            velocity_enu: Vector3::zeros(),
            sigma_enu: Vector3::repeat(1.0),
            index: self.index,
        };
        self.c_l_e().map(S::from_f64) * Measurement::<N, 3>::predict(&v, x)
    }

    /// The clock bias and drift `(b̂ + δb, d̂ + δd)`.
    fn clock<S: Scalar, const N: usize>(&self, x: &SVector<S, N>) -> (S, S) {
        let k = self.clock_index;
        (
            S::from_f64(self.clock[0]) + x[k],
            S::from_f64(self.clock[1]) + x[k + 1],
        )
    }
}

/// Geometric range plus the Sagnac correction, from the antenna at `r_a` to the satellite
/// at `r_s` (module doc).
pub fn sagnac_range<S: Scalar>(r_s: &Vector3<S>, r_a: &Vector3<S>) -> S {
    let d = r_s - r_a;
    let sagnac = (r_s[0] * r_a[1] - r_s[1] * r_a[0]) * S::from_f64(EARTH_RATE / SPEED_OF_LIGHT);
    (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt() + sagnac
}

/// Time derivative of [`sagnac_range`] for satellite and antenna moving with `v_s`, `v_a`.
pub fn sagnac_range_rate<S: Scalar>(
    r_s: &Vector3<S>,
    v_s: &Vector3<S>,
    r_a: &Vector3<S>,
    v_a: &Vector3<S>,
) -> S {
    let d = r_s - r_a;
    let range = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    let los_rate = d.dot(&(v_s - v_a)) / range;
    let sagnac = (v_s[0] * r_a[1] + r_s[0] * v_a[1] - v_s[1] * r_a[0] - r_s[1] * v_a[0])
        * S::from_f64(EARTH_RATE / SPEED_OF_LIGHT);
    los_rate + sagnac
}

/// A measured pseudorange of one satellite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pseudorange {
    /// The INS state and clock estimate.
    pub receiver: Receiver,
    /// The satellite at transmission.
    pub satellite: Transmission,
    /// Measured pseudorange \[m\].
    pub pseudorange: f64,
    /// Its standard deviation \[m\].
    pub sigma: f64,
}

impl<const N: usize> Measurement<N, 1> for Pseudorange {
    fn predict<S: Scalar>(&self, x: &SVector<S, N>) -> SVector<S, 1> {
        let r_a = self.receiver.antenna_position(x);
        let (bias, _) = self.receiver.clock(x);
        SVector::<S, 1>::new(sagnac_range(&self.satellite.position.map(S::from_f64), &r_a) + bias)
    }

    fn noise_covariance(&self) -> SMatrix<f64, 1, 1> {
        SMatrix::<f64, 1, 1>::new(self.sigma * self.sigma)
    }
}

impl Aid<1> for Pseudorange {
    fn generated_h<const N: usize>(&self) -> Option<SMatrix<f64, 1, N>> {
        crate::generated_h::appended::pseudorange(self)
    }

    const NAME: &'static str = "pseudorange";

    fn measured(&self) -> SVector<f64, 1> {
        SVector::<f64, 1>::new(self.pseudorange)
    }

    fn appended_states() -> &'static [AppendedBlock] {
        &[CLOCK_BLOCK]
    }

    fn appended_dynamics(&self) -> AppendedDynamics {
        self.receiver.clock_model.appended_dynamics()
    }
}

/// A measured pseudorange rate (Doppler) of one satellite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PseudorangeRate {
    /// The INS state and clock estimate.
    pub receiver: Receiver,
    /// The satellite at transmission.
    pub satellite: Transmission,
    /// Measured pseudorange rate \[m/s\].
    pub rate: f64,
    /// Its standard deviation \[m/s\].
    pub sigma: f64,
}

impl<const N: usize> Measurement<N, 1> for PseudorangeRate {
    fn predict<S: Scalar>(&self, x: &SVector<S, N>) -> SVector<S, 1> {
        let r_a = self.receiver.antenna_position(x);
        let v_a = self.receiver.antenna_velocity(x);
        let (_, drift) = self.receiver.clock(x);
        let c = |v: &Vector3<f64>| v.map(S::from_f64);
        let sat = &self.satellite;
        SVector::<S, 1>::new(
            sagnac_range_rate(&c(&sat.position), &c(&sat.velocity), &r_a, &v_a) + drift,
        )
    }

    fn noise_covariance(&self) -> SMatrix<f64, 1, 1> {
        SMatrix::<f64, 1, 1>::new(self.sigma * self.sigma)
    }
}

impl Aid<1> for PseudorangeRate {
    fn generated_h<const N: usize>(&self) -> Option<SMatrix<f64, 1, N>> {
        crate::generated_h::appended::pseudorange_rate(self)
    }

    const NAME: &'static str = "pseudorange_rate";

    fn measured(&self) -> SVector<f64, 1> {
        SVector::<f64, 1>::new(self.rate)
    }

    fn appended_states() -> &'static [AppendedBlock] {
        &[CLOCK_BLOCK]
    }

    fn appended_dynamics(&self) -> AppendedDynamics {
        self.receiver.clock_model.appended_dynamics()
    }
}

#[cfg(test)]
#[path = "pseudorange_tests.rs"]
mod tests;
