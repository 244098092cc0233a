//! `nav run` end to end with the sensors of appended states: a simulated flight (the
//! harness's [`flight_segments`](crate::harness::flight_segments)) with a tactical IMU,
//! GNSS position fixes, a Doppler radar, a barometer and a compass, each with injected
//! errors from [`aiding_models::simulate`]; every input written in its documented file
//! format, and a run configuration naming them, parsed by the public configuration path.

use aiding_models::DopplerErrors;
use aiding_models::simulate::{BarometerSensor, DopplerSensor, GnssReceiver, HeadingSensor};
use ins_models::error_model::StochasticModel;
use ins_models::imu_errors::{ImuErrorInjector, ImuErrorModel, ImuGrade};
use ins_models::simulator::{ImuSimulator, Trajectory, TruthSample};
use nalgebra::{Matrix3, Vector3};
use nav_engine::io::kfgins_gnss::{GnssFix, KfGinsGnssWriter};
use nav_engine::io::kfgins_imu::{ImuIncrement, KfGinsImuWriter};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// IMU rate \[Hz\].
pub const IMU_HZ: f64 = 50.0;
/// Samples between two sensor readings (5 Hz) and two GNSS fixes (1 Hz).
const SENSOR_EVERY: u64 = 10;
const GNSS_EVERY: u64 = 50;

/// The injected sensor errors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Injected {
    /// Doppler bias (3) \[m/s\], common scale factor \[–\], boresight (3) \[rad\].
    pub doppler: [f64; 7],
    /// Barometer bias \[m\].
    pub barometer: f64,
    /// Heading bias \[rad\].
    pub heading: f64,
    /// Magnetometer hard-iron bias, body axes \[µT\].
    pub magnetometer: [f64; 3],
}

/// The simulated local magnetic field, ENU \[µT\], and the magnetometer's noise \[µT\].
pub const MAGNETIC_FIELD_ENU: [f64; 3] = [-1.0, 33.0, -36.0];
const MAGNETOMETER_SIGMA: f64 = 0.2;

impl Default for Injected {
    fn default() -> Self {
        Self {
            doppler: [0.05, -0.03, 0.04, 0.01, 0.01, -0.008, 0.012],
            barometer: 3.0,
            heading: 0.02,
            magnetometer: [1.5, -0.8, 2.0],
        }
    }
}

impl Injected {
    /// The values in the order of the run's appended states: `b_dx, b_dy, b_dz, k_d, μ_x,
    /// μ_y, μ_z, b_h, b_ψ`.
    pub fn appended(&self) -> [f64; 9] {
        let d = self.doppler;
        [
            d[0],
            d[1],
            d[2],
            d[3],
            d[4],
            d[5],
            d[6],
            self.barometer,
            self.heading,
        ]
    }
}

/// What the simulation wrote.
#[derive(Debug, Clone)]
pub struct Written {
    /// The run configuration.
    pub config: PathBuf,
    /// The navigation result the run will write.
    pub navresult: PathBuf,
    /// The CSV of every aiding update the run will write.
    pub innovations: PathBuf,
    /// The truth at the last IMU sample.
    pub last: TruthSample,
}

/// The value, or a panic naming the failed simulation output.
pub(crate) fn io<T, E: std::fmt::Display>(r: Result<T, E>) -> T {
    match r {
        Ok(v) => v,
        Err(e) => panic!("simulation output: {e}"),
    }
}

/// The IMU and filter of a simulated run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Setup {
    /// The injected IMU errors.
    pub imu: ImuErrorModel,
    /// INS error states of the filter: 15 (biases) or 21 (and scale factors).
    pub states: usize,
    /// Scale of every sensor's simulated white noise (1: the σ the configuration states;
    /// 0: noise-free readings, the configuration's σ unchanged).
    pub sensor_noise: f64,
}

impl Default for Setup {
    /// The tactical preset without its misalignments (the filter has no misalignment
    /// states), and the 21-state filter, whose scale-factor states match the preset's
    /// 300 ppm.
    fn default() -> Self {
        Self {
            imu: nav_run::flight::imu_errors(ImuGrade::Tactical),
            states: 21,
            sensor_noise: 1.0,
        }
    }
}

/// Simulates `seconds` of the flight into `dir` (seed `seed`) and writes a run
/// configuration with the sensors; `extra` is appended to it (more TOML tables).
pub fn simulate(dir: &Path, seconds: f64, seed: u64, injected: &Injected, extra: &str) -> Written {
    simulate_with(dir, seconds, seed, injected, &Setup::default(), extra)
}

/// [`simulate`] with the IMU errors and the filter of `setup`.
pub fn simulate_with(
    dir: &Path,
    seconds: f64,
    seed: u64,
    injected: &Injected,
    setup: &Setup,
    extra: &str,
) -> Written {
    io(std::fs::create_dir_all(dir));
    let traj = io(Trajectory::new(
        crate::harness::flight_start(),
        &crate::harness::flight_segments(),
    ));
    let mut sim = io(ImuSimulator::new(traj, 1.0 / IMU_HZ, 2));
    let mut imu_errors = io(ImuErrorInjector::new(setup.imu, seed));
    let gm = StochasticModel::RandomConstant;
    let noise = setup.sensor_noise;
    let errors = DopplerErrors {
        bias: gm,
        scale_factor: gm,
        boresight: gm,
    };
    let lever = Vector3::new(1.0, 0.0, 0.5);
    let mut doppler = DopplerSensor::<1>::new(
        lever,
        Matrix3::identity(),
        Vector3::repeat(0.02 * noise),
        &errors,
        &injected.doppler,
        seed + 1,
    );
    let mut baro = BarometerSensor::new(
        Vector3::zeros(),
        0.5 * noise,
        gm,
        injected.barometer,
        seed + 2,
    );
    let mut compass =
        HeadingSensor::new(0.5f64.to_radians() * noise, gm, injected.heading, seed + 3);
    let mut gnss = GnssReceiver::new(
        Vector3::zeros(),
        Vector3::new(0.5, 0.5, 1.0) * noise,
        Vector3::repeat(0.05 * noise),
        seed + 4,
    );
    let mut imu_file = io(KfGinsImuWriter::create(dir.join("imu.txt")));
    let mut gnss_file = io(KfGinsGnssWriter::create(dir.join("gnss.txt")));
    let (mut dop, mut bar, mut hdg, mut mag) = (
        String::from("# sow v_x v_y v_z\n"),
        String::from("# sow height\n"),
        String::from("# sow heading_deg\n"),
        String::from("# sow m_x m_y m_z\n"),
    );
    let mut mag_noise = estimation_core::random::SplitMix64::new(seed + 5);
    let mut first: Option<TruthSample> = None;
    let mut last = sim.truth();
    let samples = (seconds * IMU_HZ).round() as u64;
    for k in 1..=samples {
        let (ideal, truth) = sim.advance();
        record_imu(&mut imu_file, &mut imu_errors, &ideal, truth.t);
        first.get_or_insert(truth);
        if k % SENSOR_EVERY == 0 {
            let v = doppler.measure(&truth);
            let t = truth.t;
            io(writeln!(dop, "{t:.4} {:.6} {:.6} {:.6}", v[0], v[1], v[2]));
            io(writeln!(bar, "{t:.4} {:.4}", baro.measure(&truth)));
            io(writeln!(
                hdg,
                "{t:.4} {:.5}",
                compass.measure(&truth).to_degrees()
            ));
            // the field in body axes, the hard-iron bias and white noise
            let c_l_b = truth.nav_state(0.0).c_b_l.transpose();
            let m = c_l_b * Vector3::from(MAGNETIC_FIELD_ENU)
                + Vector3::from(injected.magnetometer)
                + Vector3::from_fn(|_, _| MAGNETOMETER_SIGMA * noise * mag_noise.normal());
            io(writeln!(mag, "{t:.4} {:.4} {:.4} {:.4}", m[0], m[1], m[2]));
        }
        if k % GNSS_EVERY == 0 {
            let p = gnss.position(&truth);
            io(gnss_file.write(&GnssFix {
                time: truth.t,
                latitude_deg: p[0].to_degrees(),
                longitude_deg: p[1].to_degrees(),
                height: p[2],
                std_ned: Vector3::new(0.5, 0.5, 1.0),
                velocity: None,
                quality: None,
            }));
        }
        last = truth;
    }
    io(imu_file.finish());
    io(gnss_file.finish());
    for (name, text) in [
        ("doppler.txt", &dop),
        ("baro.txt", &bar),
        ("heading.txt", &hdg),
        ("magnetometer.txt", &mag),
    ] {
        io(std::fs::write(dir.join(name), text));
    }
    let f = first.unwrap_or(last);
    // the filter's scale-factor prior is the injected σ (21 states), none with 15
    let scale_ppm = |sigma: f64| if setup.states == 21 { sigma * 1e6 } else { 0.0 };
    let config = format!(
        r#"{head}
[initial_std]
position_ned = [1.0, 1.0, 1.0]
velocity_ned = [0.1, 0.1, 0.1]
attitude_deg = [0.06, 0.06, 0.2]
gyro_bias_dph = [2.0, 2.0, 2.0]
accel_bias_mgal = [2000.0, 2000.0, 2000.0]
gyro_scale_ppm = [{gs}, {gs}, {gs}]
accel_scale_ppm = [{as_}, {as_}, {as_}]

[imu_noise]
arw = 0.1
vrw = 0.05
gyro_bias_std = 2.0
accel_bias_std = 2000.0
gyro_scale_std = {gs}
accel_scale_std = {as_}
correlation_time = 10.0

[filter]
states = "{states}"
covariance_interval_s = 0.1

[[aid]]
kind = "doppler"
file = "doppler.txt"
sigma = [0.02, 0.02, 0.02]
lever_arm = [1.0, 0.0, 0.5]
scale_factors = 1
bias = {{ sigma = 0.1 }}
scale_factor = {{ sigma = 0.02 }}
boresight_deg = {{ sigma = 1.1459156 }}

[[aid]]
kind = "barometer"
file = "baro.txt"
sigma = 0.5
bias = {{ sigma = 5.0 }}

[[aid]]
kind = "heading"
file = "heading.txt"
sigma_deg = 0.5
bias_deg = {{ sigma = 2.8647890 }}
{extra}"#,
        head = run_head(&f, "out.nav"),
        states = setup.states,
        gs = scale_ppm(setup.imu.gyro.scale_factor_sigma),
        as_ = scale_ppm(setup.imu.accel.scale_factor_sigma),
    );
    let path = dir.join("run.toml");
    io(std::fs::write(&path, config));
    Written {
        config: path,
        navresult: dir.join("out.nav"),
        innovations: dir.join("innovations.csv"),
        last,
    }
}

/// Writes the measured increment of an ideal one ending at `time`.
pub(crate) fn record_imu(
    file: &mut KfGinsImuWriter,
    errors: &mut ImuErrorInjector,
    ideal: &ins_models::mechanization::ImuIncrement,
    time: f64,
) {
    let m = errors.corrupt(ideal);
    io(file.write(&ImuIncrement {
        time,
        delta_angle: m.dtheta,
        delta_velocity: m.dv,
    }));
}

/// The `[inputs]` (`imu.txt`, `gnss.txt`), `[output]` and `[initial]` tables of a run
/// starting at the truth sample `f` and writing `navresult`.
pub(crate) fn run_head(f: &TruthSample, navresult: &str) -> String {
    let e = f.euler;
    format!(
        "[inputs]\nimu = \"imu.txt\"\ngnss = \"gnss.txt\"\nstart_time = {}\n\n\
         [output]\nnavresult = \"{navresult}\"\ninnovations_csv = \"innovations.csv\"\n\n\
         [initial]\nposition = [{}, {}, {}]\nvelocity_ned = [{}, {}, {}]\nattitude_deg = [{}, {}, {}]\n",
        f.t,
        f.lat.to_degrees(),
        f.lon.to_degrees(),
        f.h,
        f.v_enu[1],
        f.v_enu[0],
        -f.v_enu[2],
        e.roll.to_degrees(),
        e.pitch.to_degrees(),
        e.yaw.to_degrees(),
    )
}

/// The horizontal distance \[m\] of a latitude and longitude \[deg\] from the truth.
pub(crate) fn horizontal_error(lat_deg: f64, lon_deg: f64, truth: &TruthSample) -> f64 {
    let m = ins_models::earth::meridian_radius(truth.lat) + truth.h;
    let n = ins_models::earth::prime_vertical_radius(truth.lat) + truth.h;
    let north = (lat_deg.to_radians() - truth.lat) * m;
    let east = (lon_deg.to_radians() - truth.lon) * n * truth.lat.cos();
    north.hypot(east)
}

/// The navigation-result line (week, sow, lat, lon, h, …) as numbers.
pub(crate) fn fields(line: &str) -> Vec<f64> {
    line.split_whitespace()
        .map(|f| f.parse().unwrap_or(f64::NAN))
        .collect()
}

/// The horizontal and vertical position error \[m\] of the last epoch of a navigation result
/// against the truth.
pub fn final_position_error(navresult: &Path, truth: &TruthSample) -> (f64, f64) {
    let text = io(std::fs::read_to_string(navresult));
    let v = fields(text.lines().last().unwrap_or(""));
    (horizontal_error(v[2], v[3], truth), (v[4] - truth.h).abs())
}

/// One aid's updates in a run's innovation CSV.
#[derive(Debug, Clone, PartialEq)]
pub struct AidInnovations {
    /// The aid (`doppler`, `gnss_position`, …).
    pub aid: String,
    /// Updates.
    pub count: usize,
    /// Mean NIS per degree of freedom.
    pub nis_per_dof: f64,
    /// Largest |innovation component| in the second half of the run (units of the aid).
    pub late_max: f64,
}

/// Per aid, in order of first appearance, the statistics of a run's innovation CSV
/// (`time,aid,accepted,nis,dim,innovation_1..3,sd_1..3`).
pub fn innovation_summary(path: &Path) -> Vec<AidInnovations> {
    let text = io(std::fs::read_to_string(path));
    let rows: Vec<Vec<&str>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    let num = |r: &[&str], i: usize| r.get(i).and_then(|v| v.parse::<f64>().ok());
    let times: Vec<f64> = rows.iter().filter_map(|r| num(r, 0)).collect();
    let middle = match (times.first(), times.last()) {
        (Some(a), Some(b)) => 0.5 * (a + b),
        _ => return Vec::new(),
    };
    let mut out: Vec<AidInnovations> = Vec::new();
    for r in &rows {
        let (Some(t), Some(nis), Some(dim)) = (num(r, 0), num(r, 3), num(r, 4)) else {
            panic!("innovation row {r:?}");
        };
        let k = match out.iter().position(|o| o.aid == r[1]) {
            Some(k) => k,
            None => {
                out.push(AidInnovations {
                    aid: r[1].to_string(),
                    count: 0,
                    nis_per_dof: 0.0,
                    late_max: 0.0,
                });
                out.len() - 1
            }
        };
        let o = &mut out[k];
        o.count += 1;
        o.nis_per_dof += nis / dim;
        if t > middle {
            for i in 5..8 {
                o.late_max = o.late_max.max(num(r, i).unwrap_or(0.0).abs());
            }
        }
    }
    for o in &mut out {
        o.nis_per_dof /= o.count as f64;
    }
    out
}
