//! Mechanization steps per second at 200 Hz (criterion), and the wall time of a 200 Hz hour.
//!
//! `cargo bench -p ins-models --bench mechanization`

use criterion::{Criterion, criterion_group, criterion_main};
use ins_models::attitude::Euler;
use ins_models::mechanization::{ImuIncrement, NavState, Strapdown};
use ins_models::transport_rate::Azimuth;
use nalgebra::Vector3;
use std::hint::black_box;
use std::time::Instant;

fn imu(k: u64) -> ImuIncrement {
    let t = k as f64 * 0.005;
    ImuIncrement {
        dt: 0.005,
        dtheta: Vector3::new(1e-4 * t.sin(), 2e-4 * t.cos(), 5e-5) * 0.005,
        dv: Vector3::new(0.2 * t.cos(), 0.1, -9.8) * 0.005,
    }
}

fn start() -> NavState {
    NavState::from_geodetic(
        0.53,
        1.99,
        20.0,
        0.0,
        &Vector3::new(10.0, 20.0, 0.0),
        &Euler::new(0.0, 0.0, 0.5),
    )
}

fn bench(c: &mut Criterion) {
    for mode in [
        Azimuth::Geographic,
        Azimuth::WanderAzimuth,
        Azimuth::FreeAzimuth,
    ] {
        let mut ins = Strapdown::new(start(), mode);
        let mut k = 0u64;
        c.bench_function(&format!("strapdown step 200 Hz ({mode:?})"), |b| {
            b.iter(|| {
                k += 1;
                ins.step(black_box(&imu(k)), None).unwrap();
            })
        });
    }
    // one 200 Hz hour, timed once
    let mut ins = Strapdown::new(start(), Azimuth::WanderAzimuth);
    let t0 = Instant::now();
    for k in 0..720_000u64 {
        ins.step(&imu(k), None).unwrap();
    }
    let el = t0.elapsed();
    black_box(ins.state);
    println!(
        "200 Hz hour (720 000 steps) of wander-azimuth mechanization: {:.3} s ({:.0} steps/s)",
        el.as_secs_f64(),
        720_000.0 / el.as_secs_f64()
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
