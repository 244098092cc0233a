//! F of the error models per evaluation: generated (codegen) vs num-dual vs central finite
//! differences, at the error-model benchmark's nav point (and the 21-state `F` in the wander-
//! and free-azimuth frames at the same point, wander angle 0.37 rad).
//!
//! `cargo bench -p codegen --bench jacobian`

use criterion::{Criterion, criterion_group, criterion_main};
use estimation_core::jacobian::central_difference;
use ins_models::error_model::*;
use ins_models::generated::*;
use nalgebra::SVector;
use std::hint::black_box;

fn benches(c: &mut Criterion) {
    let nav = codegen::nominal_nav();
    let noise = WhiteNoise {
        accel_vrw: 5e-4,
        gyro_arw: 3e-6,
    };
    let rc = StochasticModel::RandomConstant;
    let m9 = NineStateModel::canonical(noise).unwrap();
    let m15 = FifteenStateModel::with_biases(noise, rc, rc).unwrap();
    let m21 = TwentyOneStateModel::with_biases_and_scale_factors(noise, rc, rc, rc).unwrap();

    c.bench_function("F 9 generated", |b| {
        b.iter(|| psi9_dynamics_matrix(black_box(&nav)))
    });
    c.bench_function("F 9 written out (explicit.rs)", |b| {
        b.iter(|| nine_state_dynamics_matrix(black_box(&nav)))
    });
    c.bench_function("F 9 num-dual", |b| {
        b.iter(|| m9.dynamics_matrix(black_box(&nav)))
    });
    c.bench_function("F 15 generated", |b| {
        b.iter(|| psi15_dynamics_matrix(black_box(&nav), black_box(&[0.0; 2])))
    });
    c.bench_function("F 15 num-dual", |b| {
        b.iter(|| m15.dynamics_matrix(black_box(&nav)))
    });
    c.bench_function("F 21 generated", |b| {
        b.iter(|| psi21_dynamics_matrix(black_box(&nav), black_box(&[0.0; 4])))
    });
    c.bench_function("F 21 num-dual", |b| {
        b.iter(|| m21.dynamics_matrix(black_box(&nav)))
    });
    c.bench_function("F 21 central differences", |b| {
        b.iter(|| {
            central_difference(
                |x| m21.rates(x, black_box(&nav)),
                &SVector::<f64, 21>::zeros(),
                1e-3,
            )
        })
    });
    for (frame, azimuth) in [
        ("wander", ins_models::transport_rate::Azimuth::WanderAzimuth),
        ("free", ins_models::transport_rate::Azimuth::FreeAzimuth),
    ] {
        let mut nav = nav;
        nav.azimuth = azimuth;
        nav.wander_angle = 0.37;
        let generated: fn(&NavPoint<f64>, &[f64; 4]) -> _ = match azimuth {
            ins_models::transport_rate::Azimuth::FreeAzimuth => psi21_free_dynamics_matrix,
            _ => psi21_wander_dynamics_matrix,
        };
        c.bench_function(&format!("F 21 {frame} generated"), |b| {
            b.iter(|| generated(black_box(&nav), black_box(&[0.0; 4])))
        });
        c.bench_function(&format!("F 21 {frame} num-dual"), |b| {
            b.iter(|| m21.dynamics_matrix(black_box(&nav)))
        });
        c.bench_function(&format!("F 21 {frame} central differences"), |b| {
            b.iter(|| {
                central_difference(
                    |x| m21.rates(x, black_box(&nav)),
                    &SVector::<f64, 21>::zeros(),
                    1e-3,
                )
            })
        });
    }
}

criterion_group! {
    name = jacobian;
    config = Criterion::default().sample_size(30).measurement_time(std::time::Duration::from_secs(2)).warm_up_time(std::time::Duration::from_millis(500));
    targets = benches
}
criterion_main!(jacobian);
