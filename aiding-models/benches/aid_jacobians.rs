//! H of each aid per evaluation: generated (`aiding_models::generated`, by the `codegen`
//! crate) vs num-dual (`linearize`, what the filters use) vs central finite differences of
//! the `f64` prediction, at one linearization context.
//!
//! `cargo bench -p aiding-models --bench aid_jacobians`

use aiding_models::generated::*;
use aiding_models::{ErrorStateIndex, GnssPosition, GnssVelocity, NonHolonomic, ZeroVelocity};
use criterion::{Criterion, criterion_group, criterion_main};
use estimation_core::jacobian::{central_difference, measurement_jacobian};
use estimation_core::model::Measurement;
use nalgebra::{Matrix3, Rotation3, SVector, Vector2, Vector3};
use std::hint::black_box;

const I15: ErrorStateIndex = ErrorStateIndex {
    gyro_bias: Some(9),
    ..ErrorStateIndex::NINE
};
const I21: ErrorStateIndex = ErrorStateIndex {
    gyro_scale_factor: Some(15),
    ..I15
};

/// The three ways to get `H` of one aid, benchmarked under `name`.
fn three<A, const N: usize, const M: usize>(
    c: &mut Criterion,
    name: &str,
    aid: &A,
    generated: impl Fn() -> nalgebra::SMatrix<f64, M, N>,
) where
    A: Measurement<N, M>,
{
    let zero = SVector::<f64, N>::zeros();
    c.bench_function(&format!("H {name} generated"), |b| b.iter(&generated));
    c.bench_function(&format!("H {name} num-dual"), |b| {
        b.iter(|| measurement_jacobian(black_box(aid), &zero).1)
    });
    c.bench_function(&format!("H {name} central differences"), |b| {
        b.iter(|| central_difference(|x| black_box(aid).predict(x), &zero, 1e-6))
    });
}

fn benches(c: &mut Criterion) {
    let c_b_l: Matrix3<f64> = *Rotation3::from_euler_angles(0.1, -0.05, 2.0).matrix();
    let (lat, v) = (0.8, Vector3::new(12.0, -4.0, 0.3));
    let (w, l) = (
        Vector3::new(0.01, -0.03, 0.25),
        Vector3::new(0.7, -0.2, -1.1),
    );
    let position = GnssPosition {
        ins_geodetic: Vector3::new(lat, 0.2, 100.0),
        c_b_l,
        lever_arm_b: l,
        fix_geodetic: Vector3::new(lat, 0.2, 101.0),
        sigma_enu: Vector3::repeat(1.0),
        index: I15,
    };
    let velocity = |index| GnssVelocity {
        ins_latitude: lat,
        ins_velocity_enu: v,
        c_b_l,
        omega_ib_b: w,
        lever_arm_b: l,
        velocity_enu: v,
        sigma_enu: Vector3::repeat(0.1),
        index,
    };
    let nhc = NonHolonomic {
        ins_velocity_enu: v,
        c_b_l,
        sigma: Vector2::repeat(0.1),
        index: I15,
    };
    let zupt = ZeroVelocity {
        ins_velocity_enu: v,
        sigma: 0.01,
        index: I15,
    };
    three::<_, 15, 3>(c, "gnss_position 15", &position, || {
        gnss_position_h15(black_box(&c_b_l), black_box(&l))
    });
    three::<_, 15, 3>(c, "gnss_velocity 15", &velocity(I15), || {
        gnss_velocity_h15(
            black_box(lat),
            black_box(&c_b_l),
            black_box(&w),
            black_box(&l),
        )
    });
    three::<_, 21, 3>(c, "gnss_velocity 21", &velocity(I21), || {
        gnss_velocity_h21(
            black_box(lat),
            black_box(&c_b_l),
            black_box(&w),
            black_box(&l),
        )
    });
    three::<_, 15, 2>(c, "nhc 15", &nhc, || {
        nhc_h15(black_box(&v), black_box(&c_b_l))
    });
    three::<_, 15, 3>(c, "zupt 15", &zupt, zupt_h15);
}

criterion_group! {
    name = aid_jacobians;
    config = Criterion::default().sample_size(30).measurement_time(std::time::Duration::from_secs(1)).warm_up_time(std::time::Duration::from_millis(300));
    targets = benches
}
criterion_main!(aid_jacobians);
