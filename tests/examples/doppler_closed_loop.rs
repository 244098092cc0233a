//! The closed-loop Doppler, barometer and heading run of `nav run` (the test
//! `aids_convergence::nav_run_with_doppler_barometer_and_heading_converges_in_closed_loop`)
//! over many seeds and several IMU / filter setups: per appended state the normalized
//! final error `(x̂ − x) / σ`, and per setup the worst |z| and the count above 3.
//!
//! `cargo run --profile test -p scenario-tests --example doppler_closed_loop -- [SEEDS] [SETUPS]`
//!
//! SEEDS is a count (seeds 11, 12, …; default 10), SETUPS a comma-separated list of
//! `tactical-15` (the full tactical preset, the test's old setup), `tactical-21`,
//! `no-misalignment-15`, `no-misalignment-21` (the test's setup), `biases-only-15`,
//! `gyro-misalignment-21`, `accel-misalignment-21` (only that misalignment injected),
//! `noise-free-15` (perfect IMU, noise-free readings). Default: the first five. Per setup
//! also each aid's mean NIS per degree of freedom over all updates of all seeds; for seed
//! 11 each aid's mean NIS and largest late innovation go to stderr. Results in the book
//! chapter `add-a-sensor.md`.

use ins_models::imu_errors::{ImuErrorModel, ImuGrade};
use scenario_tests::sensor_run::{
    Injected, Setup, final_position_error, innovation_summary, simulate_with,
};

fn setup(name: &str) -> Option<Setup> {
    let full = ImuGrade::Tactical.model();
    let no_mis = nav_run::flight::imu_errors(ImuGrade::Tactical);
    let biases_only = ImuErrorModel {
        gyro: ins_models::imu_errors::TriadErrors {
            scale_factor_sigma: 0.0,
            ..no_mis.gyro
        },
        accel: ins_models::imu_errors::TriadErrors {
            scale_factor_sigma: 0.0,
            ..no_mis.accel
        },
    };
    let mut sensor_noise = 1.0;
    let (imu, states) = match name {
        "tactical-15" => (full, 15),
        "tactical-21" => (full, 21),
        "no-misalignment-15" => (no_mis, 15),
        "no-misalignment-21" => (no_mis, 21),
        "biases-only-15" => (biases_only, 15),
        "gyro-misalignment-21" => (
            ImuErrorModel {
                accel: no_mis.accel,
                ..full
            },
            21,
        ),
        "accel-misalignment-21" => (
            ImuErrorModel {
                gyro: no_mis.gyro,
                ..full
            },
            21,
        ),
        "noise-free-15" => {
            sensor_noise = 0.0;
            (ImuErrorModel::default(), 15)
        }
        _ => return None,
    };
    Some(Setup {
        imu,
        states,
        sensor_noise,
    })
}

fn main() {
    let mut args = std::env::args().skip(1);
    let seeds: u64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(10);
    let setups = args.next().unwrap_or_else(|| {
        "tactical-15,biases-only-15,no-misalignment-15,tactical-21,no-misalignment-21".into()
    });
    let injected = Injected::default();
    let truth = injected.appended();
    let dir = std::env::temp_dir().join(format!("sextant-doppler-cl-{}", std::process::id()));
    for name in setups.split(',') {
        let Some(s) = setup(name) else {
            eprintln!("unknown setup {name}");
            std::process::exit(2);
        };
        println!("## {name}");
        println!(
            "| seed | b_dx | b_dy | b_dz | k_d | μ_x | μ_y | μ_z | b_h | b_ψ | H err [m] | V err [m] |"
        );
        println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
        let (mut worst, mut above, mut count) = (0.0f64, 0, 0);
        let mut squares = [0.0; 9];
        // per aid: Σ NIS/dof over updates, updates
        let mut nis: Vec<(String, f64, usize)> = Vec::new();
        for seed in 11..11 + seeds {
            let w = simulate_with(&dir, 150.0, seed, &injected, &s, "");
            let config = match nav_run::run::config::RunConfig::from_file(&w.config) {
                Ok(c) => c,
                Err(e) => {
                    eprintln!("{e}");
                    std::process::exit(1);
                }
            };
            let result = match nav_run::run::run_config(&config) {
                Ok(r) => r,
                Err(e) => {
                    eprintln!("{e}");
                    std::process::exit(1);
                }
            };
            let z: Vec<f64> = result
                .appended
                .iter()
                .zip(truth)
                .map(|(a, t)| (a.estimate - t) / a.sigma)
                .collect();
            for (acc, v) in squares.iter_mut().zip(&z) {
                *acc += v * v;
                worst = worst.max(v.abs());
                above += usize::from(v.abs() > 3.0);
                count += 1;
            }
            let (h, v) = final_position_error(&w.navresult, &w.last);
            let cells: Vec<String> = z.iter().map(|v| format!("{v:+.2}")).collect();
            println!("| {seed} | {} | {h:.3} | {v:.3} |", cells.join(" | "));
            let aids = innovation_summary(&w.innovations);
            for a in &aids {
                match nis.iter_mut().find(|n| n.0 == a.aid) {
                    Some(n) => {
                        n.1 += a.nis_per_dof * a.count as f64;
                        n.2 += a.count;
                    }
                    None => nis.push((a.aid.clone(), a.nis_per_dof * a.count as f64, a.count)),
                }
            }
            if seed == 11 {
                for a in aids {
                    eprintln!(
                        "  {}: {} updates, NIS/dof {:.3}, max |ν| in the second half {:.2e}",
                        a.aid, a.count, a.nis_per_dof, a.late_max
                    );
                }
            }
        }
        let rms: Vec<String> = squares
            .iter()
            .map(|q| format!("{:.2}", (q / seeds as f64).sqrt()))
            .collect();
        println!("| rms | {} | | |", rms.join(" | "));
        println!("\n{name}: worst |z| {worst:.2}, {above} of {count} above 3");
        let means: Vec<String> = nis
            .iter()
            .map(|(aid, sum, n)| format!("{aid} {:.3} ({n} updates)", sum / *n as f64))
            .collect();
        println!(
            "{name}: mean NIS per dof over the seeds: {}\n",
            means.join(", ")
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
