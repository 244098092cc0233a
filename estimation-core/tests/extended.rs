//! Extended and linearized filtering of a nonlinear problem: a constant-velocity target
//! tracked by range and bearing from the origin, on a path that crosses the ±π bearing cut
//! (so the angle-wrapping residual matters). Both the extended filter (Jacobians at the
//! estimate) and the linearized filter on the true trajectory converge, in f32 and f64.
//! For a linear model the two coincide.

use estimation_core::filter::{Extended, Filter, Gate, Joseph, Kalman, Linearized};
use estimation_core::model::{Measurement, Process};
use estimation_core::random::SplitMix64;
use estimation_core::{AutodiffReal, Scalar};
use nalgebra::{Const, Matrix2, SMatrix, SVector, Vector2, Vector4};
use std::f64::consts::PI;

/// Constant velocity in the plane, state `[p_x, p_y, v_x, v_y]`, white-acceleration noise of
/// density `q`: `Q = q [[dt³/3, dt²/2], [dt²/2, dt]] ⊗ I₂` (Bar-Shalom et al. 2001, § 6.2.2).
struct ConstantVelocity {
    q: f64,
}

impl Process<4, 0> for ConstantVelocity {
    fn transition<S: Scalar>(
        &self,
        x: &SVector<S, 4>,
        _u: &SVector<f64, 0>,
        dt: f64,
    ) -> SVector<S, 4> {
        let dt = S::from_f64(dt);
        Vector4::new(x[0] + dt * x[2], x[1] + dt * x[3], x[2], x[3])
    }
    fn process_noise(
        &self,
        _x: &SVector<f64, 4>,
        _u: &SVector<f64, 0>,
        dt: f64,
    ) -> SMatrix<f64, 4, 4> {
        let (a, b, c) = (
            self.q * dt.powi(3) / 3.0,
            self.q * dt * dt / 2.0,
            self.q * dt,
        );
        SMatrix::<f64, 4, 4>::from_row_slice(&[
            a, 0.0, b, 0.0, //
            0.0, a, 0.0, b, //
            b, 0.0, c, 0.0, //
            0.0, b, 0.0, c,
        ])
    }
}

/// Range and bearing from the origin: `h(x) = [√(p_x² + p_y²), atan2(p_y, p_x)]`.
struct RangeBearing {
    sigma_range: f64,
    sigma_bearing: f64,
}

impl Measurement<4, 2> for RangeBearing {
    fn predict<S: Scalar>(&self, x: &SVector<S, 4>) -> SVector<S, 2> {
        Vector2::new((x[0] * x[0] + x[1] * x[1]).sqrt(), x[1].atan2(x[0]))
    }
    fn noise_covariance(&self) -> SMatrix<f64, 2, 2> {
        Matrix2::new(
            self.sigma_range.powi(2),
            0.0,
            0.0,
            self.sigma_bearing.powi(2),
        )
    }
    fn residual(&self, z: &SVector<f64, 2>, predicted: &SVector<f64, 2>) -> SVector<f64, 2> {
        let d = z[1] - predicted[1];
        // wrap into [−π, π)
        let wrapped = (d + PI).rem_euclid(2.0 * PI) - PI;
        Vector2::new(z[0] - predicted[0], wrapped)
    }
}

const DT: f64 = 1.0;
const STEPS: usize = 60;

/// Truth and measurements, f64. The target passes (−50, 0): bearing crosses ±π.
fn scenario(seed: u64) -> (Vec<SVector<f64, 4>>, Vec<SVector<f64, 2>>) {
    let mut g = SplitMix64::new(seed);
    let process = ConstantVelocity { q: 0.01 };
    let sensor = RangeBearing {
        sigma_range: 0.5,
        sigma_bearing: 0.01,
    };
    let chol = process
        .process_noise(&SVector::zeros(), &SVector::zeros(), DT)
        .cholesky()
        .unwrap();
    let mut x = Vector4::new(-50.0, 30.0, 0.5, -1.0);
    let (mut truth, mut z) = (Vec::new(), Vec::new());
    for _ in 0..STEPS {
        let w = chol.l() * Vector4::from_fn(|_, _| g.normal());
        x = process.transition(&x, &SVector::zeros(), DT) + w;
        let mut zk = sensor.predict(&x) + Vector2::new(0.5 * g.normal(), 0.01 * g.normal());
        if zk[1] > PI {
            zk[1] -= 2.0 * PI;
        }
        if zk[1] <= -PI {
            zk[1] += 2.0 * PI;
        }
        truth.push(x);
        z.push(zk);
    }
    (truth, z)
}

struct Summary {
    final_position_error: f64,
    max_bearing_innovation: f64,
    mean_nees_second_half: f64,
    rejected: usize,
}

fn run<T: AutodiffReal>(linearized: bool, seed: u64) -> Summary {
    let (truth, z) = scenario(seed);
    let process = ConstantVelocity { q: 0.01 };
    let sensor = RangeBearing {
        sigma_range: 0.5,
        sigma_bearing: 0.01,
    };
    let x0 = Vector4::new(-50.0 + 4.0, 30.0 - 3.0, 0.0, 0.0).map(T::of);
    let p0 = SMatrix::<f64, 4, 4>::from_diagonal(&Vector4::new(25.0, 25.0, 4.0, 4.0)).map(T::of);
    let filter = Kalman::new(x0, p0, Joseph).unwrap();
    let mut ekf = Extended::new(filter.clone());
    let mut lkf = Linearized::new(filter);
    let mut x_nom_prev = Vector4::new(-50.0, 30.0, 0.5, -1.0).map(T::of);
    let (mut max_bearing, mut rejected, mut nees) = (0.0f64, 0, Vec::new());
    for k in 0..STEPS {
        let x_nom = truth[k].map(T::of);
        let report = if linearized {
            lkf.predict(&process, &x_nom_prev, &SVector::zeros(), DT)
                .unwrap();
            lkf.update(&sensor, &x_nom, &z[k], Gate::Probability(T::of(0.9999)))
                .unwrap()
        } else {
            ekf.predict(&process, &SVector::zeros(), DT).unwrap();
            ekf.update(&sensor, &z[k], Gate::Probability(T::of(0.9999)))
                .unwrap()
        };
        x_nom_prev = x_nom;
        max_bearing = max_bearing.max(report.innovation[1].to_f64_lossless().abs());
        rejected += usize::from(!report.accepted);
        let f: &Kalman<T, Const<4>, Joseph> = if linearized {
            lkf.filter()
        } else {
            ekf.filter()
        };
        let e = (truth[k].map(T::of) - f.state()).map(|v| v.to_f64_lossless());
        let p = f.covariance().map(|v| v.to_f64_lossless());
        if k >= STEPS / 2 {
            nees.push(estimation_core::consistency::nees(&e, &p).unwrap());
        }
    }
    let f: &Kalman<T, Const<4>, Joseph> = if linearized {
        lkf.filter()
    } else {
        ekf.filter()
    };
    let e = (truth[STEPS - 1].map(T::of) - f.state()).map(|v| v.to_f64_lossless());
    Summary {
        final_position_error: e.fixed_rows::<2>(0).norm(),
        max_bearing_innovation: max_bearing,
        mean_nees_second_half: estimation_core::consistency::average(&nees).unwrap(),
        rejected,
    }
}

fn check<T: AutodiffReal>() {
    for seed in [1u64, 2, 3] {
        for linearized in [false, true] {
            let s = run::<T>(linearized, seed);
            let label = format!("{} seed {seed} linearized {linearized}", T::NAME);
            // started 5 m off; converges to well under a metre (measurement σ ≈ 0.5 m)
            assert!(
                s.final_position_error < 1.5,
                "{label}: final error {}",
                s.final_position_error
            );
            // the bearing crosses ±π: without wrapping an innovation near 2π would appear
            assert!(
                s.max_bearing_innovation < 0.1,
                "{label}: bearing innovation {}",
                s.max_bearing_innovation
            );
            assert_eq!(s.rejected, 0, "{label}");
            // consistent: 30 samples of χ²(4) average 4; 99.9 % of averages lie below ~7
            assert!(
                s.mean_nees_second_half < 8.0,
                "{label}: NEES {}",
                s.mean_nees_second_half
            );
        }
    }
}

#[test]
fn range_bearing_tracking_converges_f64() {
    check::<f64>();
}

#[test]
fn range_bearing_tracking_converges_f32() {
    check::<f32>();
}

/// The scenario really does cross the bearing cut.
#[test]
fn scenario_crosses_the_bearing_cut() {
    let (_, z) = scenario(1);
    let jumps = z
        .windows(2)
        .filter(|w| (w[1][1] - w[0][1]).abs() > PI)
        .count();
    assert!(jumps >= 1);
}

/// Position measured directly: a linear model.
struct Position;

impl Measurement<4, 2> for Position {
    fn predict<S: Scalar>(&self, x: &SVector<S, 4>) -> SVector<S, 2> {
        Vector2::new(x[0], x[1])
    }
    fn noise_covariance(&self) -> SMatrix<f64, 2, 2> {
        Matrix2::identity() * 0.25
    }
}

#[test]
fn linear_model_gives_the_same_result_both_ways() {
    let (truth, _) = scenario(7);
    let process = ConstantVelocity { q: 0.01 };
    let x0 = Vector4::new(-45.0, 25.0, 0.0, 0.0);
    let p0 = SMatrix::<f64, 4, 4>::identity() * 10.0;
    let mut ekf = Extended::new(Kalman::new(x0, p0, Joseph).unwrap());
    let mut lkf_far = Linearized::new(Kalman::new(x0, p0, Joseph).unwrap());
    let mut lkf_here = Linearized::new(Kalman::new(x0, p0, Joseph).unwrap());
    let mut g = SplitMix64::new(99);
    for (k, xt) in truth.iter().enumerate() {
        let z = Position.predict(xt) + Vector2::new(0.5 * g.normal(), 0.5 * g.normal());
        // an arbitrary nominal far from the truth: the linear model does not care
        let far = Vector4::new(100.0 * (k as f64).sin(), -30.0, 5.0, 2.0);
        ekf.predict(&process, &SVector::zeros(), DT).unwrap();
        lkf_far
            .predict(&process, &far, &SVector::zeros(), DT)
            .unwrap();
        let here = *lkf_here.filter().state();
        lkf_here
            .predict(&process, &here, &SVector::zeros(), DT)
            .unwrap();
        let a = ekf.update(&Position, &z, Gate::None).unwrap();
        let b = lkf_far.update(&Position, &far, &z, Gate::None).unwrap();
        let here = *lkf_here.filter().state();
        let c = lkf_here.update(&Position, &here, &z, Gate::None).unwrap();
        // nominal = estimate: bit for bit the extended filter
        assert_eq!(ekf.filter(), lkf_here.filter());
        assert_eq!(a, c);
        // any other nominal: the same to round-off (f(x_nom) + Φ(x̂ − x_nom) = Φ x̂ exactly
        // in real arithmetic)
        let dx = (ekf.filter().state() - lkf_far.filter().state()).norm();
        assert!(dx < 1e-12 * ekf.filter().state().norm(), "step {k}: {dx:e}");
        assert_eq!(ekf.filter().covariance(), lkf_far.filter().covariance());
        assert!((a.nis - b.nis).abs() < 1e-9 * a.nis.max(1.0));
    }
}

/// A pendulum, explicit Euler: `θ' = θ + Δt ω`, `ω' = ω − Δt (g/L) sin θ`, process noise on
/// ω only; measured by the bob's horizontal position `sin θ` (L = 1). Both the process and
/// the measurement are nonlinear.
struct Pendulum;

const G_OVER_L: f64 = 9.81;
const PENDULUM_DT: f64 = 0.01;
const PENDULUM_Q: f64 = 1e-4;

impl Process<2, 0> for Pendulum {
    fn transition<S: Scalar>(
        &self,
        x: &SVector<S, 2>,
        _u: &SVector<f64, 0>,
        dt: f64,
    ) -> SVector<S, 2> {
        let dt = S::from_f64(dt);
        Vector2::new(
            x[0] + dt * x[1],
            x[1] - dt * S::from_f64(G_OVER_L) * x[0].sin(),
        )
    }
    fn process_noise(
        &self,
        _x: &SVector<f64, 2>,
        _u: &SVector<f64, 0>,
        _dt: f64,
    ) -> SMatrix<f64, 2, 2> {
        Matrix2::new(0.0, 0.0, 0.0, PENDULUM_Q)
    }
}

struct Horizontal;

impl Measurement<2, 1> for Horizontal {
    fn predict<S: Scalar>(&self, x: &SVector<S, 2>) -> SVector<S, 1> {
        SVector::<S, 1>::new(x[0].sin())
    }
    fn noise_covariance(&self) -> SMatrix<f64, 1, 1> {
        SMatrix::<f64, 1, 1>::new(0.05f64.powi(2))
    }
}

fn pendulum_run<T: AutodiffReal>(linearized: bool, seed: u64) -> (f64, f64) {
    let mut g = SplitMix64::new(seed);
    let steps = 500;
    let mut x = Vector2::new(0.5, 0.0);
    let mut truth = Vec::new();
    let mut z = Vec::new();
    for _ in 0..steps {
        let prev = x;
        x = Pendulum.transition(&x, &SVector::zeros(), PENDULUM_DT)
            + Vector2::new(0.0, PENDULUM_Q.sqrt() * g.normal());
        truth.push((prev, x));
        z.push(Horizontal.predict(&x) + SVector::<f64, 1>::new(0.05 * g.normal()));
    }
    let x0 = Vector2::new(0.3, 0.5).map(T::of);
    let p0 = Matrix2::new(0.1, 0.0, 0.0, 1.0).map(T::of);
    let filter = Kalman::new(x0, p0, Joseph).unwrap();
    let mut ekf = Extended::new(filter.clone());
    let mut lkf = Linearized::new(filter);
    let mut nees = Vec::new();
    for k in 0..steps {
        let (prev, now) = (truth[k].0.map(T::of), truth[k].1.map(T::of));
        if linearized {
            lkf.predict(&Pendulum, &prev, &SVector::zeros(), PENDULUM_DT)
                .unwrap();
            lkf.update(&Horizontal, &now, &z[k], Gate::None).unwrap();
        } else {
            ekf.predict(&Pendulum, &SVector::zeros(), PENDULUM_DT)
                .unwrap();
            ekf.update(&Horizontal, &z[k], Gate::None).unwrap();
        }
        let f = if linearized {
            lkf.filter()
        } else {
            ekf.filter()
        };
        let e = (now - f.state()).map(|v| v.to_f64_lossless());
        if k >= steps / 2 {
            nees.push(
                estimation_core::consistency::nees(
                    &e,
                    &f.covariance().map(|v| v.to_f64_lossless()),
                )
                .unwrap(),
            );
        }
    }
    let f = if linearized {
        lkf.filter()
    } else {
        ekf.filter()
    };
    let e = (truth[steps - 1].1.map(T::of) - f.state()).map(|v| v.to_f64_lossless());
    (
        e[0].abs(),
        estimation_core::consistency::average(&nees).unwrap(),
    )
}

fn pendulum_check<T: AutodiffReal>() {
    for seed in [11u64, 12, 13] {
        for linearized in [false, true] {
            let (angle_error, mean_nees) = pendulum_run::<T>(linearized, seed);
            let label = format!("{} seed {seed} linearized {linearized}", T::NAME);
            // started 0.2 rad off; ends within a few hundredths of a radian
            assert!(angle_error < 0.05, "{label}: angle error {angle_error}");
            // consistent on average (χ²(2) has mean 2)
            assert!(mean_nees < 6.0, "{label}: mean NEES {mean_nees}");
        }
    }
}

#[test]
fn pendulum_converges_f64() {
    pendulum_check::<f64>();
}

#[test]
fn pendulum_converges_f32() {
    pendulum_check::<f32>();
}
