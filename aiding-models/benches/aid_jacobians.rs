//! H of each aid per evaluation: generated (`aiding_models::generated`, by the `codegen`
//! crate) vs num-dual (`linearize`, what the filters use) vs central finite differences of
//! the `f64` prediction, at one linearization context. The aids with appended states are
//! timed in the engine's layout (21 INS states, then the aid's), the generated `H` through
//! `Aid::generated_h` (the generated function and the placement of its
//! columns, what `linearize_by` pays).
//!
//! `cargo bench -p aiding-models --bench aid_jacobians`

use aiding_models::constellation::Transmission;
use aiding_models::generated::*;
use aiding_models::{
    Aid, Barometer, DopplerErrors, DopplerVelocity, ErrorStateIndex, GnssPosition, GnssVelocity,
    Heading, NonHolonomic, Pseudorange, PseudorangeRate, Receiver, ReceiverClock, ZeroVelocity,
};
use criterion::{Criterion, criterion_group, criterion_main};
use estimation_core::jacobian::{central_difference, measurement_jacobian};
use estimation_core::model::Measurement;
use ins_models::error_model::StochasticModel;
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
    appended(c, lat, v, c_b_l, w, l);
}

/// The generated `H` of an aid with appended states, in its layout.
fn placed<A: Aid<M>, const N: usize, const M: usize>(
    aid: &A,
) -> impl Fn() -> nalgebra::SMatrix<f64, M, N> + '_ {
    move || {
        black_box(aid)
            .generated_h::<N>()
            .unwrap_or_else(nalgebra::SMatrix::zeros)
    }
}

fn heading_at<const BIAS: bool>(c_b_l: Matrix3<f64>) -> Heading<BIAS> {
    Heading {
        c_b_l,
        heading: 2.0,
        sigma: 0.01,
        index: I21,
        state: 21,
        bias: StochasticModel::RandomConstant,
    }
}

fn appended(
    c: &mut Criterion,
    lat: f64,
    v: Vector3<f64>,
    c_b_l: Matrix3<f64>,
    w: Vector3<f64>,
    l: Vector3<f64>,
) {
    let rc = StochasticModel::RandomConstant;
    let d1 = DopplerVelocity::<1> {
        ins_latitude: lat,
        ins_velocity_enu: v,
        c_b_l,
        omega_ib_b: w,
        lever_arm_b: l,
        c_b_s: *Rotation3::from_euler_angles(0.1, -0.2, 0.3).matrix(),
        velocity_s: v,
        sigma_s: Vector3::repeat(0.05),
        index: I21,
        states: 21,
        errors: DopplerErrors {
            bias: rc,
            scale_factor: rc,
            boresight: rc,
        },
    };
    let d3 = DopplerVelocity::<3> {
        ins_latitude: d1.ins_latitude,
        ins_velocity_enu: d1.ins_velocity_enu,
        c_b_l: d1.c_b_l,
        omega_ib_b: d1.omega_ib_b,
        lever_arm_b: d1.lever_arm_b,
        c_b_s: d1.c_b_s,
        velocity_s: d1.velocity_s,
        sigma_s: d1.sigma_s,
        index: d1.index,
        states: d1.states,
        errors: d1.errors,
    };
    three::<_, 28, 3>(c, "doppler K=1 28", &d1, placed(&d1));
    three::<_, 30, 3>(c, "doppler K=3 30", &d3, placed(&d3));
    let baro = Barometer {
        ins_height: 100.0,
        c_b_l,
        lever_arm_b: l,
        height: 101.0,
        sigma: 0.5,
        index: I21,
        state: 21,
        bias: rc,
    };
    three::<_, 22, 1>(c, "barometer 22", &baro, placed(&baro));
    let heading = heading_at::<false>(c_b_l);
    three::<_, 21, 1>(c, "heading 21", &heading, placed(&heading));
    let heading_bias = heading_at::<true>(c_b_l);
    three::<_, 22, 1>(c, "heading+bias 22", &heading_bias, placed(&heading_bias));
    let receiver = Receiver {
        ins_geodetic: Vector3::new(lat, 0.2, 100.0),
        ins_velocity_enu: v,
        c_b_l,
        omega_ib_b: w,
        lever_arm_b: l,
        clock: nalgebra::Vector2::new(10.0, 0.1),
        clock_model: ReceiverClock::TCXO,
        index: I21,
        clock_index: 21,
    };
    let satellite = Transmission {
        satellite: 1,
        position: Vector3::new(1.53e7, 1.12e7, 1.87e7),
        velocity: Vector3::new(1234.0, -2345.0, 987.0),
        travel_time: 0.07,
    };
    let range = Pseudorange {
        receiver,
        satellite,
        pseudorange: 2.1e7,
        sigma: 3.0,
    };
    three::<_, 23, 1>(c, "pseudorange 23", &range, placed(&range));
    let rate = PseudorangeRate {
        receiver,
        satellite,
        rate: 100.0,
        sigma: 0.1,
    };
    three::<_, 23, 1>(c, "pseudorange rate 23", &rate, placed(&rate));
}

criterion_group! {
    name = aid_jacobians;
    config = Criterion::default().sample_size(30).measurement_time(std::time::Duration::from_secs(1)).warm_up_time(std::time::Duration::from_millis(300));
    targets = benches
}
criterion_main!(aid_jacobians);
