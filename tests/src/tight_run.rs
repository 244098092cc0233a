//! The tightly vs loosely coupled experiment of [`tight_scenario`](crate::tight_scenario)
//! through `nav run`: the same simulated drive, IMU, clock and reduced-tracking window,
//! written as files — IMU, position fixes (epochs with four or more satellites), and
//! pseudoranges — and two run configurations that differ only in `[filter] coupling`.

use crate::sensor_run::{fields, horizontal_error, io, record_imu, run_head};
use crate::tight_scenario::{TightScenario, antenna, gnss_simulator, trajectory};
use ins_models::imu_errors::ImuErrorInjector;
use ins_models::simulator::{ImuSimulator, TruthSample};
use nalgebra::Vector3;
use nav_engine::io::kfgins_gnss::{GnssFix, KfGinsGnssWriter};
use nav_engine::io::kfgins_imu::KfGinsImuWriter;
use rand::{SeedableRng, rngs::StdRng};
use rand_distr::{Distribution, StandardNormal};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The files of the experiment.
#[derive(Debug, Clone)]
pub struct TightFiles {
    /// Configuration of the loosely coupled run.
    pub loose: PathBuf,
    /// Configuration of the tightly coupled run.
    pub tight: PathBuf,
    /// The truth at every GNSS epoch.
    pub truth: Vec<TruthSample>,
}

/// Simulates the scenario into `dir` and writes both configurations.
pub fn write(s: &TightScenario, dir: &Path) -> TightFiles {
    io(std::fs::create_dir_all(dir));
    let imu_model = s.grade.model();
    let mut sim = io(ImuSimulator::new(trajectory(), 1.0 / s.imu_rate_hz, 2));
    let mut injector = io(ImuErrorInjector::new(imu_model, s.seed));
    let first = sim.truth();
    let (_, mut gnss) = gnss_simulator(s, &first);
    let mut fix_rng = StdRng::seed_from_u64(s.seed + 2);
    let mut imu_file = io(KfGinsImuWriter::create(dir.join("imu.txt")));
    let mut fix_file = io(KfGinsGnssWriter::create(dir.join("gnss.txt")));
    let mut ranges = String::from("# sow satellite pseudorange pseudorange_rate\n");
    let epoch_every = s.imu_rate_hz.round() as u64;
    let samples = ((s.window_start + s.window_length) * s.imu_rate_hz).round() as u64;
    let mut truth_epochs = Vec::new();
    let mut start: Option<TruthSample> = None;
    for k in 1..=samples {
        let (ideal, truth) = sim.advance();
        record_imu(&mut imu_file, &mut injector, &ideal, truth.t);
        start.get_or_insert(truth);
        if !k.is_multiple_of(epoch_every) {
            continue;
        }
        let (r_a, v_a) = antenna(&truth);
        let obs = io(gnss.observe(truth.t, &r_a, &v_a));
        for o in &obs {
            io(writeln!(
                ranges,
                "{:.4} {} {:.4} {:.5}",
                truth.t, o.satellite, o.pseudorange, o.pseudorange_rate
            ));
        }
        if obs.len() >= 4 {
            let mut n = || -> f64 { StandardNormal.sample(&mut fix_rng) };
            let d = Vector3::new(n(), n(), n()) * s.sigma_fix;
            let m = ins_models::earth::meridian_radius(truth.lat) + truth.h;
            let p =
                (ins_models::earth::prime_vertical_radius(truth.lat) + truth.h) * truth.lat.cos();
            io(fix_file.write(&GnssFix {
                time: truth.t,
                latitude_deg: (truth.lat + d[0] / m).to_degrees(),
                longitude_deg: (truth.lon + d[1] / p).to_degrees(),
                height: truth.h + d[2],
                std_ned: Vector3::repeat(s.sigma_fix),
                velocity: None,
                quality: None,
            }));
        }
        truth_epochs.push(truth);
    }
    io(imu_file.finish());
    io(fix_file.finish());
    io(std::fs::write(dir.join("pseudoranges.txt"), ranges));
    let f = start.unwrap_or(first);
    let configs = ["loose", "tight"].map(|coupling| {
        let path = dir.join(format!("{coupling}.toml"));
        io(std::fs::write(&path, config(s, &f, coupling)));
        path
    });
    let [loose, tight] = configs;
    TightFiles {
        loose,
        tight,
        truth: truth_epochs,
    }
}

/// The run configuration: the IMU grade's error model in `nav run`'s units, `coupling`.
fn config(s: &TightScenario, f: &TruthSample, coupling: &str) -> String {
    let imu = s.grade.model();
    let bias = |t: &ins_models::imu_errors::TriadErrors| {
        t.bias.random_constant.hypot(t.bias.gauss_markov_sigma)
    };
    let dph = |x: f64| x.to_degrees() * 3600.0;
    let mgal = |x: f64| x / 1e-5;
    let tau_h = imu.gyro.bias.gauss_markov_tau.max(1.0) / 3600.0;
    format!(
        r#"{head}
[initial_std]
position_ned = [1.0, 1.0, 1.0]
velocity_ned = [0.05, 0.05, 0.05]
attitude_deg = [{lvl}, {lvl}, {hdg}]
gyro_bias_dph = [{gb}, {gb}, {gb}]
accel_bias_mgal = [{ab}, {ab}, {ab}]
gyro_scale_ppm = [0.0, 0.0, 0.0]
accel_scale_ppm = [0.0, 0.0, 0.0]

[imu_noise]
arw = {arw}
vrw = {vrw}
gyro_bias_std = {gb}
accel_bias_std = {ab}
gyro_scale_std = 0.0
accel_scale_std = 0.0
correlation_time = {tau_h}

[filter]
states = "15"
covariance_interval_s = {interval}
coupling = "{coupling}"

[tight]
pseudoranges = "pseudoranges.txt"
clock = "tcxo"
initial_clock = [0.0, 0.0]
initial_clock_sigma = [1e4, 10.0]
sigma_pseudorange = {sr}
sigma_pseudorange_rate = {srr}
"#,
        head = run_head(f, &format!("{coupling}.nav")),
        lvl = 1e-3f64.to_degrees(),
        hdg = 5e-3f64.to_degrees(),
        gb = dph(bias(&imu.gyro)),
        ab = mgal(bias(&imu.accel)),
        arw = imu.gyro.noise_density.to_degrees() * 60.0,
        vrw = imu.accel.noise_density * 60.0,
        interval = s.covariance_interval as f64 / s.imu_rate_hz,
        sr = s.sigma.0,
        srr = s.sigma.1,
    )
}

/// The largest horizontal position error \[m\] of a navigation result over the truth epochs
/// at or after `from` \[s\].
pub fn max_horizontal_error(navresult: &Path, truth: &[TruthSample], from: f64) -> f64 {
    let text = io(std::fs::read_to_string(navresult));
    let mut worst: f64 = 0.0;
    let mut epochs = truth.iter().filter(|t| t.t >= from - 1e-9).peekable();
    for line in text.lines() {
        let Some(t) = epochs.peek() else { break };
        let v = fields(line);
        if (v[1] - t.t).abs() > 5e-3 {
            continue;
        }
        worst = worst.max(horizontal_error(v[2], v[3], t));
        epochs.next();
    }
    assert!(
        epochs.peek().is_none(),
        "every truth epoch found in {navresult:?}"
    );
    worst
}
