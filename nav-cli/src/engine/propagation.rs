//! Covariance propagation of the error state at a sub-multiple of the IMU rate.
//!
//! The mechanization runs at every IMU sample; the error covariance is propagated once per
//! `interval` samples over the accumulated time `T` with `Φ = I + FT + F²T²/2` and the
//! matching second-order `Q_d` ([`discretize_series`]), `F` evaluated at the end of the
//! interval with the interval's mean specific force and angular rate (Groves 2013,
//! §14.2.4: the system-propagation rate of the error covariance may be lower than the
//! mechanization rate because the error dynamics change slowly). The run's figures with
//! `interval` 1 and 10 are in the book chapter `integration.md`.

use super::filter::ErrorFilter;
use ins_models::error_model::{ErrorModel, NavPoint, SeriesOrder, discretize_series};
use ins_models::mechanization::{ImuIncrement, NavState};
use nalgebra::{SMatrix, Vector3};

/// `F` of the error model at `nav`: the written-out assembly of ins-models (equal to the
/// num-dual F to 1e-12, tested there), about 30x cheaper than differentiating at run time.
fn dynamics_matrix<const N: usize>(
    model: &ErrorModel<N>,
    nav: &NavPoint<f64>,
) -> SMatrix<f64, N, N> {
    model.dynamics_matrix_written_out(nav)
}

/// Accumulates corrected IMU increments between covariance steps.
#[derive(Debug, Clone, PartialEq)]
pub struct CovariancePropagator<const N: usize> {
    model: ErrorModel<N>,
    interval: usize,
    steps: usize,
    dt: f64,
    dtheta: Vector3<f64>,
    dv: Vector3<f64>,
}

impl<const N: usize> CovariancePropagator<N> {
    /// A propagator of `model` every `interval` IMU samples (at least 1).
    pub fn new(model: ErrorModel<N>, interval: usize) -> Self {
        Self {
            model,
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
        let f = dynamics_matrix(&self.model, &point);
        let q = self.model.noise_density(&point);
        let (phi, qd) = discretize_series(&f, &q, self.dt, SeriesOrder::Second);
        filter.propagate(&phi, &qd)?;
        self.steps = 0;
        self.dt = 0.0;
        self.dtheta = Vector3::zeros();
        self.dv = Vector3::zeros();
        Ok(())
    }
}
