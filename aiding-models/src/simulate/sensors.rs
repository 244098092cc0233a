//! The sensor simulators: each reads the truth and adds its errors.

use super::{ErrorStates, SensorErrors, normal3};
use crate::doppler::DopplerErrors;
use crate::heading::wrap_angle;
use estimation_core::random::SplitMix64;
use ins_models::attitude::rotation_matrix;
use ins_models::earth::{earth_rate_enu, meridian_radius, prime_vertical_radius};
use ins_models::error_model::StochasticModel;
use ins_models::simulator::TruthSample;
use nalgebra::{Matrix3, Vector3};

/// `C_B^L` of the truth (ENU).
fn attitude(t: &TruthSample) -> Matrix3<f64> {
    t.euler.to_dcm_enu()
}

/// Velocity over the earth of a point at `lever_arm_b`, ENU: `v + C_B^L (ω_EB^B × l)`.
fn point_velocity(t: &TruthSample, lever_arm_b: &Vector3<f64>) -> Vector3<f64> {
    let c = attitude(t);
    let w_eb = t.omega_ib_b - c.transpose() * earth_rate_enu(t.lat);
    t.v_enu + c * w_eb.cross(lever_arm_b)
}

/// A GNSS receiver: antenna position fixes and velocities from the truth at the lever
/// arm, each with white ENU noise.
#[derive(Debug, Clone)]
pub struct GnssReceiver {
    /// Antenna lever arm, body axes \[m\].
    pub lever_arm_b: Vector3<f64>,
    /// Position noise standard deviations, ENU \[m\].
    pub sigma_position_enu: Vector3<f64>,
    /// Velocity noise standard deviations, ENU \[m/s\].
    pub sigma_velocity_enu: Vector3<f64>,
    rng: SplitMix64,
}

impl GnssReceiver {
    /// A receiver with its own seeded noise.
    pub fn new(
        lever_arm_b: Vector3<f64>,
        sigma_position_enu: Vector3<f64>,
        sigma_velocity_enu: Vector3<f64>,
        seed: u64,
    ) -> Self {
        Self {
            lever_arm_b,
            sigma_position_enu,
            sigma_velocity_enu,
            rng: SplitMix64::new(seed),
        }
    }

    /// A position fix: latitude, longitude \[rad\], height \[m\] of the antenna.
    pub fn position(&mut self, t: &TruthSample) -> Vector3<f64> {
        let d = attitude(t) * self.lever_arm_b + normal3(&mut self.rng, &self.sigma_position_enu);
        let m = meridian_radius(t.lat) + t.h;
        let n = prime_vertical_radius(t.lat) + t.h;
        Vector3::new(
            t.lat + d[1] / m,
            t.lon + d[0] / (n * t.lat.cos()),
            t.h + d[2],
        )
    }

    /// A velocity, ENU \[m/s\].
    pub fn velocity(&mut self, t: &TruthSample) -> Vector3<f64> {
        point_velocity(t, &self.lever_arm_b) + normal3(&mut self.rng, &self.sigma_velocity_enu)
    }
}

/// A Doppler velocity sensor with bias, scale-factor (`K` = 1 or 3) and boresight errors.
#[derive(Debug, Clone)]
pub struct DopplerSensor<const K: usize> {
    /// Sensor lever arm, body axes \[m\].
    pub lever_arm_b: Vector3<f64>,
    /// Nominal mounting `C_B^S`.
    pub c_b_s: Matrix3<f64>,
    /// Noise standard deviations, sensor axes \[m/s\].
    pub sigma_s: Vector3<f64>,
    errors: ErrorStates,
    rng: SplitMix64,
}

impl<const K: usize> DopplerSensor<K> {
    /// A sensor with injected initial errors `(b, k, μ)` (`3 + K + 3` values, in the order
    /// of the aid's appended states) evolving by `models`.
    pub fn new(
        lever_arm_b: Vector3<f64>,
        c_b_s: Matrix3<f64>,
        sigma_s: Vector3<f64>,
        models: &DopplerErrors,
        initial: &[f64],
        seed: u64,
    ) -> Self {
        let mut m = vec![models.bias; 3];
        m.extend(std::iter::repeat_n(models.scale_factor, K));
        m.extend([models.boresight; 3]);
        Self {
            lever_arm_b,
            c_b_s,
            sigma_s,
            errors: ErrorStates::new(&m, initial),
            rng: SplitMix64::new(seed),
        }
    }

    /// A reading in the sensor axes: the true sensor axes turned by the boresight `μ`
    /// (`exp(−[μ×]) C_B^S`), each axis scaled by `1 + k`, plus bias and noise.
    pub fn measure(&mut self, t: &TruthSample) -> Vector3<f64> {
        let e = |i| self.errors.get(i);
        let v_b = attitude(t).transpose() * point_velocity(t, &self.lever_arm_b);
        let mu = Vector3::new(e(3 + K), e(4 + K), e(5 + K));
        let axes = rotation_matrix(&(-mu)) * self.c_b_s;
        let k = Vector3::from_fn(|r, _| e(3 + if K == 1 { 0 } else { r }));
        let clean = (axes * v_b).component_mul(&(Vector3::repeat(1.0) + k))
            + Vector3::new(e(0), e(1), e(2));
        clean + normal3(&mut self.rng, &self.sigma_s)
    }
}

/// A barometric altimeter with a bias state.
#[derive(Debug, Clone)]
pub struct BarometerSensor {
    /// Pressure port lever arm, body axes \[m\].
    pub lever_arm_b: Vector3<f64>,
    /// Noise standard deviation \[m\].
    pub sigma: f64,
    errors: ErrorStates,
    rng: SplitMix64,
}

impl BarometerSensor {
    /// A barometer with injected initial bias evolving by `bias`.
    pub fn new(
        lever_arm_b: Vector3<f64>,
        sigma: f64,
        bias: StochasticModel,
        initial_bias: f64,
        seed: u64,
    ) -> Self {
        Self {
            lever_arm_b,
            sigma,
            errors: ErrorStates::new(&[bias], &[initial_bias]),
            rng: SplitMix64::new(seed),
        }
    }

    /// A height reading \[m\]: the port's height plus bias and noise.
    pub fn measure(&mut self, t: &TruthSample) -> f64 {
        let port = t.h + (attitude(t) * self.lever_arm_b)[2];
        port + self.errors.get(0) + self.sigma * self.rng.normal()
    }
}

/// A heading sensor (compass) with a bias state.
#[derive(Debug, Clone)]
pub struct HeadingSensor {
    /// Noise standard deviation \[rad\].
    pub sigma: f64,
    errors: ErrorStates,
    rng: SplitMix64,
}

impl HeadingSensor {
    /// A compass with injected initial bias \[rad\] evolving by `bias`.
    pub fn new(sigma: f64, bias: StochasticModel, initial_bias: f64, seed: u64) -> Self {
        Self {
            sigma,
            errors: ErrorStates::new(&[bias], &[initial_bias]),
            rng: SplitMix64::new(seed),
        }
    }

    /// A heading reading in `(−π, π]`: the true yaw plus bias and noise.
    pub fn measure(&mut self, t: &TruthSample) -> f64 {
        wrap_angle(t.euler.yaw + self.errors.get(0) + self.sigma * self.rng.normal())
    }
}

impl<const K: usize> SensorErrors for DopplerSensor<K> {
    fn errors(&mut self) -> (&mut ErrorStates, &mut SplitMix64) {
        (&mut self.errors, &mut self.rng)
    }
    fn error_states(&self) -> &ErrorStates {
        &self.errors
    }
}

impl SensorErrors for BarometerSensor {
    fn errors(&mut self) -> (&mut ErrorStates, &mut SplitMix64) {
        (&mut self.errors, &mut self.rng)
    }
    fn error_states(&self) -> &ErrorStates {
        &self.errors
    }
}

impl SensorErrors for HeadingSensor {
    fn errors(&mut self) -> (&mut ErrorStates, &mut SplitMix64) {
        (&mut self.errors, &mut self.rng)
    }
    fn error_states(&self) -> &ErrorStates {
        &self.errors
    }
}
