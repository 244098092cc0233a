//! A wheel-speed odometer: the forward speed of the wheel's contact point, with a
//! scale-factor state (tyre radius) and a lever arm from the IMU. Everything an aid needs
//! is in this file: the measurement model, the sensor and its `[[aid]]` settings.
//!
//! The odometer measures `s = (1 + k) [C_L^B v^L + ω_EB^B × l]_x`, the speed of the wheel
//! over the ground along the body x axis, scaled by the tyre-radius error `k`. With
//! `v^L = v̂ − δv` and `C_B^L = exp([ψ×]) Ĉ_B^L` (the INS error states) and `k` appended,
//! the model is linearized at `δx = 0` by num-dual (no generated code). `ω_EB^B` is taken as
//! the corrected gyro output `ω̂_IB^B`: the earth rate left out contributes at most
//! `|ω_IE| |l| = 7.3e-5` m/s per metre of lever arm, three orders below the noise.
//!
//! Closed loop, as for the built-in Doppler sensor: the reading is first divided by the
//! current estimate, `z' = z / (1 + k̂)`, so the state in the update is the residual `δk`,
//! fed back as `k̂ ← k̂ + δk̂`.

use aiding_models::{Aid, AppendedBlock, AppendedDynamics, ErrorStateIndex, true_attitude};
use estimation_core::Scalar;
use estimation_core::model::Measurement;
use ins_models::error_model::StochasticModel;
use nalgebra::{Matrix1, Matrix3, SMatrix, SVector, Vector1, Vector3};
use nav_engine::engine::{Appended, Due, EngineError, Fuse, Fusion, Readings, Sensor, Timed};
use nav_engine::registry::{
    AidConfig, AidContext, BoxedSensor, ErrorStateConfig, default_gate, gate,
};
use serde::Deserialize;
use std::path::PathBuf;

/// The odometer's measurement and the INS state it is compared with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelSpeed {
    /// INS velocity `v̂^L` (ENU) \[m/s\].
    pub ins_velocity_enu: Vector3<f64>,
    /// INS attitude `Ĉ_B^L`.
    pub c_b_l: Matrix3<f64>,
    /// Corrected gyro output `ω̂_IB^B` \[rad/s\].
    pub omega_ib_b: Vector3<f64>,
    /// Wheel contact point from the IMU, body front, right, down \[m\].
    pub lever_arm_b: Vector3<f64>,
    /// Measured speed, corrected by the scale-factor estimate \[m/s\].
    pub speed: f64,
    /// Its standard deviation \[m/s\].
    pub sigma: f64,
    /// Where the INS blocks sit in the error state.
    pub index: ErrorStateIndex,
    /// Index of the scale-factor state.
    pub state: usize,
    /// Stochastic model of the scale factor.
    pub scale_factor: StochasticModel,
}

fn block3<S: Scalar, const N: usize>(x: &SVector<S, N>, at: usize) -> Vector3<S> {
    Vector3::new(x[at], x[at + 1], x[at + 2])
}

impl<const N: usize> Measurement<N, 1> for WheelSpeed {
    fn predict<S: Scalar>(&self, x: &SVector<S, N>) -> SVector<S, 1> {
        let v = self.ins_velocity_enu.map(S::from_f64) - block3(x, self.index.velocity);
        let c_b_l = true_attitude(&self.c_b_l, &block3(x, self.index.attitude));
        let rotation = self.omega_ib_b.cross(&self.lever_arm_b).map(S::from_f64);
        let v_wheel = c_b_l.transpose() * v + rotation;
        Vector1::new((S::one() + x[self.state]) * v_wheel[0])
    }

    fn noise_covariance(&self) -> SMatrix<f64, 1, 1> {
        Matrix1::new(self.sigma * self.sigma)
    }
}

impl Aid<1> for WheelSpeed {
    const NAME: &'static str = "wheel_speed";

    fn measured(&self) -> SVector<f64, 1> {
        Vector1::new(self.speed)
    }

    fn appended_states() -> &'static [AppendedBlock] {
        &[("odometer_scale_factor", &["k_odo"])]
    }

    fn appended_dynamics(&self) -> AppendedDynamics {
        AppendedDynamics::diagonal(&[self.scale_factor])
    }
}

/// One odometer reading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedReading {
    /// GPS seconds of week.
    pub time: f64,
    /// Forward speed \[m/s\].
    pub speed: f64,
}

impl Timed for SpeedReading {
    fn time(&self) -> f64 {
        self.time
    }
}

/// `[[aid]] kind = "wheel_speed"`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WheelSpeedConfig {
    /// Readings file `sow speed`.
    pub file: PathBuf,
    /// Standard deviation of a reading \[m/s\].
    #[serde(deserialize_with = "nav_engine::checked::positive")]
    pub sigma: f64,
    /// Wheel contact point from the IMU, body front, right, down \[m\].
    #[serde(default, deserialize_with = "nav_engine::checked::finite3")]
    pub lever_arm: [f64; 3],
    /// The scale factor \[–\].
    pub scale_factor: ErrorStateConfig,
    /// χ² gate probability (0 disables the gate).
    #[serde(
        default = "default_gate",
        deserialize_with = "nav_engine::checked::probability"
    )]
    pub gate_probability: Option<f64>,
}

impl AidConfig for WheelSpeedConfig {
    const KIND: &'static str = "wheel_speed";
    const ABOUT: &'static str = "wheel-speed odometer (`sow speed`), scale-factor state";

    fn sensor(self, context: &AidContext) -> Result<BoxedSensor, EngineError> {
        let r = context.columns(&self.file, ["time", "speed"])?;
        let readings = Readings::new(r.map(|v| {
            v.map(|v| SpeedReading {
                time: v[0],
                speed: v[1],
            })
        }));
        Ok(Box::new(WheelSpeedSensor {
            readings,
            config: self,
        }))
    }
}

/// The odometer as an engine sensor.
#[derive(Debug)]
pub struct WheelSpeedSensor {
    readings: Readings<'static, SpeedReading>,
    config: WheelSpeedConfig,
}

impl Sensor for WheelSpeedSensor {
    fn name(&self) -> &'static str {
        WheelSpeed::NAME
    }

    fn appended(&self) -> Appended {
        let k = &self.config.scale_factor;
        let model = WheelSpeed {
            ins_velocity_enu: Vector3::zeros(),
            c_b_l: Matrix3::identity(),
            omega_ib_b: Vector3::zeros(),
            lever_arm_b: Vector3::zeros(),
            speed: 0.0,
            sigma: self.config.sigma,
            index: ErrorStateIndex::NINE,
            state: 0,
            scale_factor: k.model(1.0),
        };
        Appended::of_aid::<1, _>(&model, vec![k.sigma])
    }

    fn next(&mut self) -> Result<Option<Due>, EngineError> {
        self.readings.due()
    }

    fn skip(&mut self) {
        let _ = self.readings.take();
    }
}

impl<const A: usize> Fuse<A> for WheelSpeedSensor {
    fn update(&mut self, fusion: &mut Fusion<'_, A>) -> Result<(), EngineError> {
        let Some(r) = self.readings.take()? else {
            return Ok(());
        };
        let c = &self.config;
        let one_plus_k = 1.0 + fusion.estimates()[0];
        let nav = fusion.navigation();
        let l = c.lever_arm;
        let aid = WheelSpeed {
            ins_velocity_enu: nav.v_l,
            c_b_l: nav.c_b_l,
            omega_ib_b: fusion.angular_rate(),
            lever_arm_b: Vector3::new(l[0], l[1], l[2]),
            speed: r.speed / one_plus_k,
            sigma: c.sigma / one_plus_k,
            index: fusion.index(),
            state: fusion.first_state(),
            scale_factor: c.scale_factor.model(1.0),
        };
        fusion
            .fuse::<_, 1>(&aid, gate(c.gate_probability))
            .map(|_| ())
    }
}
