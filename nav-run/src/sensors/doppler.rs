//! A Doppler velocity sensor (radar, DVL) with its bias, scale-factor and boresight states:
//! the [`DopplerVelocity`] aid, closed loop.
//!
//! The aid is written for the total error (`h = (I + diag k) exp(−[μ×]) C_B^S v + b`) and
//! linearized at `δx = 0`; the sensor first removes its current estimates from the reading
//! — `z' = (z − b̂) ⊘ (1 + k̂)` with the mounting turned to `exp(−[μ̂×]) C_B^S` — so that
//! the appended states of the update are the residual errors `δb, δk, δμ`, fed back as
//! `b̂ ← b̂ + δb̂` (the instrument corrections' rule). At the fixed point the residuals
//! vanish and the estimates are the totals.

use aiding_models::{DopplerErrors, DopplerVelocity, ErrorStateIndex};
use ins_models::attitude::rotation_matrix;
use nalgebra::{Matrix3, Vector3};
use nav_engine::engine::{Appended, Due, EngineError, Fuse, Fusion, Readings, Sensor, Timed};
use nav_engine::registry::{
    AidConfig, AidContext, BoxedSensor, ErrorStateConfig, default_gate, gate, gate_probability,
};
use serde::Deserialize;
use std::path::PathBuf;

fn one() -> usize {
    1
}

/// `[[aid]] kind = "doppler"`: a Doppler velocity sensor (radar, DVL), readings in the
/// sensor axes, bias, scale-factor and boresight states appended.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DopplerConfig {
    /// Readings file `sow v_x v_y v_z` (see [`nav_engine::io::aid_text`]).
    pub file: PathBuf,
    /// Standard deviations of the three axes \[m/s\].
    #[serde(deserialize_with = "nav_engine::checked::positive3")]
    pub sigma: [f64; 3],
    /// Lever arm from the IMU, body front, right, down \[m\].
    #[serde(default)]
    #[serde(deserialize_with = "nav_engine::checked::finite3")]
    pub lever_arm: [f64; 3],
    /// Mounting: rotation vector θ of the sensor axes from the body axes \[deg\],
    /// `C_B^S = exp(−[θ×])` (zero: sensor axes = body axes).
    #[serde(default)]
    #[serde(deserialize_with = "nav_engine::checked::finite3")]
    pub mounting_deg: [f64; 3],
    /// Scale-factor states: 1 (common) or 3 (per axis).
    #[serde(default = "one")]
    pub scale_factors: usize,
    /// Bias \[m/s\].
    pub bias: ErrorStateConfig,
    /// Scale factor \[–\].
    pub scale_factor: ErrorStateConfig,
    /// Boresight angles \[deg\].
    pub boresight_deg: ErrorStateConfig,
    /// χ² gate probability (0 disables the gate).
    #[serde(default = "default_gate")]
    #[serde(deserialize_with = "nav_engine::checked::probability")]
    pub gate_probability: Option<f64>,
}

impl AidConfig for DopplerConfig {
    const KIND: &'static str = "doppler";
    const ABOUT: &'static str =
        "velocity over the ground in the sensor axes (`sow v_x v_y v_z`), bias, scale, boresight";

    fn sensor(self, context: &AidContext) -> Result<BoxedSensor, EngineError> {
        if !matches!(self.scale_factors, 1 | 3) {
            return Err(EngineError::Setting {
                what: "scale_factors",
                reason: format!("{} (1 or 3)", self.scale_factors),
            });
        }
        let r = context.columns(&self.file, ["time", "v_x", "v_y", "v_z"])?;
        let readings = Readings::new(r.map(|v| {
            v.map(|v| DopplerReading {
                time: v[0],
                velocity_s: Vector3::new(v[1], v[2], v[3]),
            })
        }));
        let deg = 1f64.to_radians();
        let v3 = |a: [f64; 3]| Vector3::new(a[0], a[1], a[2]);
        let settings = DopplerSettings {
            lever_arm_b: v3(self.lever_arm),
            c_b_s: rotation_matrix(&(-v3(self.mounting_deg) * deg)),
            sigma: v3(self.sigma),
            scale_factors: self.scale_factors,
            errors: DopplerErrors {
                bias: self.bias.model(1.0),
                scale_factor: self.scale_factor.model(1.0),
                boresight: self.boresight_deg.model(deg),
            },
            initial_sigma: Vector3::new(
                self.bias.sigma,
                self.scale_factor.sigma,
                self.boresight_deg.sigma * deg,
            ),
            gate_probability: gate_probability(self.gate_probability),
        };
        Ok(Box::new(DopplerSensor::new(readings, settings)))
    }
}

/// A Doppler velocity reading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DopplerReading {
    /// GPS seconds of week.
    pub time: f64,
    /// Velocity over the ground, sensor axes \[m/s\].
    pub velocity_s: Vector3<f64>,
}

impl Timed for DopplerReading {
    fn time(&self) -> f64 {
        self.time
    }
}

/// A Doppler velocity sensor and its error states.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DopplerSettings {
    /// Sensor lever arm from the IMU, body front, right, down \[m\].
    pub lever_arm_b: Vector3<f64>,
    /// Nominal mounting `C_B^S` (body to sensor axes).
    pub c_b_s: Matrix3<f64>,
    /// Measurement standard deviations, sensor axes \[m/s\].
    pub sigma: Vector3<f64>,
    /// Scale-factor states: 1 (common to the three axes) or 3 (one per axis).
    pub scale_factors: usize,
    /// Stochastic models of bias, scale factor and boresight.
    pub errors: DopplerErrors,
    /// Initial standard deviations of bias \[m/s\], scale factor \[–\], boresight \[rad\].
    pub initial_sigma: Vector3<f64>,
    /// χ² gate probability (`None`: no gate).
    pub gate_probability: Option<f64>,
}

/// The aid of the settings at a zero state (names, dynamics; fields set per update).
fn template<const K: usize>(d: &DopplerSettings) -> DopplerVelocity<K> {
    DopplerVelocity {
        ins_latitude: 0.0,
        ins_velocity_enu: Vector3::zeros(),
        c_b_l: Matrix3::identity(),
        omega_ib_b: Vector3::zeros(),
        lever_arm_b: d.lever_arm_b,
        c_b_s: d.c_b_s,
        velocity_s: Vector3::zeros(),
        sigma_s: d.sigma,
        index: ErrorStateIndex::NINE,
        states: 0,
        errors: d.errors,
    }
}

/// The Doppler sensor.
#[derive(Debug)]
pub struct DopplerSensor<'s> {
    readings: Readings<'s, DopplerReading>,
    settings: DopplerSettings,
}

impl<'s> DopplerSensor<'s> {
    /// A sensor of these readings.
    pub fn new(readings: Readings<'s, DopplerReading>, settings: DopplerSettings) -> Self {
        Self { readings, settings }
    }

    fn one_scale_factor(&self) -> bool {
        self.settings.scale_factors == 1
    }

    fn update_with<const A: usize, const K: usize>(
        &self,
        fusion: &mut Fusion<'_, A>,
        r: &DopplerReading,
    ) -> Result<(), EngineError> {
        let d = &self.settings;
        let x = fusion.estimates();
        let b = Vector3::new(x[0], x[1], x[2]);
        let k = Vector3::from_fn(|i, _| x[3 + if K == 1 { 0 } else { i }]);
        let mu = Vector3::new(x[3 + K], x[4 + K], x[5 + K]);
        let one_plus_k = Vector3::repeat(1.0) + k;
        let nav = fusion.navigation();
        let (lat, _, _) = nav.lat_lon_wander();
        let aid = DopplerVelocity::<K> {
            ins_latitude: lat,
            ins_velocity_enu: nav.v_l,
            c_b_l: nav.c_b_l,
            omega_ib_b: fusion.angular_rate(),
            c_b_s: rotation_matrix(&(-mu)) * d.c_b_s,
            velocity_s: (r.velocity_s - b).component_div(&one_plus_k),
            sigma_s: d.sigma.component_div(&one_plus_k),
            index: fusion.index(),
            states: fusion.first_state(),
            ..template::<K>(d)
        };
        fusion
            .fuse::<_, 3>(&aid, gate(d.gate_probability))
            .map(|_| ())
    }
}

impl Sensor for DopplerSensor<'_> {
    fn name(&self) -> &'static str {
        "doppler"
    }

    fn appended(&self) -> Appended {
        let d = &self.settings;
        let s = d.initial_sigma;
        let k = if self.one_scale_factor() { 1 } else { 3 };
        let mut sigma = vec![s[0]; 3];
        sigma.extend(std::iter::repeat_n(s[1], k));
        sigma.extend([s[2]; 3]);
        if self.one_scale_factor() {
            Appended::of_aid::<3, _>(&template::<1>(d), sigma)
        } else {
            Appended::of_aid::<3, _>(&template::<3>(d), sigma)
        }
    }

    fn next(&mut self) -> Result<Option<Due>, EngineError> {
        self.readings.due()
    }

    fn skip(&mut self) {
        let _ = self.readings.take();
    }
}

impl<const A: usize> Fuse<A> for DopplerSensor<'_> {
    fn update(&mut self, fusion: &mut Fusion<'_, A>) -> Result<(), EngineError> {
        let Some(r) = self.readings.take()? else {
            return Ok(());
        };
        if self.one_scale_factor() {
            self.update_with::<A, 1>(fusion, &r)
        } else {
            self.update_with::<A, 3>(fusion, &r)
        }
    }
}
