//! Covariance propagation of the error state at a sub-multiple of the IMU rate.
//!
//! The mechanization runs at every IMU sample; the error covariance is propagated once per
//! `interval` samples over the accumulated time `T` with `Φ = I + FT + F²T²/2` and the
//! matching second-order `Q_d` ([`discretize_series`]), `F` evaluated at the end of the
//! interval with the interval's mean specific force and angular rate (Groves 2013,
//! §14.2.4: the system-propagation rate of the error covariance may be lower than the
//! mechanization rate because the error dynamics change slowly). The run's figures with
//! `interval` 1 and 10 are in the book chapter `integration.md`.
//!
//! `F` comes from the configured [`JacobianMethod`] (the generated code by default). The
//! series and `Φ P Φᵀ` are formed by the sparse kernels of [`FSparsity`] (the pattern of
//! `F` found once per model; the same algebra as the dense `discretize_series` and
//! `Φ P Φᵀ + Q_d` to 1e-13, tested in ins-models), at a fraction of the dense cost.

use super::filter::ErrorFilter;
use ins_models::error_model::{ErrorModel, FSparsity, JacobianMethod, NavPoint};
use ins_models::mechanization::{ImuIncrement, NavState};
use nalgebra::Vector3;

/// Accumulates corrected IMU increments between covariance steps.
#[derive(Debug, Clone, PartialEq)]
pub struct CovariancePropagator<const N: usize> {
    model: ErrorModel<N>,
    jacobian: JacobianMethod,
    /// Pattern of `F` and of `Φ − I = FT + F²T²/2`.
    pattern: FSparsity<N>,
    square: FSparsity<N>,
    interval: usize,
    steps: usize,
    dt: f64,
    dtheta: Vector3<f64>,
    dv: Vector3<f64>,
}

impl<const N: usize> CovariancePropagator<N> {
    /// A propagator of `model` every `interval` IMU samples (at least 1), `F` by the
    /// generated code.
    pub fn new(model: ErrorModel<N>, interval: usize) -> Self {
        Self::with_jacobian(model, interval, JacobianMethod::default())
    }

    /// A propagator of `model` every `interval` IMU samples, `F` by `jacobian`.
    pub fn with_jacobian(model: ErrorModel<N>, interval: usize, jacobian: JacobianMethod) -> Self {
        let pattern = FSparsity::of_model(&model);
        let square = pattern.with_square();
        Self {
            model,
            jacobian,
            pattern,
            square,
            interval: interval.max(1),
            steps: 0,
            dt: 0.0,
            dtheta: Vector3::zeros(),
            dv: Vector3::zeros(),
        }
    }

    /// The error model.
    pub fn model(&self) -> &ErrorModel<N> {
        &self.model
    }

    /// Adds one corrected increment; true when a covariance step is due.
    pub fn add(&mut self, imu: &ImuIncrement) -> bool {
        self.steps += 1;
        self.dt += imu.dt;
        self.dtheta += imu.dtheta;
        self.dv += imu.dv;
        self.steps >= self.interval
    }

    /// Mean angular rate and specific force of the pending interval (zero if empty).
    pub fn mean_rates(&self) -> (Vector3<f64>, Vector3<f64>) {
        if self.dt > 0.0 {
            (self.dtheta / self.dt, self.dv / self.dt)
        } else {
            (Vector3::zeros(), Vector3::zeros())
        }
    }

    /// Propagates the filter over the pending interval (nothing if empty) at the navigation
    /// state `nav` reached at its end.
    pub fn flush(
        &mut self,
        nav: &NavState,
        filter: &mut ErrorFilter<N>,
    ) -> estimation_core::Result<()> {
        if self.steps == 0 || self.dt <= 0.0 {
            return Ok(());
        }
        let (omega, force) = self.mean_rates();
        let (lat, _, _) = nav.lat_lon_wander();
        let point = NavPoint::wgs84(lat, nav.h, nav.v_l, nav.c_b_l, force, omega);
        let f = self.model.dynamics_matrix_by(self.jacobian, &point);
        let q = self.model.noise_density(&point);
        let step = self.pattern.second_order_step(&f, self.dt);
        let qd = self.pattern.second_order_noise(&f, &q, self.dt);
        filter.propagate_sparse(&self.square, &step, &qd)?;
        self.steps = 0;
        self.dt = 0.0;
        self.dtheta = Vector3::zeros();
        self.dv = Vector3::zeros();
        Ok(())
    }
}
