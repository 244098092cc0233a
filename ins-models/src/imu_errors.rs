//! Inertial instrument errors: the notes' "Simple Inertial Error Models" (Day 3, Segment 2
//! continued), with seeded noise.
//!
//! For the gyros (accelerometers alike, with `a` for `ω` and index `a` for `g`):
//!
//! `εω_x = ΔB_gx + ΔK_gx ω_x + θ_gxy ω_y + θ_gxz ω_z`
//! `εω_y = ΔB_gy + ΔK_gy ω_y + θ_gyz ω_z + θ_gyx ω_x`
//! `εω_z = ΔB_gz + ΔK_gz ω_z + θ_gzx ω_x + θ_gzy ω_y`
//!
//! with `θ_gij` the misalignment of the i-th gyro axis toward the j-th. In matrix form
//! `εω = ΔB + M ω`, `M = [[ΔK_x, θ_xy, θ_xz], [θ_yx, ΔK_y, θ_yz], [θ_zx, θ_zy, ΔK_z]]`,
//! plus white noise (angle / velocity random walk). The bias is the sum of the notes' three
//! components (fixed, turn-on "bias stability" as a random constant, in-run "bias drift" as
//! a random walk) and an optional first-order Gauss–Markov term (bias instability).
//!
//! On increments over `dt` (an error `δ = Δ̃ − Δ`):
//! `δΔθ = b dt + M Δθ + n`, `n ~ N(0, ARW² dt)` per axis.

use crate::error::{InsError, Result};
use crate::mechanization::ImuIncrement;
use nalgebra::{Matrix3, Vector3};
use rand::{SeedableRng, rngs::StdRng};
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

/// The stochastic model of one instrument triad's bias (units: rad/s or m/s²).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BiasModel {
    /// Fixed (deterministic) bias per axis, the same every run.
    pub fixed: [f64; 3],
    /// Turn-on to turn-on bias: a random constant, `N(0, σ²)` drawn once per run.
    pub random_constant: f64,
    /// In-run random walk: density `q` (units per √s); `b += q √dt N(0,1)`.
    pub random_walk: f64,
    /// First-order Gauss–Markov standard deviation (steady state).
    pub gauss_markov_sigma: f64,
    /// First-order Gauss–Markov correlation time \[s\] (`∞`/0 disables).
    pub gauss_markov_tau: f64,
}

/// One triad (gyros or accelerometers): bias, scale factor, misalignment and white noise.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TriadErrors {
    /// Bias model.
    pub bias: BiasModel,
    /// Scale-factor error: fixed part per axis (dimensionless, e.g. 1e-4 = 100 ppm).
    pub scale_factor_fixed: [f64; 3],
    /// Scale-factor error: random constant, standard deviation.
    pub scale_factor_sigma: f64,
    /// Misalignments `θ_ij` \[rad\], fixed, in the order xy, xz, yz, yx, zx, zy.
    pub misalignment_fixed: [f64; 6],
    /// Misalignments: random constant standard deviation \[rad\].
    pub misalignment_sigma: f64,
    /// White-noise density: angle random walk \[rad/√s\] or velocity random walk
    /// \[m/s/√s\].
    pub noise_density: f64,
}

/// The error model of a full IMU.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ImuErrorModel {
    /// Gyro triad (units rad/s).
    pub gyro: TriadErrors,
    /// Accelerometer triad (units m/s²).
    pub accel: TriadErrors,
}

const DEG_PER_HOUR: f64 = std::f64::consts::PI / 180.0 / 3600.0;
const DEG_PER_ROOT_HOUR: f64 = std::f64::consts::PI / 180.0 / 60.0;
const MICRO_G: f64 = 9.80665e-6;
const M_S_PER_ROOT_HOUR: f64 = 1.0 / 60.0;
const PPM: f64 = 1e-6;

/// IMU grade presets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ImuGrade {
    /// No errors.
    Perfect,
    /// Navigation (aviation) grade, ~1 nmi/h: gyro bias 0.01 °/h, ARW 0.002 °/√h,
    /// accelerometer bias 30 µg, VRW 0.01 m/s/√h, scale factors 5/50 ppm (Groves 2013,
    /// *Principles of GNSS, Inertial, and Multisensor Integrated Navigation*, 2nd ed.,
    /// §4.4 and Tables 4.1–4.2; Titterton & Weston 2004, Table 7.1).
    Navigation,
    /// Tactical grade: gyro bias 1 °/h, ARW 0.1 °/√h, accelerometer bias 1 mg,
    /// VRW 0.05 m/s/√h, scale factors 300 ppm, misalignments 0.5 mrad (Groves Tables 4.1–4.2).
    Tactical,
    /// Consumer / automotive MEMS: gyro bias 100 °/h turn-on plus 10 °/h Gauss–Markov
    /// (τ = 1 h), ARW 0.3 °/√h, accelerometer bias 10 mg, VRW 0.1 m/s/√h, scale factors
    /// 0.1 %, misalignments 1 mrad (Groves Table 4.1 "automotive"; the drive_0708 consumer
    /// IMU: 0.23 °/√h, 12 °/h, 1200 mGal, 1000 ppm).
    Consumer,
}

impl ImuGrade {
    /// The preset error model (random constants given as 1σ).
    pub fn model(self) -> ImuErrorModel {
        let triad =
            |bias_rc: f64, rw: f64, gm: f64, tau: f64, sf: f64, mis: f64, noise: f64| TriadErrors {
                bias: BiasModel {
                    fixed: [0.0; 3],
                    random_constant: bias_rc,
                    random_walk: rw,
                    gauss_markov_sigma: gm,
                    gauss_markov_tau: tau,
                },
                scale_factor_fixed: [0.0; 3],
                scale_factor_sigma: sf,
                misalignment_fixed: [0.0; 6],
                misalignment_sigma: mis,
                noise_density: noise,
            };
        match self {
            ImuGrade::Perfect => ImuErrorModel::default(),
            ImuGrade::Navigation => ImuErrorModel {
                gyro: triad(
                    0.01 * DEG_PER_HOUR,
                    0.0,
                    0.003 * DEG_PER_HOUR,
                    3600.0,
                    5.0 * PPM,
                    10e-6,
                    0.002 * DEG_PER_ROOT_HOUR,
                ),
                accel: triad(
                    30.0 * MICRO_G,
                    0.0,
                    10.0 * MICRO_G,
                    3600.0,
                    50.0 * PPM,
                    20e-6,
                    0.01 * M_S_PER_ROOT_HOUR,
                ),
            },
            ImuGrade::Tactical => ImuErrorModel {
                gyro: triad(
                    1.0 * DEG_PER_HOUR,
                    0.0,
                    0.3 * DEG_PER_HOUR,
                    3600.0,
                    300.0 * PPM,
                    0.5e-3,
                    0.1 * DEG_PER_ROOT_HOUR,
                ),
                accel: triad(
                    1000.0 * MICRO_G,
                    0.0,
                    100.0 * MICRO_G,
                    3600.0,
                    300.0 * PPM,
                    0.5e-3,
                    0.05 * M_S_PER_ROOT_HOUR,
                ),
            },
            ImuGrade::Consumer => ImuErrorModel {
                gyro: triad(
                    100.0 * DEG_PER_HOUR,
                    0.0,
                    10.0 * DEG_PER_HOUR,
                    3600.0,
                    1000.0 * PPM,
                    1e-3,
                    0.3 * DEG_PER_ROOT_HOUR,
                ),
                accel: triad(
                    10_000.0 * MICRO_G,
                    0.0,
                    1000.0 * MICRO_G,
                    3600.0,
                    1000.0 * PPM,
                    1e-3,
                    0.1 * M_S_PER_ROOT_HOUR,
                ),
            },
        }
    }
}

/// The realized errors of one triad in one run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TriadRealization {
    /// Fixed + random-constant bias.
    pub bias_constant: Vector3<f64>,
    /// Random-walk bias state.
    pub bias_walk: Vector3<f64>,
    /// Gauss–Markov bias state.
    pub bias_markov: Vector3<f64>,
    /// `M` of the module doc: scale factors on the diagonal, misalignments off it.
    pub m: Matrix3<f64>,
}

impl TriadRealization {
    /// The total bias now.
    pub fn bias(&self) -> Vector3<f64> {
        self.bias_constant + self.bias_walk + self.bias_markov
    }
}

/// One run's instrument errors: the realization and the seeded generator of its noise.
#[derive(Debug)]
pub struct ImuErrorInjector {
    model: ImuErrorModel,
    /// Gyro realization (rad/s).
    pub gyro: TriadRealization,
    /// Accelerometer realization (m/s²).
    pub accel: TriadRealization,
    rng: StdRng,
}

fn normal3(rng: &mut StdRng) -> Vector3<f64> {
    Vector3::new(
        StandardNormal.sample(rng),
        StandardNormal.sample(rng),
        StandardNormal.sample(rng),
    )
}

fn check_triad(t: &TriadErrors, which: &str) -> Result<()> {
    let values = [
        t.bias.random_constant,
        t.bias.random_walk,
        t.bias.gauss_markov_sigma,
        t.bias.gauss_markov_tau,
        t.scale_factor_sigma,
        t.misalignment_sigma,
        t.noise_density,
    ];
    if values.iter().any(|v| !(v.is_finite() && *v >= 0.0)) {
        return Err(InsError::InvalidParameter {
            what: format!("{which} error model"),
            reason: "standard deviations, densities and τ must be finite and ≥ 0".into(),
        });
    }
    Ok(())
}

impl TriadRealization {
    fn draw(t: &TriadErrors, rng: &mut StdRng) -> Self {
        let bias_constant = Vector3::from(t.bias.fixed) + normal3(rng) * t.bias.random_constant;
        let bias_markov = if t.bias.gauss_markov_tau > 0.0 {
            normal3(rng) * t.bias.gauss_markov_sigma
        } else {
            Vector3::zeros()
        };
        let sf = Vector3::from(t.scale_factor_fixed) + normal3(rng) * t.scale_factor_sigma;
        let mut mis = [0.0; 6];
        for (k, m) in mis.iter_mut().enumerate() {
            let z: f64 = StandardNormal.sample(rng);
            *m = t.misalignment_fixed[k] + z * t.misalignment_sigma;
        }
        // order xy, xz, yz, yx, zx, zy (the notes' equations, row by row)
        let [xy, xz, yz, yx, zx, zy] = mis;
        let m = Matrix3::new(sf[0], xy, xz, yx, sf[1], yz, zx, zy, sf[2]);
        Self {
            bias_constant,
            bias_walk: Vector3::zeros(),
            bias_markov,
            m,
        }
    }

    /// Advances the time-varying bias states by `dt`.
    fn advance(&mut self, t: &TriadErrors, dt: f64, rng: &mut StdRng) {
        if t.bias.random_walk > 0.0 {
            self.bias_walk += normal3(rng) * (t.bias.random_walk * dt.sqrt());
        }
        if t.bias.gauss_markov_tau > 0.0 && t.bias.gauss_markov_sigma > 0.0 {
            let phi = (-dt / t.bias.gauss_markov_tau).exp();
            let q = t.bias.gauss_markov_sigma * (1.0 - phi * phi).sqrt();
            self.bias_markov = self.bias_markov * phi + normal3(rng) * q;
        }
    }

    /// The error of an increment `x` over `dt` with bias at mid-interval:
    /// `b dt + M x + noise √dt N(0, 1)`.
    fn error(&self, t: &TriadErrors, x: &Vector3<f64>, dt: f64, rng: &mut StdRng) -> Vector3<f64> {
        let mut e = self.bias() * dt + self.m * x;
        if t.noise_density > 0.0 {
            e += normal3(rng) * (t.noise_density * dt.sqrt());
        }
        e
    }
}

impl ImuErrorInjector {
    /// Draws a realization of `model` from the generator seeded with `seed`.
    pub fn new(model: ImuErrorModel, seed: u64) -> Result<Self> {
        check_triad(&model.gyro, "gyro")?;
        check_triad(&model.accel, "accelerometer")?;
        let mut rng = StdRng::seed_from_u64(seed);
        let gyro = TriadRealization::draw(&model.gyro, &mut rng);
        let accel = TriadRealization::draw(&model.accel, &mut rng);
        Ok(Self {
            model,
            gyro,
            accel,
            rng,
        })
    }
    /// The model.
    pub fn model(&self) -> &ImuErrorModel {
        &self.model
    }
    /// The measured increment for an ideal one (and advances the bias processes).
    pub fn corrupt(&mut self, ideal: &ImuIncrement) -> ImuIncrement {
        let dt = ideal.dt;
        let g = self.model.gyro;
        let a = self.model.accel;
        self.gyro.advance(&g, 0.5 * dt, &mut self.rng);
        self.accel.advance(&a, 0.5 * dt, &mut self.rng);
        let dtheta = ideal.dtheta + self.gyro.error(&g, &ideal.dtheta, dt, &mut self.rng);
        let dv = ideal.dv + self.accel.error(&a, &ideal.dv, dt, &mut self.rng);
        self.gyro.advance(&g, 0.5 * dt, &mut self.rng);
        self.accel.advance(&a, 0.5 * dt, &mut self.rng);
        ImuIncrement { dt, dtheta, dv }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matrix_form_matches_the_notes_equations() {
        let mut model = ImuErrorModel::default();
        model.gyro.bias.fixed = [1e-5, -2e-5, 3e-5];
        model.gyro.scale_factor_fixed = [1e-3, 2e-3, 3e-3];
        // xy, xz, yz, yx, zx, zy
        model.gyro.misalignment_fixed = [1e-4, 2e-4, 3e-4, 4e-4, 5e-4, 6e-4];
        let mut inj = ImuErrorInjector::new(model, 1).unwrap();
        let w = Vector3::new(0.1, -0.2, 0.3);
        let dt = 0.01;
        let out = inj.corrupt(&ImuIncrement {
            dt,
            dtheta: w * dt,
            dv: Vector3::zeros(),
        });
        let e = (out.dtheta - w * dt) / dt;
        let (b, k, t) = (
            model.gyro.bias.fixed,
            model.gyro.scale_factor_fixed,
            model.gyro.misalignment_fixed,
        );
        // εω_x = ΔB_gx + ΔK_gx ω_x + θ_gxy ω_y + θ_gxz ω_z
        let ex = b[0] + k[0] * w[0] + t[0] * w[1] + t[1] * w[2];
        // εω_y = ΔB_gy + ΔK_gy ω_y + θ_gyz ω_z + θ_gyx ω_x
        let ey = b[1] + k[1] * w[1] + t[2] * w[2] + t[3] * w[0];
        // εω_z = ΔB_gz + ΔK_gz ω_z + θ_gzx ω_x + θ_gzy ω_y
        let ez = b[2] + k[2] * w[2] + t[4] * w[0] + t[5] * w[1];
        assert!((e - Vector3::new(ex, ey, ez)).norm() < 1e-15);
    }

    #[test]
    fn noise_and_gauss_markov_statistics() {
        // ARW: std of Δθ noise is σ √dt; Gauss–Markov: steady-state σ and lag-τ correlation e⁻¹.
        let mut model = ImuErrorModel::default();
        model.gyro.noise_density = 1e-3;
        model.accel.bias.gauss_markov_sigma = 0.01;
        model.accel.bias.gauss_markov_tau = 10.0;
        let mut inj = ImuErrorInjector::new(model, 7).unwrap();
        let dt = 0.1;
        let n = 200_000;
        let ideal = ImuIncrement {
            dt,
            dtheta: Vector3::zeros(),
            dv: Vector3::zeros(),
        };
        let (mut s2, mut b2, mut bb) = (0.0, 0.0, 0.0);
        let lag = (10.0 / dt) as usize;
        let mut hist = Vec::with_capacity(n);
        for _ in 0..n {
            let out = inj.corrupt(&ideal);
            s2 += out.dtheta[0] * out.dtheta[0];
            hist.push(inj.accel.bias_markov[1]);
        }
        for i in 0..n - lag {
            b2 += hist[i] * hist[i];
            bb += hist[i] * hist[i + lag];
        }
        let sd = (s2 / n as f64).sqrt();
        assert!((sd / (1e-3 * dt.sqrt()) - 1.0).abs() < 0.01, "{sd}");
        let var = b2 / (n - lag) as f64;
        assert!((var.sqrt() / 0.01 - 1.0).abs() < 0.1, "{var}");
        let rho = bb / b2;
        assert!((rho - (-1.0f64).exp()).abs() < 0.05, "{rho}");
    }

    #[test]
    fn random_walk_variance_grows_linearly() {
        let mut model = ImuErrorModel::default();
        model.gyro.bias.random_walk = 1e-4;
        let ideal = ImuIncrement {
            dt: 1.0,
            dtheta: Vector3::zeros(),
            dv: Vector3::zeros(),
        };
        let mut sum = 0.0;
        let runs = 400;
        for seed in 0..runs {
            let mut inj = ImuErrorInjector::new(model, seed).unwrap();
            for _ in 0..100 {
                inj.corrupt(&ideal);
            }
            sum += inj.gyro.bias_walk.norm_squared() / 3.0;
        }
        let var = sum / runs as f64;
        // variance q² t = 1e-8 · 100
        assert!((var / 1e-6 - 1.0).abs() < 0.1, "{var}");
    }

    #[test]
    fn seeded_runs_repeat_and_differ_by_seed() {
        let model = ImuGrade::Tactical.model();
        let a = ImuErrorInjector::new(model, 42).unwrap();
        let b = ImuErrorInjector::new(model, 42).unwrap();
        let c = ImuErrorInjector::new(model, 43).unwrap();
        assert_eq!(a.gyro, b.gyro);
        assert_ne!(a.gyro, c.gyro);
        let mut bad = model;
        bad.gyro.noise_density = -1.0;
        assert!(ImuErrorInjector::new(bad, 0).is_err());
    }

    #[test]
    fn presets_are_ordered_by_grade() {
        let n = ImuGrade::Navigation.model();
        let t = ImuGrade::Tactical.model();
        let c = ImuGrade::Consumer.model();
        assert!(n.gyro.bias.random_constant < t.gyro.bias.random_constant);
        assert!(t.gyro.bias.random_constant < c.gyro.bias.random_constant);
        assert!(n.accel.noise_density < t.accel.noise_density);
        // navigation gyro bias 0.01 °/h in rad/s
        assert!((n.gyro.bias.random_constant - 4.848e-8).abs() < 1e-11);
    }
}
