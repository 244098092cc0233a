//! Covariance propagation of the INS error state augmented by appended states (receiver
//! clock, sensor error states): `N` INS states followed by `A − N` appended ones.
//!
//! The two subsystems are uncoupled in the dynamics (the appended states do not depend on
//! the INS errors and vice versa), so the augmented system is block diagonal,
//!
//! $$ F = \begin{bmatrix} F_{INS} & 0 \\ 0 & F_a \end{bmatrix}, \qquad Q_c = \begin{bmatrix} Q_{INS} & 0 \\ 0 & Q_{c,a} \end{bmatrix} $$
//!
//! and so are `Φ` and `Q_d`: the INS block is discretized as in
//! [`super::CovariancePropagator`] (second-order series, `F` at the end of the interval
//! with the interval's mean rates), the appended block exactly by Van Loan's method
//! ([`super::appended::van_loan`]; for the clock equal to [`ReceiverClock::discrete`](aiding_models::ReceiverClock::discrete)),
//! computed once per interval length.

use super::appended::van_loan;
use super::filter::ErrorFilter;
use aiding_models::AppendedDynamics;
use ins_models::error_model::{ErrorModel, NavPoint, SeriesOrder, discretize_series};
use ins_models::mechanization::{ImuIncrement, NavState};
use nalgebra::{DMatrix, SMatrix};

/// The `A × A` block-diagonal transition and noise of an `N`-state INS block and an
/// appended block of `A − N` states.
pub fn augment<const N: usize, const A: usize>(
    ins: &(SMatrix<f64, N, N>, SMatrix<f64, N, N>),
    phi_a: &DMatrix<f64>,
    qd_a: &DMatrix<f64>,
) -> (SMatrix<f64, A, A>, SMatrix<f64, A, A>) {
    let mut phi = SMatrix::<f64, A, A>::zeros();
    let mut qd = SMatrix::<f64, A, A>::zeros();
    phi.fixed_view_mut::<N, N>(0, 0).copy_from(&ins.0);
    qd.fixed_view_mut::<N, N>(0, 0).copy_from(&ins.1);
    let p = A - N;
    phi.view_mut((N, N), (p, p)).copy_from(phi_a);
    qd.view_mut((N, N), (p, p)).copy_from(qd_a);
    (phi, qd)
}

/// Accumulates corrected IMU increments between covariance steps of the augmented state.
#[derive(Debug, Clone, PartialEq)]
pub struct AugmentedPropagator<const N: usize, const A: usize> {
    model: ErrorModel<N>,
    appended: AppendedDynamics,
    /// `(Δt, Φ_a, Q_d,a)` of the last interval length.
    discrete: Option<(f64, DMatrix<f64>, DMatrix<f64>)>,
    interval: usize,
    pending: Vec<ImuIncrement>,
}

impl<const N: usize, const A: usize> AugmentedPropagator<N, A> {
    /// A propagator of `model` and the appended dynamics (`A − N` states) every `interval`
    /// IMU samples (at least 1).
    pub fn new(model: ErrorModel<N>, appended: AppendedDynamics, interval: usize) -> Self {
        Self {
            model,
            appended,
            discrete: None,
            interval: interval.max(1),
            pending: Vec::with_capacity(interval.max(1)),
        }
    }

    /// The INS error model.
    pub fn model(&self) -> &ErrorModel<N> {
        &self.model
    }

    /// Adds one corrected increment; true when a covariance step is due.
    pub fn add(&mut self, imu: &ImuIncrement) -> bool {
        self.pending.push(*imu);
        self.pending.len() >= self.interval
    }

    /// Propagates the filter over the pending interval (nothing if empty) at the navigation
    /// state `nav` reached at its end.
    pub fn flush(
        &mut self,
        nav: &NavState,
        filter: &mut ErrorFilter<A>,
    ) -> estimation_core::Result<()> {
        let dt: f64 = self.pending.iter().map(|s| s.dt).sum();
        if self.pending.is_empty() || dt <= 0.0 {
            return Ok(());
        }
        let omega = self
            .pending
            .iter()
            .map(|s| s.dtheta)
            .sum::<nalgebra::Vector3<f64>>()
            / dt;
        let force = self
            .pending
            .iter()
            .map(|s| s.dv)
            .sum::<nalgebra::Vector3<f64>>()
            / dt;
        let (lat, _, _) = nav.lat_lon_wander();
        let point = NavPoint::wgs84(lat, nav.h, nav.v_l, nav.c_b_l, force, omega);
        let f = self.model.dynamics_matrix_written_out(&point);
        let q = self.model.noise_density(&point);
        let ins = discretize_series(&f, &q, dt, SeriesOrder::Second);
        if self.discrete.as_ref().is_none_or(|(t, _, _)| *t != dt) {
            let (phi, qd) = van_loan(&self.appended, dt);
            self.discrete = Some((dt, phi, qd));
        }
        let (phi, qd) = match &self.discrete {
            Some((_, phi_a, qd_a)) => augment::<N, A>(&ins, phi_a, qd_a),
            None => return Ok(()),
        };
        filter.propagate(&phi, &qd)?;
        self.pending.clear();
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use aiding_models::ReceiverClock;
    use ins_models::error_model::discretize_van_loan;
    use nalgebra::Matrix2;

    /// The block-diagonal assembly equals Van Loan's method on the whole augmented system.
    #[test]
    fn block_diagonal_discretization_equals_van_loan_of_the_augmented_system() {
        let clock = ReceiverClock::TCXO;
        let f_ins = SMatrix::<f64, 3, 3>::new(0.0, 1.0, 0.0, 0.0, 0.0, 1.0, -1e-6, 0.0, 0.0);
        let q_ins = SMatrix::<f64, 3, 3>::from_diagonal(&nalgebra::Vector3::new(0.0, 1e-4, 1e-6));
        let dt = 0.1;
        let (phi_i, _) = discretize_van_loan(&f_ins, &q_ins, dt).unwrap();
        let (_, qd_i) = discretize_van_loan(&f_ins, &q_ins, dt).unwrap();
        let (phi_c, qd_c) = clock.discrete(dt);
        let dyn2 = |m: &Matrix2<f64>| DMatrix::from_fn(2, 2, |i, j| m[(i, j)]);
        let (phi, qd) = augment::<3, 5>(&(phi_i, qd_i), &dyn2(&phi_c), &dyn2(&qd_c));
        let mut f = SMatrix::<f64, 5, 5>::zeros();
        let mut q = SMatrix::<f64, 5, 5>::zeros();
        f.fixed_view_mut::<3, 3>(0, 0).copy_from(&f_ins);
        q.fixed_view_mut::<3, 3>(0, 0).copy_from(&q_ins);
        f.fixed_view_mut::<2, 2>(3, 3)
            .copy_from(&clock.dynamics_matrix());
        q.fixed_view_mut::<2, 2>(3, 3)
            .copy_from(&clock.noise_density());
        let (phi_vl, qd_vl) = discretize_van_loan(&f, &q, dt).unwrap();
        assert!((phi - phi_vl).abs().max() < 1e-12);
        let scale = qd.abs().max();
        assert!((qd - qd_vl).abs().max() < 1e-9 * scale);
        let m: Matrix2<f64> = qd.fixed_view::<2, 2>(3, 3).into_owned();
        assert_eq!(m, clock.discrete(dt).1);
    }
}
