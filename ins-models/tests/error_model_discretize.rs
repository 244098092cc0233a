//! Φ and Q_d: Van Loan (exact for constant F) against the first- and second-order series
//! used in the IMU-rate loop, and the covariance propagation.

use ins_models::error_model::*;
use nalgebra::{Matrix3, Rotation3, SMatrix, Vector3};

fn model21() -> TwentyOneStateModel {
    TwentyOneStateModel::with_biases_and_scale_factors(
        WhiteNoise {
            accel_vrw: 5e-4,
            gyro_arw: 3e-6,
        },
        StochasticModel::GaussMarkov {
            sigma: 1e-6,
            correlation_time: 3600.0,
        },
        StochasticModel::RandomWalk { psd: 1e-10 },
        StochasticModel::RandomConstant,
    )
    .unwrap()
}

fn flying() -> NavPoint<f64> {
    let c: Matrix3<f64> = *Rotation3::from_euler_angles(0.1, -0.05, 2.0).matrix();
    NavPoint::wgs84(
        0.8,
        3000.0,
        Vector3::new(120.0, -80.0, 2.0),
        c,
        Vector3::new(1.5, 0.4, -9.9),
        Vector3::new(0.02, -0.05, 0.1),
    )
}

fn rel(a: &SMatrix<f64, 21, 21>, b: &SMatrix<f64, 21, 21>) -> f64 {
    (a - b).amax() / b.amax()
}

#[test]
fn series_agrees_with_van_loan_at_imu_rate_with_the_expected_order() {
    let model = model21();
    let nav = flying();
    let f = model.dynamics_matrix(&nav);
    let q = model.noise_density(&nav);
    let mut last: Option<(f64, f64, f64, f64)> = None;
    for dt in [0.02, 0.01, 0.005] {
        let (phi, qd) = discretize_van_loan(&f, &q, dt).unwrap();
        let (phi1, qd1) = discretize_series(&f, &q, dt, SeriesOrder::First);
        let (phi2, qd2) = discretize_series(&f, &q, dt, SeriesOrder::Second);
        let e = (
            rel(&phi1, &phi),
            rel(&phi2, &phi),
            rel(&qd1, &qd),
            rel(&qd2, &qd),
        );
        println!(
            "dt = {dt}: Φ first {:.2e}, second {:.2e}; Q_d first {:.2e}, second {:.2e}",
            e.0, e.1, e.2, e.3
        );
        assert!(e.1 < 1e-4, "{e:?}");
        assert!(e.3 < 1e-6, "{e:?}");
        if let Some(p) = last {
            // halving dt: first-order error ÷4, second-order ÷8 (local truncation)
            assert!((p.0 / e.0 - 4.0).abs() < 0.5, "{p:?} {e:?}");
            assert!((p.1 / e.1 - 8.0).abs() < 1.5, "{p:?} {e:?}");
            assert!((p.2 / e.2 - 2.0).abs() < 0.5, "{p:?} {e:?}");
            assert!((p.3 / e.3 - 4.0).abs() < 1.5, "{p:?} {e:?}");
        }
        last = Some(e);
    }
}

/// 200 steps of the second-order series at 200 Hz against one Van Loan step over 1 s:
/// `Φ_1s = Π Φ_k`, `P` propagated both ways.
#[test]
fn accumulated_series_matches_one_van_loan_second() {
    let model = model21();
    let nav = flying();
    let f = model.dynamics_matrix(&nav);
    let q = model.noise_density(&nav);
    let (phi_1s, qd_1s) = discretize_van_loan(&f, &q, 1.0).unwrap();
    let (phi, qd) = discretize_series(&f, &q, 0.005, SeriesOrder::Second);
    let p0 =
        SMatrix::<f64, 21, 21>::from_diagonal(&nalgebra::SVector::<f64, 21>::from_fn(|i, _| {
            10f64.powi(-(i as i32 % 7))
        }));
    let mut p = p0;
    let mut acc = SMatrix::<f64, 21, 21>::identity();
    for _ in 0..200 {
        p = propagate_covariance(&p, &phi, &qd);
        acc = phi * acc;
    }
    let p_exact = propagate_covariance(&p0, &phi_1s, &qd_1s);
    println!(
        "1 s: accumulated Φ misfit {:.2e}, P misfit {:.2e}",
        rel(&acc, &phi_1s),
        rel(&p, &p_exact)
    );
    assert!(rel(&acc, &phi_1s) < 1e-5);
    assert!(rel(&p, &p_exact) < 1e-6);
    // symmetric and with a non-negative diagonal
    assert!((p - p.transpose()).amax() == 0.0);
    assert!(p.diagonal().iter().all(|d| *d >= 0.0));
}

/// A Gauss–Markov block discretizes to the closed form `e^{−Δt/τ}`,
/// `σ²(1 − e^{−2Δt/τ})` (its block is decoupled from the others).
#[test]
fn gauss_markov_block_matches_its_closed_form() {
    let model = model21();
    let nav = flying();
    let (phi, qd) = discretize_van_loan(
        &model.dynamics_matrix(&nav),
        &model.noise_density(&nav),
        100.0,
    )
    .unwrap();
    let i = model.layout().range("gyro_bias").unwrap().start;
    let (sigma, tau) = (1e-6f64, 3600.0f64);
    assert!((phi[(i, i)] - (-100.0 / tau).exp()).abs() < 1e-12);
    let expected = sigma * sigma * (1.0 - (-200.0 / tau).exp());
    assert!((qd[(i, i)] - expected).abs() < 1e-9 * expected);
}
