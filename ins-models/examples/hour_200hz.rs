//! The speed target of issue 4: a 200 Hz hour of strapdown mechanization plus 21-state
//! covariance propagation (F written out, `P ← (I + FΔt) P (I + FΔt)ᵀ + QΔt` by the sparse
//! kernel) — prints the wall time of the whole loop (median and range of `--repeat R`
//! runs, default 5). `--interval K` also times the lower-rate option: the mechanization at
//! every sample, `F` once per `K` samples (mean rates of the interval) and
//! `P ← Φ P Φᵀ + Q_d` with the second-order sparse `Φ = I + FT + F²T²/2`, `T = KΔt`, and
//! prints its largest σ difference from the per-step propagation. With `--reference`, also
//! propagates the dense second-order series at every step along the same trajectory and
//! prints how far the sparse σ are from it.
//!
//! `cargo run --release -p ins-models --example hour_200hz [-- --reference --interval 10 --repeat 5]`

use ins_models::error_model::*;
use ins_models::mechanization::{ImuIncrement, NavState, Strapdown};
use ins_models::simulator::{ImuSimulator, InitialState, Segment, Trajectory};
use ins_models::transport_rate::Azimuth;
use nalgebra::{SMatrix, SVector, Vector3};
use std::time::Instant;

const RATE_HZ: f64 = 200.0;

fn trajectory() -> Trajectory {
    let init = InitialState {
        lat_deg: 30.5,
        lon_deg: 114.3,
        height_m: 20.0,
        speed_m_s: 0.0,
        heading_deg: 30.0,
        flight_path_deg: 0.0,
    };
    let mut segs = vec![
        Segment::Static { duration_s: 300.0 },
        Segment::Accelerate {
            duration_s: 60.0,
            speed_change_m_s: 150.0,
        },
    ];
    // racetrack: 4 × (cruise 300 s, 180° turn 60 s) ≈ 24 min, then again
    for _ in 0..8 {
        segs.push(Segment::Cruise { duration_s: 300.0 });
        segs.push(Segment::Turn {
            duration_s: 60.0,
            heading_change_deg: 180.0,
        });
    }
    segs.push(Segment::Cruise { duration_s: 360.0 });
    Trajectory::new(init, &segs).expect("valid trajectory")
}

fn model() -> TwentyOneStateModel {
    TwentyOneStateModel::with_biases_and_scale_factors(
        WhiteNoise {
            accel_vrw: 1e-3,
            gyro_arw: 3e-6,
        },
        StochasticModel::GaussMarkov {
            sigma: 5e-6,
            correlation_time: 3600.0,
        },
        StochasticModel::GaussMarkov {
            sigma: 5e-4,
            correlation_time: 3600.0,
        },
        StochasticModel::RandomConstant,
    )
    .expect("valid model")
}

fn p0() -> SMatrix<f64, 21, 21> {
    let s = [
        5.0, 5.0, 5.0, 0.1, 0.1, 0.1, 1e-4, 1e-4, 1e-3, 5e-6, 5e-6, 5e-6, 5e-4, 5e-4, 5e-4, 1e-4,
        1e-4, 1e-4, 1e-4, 1e-4, 1e-4,
    ];
    SMatrix::from_diagonal(&SVector::<f64, 21>::from_column_slice(&s).map(|x| x * x))
}

/// Value of `--name N` on the command line.
fn option(name: &str, default: usize) -> usize {
    let args: Vec<String> = std::env::args().collect();
    args.iter()
        .position(|a| a == name)
        .and_then(|i| args.get(i + 1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// Median, smallest and largest of `x`.
fn spread(x: &mut [f64]) -> (f64, f64, f64) {
    x.sort_by(f64::total_cmp);
    (x[x.len() / 2], x[0], x[x.len() - 1])
}

/// Mechanization plus per-step sparse first-order propagation: (seconds, final P).
fn per_step(
    imu: &[ImuIncrement],
    start: &NavState,
    model: &TwentyOneStateModel,
    azimuth: Azimuth,
) -> (f64, SMatrix<f64, 21, 21>) {
    let dt = 1.0 / RATE_HZ;
    let clock = Instant::now();
    let pattern = FSparsity::of_model(model);
    let mut ins = Strapdown::new(*start, azimuth);
    let mut p = p0();
    for s in imu {
        ins.step(s, None).expect("finite IMU");
        let nav = NavPoint::from_nav_state(&ins.state, azimuth, s.dv / dt, s.dtheta / dt);
        let f = model.dynamics_matrix_written_out(&nav);
        let q_d = model.noise_density(&nav) * dt;
        pattern.propagate(&mut p, &f, &q_d, dt);
    }
    (clock.elapsed().as_secs_f64(), p)
}

/// Mechanization at every sample, `P` once per `k` samples with the second-order sparse
/// series over `T = kΔt` at the mean rates of the interval: (seconds, final P).
fn lower_rate(
    imu: &[ImuIncrement],
    start: &NavState,
    model: &TwentyOneStateModel,
    azimuth: Azimuth,
    k: usize,
) -> (f64, SMatrix<f64, 21, 21>) {
    let clock = Instant::now();
    let pattern = FSparsity::of_model(model);
    let square = pattern.with_square();
    let mut ins = Strapdown::new(*start, azimuth);
    let mut p = p0();
    for chunk in imu.chunks(k) {
        let (mut t, mut dtheta, mut dv) = (0.0, Vector3::zeros(), Vector3::zeros());
        for s in chunk {
            ins.step(s, None).expect("finite IMU");
            t += s.dt;
            dtheta += s.dtheta;
            dv += s.dv;
        }
        let nav = NavPoint::from_nav_state(&ins.state, azimuth, dv / t, dtheta / t);
        let f = model.dynamics_matrix_written_out(&nav);
        let step = pattern.second_order_step(&f, t);
        let q_d = pattern.second_order_noise(&f, &model.noise_density(&nav), t);
        square.propagate(&mut p, &step, &q_d, 1.0);
    }
    (clock.elapsed().as_secs_f64(), p)
}

/// Largest relative difference of the standard deviations of `a` from those of `b`.
fn sigma_difference(a: &SMatrix<f64, 21, 21>, b: &SMatrix<f64, 21, 21>) -> f64 {
    (0..21)
        .map(|i| ((a[(i, i)].sqrt() - b[(i, i)].sqrt()) / b[(i, i)].sqrt()).abs())
        .fold(0.0, f64::max)
}

fn main() {
    let reference = std::env::args().any(|a| a == "--reference");
    let repeat = option("--repeat", 5).max(1);
    let interval = option("--interval", 0);
    let dt = 1.0 / RATE_HZ;
    let mut sim = ImuSimulator::new(trajectory(), dt, 1).expect("valid simulator");
    let t0 = sim.truth().nav_state(0.0);
    let n = sim.len().min((3600.0 * RATE_HZ) as u64);
    let imu: Vec<ImuIncrement> = (0..n).map(|_| sim.advance().0).collect();
    let model = model();
    let azimuth = Azimuth::WanderAzimuth;

    let mut times = Vec::with_capacity(repeat);
    let mut p = p0();
    for _ in 0..repeat {
        let (secs, last) = per_step(&imu, &t0, &model, azimuth);
        times.push(secs);
        p = last;
    }
    let (median, low, high) = spread(&mut times);
    println!(
        "{n} steps ({:.0} s at {RATE_HZ} Hz): mechanization + 21-state F (written out) + sparse P: \
         median {median:.3} s of {repeat} runs (range {low:.3}–{high:.3} s; {:.2} µs/step)",
        n as f64 * dt,
        median / n as f64 * 1e6
    );
    if interval > 1 {
        let mut times = Vec::with_capacity(repeat);
        let mut pl = p0();
        for _ in 0..repeat {
            let (secs, last) = lower_rate(&imu, &t0, &model, azimuth, interval);
            times.push(secs);
            pl = last;
        }
        let (median, low, high) = spread(&mut times);
        println!(
            "P every {interval} samples ({:.0} Hz, 2nd-order sparse Φ over {:.3} s): median \
             {median:.3} s (range {low:.3}–{high:.3} s); largest σ difference from per-step \
             after the hour {:.2e}",
            RATE_HZ / interval as f64,
            interval as f64 * dt,
            sigma_difference(&pl, &p)
        );
    }

    // the parts, for the table
    let start = Instant::now();
    let mut ins = Strapdown::new(t0, azimuth);
    for s in &imu {
        ins.step(s, None).expect("finite IMU");
    }
    let mech = start.elapsed().as_secs_f64();
    println!("mechanization alone: {mech:.3} s");
    let nav = NavPoint::from_nav_state(&ins.state, azimuth, imu[0].dv / dt, imu[0].dtheta / dt);
    let start = Instant::now();
    let mut acc = 0.0;
    for _ in 0..n {
        acc += model.dynamics_matrix_written_out(std::hint::black_box(&nav))[(3, 7)];
    }
    println!(
        "21-state F written out alone: {:.3} s ({acc:.1e})",
        start.elapsed().as_secs_f64()
    );
    let pattern = FSparsity::of_model(&model);
    let f = model.dynamics_matrix_written_out(&nav);
    let nnz = f.iter().filter(|x| **x != 0.0).count();
    let q_d = model.noise_density(&nav) * dt;
    let mut pp = p0();
    let start = Instant::now();
    for _ in 0..n {
        pattern.propagate(&mut pp, std::hint::black_box(&f), &q_d, dt);
    }
    println!(
        "sparse P alone (cached pattern of {} entries): {:.3} s (F has {nnz} non-zeros of 441)",
        pattern.nnz(),
        start.elapsed().as_secs_f64()
    );
    let phi = SMatrix::<f64, 21, 21>::identity() + f * dt;
    let mut pd = p0();
    let m = n / 20;
    let start = Instant::now();
    for _ in 0..m {
        pd = propagate_covariance(std::hint::black_box(&pd), &phi, &q_d);
    }
    println!(
        "dense P (for comparison), extrapolated to {n} steps: {:.3} s",
        start.elapsed().as_secs_f64() * 20.0
    );

    if reference {
        let mut ins = Strapdown::new(t0, azimuth);
        let mut pr = p0();
        for s in &imu {
            ins.step(s, None).expect("finite IMU");
            let nav = NavPoint::from_nav_state(&ins.state, azimuth, s.dv / dt, s.dtheta / dt);
            let f = model.dynamics_matrix_written_out(&nav);
            let (phi, qd) =
                discretize_series(&f, &model.noise_density(&nav), dt, SeriesOrder::Second);
            pr = propagate_covariance(&pr, &phi, &qd);
        }
        let names = model.layout().state_names();
        for (i, name) in names.iter().enumerate() {
            let (a, b) = (p[(i, i)].sqrt(), pr[(i, i)].sqrt());
            println!(
                "σ {name:>6}: sparse 1st order {a:.6e}, dense 2nd order {b:.6e}, rel. {:.1e}",
                (a - b) / b
            );
        }
        println!(
            "largest relative σ difference after the hour: {:.2e}",
            sigma_difference(&p, &pr)
        );
        if interval > 1 {
            let (_, pl) = lower_rate(&imu, &t0, &model, azimuth, interval);
            println!(
                "largest relative σ difference, P every {interval} samples vs dense 2nd order per step: {:.2e}",
                sigma_difference(&pl, &pr)
            );
        }
    }
}
