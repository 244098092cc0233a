//! Fine alignment: a 15-state psi-angle Kalman filter (the error model of
//! [`crate::error_model`] with random-constant gyro and accelerometer biases) on a
//! stationary INS, updated with zero-velocity and known-position measurements.
//!
//! The attitude and velocity are mechanized at the IMU rate with eqs. (7) and (8) (position
//! held at the known point); every `update_interval` the covariance is propagated with
//! Van Loan's Φ, Q_d and the measurement `z = [ΔR; δv] = [0; v̂]` (H = [I₆ 0]) is processed.
//! The estimated errors are fed back (closed loop): `Ĉ_B^L ← exp([ψ×]) Ĉ_B^L`, `v̂ ← v̂ − δv`,
//! bias estimates accumulate, and the error state is reset to zero.
//!
//! Stationary, `ψ_U` and the east gyro bias (and each tilt and the matching horizontal
//! accelerometer bias) are not separately observable: the filter converges to the textbook
//! accuracy `ψ_N ≈ b_E/g`, `ψ_E ≈ −b_N/g`, `ψ_U ≈ −ε_E/(Ω cos φ) + tan φ · b_E/g`.

use super::AlignmentError;
use crate::earth;
use crate::error_model::{
    FifteenStateModel, NavPoint, StochasticModel, WhiteNoise, discretize_van_loan,
};
use estimation_core::filter::{Filter, Gate, Joseph, Kalman};
use nalgebra::{Const, Matrix3, Rotation3, SMatrix, SVector, Vector3};

/// One IMU output sample (rates, not increments).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImuSample {
    /// Measured angular rate `ω̃_IB^B` \[rad/s\].
    pub angular_rate_b: Vector3<f64>,
    /// Measured specific force `ã_sf^B` \[m/s²\].
    pub specific_force_b: Vector3<f64>,
    /// Sample interval \[s\].
    pub dt: f64,
}

/// Settings of the fine-alignment filter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FineAlignmentConfig {
    /// Known latitude \[rad\].
    pub latitude: f64,
    /// Known height \[m\].
    pub height: f64,
    /// Sensor white noise (VRW, ARW).
    pub noise: WhiteNoise,
    /// Prior gyro bias σ \[rad/s\].
    pub gyro_bias_sigma: f64,
    /// Prior accelerometer bias σ \[m/s²\].
    pub accel_bias_sigma: f64,
    /// Prior tilt σ (east, north) \[rad\].
    pub tilt_sigma: f64,
    /// Prior heading σ \[rad\].
    pub heading_sigma: f64,
    /// Zero-velocity measurement σ (vibration, sway) \[m/s\].
    pub velocity_sigma: f64,
    /// Known-position measurement σ \[m\].
    pub position_sigma: f64,
    /// Time between filter updates \[s\].
    pub update_interval: f64,
}

/// The fine-alignment filter and its mechanized attitude.
#[derive(Debug, Clone)]
pub struct FineAlignment {
    config: FineAlignmentConfig,
    model: FifteenStateModel,
    filter: Kalman<f64, Const<15>, Joseph>,
    c_b_l: Matrix3<f64>,
    v_l: Vector3<f64>,
    gyro_bias: Vector3<f64>,
    accel_bias: Vector3<f64>,
    gravity: f64,
    since_update: f64,
    mean_rate: Vector3<f64>,
    mean_force: Vector3<f64>,
    updates: usize,
}

impl FineAlignment {
    /// Starts from a coarse attitude `C_B^L` (e.g. from [`gyrocompass`](super::gyrocompass)).
    pub fn new(c_b_l: Matrix3<f64>, config: FineAlignmentConfig) -> Result<Self, AlignmentError> {
        let vals = [
            config.latitude,
            config.height,
            config.gyro_bias_sigma,
            config.accel_bias_sigma,
            config.tilt_sigma,
            config.heading_sigma,
            config.velocity_sigma,
            config.position_sigma,
            config.update_interval,
        ];
        if let Some(index) = vals.iter().position(|v| !v.is_finite()) {
            return Err(AlignmentError::NotFinite {
                what: "fine alignment configuration",
                index,
            });
        }
        if vals[2..].iter().any(|v| *v <= 0.0) {
            return Err(AlignmentError::InvalidParameter {
                what: "fine alignment configuration",
                reason: "standard deviations and the update interval must be positive",
            });
        }
        if !c_b_l.iter().all(|x| x.is_finite()) {
            return Err(AlignmentError::NotFinite {
                what: "initial attitude",
                index: 0,
            });
        }
        let model = FifteenStateModel::with_biases(
            config.noise,
            StochasticModel::RandomConstant,
            StochasticModel::RandomConstant,
        )?;
        let mut p0 = SVector::<f64, 15>::zeros();
        let sd = [
            config.position_sigma,
            config.position_sigma,
            config.position_sigma,
            config.velocity_sigma,
            config.velocity_sigma,
            config.velocity_sigma,
            config.tilt_sigma,
            config.tilt_sigma,
            config.heading_sigma,
        ];
        for (i, s) in sd.iter().enumerate() {
            p0[i] = s * s;
        }
        for i in 9..12 {
            p0[i] = config.gyro_bias_sigma.powi(2);
            p0[i + 3] = config.accel_bias_sigma.powi(2);
        }
        let filter = Kalman::new(
            SVector::zeros(),
            SMatrix::<f64, 15, 15>::from_diagonal(&p0),
            Joseph,
        )?;
        Ok(Self {
            config,
            model,
            filter,
            c_b_l: Rotation3::from_matrix(&c_b_l).into_inner(),
            v_l: Vector3::zeros(),
            gyro_bias: Vector3::zeros(),
            accel_bias: Vector3::zeros(),
            gravity: earth::normal_gravity(config.latitude, config.height),
            since_update: 0.0,
            mean_rate: Vector3::zeros(),
            mean_force: Vector3::zeros(),
            updates: 0,
        })
    }

    /// Mechanizes one IMU sample (eqs. (7), (8), position held) and, when an update
    /// interval has elapsed, propagates the covariance and processes the zero-velocity and
    /// known-position measurement. On error the alignment state is unchanged.
    pub fn process(&mut self, sample: &ImuSample) -> Result<(), AlignmentError> {
        let finite = sample.angular_rate_b.iter().all(|x| x.is_finite())
            && sample.specific_force_b.iter().all(|x| x.is_finite());
        if !finite || !sample.dt.is_finite() {
            return Err(AlignmentError::NotFinite {
                what: "IMU sample",
                index: 0,
            });
        }
        if sample.dt <= 0.0 {
            return Err(AlignmentError::InvalidParameter {
                what: "IMU sample interval",
                reason: "must be positive",
            });
        }
        let dt = sample.dt;
        let w_ie = earth::earth_rate_enu(self.config.latitude);
        let w = sample.angular_rate_b - self.gyro_bias;
        let f = sample.specific_force_b - self.accel_bias;
        // eq. (7): Ċ = C Ω_IB − Ω_IE C (transport rate zero, stationary)
        let c_next = Rotation3::from_scaled_axis(-w_ie * dt).matrix()
            * self.c_b_l
            * Rotation3::from_scaled_axis(w * dt).matrix();
        // eq. (8): v̇ = C a_sf + g − 2 ω_IE × v
        let g_l = Vector3::new(0.0, 0.0, -self.gravity);
        let v_next = self.v_l + (self.c_b_l * f + g_l - 2.0 * w_ie.cross(&self.v_l)) * dt;
        let mut next = self.clone();
        next.c_b_l = c_next;
        next.v_l = v_next;
        next.mean_rate += w * dt;
        next.mean_force += f * dt;
        next.since_update += dt;
        if next.since_update >= self.config.update_interval - 1e-9 {
            next.update()?;
        }
        *self = next;
        Ok(())
    }

    fn update(&mut self) -> Result<(), AlignmentError> {
        let tau = self.since_update;
        let nav = NavPoint::wgs84(
            self.config.latitude,
            self.config.height,
            self.v_l,
            self.c_b_l,
            self.mean_force / tau,
            self.mean_rate / tau,
        );
        let f = self.model.dynamics_matrix(&nav);
        let q = self.model.noise_density(&nav);
        let (phi, qd) = discretize_van_loan(&f, &q, tau)?;
        let x_pred = phi * self.filter.state();
        self.filter.propagate(x_pred, &phi, &qd)?;
        let mut h = SMatrix::<f64, 6, 15>::zeros();
        for i in 0..6 {
            h[(i, i)] = 1.0;
        }
        let mut z = SVector::<f64, 6>::zeros();
        for i in 0..3 {
            z[3 + i] = self.v_l[i];
        }
        let (sp, sv) = (self.config.position_sigma, self.config.velocity_sigma);
        let r = SMatrix::<f64, 6, 6>::from_diagonal(&SVector::<f64, 6>::from_column_slice(&[
            sp * sp,
            sp * sp,
            sp * sp,
            sv * sv,
            sv * sv,
            sv * sv,
        ]));
        let nu = z - h * self.filter.state();
        self.filter.correct(&nu, &h, &r, Gate::None)?;
        // closed-loop feedback
        let x = *self.filter.state();
        let psi = Vector3::new(x[6], x[7], x[8]);
        self.c_b_l = Rotation3::from_scaled_axis(psi).matrix() * self.c_b_l;
        self.v_l -= Vector3::new(x[3], x[4], x[5]);
        self.gyro_bias += Vector3::new(x[9], x[10], x[11]);
        self.accel_bias += Vector3::new(x[12], x[13], x[14]);
        self.filter.set_state(SVector::zeros())?;
        self.since_update = 0.0;
        self.mean_rate = Vector3::zeros();
        self.mean_force = Vector3::zeros();
        self.updates += 1;
        Ok(())
    }

    /// The current attitude estimate `Ĉ_B^L`.
    pub fn attitude(&self) -> Matrix3<f64> {
        self.c_b_l
    }

    /// The estimated gyro bias \[rad/s\].
    pub fn gyro_bias(&self) -> Vector3<f64> {
        self.gyro_bias
    }

    /// The estimated accelerometer bias \[m/s²\].
    pub fn accel_bias(&self) -> Vector3<f64> {
        self.accel_bias
    }

    /// Standard deviations of the attitude errors `ψ_E, ψ_N, ψ_U` \[rad\].
    pub fn attitude_sigma(&self) -> Vector3<f64> {
        let p = self.filter.covariance_ref();
        Vector3::new(p[(6, 6)].sqrt(), p[(7, 7)].sqrt(), p[(8, 8)].sqrt())
    }

    /// The error-state covariance.
    pub fn covariance(&self) -> SMatrix<f64, 15, 15> {
        *self.filter.covariance_ref()
    }

    /// Number of measurement updates processed.
    pub fn updates(&self) -> usize {
        self.updates
    }
}
