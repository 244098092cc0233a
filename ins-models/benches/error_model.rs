//! Error-model costs per IMU step: F by num-dual (9, 15, 21 states) and written out (9, 21),
//! Φ/Q_d by the second-order series and by Van Loan, and the covariance propagation
//! `P = Φ P Φᵀ + Q_d` for 15 and 21 states, dense and sparse (`Φ = I + FΔt`).
//!
//! Budget: a 200 Hz hour is 720 000 steps; with mechanization, the 21-state propagation
//! must stay ≲ 2.5 µs per step for the whole hour to fit in 2 s.
//!
//! `cargo bench -p ins-models --bench error_model`

use criterion::{Criterion, criterion_group, criterion_main};
use ins_models::error_model::*;
use nalgebra::{Rotation3, SMatrix, SVector, Vector3};
use std::hint::black_box;

fn nav() -> NavPoint<f64> {
    NavPoint::wgs84(
        0.8,
        3000.0,
        Vector3::new(120.0, -80.0, 2.0),
        *Rotation3::from_euler_angles(0.1, -0.05, 2.0).matrix(),
        Vector3::new(1.5, 0.4, -9.9),
        Vector3::new(0.02, -0.05, 0.1),
    )
}

fn noise() -> WhiteNoise {
    WhiteNoise {
        accel_vrw: 5e-4,
        gyro_arw: 3e-6,
    }
}

fn p0<const N: usize>() -> SMatrix<f64, N, N> {
    SMatrix::from_diagonal(&SVector::<f64, N>::from_fn(|i, _| 1.0 + i as f64))
}

fn benches(c: &mut Criterion) {
    let nav = nav();
    let rc = StochasticModel::RandomConstant;
    let m9 = NineStateModel::canonical(noise()).unwrap();
    let m15 = FifteenStateModel::with_biases(noise(), rc, rc).unwrap();
    let m21 = TwentyOneStateModel::with_biases_and_scale_factors(noise(), rc, rc, rc).unwrap();
    let dt = 0.005;

    c.bench_function("F 9 (written out)", |b| {
        b.iter(|| nine_state_dynamics_matrix(black_box(&nav)))
    });
    c.bench_function("F 9 (num-dual)", |b| {
        b.iter(|| m9.dynamics_matrix(black_box(&nav)))
    });
    c.bench_function("F 15 (num-dual)", |b| {
        b.iter(|| m15.dynamics_matrix(black_box(&nav)))
    });
    c.bench_function("F 21 (num-dual)", |b| {
        b.iter(|| m21.dynamics_matrix(black_box(&nav)))
    });
    c.bench_function("F 21 (written out)", |b| {
        b.iter(|| m21.dynamics_matrix_written_out(black_box(&nav)))
    });

    let f15 = m15.dynamics_matrix(&nav);
    let q15 = m15.noise_density(&nav);
    let f21 = m21.dynamics_matrix(&nav);
    let q21 = m21.noise_density(&nav);
    c.bench_function("Phi/Qd 15 (series, 2nd order)", |b| {
        b.iter(|| discretize_series(black_box(&f15), black_box(&q15), dt, SeriesOrder::Second))
    });
    c.bench_function("Phi/Qd 21 (series, 2nd order)", |b| {
        b.iter(|| discretize_series(black_box(&f21), black_box(&q21), dt, SeriesOrder::Second))
    });
    c.bench_function("Phi/Qd 21 (series, 1st order)", |b| {
        b.iter(|| discretize_series(black_box(&f21), black_box(&q21), dt, SeriesOrder::First))
    });
    c.bench_function("Phi/Qd 21 (Van Loan)", |b| {
        b.iter(|| discretize_van_loan(black_box(&f21), black_box(&q21), dt))
    });

    let (phi15, qd15) = discretize_series(&f15, &q15, dt, SeriesOrder::Second);
    let (phi21, qd21) = discretize_series(&f21, &q21, dt, SeriesOrder::Second);
    let mut p15 = p0::<15>();
    c.bench_function("P = Phi P Phi' + Q (15)", |b| {
        b.iter(|| {
            p15 = propagate_covariance(black_box(&p15), &phi15, &qd15);
        })
    });
    let mut p21 = p0::<21>();
    c.bench_function("P = Phi P Phi' + Q (21)", |b| {
        b.iter(|| {
            p21 = propagate_covariance(black_box(&p21), &phi21, &qd21);
        })
    });
    let mut p21s = p0::<21>();
    c.bench_function("P sparse, Phi = I + F dt (21)", |b| {
        b.iter(|| propagate_covariance_sparse(&mut p21s, black_box(&f21), &qd21, dt))
    });
    // the IMU-rate step of issue 4 with the pattern of F cached once per model
    let pattern15 = FSparsity::of_model(&m15);
    let qd15_1 = q15 * dt;
    let mut p15c = p0::<15>();
    c.bench_function("P sparse, cached pattern (15)", |b| {
        b.iter(|| pattern15.propagate(&mut p15c, black_box(&f15), &qd15_1, dt))
    });
    let pattern21 = FSparsity::of_model(&m21);
    let qd21_1 = q21 * dt;
    let mut p21c = p0::<21>();
    c.bench_function("P sparse, cached pattern (21)", |b| {
        b.iter(|| pattern21.propagate(&mut p21c, black_box(&f21), &qd21_1, dt))
    });
    let mut p = p0::<21>();
    c.bench_function("21-state step: generated F + Q + cached-pattern P", |b| {
        b.iter(|| {
            let f = m21.dynamics_matrix_by(JacobianMethod::Generated, black_box(&nav));
            let q = m21.noise_density(&nav) * dt;
            pattern21.propagate(&mut p, &f, &q, dt);
        })
    });
    let mut p = p0::<21>();
    c.bench_function("21-state step: written-out F + Q + sparse P", |b| {
        b.iter(|| {
            let f = m21.dynamics_matrix_written_out(black_box(&nav));
            let q = m21.noise_density(&nav) * dt;
            propagate_covariance_sparse(&mut p, &f, &q, dt);
        })
    });
    // the per-step job with the num-dual F and the dense second-order series
    let mut p = p0::<21>();
    c.bench_function("21-state step: F + series + P (per IMU step)", |b| {
        b.iter(|| {
            let f = m21.dynamics_matrix(black_box(&nav));
            let q = m21.noise_density(&nav);
            let (phi, qd) = discretize_series(&f, &q, dt, SeriesOrder::Second);
            p = propagate_covariance(&p, &phi, &qd);
        })
    });
    // lower-rate propagation: F from the IMU output averaged over 20 steps (10 Hz), one
    // series Φ/Q_d over 0.1 s and one P propagation; the cost per IMU step is this / 20
    let mut p = p0::<21>();
    c.bench_function(
        "21-state, P at 10 Hz from averaged IMU (per 20 IMU steps)",
        |b| {
            b.iter(|| {
                let f = m21.dynamics_matrix(black_box(&nav));
                let q = m21.noise_density(&nav);
                let (phi, qd) = discretize_series(&f, &q, 20.0 * dt, SeriesOrder::Second);
                p = propagate_covariance(&p, &phi, &qd);
            })
        },
    );
}

criterion_group! {
    name = error_model;
    config = Criterion::default().sample_size(30).measurement_time(std::time::Duration::from_secs(2)).warm_up_time(std::time::Duration::from_millis(500));
    targets = benches
}
criterion_main!(error_model);
