//! A user's own aid through Sextant, with no edit to the project: a wheel-speed odometer
//! ([`wheel_speed`]) registered beside the built-in aids and run by `nav-engine` on a
//! simulated drive with a truth trajectory.
//!
//! The drive (about five minutes: a start from rest, turns both ways, speed changes) is
//! flown by the strapdown simulator of `ins-models` with a tactical-grade IMU's errors
//! injected; GNSS fixes at 1 Hz (σ 0.5 m horizontal, 1 m vertical) are removed during a
//! 60 s outage; the odometer reads the wheel's forward speed at 10 Hz with a +0.8 %
//! tyre-radius error and σ 0.05 m/s. The same data are filtered twice, with and without the
//! odometer.
//!
//! ```text
//! cargo run --release -p custom-aid
//! ```

mod wheel_speed;

use estimation_core::filter::FilterKind;
use estimation_core::random::SplitMix64;
use ins_models::earth::{meridian_radius, prime_vertical_radius};
use ins_models::imu_errors::{ImuErrorInjector, ImuGrade};
use ins_models::simulator::{
    ImuSimulator, InitialState as Start, Segment, Trajectory, TruthSample,
};
use nalgebra::{Vector2, Vector3};
use nav_engine::engine::{
    AidOutcome, AnyEngine, AnySize, EngineError, EngineSettings, InitialState, Readings, RunPlan,
    Sink, Solution, integrate,
};
use nav_engine::io::kfgins_imu::ImuIncrement;
use nav_engine::registry::{AidContext, Registry};
use nav_run::flight::{imu_errors, model_spec};
use nav_run::sensors::{
    GnssPositionSensor, GnssPositionSettings, NhcSensor, NhcSettings, PositionFix,
};
use std::fmt::Write as _;
use std::process::ExitCode;
use wheel_speed::WheelSpeedConfig;

/// IMU rate \[Hz\].
const IMU_HZ: f64 = 100.0;
/// The injected tyre-radius (scale-factor) error.
const SCALE_FACTOR: f64 = 0.008;
/// Odometer noise \[m/s\].
const ODOMETER_SIGMA: f64 = 0.05;
/// The GNSS outage \[s from the start\].
const OUTAGE: (f64, f64) = (180.0, 240.0);

/// The `[[aid]]` table of the odometer, as a `nav run` configuration would carry it.
const ODOMETER_TABLE: &str = r#"
kind = "wheel_speed"
file = "odometer.txt"
sigma = 0.05
lever_arm = [-1.2, 0.0, 0.4]
scale_factor = { sigma = 0.02 }
"#;

fn drive() -> Result<Trajectory, ins_models::InsError> {
    let start = Start {
        lat_deg: 48.15,
        lon_deg: 11.57,
        height_m: 520.0,
        speed_m_s: 0.0,
        heading_deg: 30.0,
        flight_path_deg: 0.0,
    };
    let turn = |d: f64, deg: f64| Segment::Turn {
        duration_s: d,
        heading_change_deg: deg,
    };
    let speed = |d: f64, dv: f64| Segment::Accelerate {
        duration_s: d,
        speed_change_m_s: dv,
    };
    let cruise = |d: f64| Segment::Cruise { duration_s: d };
    Trajectory::new(
        start,
        &[
            Segment::Static { duration_s: 10.0 },
            speed(15.0, 15.0),
            cruise(30.0),
            turn(15.0, 90.0),
            cruise(25.0),
            speed(10.0, 5.0),
            turn(20.0, -120.0),
            cruise(40.0),
            turn(15.0, 60.0),
            speed(10.0, -8.0),
            cruise(30.0),
            turn(20.0, -90.0),
            cruise(30.0),
            turn(15.0, 45.0),
            speed(10.0, 6.0),
            cruise(30.0),
        ],
    )
}

/// The simulated drive: truth at every IMU time, the IMU samples (the first a start
/// marker), the GNSS fixes and the odometer file's text.
struct Data {
    truth: Vec<TruthSample>,
    imu: Vec<ImuIncrement>,
    fixes: Vec<PositionFix>,
    odometer: String,
}

fn simulate() -> Result<Data, ins_models::InsError> {
    let mut sim = ImuSimulator::new(drive()?, 1.0 / IMU_HZ, 4)?;
    let mut injector = ImuErrorInjector::new(imu_errors(ImuGrade::Tactical), 7)?;
    let mut gnss = aiding_models::simulate::GnssReceiver::new(
        Vector3::zeros(),
        Vector3::new(0.5, 0.5, 1.0),
        Vector3::zeros(),
        8,
    );
    let mut noise = SplitMix64::new(9);
    let lever = Vector3::new(-1.2, 0.0, 0.4);
    let first = sim.truth();
    let mut data = Data {
        truth: vec![first],
        imu: vec![ImuIncrement {
            time: first.t,
            delta_angle: Vector3::zeros(),
            delta_velocity: Vector3::zeros(),
        }],
        fixes: Vec::new(),
        odometer: String::from("# sow speed\n"),
    };
    for k in 1..=sim.len() {
        let (ideal, truth) = sim.advance();
        let m = injector.corrupt(&ideal);
        data.imu.push(ImuIncrement {
            time: truth.t,
            delta_angle: m.dtheta,
            delta_velocity: m.dv,
        });
        if k % 100 == 0 {
            data.fixes.push(PositionFix {
                time: truth.t,
                geodetic: gnss.position(&truth),
                sigma_ned: Vector3::new(0.5, 0.5, 1.0),
                velocity: None,
                quality: None,
            });
        }
        if k % 10 == 0 {
            // the wheel's forward speed over the ground, scaled by the tyre error
            let nav = truth.nav_state(0.0);
            let v_b = nav.c_b_l.transpose() * truth.v_enu + truth.omega_ib_b.cross(&lever);
            let s = (1.0 + SCALE_FACTOR) * v_b[0] + ODOMETER_SIGMA * noise.normal();
            let _ = writeln!(data.odometer, "{:.4} {s:.5}", truth.t);
        }
        data.truth.push(truth);
    }
    Ok(data)
}

/// The largest horizontal error against the truth inside the outage, and the NIS of the
/// odometer's updates.
struct Errors<'a> {
    truth: &'a [TruthSample],
    epoch: usize,
    outage_max: f64,
    nis: Vec<f64>,
}

impl Sink for Errors<'_> {
    fn epoch(&mut self, s: &Solution) -> Result<(), EngineError> {
        if let Some(t) = self.truth.get(self.epoch) {
            let dn = (s.latitude_deg.to_radians() - t.lat) * (meridian_radius(t.lat) + t.h);
            let de = (s.longitude_deg.to_radians() - t.lon)
                * (prime_vertical_radius(t.lat) + t.h)
                * t.lat.cos();
            if t.t >= OUTAGE.0 && t.t < OUTAGE.1 {
                self.outage_max = self.outage_max.max(dn.hypot(de));
            }
        }
        self.epoch += 1;
        Ok(())
    }

    fn aid(&mut self, o: &AidOutcome) -> Result<(), EngineError> {
        if o.aid == "wheel_speed" {
            self.nis.push(o.nis);
        }
        Ok(())
    }
}

/// What one run gave.
struct Outcome {
    outage_max: f64,
    nis: Vec<f64>,
    scale_factor: Option<(f64, f64)>,
}

fn run(data: &Data, odometer: Option<BoxedSensorFrom>) -> Result<Outcome, EngineError> {
    let imu = imu_errors(ImuGrade::Tactical);
    let spec = model_spec(&imu);
    let first = &data.truth[0];
    let sigma = nav_run::flight::initial_uncertainty(&Default::default(), &imu);
    // the start: the truth with the position and heading off by about their σ
    let e = first.euler;
    let init = InitialState {
        geodetic: Vector3::new(
            first.lat + 0.3 / meridian_radius(first.lat),
            first.lon,
            first.h,
        ),
        velocity_ned: Vector3::zeros(),
        attitude: Vector3::new(e.roll, e.pitch, e.yaw + 0.3f64.to_radians()),
        correction: Default::default(),
    };
    let settings = EngineSettings {
        filter: FilterKind::Joseph,
        covariance_interval_s: 0.1,
        ..EngineSettings::default()
    };
    let gnss = GnssPositionSensor::new(
        Readings::new(data.fixes.iter().copied().map(Ok)),
        GnssPositionSettings::default(),
    );
    // a land vehicle: the non-holonomic constraint in both runs
    let nhc = NhcSensor::new(NhcSettings {
        sigma: Vector2::new(0.1, 0.1),
        interval: 0.1,
        min_speed: 0.5,
    });
    let mut sensors: Vec<Box<dyn AnySize + '_>> = vec![Box::new(gnss), Box::new(nhc)];
    if let Some(s) = odometer {
        sensors.push(s);
    }
    let plan = RunPlan {
        start_time: first.t,
        outages: vec![OUTAGE],
        ..RunPlan::default()
    };
    let mut sink = Errors {
        truth: &data.truth,
        epoch: 0,
        outage_max: 0.0,
        nis: Vec::new(),
    };
    let make = |start| AnyEngine::new(&spec, start, &init, &sigma, settings, sensors);
    let (engine, _) = integrate(make, data.imu.iter().copied().map(Ok), &plan, &mut sink)?;
    let scale_factor = engine
        .appended_estimates()
        .into_iter()
        .find(|a| a.name == "k_odo")
        .map(|a| (a.estimate, a.sigma));
    Ok(Outcome {
        outage_max: sink.outage_max,
        nis: sink.nis,
        scale_factor,
    })
}

type BoxedSensorFrom = nav_engine::registry::BoxedSensor;

/// What the example measures.
struct Report {
    registered: String,
    /// Scale-factor estimate and its σ.
    scale_factor: (f64, f64),
    /// Largest horizontal error in the outage with and without the odometer \[m\].
    outage_max: (f64, f64),
    /// NIS of the odometer's updates.
    nis: Vec<f64>,
}

impl Report {
    /// The scale-factor error in σ.
    fn z(&self) -> f64 {
        (self.scale_factor.0 - SCALE_FACTOR) / self.scale_factor.1
    }

    fn mean_nis(&self) -> f64 {
        self.nis.iter().sum::<f64>() / self.nis.len().max(1) as f64
    }

    /// Fraction of the NIS within the 95 % χ²(1) bound.
    fn within_95(&self) -> f64 {
        self.nis.iter().filter(|&&x| x <= 3.841).count() as f64 / self.nis.len().max(1) as f64
    }
}

fn measure() -> Result<Report, Box<dyn std::error::Error>> {
    let data = simulate()?;
    let dir = std::env::temp_dir().join(format!("sextant-custom-aid-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    std::fs::write(dir.join("odometer.txt"), &data.odometer)?;

    // the built-in aids and the user's own, one line
    let mut registry = nav_run::sensors::registry();
    registry.register::<WheelSpeedConfig>();
    let odometer = build(&registry, &AidContext::new(&dir));
    let with = odometer.and_then(|o| Ok(run(&data, Some(o))?));
    std::fs::remove_dir_all(&dir)?;
    let with = with?;
    let without = run(&data, None)?;
    Ok(Report {
        registered: kinds(&registry),
        scale_factor: with.scale_factor.ok_or("no scale-factor state")?,
        outage_max: (with.outage_max, without.outage_max),
        nis: with.nis,
    })
}

fn main() -> ExitCode {
    let r = match measure() {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            let mut source = e.source();
            while let Some(s) = source {
                eprintln!("  caused by: {s}");
                source = s.source();
            }
            return ExitCode::FAILURE;
        }
    };
    println!("registered aids: {}", r.registered);
    println!(
        "odometer scale factor: estimated {:+.5} ± {:.5}, injected {SCALE_FACTOR:+.5} ({:+.2} σ)",
        r.scale_factor.0,
        r.scale_factor.1,
        r.z()
    );
    println!(
        "largest horizontal error in the {:.0} s GNSS outage: {:.2} m with the odometer, {:.2} m without",
        OUTAGE.1 - OUTAGE.0,
        r.outage_max.0,
        r.outage_max.1
    );
    println!(
        "odometer updates {}: mean NIS {:.3} (1 for a consistent filter), {:.1} % within the 95 % χ²(1) bound",
        r.nis.len(),
        r.mean_nis(),
        100.0 * r.within_95()
    );
    if r.z().abs() <= 3.0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}

/// The odometer sensor from its `[[aid]]` table through the registry.
fn build(
    registry: &Registry,
    context: &AidContext,
) -> Result<BoxedSensorFrom, Box<dyn std::error::Error>> {
    let mut table: toml::Table = toml::from_str(ODOMETER_TABLE)?;
    let kind = match table.remove("kind") {
        Some(toml::Value::String(k)) => k,
        _ => return Err("the table has no kind".into()),
    };
    Ok(registry.build(&kind, table, context)?)
}

fn kinds(registry: &Registry) -> String {
    registry
        .kinds()
        .map(|(k, _)| k)
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The example's claims: the scale factor within 3σ of the injected one, a consistent
    /// NIS (the mean of n χ²(1) draws has σ = √(2/n)), a smaller outage error.
    #[test]
    fn the_odometer_is_estimated_consistently_and_helps_in_the_outage() {
        let r = measure().expect("runs");
        assert!(r.registered.ends_with("wheel_speed"), "{}", r.registered);
        assert!(r.z().abs() <= 3.0, "scale factor {:?}", r.scale_factor);
        let n = r.nis.len() as f64;
        assert!(n > 3000.0);
        assert!(
            (r.mean_nis() - 1.0).abs() < 4.0 * (2.0 / n).sqrt(),
            "{}",
            r.mean_nis()
        );
        assert!(r.outage_max.0 < r.outage_max.1, "{:?}", r.outage_max);
    }
}
