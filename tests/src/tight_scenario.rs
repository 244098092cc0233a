//! The tightly vs loosely coupled experiment: one simulated drive, one IMU with errors from
//! a grade preset, one receiver clock, all seeded; a window in which only the few highest
//! satellites are tracked.
//!
//! - **Tightly coupled** ([`nav_engine::engine::Engine`] with a
//!   [`nav_run::sensors::SatelliteSensor`]): every tracked satellite's pseudorange and
//!   rate update the INS + clock error state, inside the window too.
//! - **Loosely coupled** (the same engine with a
//!   [`nav_run::sensors::GnssPositionSensor`]): a position fix (truth + noise of
//!   `sigma_fix`) at every epoch with at least four satellites; in the window there is none,
//!   so the filter coasts free-inertially.

use aiding_models::constellation::SubsetWindow;
use aiding_models::pseudorange_simulator::PseudorangeSimulator;
use aiding_models::{Constellation, ConstellationDesign, ReceiverClock, Visibility};
use ins_models::earth::c_enu_to_ecef;
use ins_models::error_model::{ErrorModel, StochasticModel, WhiteNoise};
use ins_models::imu_errors::{ImuErrorInjector, ImuErrorModel, ImuGrade};
use ins_models::simulator::{
    ImuSimulator, InitialState as Start, Segment, Trajectory, TruthSample,
};
use nalgebra::{Vector2, Vector3};
use nav_engine::engine::{
    Engine, EngineSettings, InitialState, InitialUncertainty, Readings, RunStart,
};
use nav_run::sensors::{
    ClockSettings, GnssPositionSensor, GnssPositionSettings, PositionFix, SatelliteEpoch,
    SatelliteSensor,
};
use rand::{SeedableRng, rngs::StdRng};
use rand_distr::{Distribution, StandardNormal};

/// The experiment's parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct TightScenario {
    /// Seed of the IMU errors; the GNSS noise uses `seed + 1`, the fixes `seed + 2`.
    pub seed: u64,
    /// IMU grade.
    pub grade: ImuGrade,
    /// IMU rate \[Hz\].
    pub imu_rate_hz: f64,
    /// Start of the reduced-tracking window \[s\] (full tracking before).
    pub window_start: f64,
    /// Its length \[s\] (the run ends with it).
    pub window_length: f64,
    /// Satellites tracked in the window (the highest at its start).
    pub window_satellites: usize,
    /// The receiver oscillator (truth and filter).
    pub clock: ReceiverClock,
    /// True initial clock bias \[m\] and drift \[m/s\].
    pub true_clock: Vector2<f64>,
    /// Pseudorange and rate noise \[m, m/s\].
    pub sigma: (f64, f64),
    /// Loosely coupled fix noise, per axis \[m\].
    pub sigma_fix: f64,
    /// IMU samples per covariance step.
    pub covariance_interval: usize,
}

impl Default for TightScenario {
    fn default() -> Self {
        Self {
            seed: 7,
            grade: ImuGrade::Consumer,
            imu_rate_hz: 50.0,
            window_start: 120.0,
            window_length: 60.0,
            window_satellites: 3,
            clock: ReceiverClock::TCXO,
            true_clock: Vector2::new(3000.0, 1.5),
            sigma: (2.0, 0.05),
            sigma_fix: 2.0,
            covariance_interval: 5,
        }
    }
}

/// What the experiment measured.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WindowReport {
    /// Tightly coupled horizontal position error: largest in the window, at its end \[m\].
    pub tight_max: f64,
    /// At the window's end \[m\].
    pub tight_end: f64,
    /// Loosely coupled: largest in the window \[m\].
    pub loose_max: f64,
    /// At the window's end \[m\].
    pub loose_end: f64,
    /// Both filters' horizontal error at the window's start \[m\] (tight, loose).
    pub at_start: (f64, f64),
    /// Largest |clock bias error| / σ over the GNSS epochs after the first 10 s.
    pub clock_bias_worst_z: f64,
    /// Largest |clock drift error| / σ over the same epochs.
    pub clock_drift_worst_z: f64,
    /// Fraction of those epochs with both clock errors within 3σ.
    pub clock_within_3_sigma: f64,
    /// Clock bias error and σ at the window's start \[m\] (after full tracking).
    pub clock_bias_before: (f64, f64),
    /// Clock drift error and σ at the window's start \[m/s\].
    pub clock_drift_before: (f64, f64),
    /// Clock bias error and σ at the end \[m\].
    pub clock_bias_end: (f64, f64),
    /// Clock drift error and σ at the end \[m/s\].
    pub clock_drift_end: (f64, f64),
    /// Satellites tracked per epoch before the window (smallest) and in it (largest).
    pub satellites: (usize, usize),
    /// Pseudorange and rate updates rejected by the gate.
    pub rejected: usize,
}

pub(crate) fn trajectory() -> Trajectory {
    let start = Start {
        lat_deg: 45.0,
        lon_deg: 7.0,
        height_m: 300.0,
        speed_m_s: 15.0,
        heading_deg: 30.0,
        flight_path_deg: 0.0,
    };
    let segments = [
        Segment::Cruise { duration_s: 20.0 },
        Segment::Turn {
            duration_s: 20.0,
            heading_change_deg: 90.0,
        },
        Segment::Accelerate {
            duration_s: 10.0,
            speed_change_m_s: 5.0,
        },
        Segment::Cruise { duration_s: 20.0 },
        Segment::Turn {
            duration_s: 20.0,
            heading_change_deg: -120.0,
        },
        Segment::Cruise { duration_s: 1000.0 },
    ];
    // the segments are validated constants
    Trajectory::new(start, &segments).expect("valid trajectory")
}

/// The error model matching an IMU grade (biases as Gauss–Markov of the total σ).
pub fn fifteen_state_model(imu: &ImuErrorModel) -> ErrorModel<15> {
    let bias = |t: &ins_models::imu_errors::TriadErrors| StochasticModel::GaussMarkov {
        sigma: t.bias.random_constant.hypot(t.bias.gauss_markov_sigma),
        correlation_time: t.bias.gauss_markov_tau.max(1.0),
    };
    let noise = WhiteNoise {
        accel_vrw: imu.accel.noise_density,
        gyro_arw: imu.gyro.noise_density,
    };
    ErrorModel::with_biases(noise, bias(&imu.gyro), bias(&imu.accel)).expect("valid model")
}

/// The true antenna ECEF position and velocity (lever arm zero: the IMU point).
pub(crate) fn antenna(truth: &TruthSample) -> (Vector3<f64>, Vector3<f64>) {
    let nav = truth.nav_state(0.0);
    let c_l_e = c_enu_to_ecef(truth.lat, truth.lon);
    (nav.position_ecef(), c_l_e * truth.v_enu)
}

fn horizontal(e: Vector3<f64>) -> f64 {
    e[0].hypot(e[1])
}

/// Runs both filters on the same data, with the 15-state INS error model.
pub fn run(s: &TightScenario) -> WindowReport {
    run_with::<15, 17>(s, fifteen_state_model(&s.grade.model()))
}

/// The same with the 21-state model (scale factors as random constants of the preset's σ).
pub fn run_21(s: &TightScenario) -> WindowReport {
    let imu = s.grade.model();
    let base = fifteen_state_model(&imu);
    let scale = StochasticModel::RandomConstant;
    let a = base.augmentation();
    let model = ErrorModel::<21>::new(
        ins_models::error_model::Augmentation {
            gyro_scale_factor: Some(scale),
            accel_scale_factor: Some(scale),
            ..*a
        },
        *base.noise(),
    )
    .expect("valid model");
    run_with::<21, 23>(s, model)
}

/// The constellation and the pseudorange simulator of the scenario: full tracking above a
/// 10° mask, the `window_satellites` highest at the window's start tracked in the window.
pub fn gnss_simulator(
    s: &TightScenario,
    first: &TruthSample,
) -> (Constellation, PseudorangeSimulator) {
    let constellation = Constellation::walker(&ConstellationDesign::GPS);
    let mask = Visibility {
        mask: 10f64.to_radians(),
        windows: vec![],
    };
    let (r0, _) = antenna(first);
    let subset = mask.highest(&constellation, s.window_start, &r0, s.window_satellites);
    let visibility = Visibility {
        windows: vec![SubsetWindow {
            t_start: s.window_start,
            t_end: s.window_start + s.window_length + 1.0,
            satellites: subset,
        }],
        ..mask
    };
    let gnss = PseudorangeSimulator::new(
        constellation.clone(),
        visibility,
        s.clock,
        s.true_clock,
        s.sigma,
        s.seed + 1,
    );
    (constellation, gnss)
}

/// Runs both filters on the same data with an `N`-state INS model (`A = N + 2`).
pub fn run_with<const N: usize, const A: usize>(
    s: &TightScenario,
    model: ErrorModel<N>,
) -> WindowReport {
    let imu_model = s.grade.model();
    let traj = trajectory();
    let mut sim = ImuSimulator::new(traj, 1.0 / s.imu_rate_hz, 2).expect("valid simulator");
    let mut injector = ImuErrorInjector::new(imu_model, s.seed).expect("valid IMU model");
    let first = sim.truth();
    let (constellation, mut gnss) = gnss_simulator(s, &first);
    let mut fix_rng = StdRng::seed_from_u64(s.seed + 2);
    let e = first.euler;
    let init = InitialState {
        geodetic: Vector3::new(first.lat, first.lon, first.h),
        velocity_ned: Vector3::new(first.v_enu[1], first.v_enu[0], -first.v_enu[2]),
        attitude: Vector3::new(e.roll, e.pitch, e.yaw),
        correction: Default::default(),
    };
    let grade_sigma = |t: &ins_models::imu_errors::TriadErrors| {
        Vector3::repeat(t.bias.random_constant.hypot(t.bias.gauss_markov_sigma))
    };
    let sigma = InitialUncertainty {
        position_ned: Vector3::repeat(1.0),
        velocity_ned: Vector3::repeat(0.05),
        attitude: Vector3::new(1e-3, 1e-3, 5e-3),
        gyro_bias: grade_sigma(&imu_model.gyro),
        accel_bias: grade_sigma(&imu_model.accel),
        gyro_scale_factor: Vector3::repeat(imu_model.gyro.scale_factor_sigma),
        accel_scale_factor: Vector3::repeat(imu_model.accel.scale_factor_sigma),
    };
    let engine = EngineSettings {
        covariance_interval_s: s.covariance_interval as f64 / s.imu_rate_hz,
        ..EngineSettings::default()
    };
    let gnss_settings = GnssPositionSettings::default();
    let (fixes, fix_feed) = Readings::feed();
    let loose_gnss = GnssPositionSensor::new(fixes, gnss_settings);
    let start = RunStart {
        time: 0.0,
        imu_rate_hz: s.imu_rate_hz,
    };
    let mut loose = Engine::<N, N>::new(
        model.clone(),
        start,
        &init,
        &sigma,
        engine,
        vec![Box::new(loose_gnss)],
    )
    .expect("start");
    let clock = ClockSettings {
        clock: s.clock,
        initial: Vector2::zeros(),
        initial_sigma: Vector2::new(1e4, 10.0),
        sigma_pseudorange: s.sigma.0,
        sigma_pseudorange_rate: s.sigma.1,
        lever_arm_b: gnss_settings.lever_arm_b,
        gate_probability: gnss_settings.gate_probability,
    };
    let (epochs, epoch_feed) = Readings::feed();
    let satellites = SatelliteSensor::new(epochs, clock, constellation);
    let mut tight = Engine::<N, A>::new(
        model,
        start,
        &init,
        &sigma,
        engine,
        vec![Box::new(satellites)],
    )
    .expect("start");
    let clock_of = |e: &Engine<'_, N, A>| {
        let a = e.appended_estimates();
        (
            Vector2::new(a[0].estimate, a[1].estimate),
            Vector2::new(a[0].sigma, a[1].sigma),
        )
    };
    let mut outcomes = Vec::new();
    let mut report = WindowReport {
        satellites: (usize::MAX, 0),
        ..WindowReport::default()
    };
    let epoch_every = s.imu_rate_hz.round() as u64;
    let end = s.window_start + s.window_length;
    let mut k = 0u64;
    let (mut epochs, mut inside) = (0usize, 0usize);
    loop {
        let (ideal, truth) = sim.advance();
        k += 1;
        let t = truth.t;
        let imu = injector.corrupt(&ideal);
        tight
            .propagate(t, &imu.dtheta, &imu.dv)
            .expect("tight propagate");
        loose
            .propagate(t, &imu.dtheta, &imu.dv)
            .expect("loose propagate");
        let in_window = t >= s.window_start - 1e-9;
        if k.is_multiple_of(epoch_every) {
            let (r_a, v_a) = antenna(&truth);
            let obs = gnss.observe(t, &r_a, &v_a).expect("epoch");
            let tracked = obs.len();
            epoch_feed.push(SatelliteEpoch {
                time: t,
                observations: obs,
            });
            outcomes.clear();
            tight.update_due(&mut outcomes).expect("tight update");
            report.rejected += outcomes.iter().filter(|o| !o.accepted).count();
            if in_window {
                report.satellites.1 = report.satellites.1.max(tracked);
            } else {
                report.satellites.0 = report.satellites.0.min(tracked);
            }
            if tracked >= 4 {
                let mut n = || -> f64 { StandardNormal.sample(&mut fix_rng) };
                let (dn, de, du) = (n() * s.sigma_fix, n() * s.sigma_fix, n() * s.sigma_fix);
                let m = ins_models::earth::meridian_radius(truth.lat) + truth.h;
                let p = (ins_models::earth::prime_vertical_radius(truth.lat) + truth.h)
                    * truth.lat.cos();
                let fix = PositionFix {
                    time: t,
                    geodetic: Vector3::new(truth.lat + dn / m, truth.lon + de / p, truth.h + du),
                    sigma_ned: Vector3::repeat(s.sigma_fix),
                    velocity: None,
                    quality: None,
                };
                fix_feed.push(fix);
                loose.update_due(&mut Vec::new()).expect("loose update");
            }
            let (clock, sd) = clock_of(&tight);
            let err = clock - gnss.clock();
            if t > 10.0 {
                let z = Vector2::new(err[0].abs() / sd[0], err[1].abs() / sd[1]);
                report.clock_bias_worst_z = report.clock_bias_worst_z.max(z[0]);
                report.clock_drift_worst_z = report.clock_drift_worst_z.max(z[1]);
                epochs += 1;
                inside += usize::from(z.max() <= 3.0);
            }
            if !in_window {
                report.clock_bias_before = (err[0], sd[0]);
                report.clock_drift_before = (err[1], sd[1]);
            }
            report.clock_bias_end = (err[0], sd[0]);
            report.clock_drift_end = (err[1], sd[1]);
        }
        let reference = truth.nav_state(0.0);
        let et = horizontal(tight.navigation().position_error_enu(&reference));
        let el = horizontal(loose.navigation().position_error_enu(&reference));
        if !in_window {
            report.at_start = (et, el);
        } else {
            report.tight_max = report.tight_max.max(et);
            report.loose_max = report.loose_max.max(el);
        }
        if t >= end - 1e-9 {
            report.tight_end = et;
            report.loose_end = el;
            report.clock_within_3_sigma = inside as f64 / epochs.max(1) as f64;
            return report;
        }
    }
}
