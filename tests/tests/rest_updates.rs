//! Zero angular-rate updates on a simulated drive with stops: a perfect IMU with a known
//! constant gyro bias added, GNSS fixes at 1 Hz, through the engine with and without the
//! ZARU. The updates fire only where the body does not turn relative to the earth — at the
//! stops, and on the straight cruise, which the gyros and accelerometers of a perfect IMU
//! cannot tell from rest (a real vehicle's vibration can: `accel_std`); there the only
//! rate over the earth is the transport rate `v/R` ≈ 0.3 °/h at 10 m/s, below the update's
//! σ — and the gyro bias — the vertical axis above all, which GNSS positions see only
//! through the heading's slow drift — is estimated far better with them.

use estimation_core::random::SplitMix64;
use ins_models::earth::{meridian_radius, prime_vertical_radius};
use ins_models::error_model::{StochasticModel, WhiteNoise};
use ins_models::simulator::{
    ImuSimulator, InitialState as Start, Segment, Trajectory, TruthSample,
};
use nalgebra::Vector3;
use nav_engine::engine::{
    AidOutcome, AnyEngine, AnySize, EngineError, EngineSettings, InitialState, InitialUncertainty,
    ModelSpec, Readings, RunPlan, Sink, Solution, StateModel, integrate,
};
use nav_engine::io::kfgins_imu::ImuIncrement;
use nav_run::sensors::{
    GnssPositionSensor, GnssPositionSettings, PositionFix, ZaruConfig, ZaruSensor,
};

const DPH: f64 = std::f64::consts::PI / 180.0 / 3600.0;
/// The injected gyro bias \[deg/h\].
const BIAS_DPH: [f64; 3] = [10.0, -20.0, 30.0];

fn drive() -> Trajectory {
    let speed = |d: f64, dv: f64| Segment::Accelerate {
        duration_s: d,
        speed_change_m_s: dv,
    };
    Trajectory::new(
        Start {
            lat_deg: 45.0,
            lon_deg: 7.0,
            height_m: 300.0,
            speed_m_s: 0.0,
            heading_deg: 20.0,
            flight_path_deg: 0.0,
        },
        &[
            Segment::Static { duration_s: 30.0 },
            speed(10.0, 10.0),
            Segment::Cruise { duration_s: 20.0 },
            Segment::Turn {
                duration_s: 10.0,
                heading_change_deg: 90.0,
            },
            speed(10.0, -10.0),
            Segment::Static { duration_s: 20.0 },
            speed(10.0, 8.0),
            Segment::Cruise { duration_s: 20.0 },
        ],
    )
    .expect("valid trajectory")
}

struct Data {
    truth: Vec<TruthSample>,
    imu: Vec<ImuIncrement>,
    fixes: Vec<PositionFix>,
}

fn simulate() -> Data {
    let mut sim = ImuSimulator::new(drive(), 0.01, 4).expect("valid simulator");
    let bias = Vector3::from(BIAS_DPH) * DPH;
    let mut noise = SplitMix64::new(5);
    let first = sim.truth();
    let mut d = Data {
        truth: vec![first],
        imu: vec![ImuIncrement {
            time: first.t,
            delta_angle: Vector3::zeros(),
            delta_velocity: Vector3::zeros(),
        }],
        fixes: Vec::new(),
    };
    for k in 1..=sim.len() {
        let (ideal, truth) = sim.advance();
        d.imu.push(ImuIncrement {
            time: truth.t,
            delta_angle: ideal.dtheta + bias * ideal.dt,
            delta_velocity: ideal.dv,
        });
        if k % 100 == 0 {
            let (m, n) = (meridian_radius(truth.lat), prime_vertical_radius(truth.lat));
            let mut e = || 0.5 * noise.normal();
            d.fixes.push(PositionFix {
                time: truth.t,
                geodetic: Vector3::new(
                    truth.lat + e() / (m + truth.h),
                    truth.lon + e() / ((n + truth.h) * truth.lat.cos()),
                    truth.h + e(),
                ),
                sigma_ned: Vector3::repeat(0.5),
                velocity: None,
                quality: None,
            });
        }
        d.truth.push(truth);
    }
    d
}

/// The ZARU updates' times and the last solution.
#[derive(Default)]
struct Seen {
    zaru_times: Vec<f64>,
    last: Option<Solution>,
}

impl Sink for Seen {
    fn epoch(&mut self, s: &Solution) -> Result<(), EngineError> {
        self.last = Some(*s);
        Ok(())
    }
    fn aid(&mut self, o: &AidOutcome) -> Result<(), EngineError> {
        if o.aid == "zaru" {
            self.zaru_times.push(o.time);
        }
        Ok(())
    }
}

fn run(d: &Data, zaru: bool) -> Seen {
    let rc = StochasticModel::RandomConstant;
    let spec = ModelSpec {
        states: StateModel::Fifteen,
        noise: WhiteNoise {
            gyro_arw: 1e-5,
            accel_vrw: 1e-4,
        },
        gyro_bias: rc,
        accel_bias: rc,
        gyro_scale_factor: rc,
        accel_scale_factor: rc,
    };
    let first = &d.truth[0];
    let e = first.euler;
    let init = InitialState {
        geodetic: Vector3::new(first.lat, first.lon, first.h),
        velocity_ned: Vector3::zeros(),
        attitude: Vector3::new(e.roll, e.pitch, e.yaw),
        correction: Default::default(),
    };
    let sigma = InitialUncertainty {
        position_ned: Vector3::repeat(0.5),
        velocity_ned: Vector3::repeat(0.05),
        attitude: Vector3::new(0.05, 0.05, 0.5).map(f64::to_radians),
        gyro_bias: Vector3::repeat(50.0 * DPH),
        accel_bias: Vector3::repeat(1e-3),
        gyro_scale_factor: Vector3::zeros(),
        accel_scale_factor: Vector3::zeros(),
    };
    let settings = EngineSettings {
        covariance_interval_s: 0.1,
        ..EngineSettings::default()
    };
    let gnss = GnssPositionSensor::new(
        Readings::new(d.fixes.iter().copied().map(Ok)),
        GnssPositionSettings::default(),
    );
    let mut sensors: Vec<Box<dyn AnySize + '_>> = vec![Box::new(gnss)];
    if zaru {
        sensors.push(Box::new(ZaruSensor::new(ZaruConfig {
            sigma_dps: 0.005,
            interval: 0.1,
            // above the residual bias and the earth rate at rest (≤ 50 + 15 °/h), far below
            // the turns
            gyro_tolerance_dps: 0.02,
            accel_tolerance: 0.1,
            window_s: 0.5,
            accel_std: None,
        })));
    }
    let plan = RunPlan {
        start_time: first.t,
        ..RunPlan::default()
    };
    let mut seen = Seen::default();
    let make = |start| AnyEngine::new(&spec, start, &init, &sigma, settings, sensors);
    integrate(make, d.imu.iter().copied().map(Ok), &plan, &mut seen).expect("runs");
    seen
}

#[test]
fn zero_angular_rate_updates_fire_where_the_body_does_not_turn_and_find_the_gyro_bias() {
    let d = simulate();
    let with = run(&d, true);
    let without = run(&d, false);
    // when: only at the stops, in both of them
    let speed_at = |t: f64| {
        let k = d.truth.partition_point(|s| s.t < t - 1e-9);
        d.truth[k.min(d.truth.len() - 1)].v_enu.norm()
    };
    assert!(!with.zaru_times.is_empty());
    let turn_at = |t: f64| {
        let k = d.truth.partition_point(|s| s.t < t - 1e-9);
        let s = &d.truth[k.min(d.truth.len() - 1)];
        let c_l_b = s.nav_state(0.0).c_b_l.transpose();
        (s.omega_ib_b - c_l_b * ins_models::earth::earth_rate_enu(s.lat)).norm()
    };
    let fastest_turn = with
        .zaru_times
        .iter()
        .map(|&t| turn_at(t))
        .fold(0.0, f64::max);
    let moving = with
        .zaru_times
        .iter()
        .filter(|&&t| speed_at(t) > 0.05)
        .count();
    println!(
        "largest truth rate over the earth at a ZARU update: {:.3} deg/h; {moving} updates while moving",
        fastest_turn / DPH
    );
    // the detector's window mean is below its tolerance, 72 °/h: so is each update's truth
    assert!(fastest_turn < 72.0 * DPH, "{}", fastest_turn / DPH);
    let second_stop = with
        .zaru_times
        .iter()
        .filter(|&&t| t > 90.0 && speed_at(t) < 1e-9)
        .count();
    assert!(
        second_stop > 10,
        "{} updates at the second stop",
        second_stop
    );
    println!(
        "ZARU updates: {} ({second_stop} at the second stop)",
        with.zaru_times.len()
    );
    // what: the gyro bias at the end
    let bias = |s: &Seen| {
        let s = s.last.expect("epochs");
        Vector3::new(s.gyro_bias_x_dph, s.gyro_bias_y_dph, s.gyro_bias_z_dph)
    };
    let truth = Vector3::from(BIAS_DPH);
    let (e_with, e_without) = (bias(&with) - truth, bias(&without) - truth);
    println!("gyro bias error [deg/h]: with ZARU {e_with:?}, without {e_without:?}");
    assert!(e_with.abs().max() < 2.0, "{e_with:?}");
    assert!(
        e_with[2].abs() < 0.2 * e_without[2].abs(),
        "{e_with:?} vs {e_without:?}"
    );
}
