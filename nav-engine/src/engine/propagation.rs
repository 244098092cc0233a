//! Covariance propagation of the error state — `N` INS states followed by the sensors'
//! appended states, `A` in all — at a sub-multiple of the IMU rate.
//!
//! The mechanization runs at every IMU sample; the error covariance is propagated once per
//! `interval` samples over the accumulated time `T` (Groves 2013, §14.2.4: the
//! system-propagation rate of the error covariance may be lower than the mechanization rate
//! because the error dynamics change slowly). The two subsystems are uncoupled in the
//! dynamics (the appended states do not depend on the INS errors and vice versa), so
//!
//! $$ F = \begin{bmatrix} F_{INS} & 0 \\ 0 & F_a \end{bmatrix}, \qquad Q_c = \begin{bmatrix} Q_{INS} & 0 \\ 0 & Q_{c,a} \end{bmatrix} $$
//!
//! and so are `Φ` and `Q_d`:
//!
//! - the INS block by the second-order series `Φ = I + FT + F²T²/2` and the matching `Q_d`
//!   ([`discretize_series`](ins_models::error_model::discretize_series)), `F` evaluated at
//!   the end of the interval with the interval's mean specific force and angular rate, from
//!   the configured [`JacobianMethod`] (the generated code by default);
//! - the appended block exactly by Van Loan's method ([`van_loan`]; for a receiver clock
//!   equal to [`ReceiverClock::discrete`](aiding_models::ReceiverClock::discrete)), computed
//!   once per interval length; states past the last block are held (`Φ = I`, `Q_d = 0`).
//!
//! `Φ P Φᵀ + Q_d` is formed by the sparse kernels of [`FSparsity`] (the pattern of `Φ − I`
//! found once; the same algebra as the dense product to 1e-13, tested in ins-models), at a
//! fraction of the dense cost.

use super::appended::van_loan;
use super::filter::ErrorFilter;
use aiding_models::AppendedDynamics;
use ins_models::error_model::{ErrorModel, FSparsity, JacobianMethod, NavPoint};
use ins_models::mechanization::{ImuIncrement, NavState};
use nalgebra::{DMatrix, SMatrix, Vector3};

/// The flush of pending covariance propagation, whatever the INS model's size.
pub(crate) trait Flush<const A: usize> {
    /// Propagates the filter over the pending interval (nothing if empty) at the
    /// navigation state `nav` reached at its end.
    fn flush(&mut self, nav: &NavState, filter: &mut ErrorFilter<A>)
    -> estimation_core::Result<()>;
}

/// Accumulates corrected IMU increments between covariance steps.
#[derive(Debug, Clone, PartialEq)]
pub struct CovariancePropagator<const N: usize, const A: usize> {
    model: ErrorModel<N>,
    jacobian: JacobianMethod,
    /// Pattern of the INS `F`.
    pattern: FSparsity<N>,
    /// Pattern of the whole `Φ − I`.
    square: FSparsity<A>,
    appended: AppendedDynamics,
    /// `(T, Φ_a − I, Q_d,a)` of the last interval length.
    discrete: Option<(f64, DMatrix<f64>, DMatrix<f64>)>,
    interval: usize,
    steps: usize,
    dt: f64,
    dtheta: Vector3<f64>,
    dv: Vector3<f64>,
}

impl<const N: usize, const A: usize> CovariancePropagator<N, A> {
    /// A propagator of `model` and the appended dynamics (at most `A − N` states) every
    /// `interval` IMU samples (at least 1), `F` by `jacobian`.
    pub fn new(
        model: ErrorModel<N>,
        appended: AppendedDynamics,
        interval: usize,
        jacobian: JacobianMethod,
    ) -> Self {
        let pattern = FSparsity::of_model(&model);
        let ins = pattern.with_square();
        let mut marks = SMatrix::<f64, A, A>::zeros();
        for i in 0..N {
            for j in 0..N {
                if ins.contains(i, j) {
                    marks[(i, j)] = 1.0;
                }
            }
        }
        Self {
            model,
            jacobian,
            pattern,
            square: FSparsity::of(&marks),
            appended,
            discrete: None,
            interval: interval.max(1),
            steps: 0,
            dt: 0.0,
            dtheta: Vector3::zeros(),
            dv: Vector3::zeros(),
        }
    }

    /// The INS error model.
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

    /// `Φ_a − I` and `Q_d,a` of the appended block over `dt` (cached per interval length),
    /// with the pattern grown to hold `Φ_a − I`.
    fn appended_block(&mut self, dt: f64) -> Option<(&DMatrix<f64>, &DMatrix<f64>)> {
        let d = self.appended.dim();
        if d == 0 || N + d > A {
            return None;
        }
        if self.discrete.as_ref().is_none_or(|(t, _, _)| *t != dt) {
            let (phi, qd) = van_loan(&self.appended, dt);
            let step = phi - DMatrix::identity(d, d);
            let mut marks = SMatrix::<f64, A, A>::zeros();
            for i in 0..d {
                for j in 0..d {
                    if step[(i, j)] != 0.0 && !self.square.contains(N + i, N + j) {
                        marks[(N + i, N + j)] = 1.0;
                    }
                }
            }
            if marks.iter().any(|&m| m != 0.0) {
                self.square.include(&marks);
            }
            self.discrete = Some((dt, step, qd));
        }
        self.discrete.as_ref().map(|(_, s, q)| (s, q))
    }
}

impl<const N: usize, const A: usize> Flush<A> for CovariancePropagator<N, A> {
    fn flush(
        &mut self,
        nav: &NavState,
        filter: &mut ErrorFilter<A>,
    ) -> estimation_core::Result<()> {
        if self.steps == 0 || self.dt <= 0.0 {
            return Ok(());
        }
        let (omega, force) = self.mean_rates();
        let (lat, _, _) = nav.lat_lon_wander();
        let point = NavPoint::wgs84(lat, nav.h, nav.v_l, nav.c_b_l, force, omega);
        let f = self.model.dynamics_matrix_by(self.jacobian, &point);
        let q = self.model.noise_density(&point);
        let dt = self.dt;
        let mut step = SMatrix::<f64, A, A>::zeros();
        let mut qd = SMatrix::<f64, A, A>::zeros();
        step.fixed_view_mut::<N, N>(0, 0)
            .copy_from(&self.pattern.second_order_step(&f, dt));
        qd.fixed_view_mut::<N, N>(0, 0)
            .copy_from(&self.pattern.second_order_noise(&f, &q, dt));
        if let Some((step_a, qd_a)) = self.appended_block(dt) {
            let d = step_a.nrows();
            step.view_mut((N, N), (d, d)).copy_from(step_a);
            qd.view_mut((N, N), (d, d)).copy_from(qd_a);
        }
        filter.propagate_sparse(&self.square, &step, &qd)?;
        self.steps = 0;
        self.dt = 0.0;
        self.dtheta = Vector3::zeros();
        self.dv = Vector3::zeros();
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use aiding_models::ReceiverClock;
    use estimation_core::filter::FilterKind;
    use ins_models::error_model::{
        SeriesOrder, StochasticModel, WhiteNoise, discretize_series, discretize_van_loan,
    };

    /// One step of a 15-state INS model with a receiver clock appended, from a dense
    /// covariance coupling the two, equals the dense `Φ P Φᵀ + Q_d` of the block-diagonal
    /// `Φ`, `Q_d` — the INS block's second-order series, the clock's closed form (Brown &
    /// Hwang 2012, eq. 9.3.11) — and the clock block equals Van Loan's method on the joint
    /// system; the padding state stays zero.
    #[test]
    fn block_diagonal_step_equals_van_loan_of_the_augmented_system() {
        let rc = StochasticModel::RandomConstant;
        let model = ErrorModel::<15>::with_biases(WhiteNoise::default(), rc, rc).unwrap();
        let clock = ReceiverClock::TCXO;
        let (fc, qc) = (clock.dynamics_matrix(), clock.noise_density());
        let appended = AppendedDynamics::new(
            DMatrix::from_fn(2, 2, |i, j| fc[(i, j)]),
            DMatrix::from_fn(2, 2, |i, j| qc[(i, j)]),
        );
        let mut prop = CovariancePropagator::<15, 18>::new(
            model.clone(),
            appended,
            1,
            JacobianMethod::WrittenOut,
        );
        let p0 = SMatrix::<f64, 18, 18>::from_fn(|i, j| {
            let d = (i as f64 - j as f64).abs();
            if i.max(j) == 17 {
                0.0
            } else {
                1e-2 * (-d).exp()
            }
        }) + SMatrix::<f64, 18, 18>::from_diagonal(
            &nalgebra::SVector::<f64, 18>::from_fn(|i, _| if i == 17 { 0.0 } else { 1.0 }),
        );
        let mut filter = ErrorFilter::new(FilterKind::Joseph, p0).unwrap();
        let nav = NavState::from_geodetic(
            0.7,
            0.2,
            300.0,
            0.0,
            &Vector3::new(10.0, 5.0, 0.1),
            &ins_models::attitude::Euler::new(0.01, -0.02, 0.5),
        );
        let dt = 0.01;
        prop.add(&ImuIncrement {
            dt,
            dtheta: Vector3::new(1e-4, -2e-4, 3e-4),
            dv: Vector3::new(0.01, -0.02, 9.8 * dt),
        });
        let (omega, force) = prop.mean_rates();
        prop.flush(&nav, &mut filter).unwrap();
        let (lat, _, _) = nav.lat_lon_wander();
        let point = NavPoint::wgs84(lat, nav.h, nav.v_l, nav.c_b_l, force, omega);
        let ins = discretize_series(
            &model.dynamics_matrix_written_out(&point),
            &model.noise_density(&point),
            dt,
            SeriesOrder::Second,
        );
        let (phi_c, qd_c) = clock.discrete(dt);
        let mut phi = SMatrix::<f64, 17, 17>::zeros();
        let mut qd = SMatrix::<f64, 17, 17>::zeros();
        phi.fixed_view_mut::<15, 15>(0, 0).copy_from(&ins.0);
        qd.fixed_view_mut::<15, 15>(0, 0).copy_from(&ins.1);
        phi.fixed_view_mut::<2, 2>(15, 15).copy_from(&phi_c);
        qd.fixed_view_mut::<2, 2>(15, 15).copy_from(&qd_c);
        let p: SMatrix<f64, 17, 17> = p0.fixed_view::<17, 17>(0, 0).into_owned();
        let expected = phi * p * phi.transpose() + qd;
        let got = filter.covariance();
        let err = (got.fixed_view::<17, 17>(0, 0) - expected).abs().max();
        assert!(err < 1e-13 * expected.abs().max(), "{err:e}");
        // the joint system's exact discretization has the same clock block
        let mut f = SMatrix::<f64, 17, 17>::zeros();
        let mut q = SMatrix::<f64, 17, 17>::zeros();
        f.fixed_view_mut::<15, 15>(0, 0)
            .copy_from(&model.dynamics_matrix_written_out(&point));
        q.fixed_view_mut::<15, 15>(0, 0)
            .copy_from(&model.noise_density(&point));
        f.fixed_view_mut::<2, 2>(15, 15).copy_from(&fc);
        q.fixed_view_mut::<2, 2>(15, 15).copy_from(&qc);
        let (phi_vl, qd_vl) = discretize_van_loan(&f, &q, dt).unwrap();
        let clock_vl = phi_vl * p * phi_vl.transpose() + qd_vl;
        let clock_err = (got.fixed_view::<2, 2>(15, 15) - clock_vl.fixed_view::<2, 2>(15, 15))
            .abs()
            .max();
        assert!(clock_err < 1e-12, "{clock_err:e}");
        // the held state stays zero
        assert_eq!(got.row(17).abs().max(), 0.0);
    }
}
