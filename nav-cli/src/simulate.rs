//! `nav simulate --scenario FILE.toml --out DIR [--free-inertial]`: truth and IMU files from
//! a scenario, and optionally the free-inertial solution of the errored IMU.
//!
//! Files written to `DIR`:
//! - `truth.csv`: time, GPS seconds of week, lat/lon \[deg\], height, ENU velocity, roll,
//!   pitch, yaw \[deg\];
//! - `truth_kfgins.txt`: the same truth in the KF-GINS navigation-result layout
//!   (week, seconds of week, lat, lon, h, v north/east/down, roll, pitch, yaw in degrees);
//! - `imu.csv`, `imu_ideal.csv`: measured (errored) and ideal increments;
//! - `imu_kfgins.txt`: the measured increments in the KF-GINS IMU text format (GPS seconds
//!   of week, Δθ x y z \[rad\], Δv x y z \[m/s\], body front-right-down);
//! - with `--free-inertial`: `free_inertial.csv` (solution and its ENU position error) and
//!   `monte_carlo.csv` (final errors of every seeded run);
//! - `summary.json` (with the times at which a waypoint scenario reaches its waypoints).

use ins_models::InsError;
use ins_models::mechanization::{ImuIncrement, NavState};
use ins_models::simulator::{RunSummary, Scenario, TruthSample, free_inertial_run, monte_carlo};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// Simulate a trajectory with its IMU and GNSS: truth and sensor files
///
/// The scenario's trajectory segments and IMU grade give the truth, the IMU increments and
/// GNSS fixes, written in CSV and the KF-GINS text format.
#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// Scenario description (TOML).
    #[arg(long)]
    pub scenario: PathBuf,
    /// Output directory (created if missing).
    #[arg(long)]
    pub out: PathBuf,
    /// Also mechanize the errored IMU and write the free-inertial solution.
    #[arg(long)]
    pub free_inertial: bool,
    /// Override the scenario's seed.
    #[arg(long)]
    pub seed: Option<u64>,
}

/// What can go wrong in `nav simulate`.
#[derive(Debug, thiserror::Error)]
pub enum SimulateError {
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The scenario is invalid or the simulation failed.
    #[error("{path}: {source}")]
    Scenario {
        /// The scenario file.
        path: PathBuf,
        /// The cause.
        source: InsError,
    },
    /// Summary serialization failed.
    #[error("summary: {0}")]
    Json(#[from] serde_json::Error),
}

struct Out {
    path: PathBuf,
    w: BufWriter<File>,
}

impl Out {
    fn create(dir: &Path, name: &str) -> Result<Self, SimulateError> {
        let path = dir.join(name);
        let f = File::create(&path).map_err(|source| SimulateError::Io {
            path: path.clone(),
            source,
        })?;
        Ok(Self {
            path,
            w: BufWriter::new(f),
        })
    }
    fn line(&mut self, s: std::fmt::Arguments) -> Result<(), SimulateError> {
        self.w
            .write_fmt(s)
            .and_then(|_| self.w.write_all(b"\n"))
            .map_err(|source| SimulateError::Io {
                path: self.path.clone(),
                source,
            })
    }
    fn finish(mut self) -> Result<(), SimulateError> {
        self.w.flush().map_err(|source| SimulateError::Io {
            path: self.path,
            source,
        })
    }
}

fn yaw360(yaw: f64) -> f64 {
    let d = yaw.to_degrees();
    if d < 0.0 { d + 360.0 } else { d }
}

fn imu_csv(o: &mut Out, t: f64, sow: f64, imu: &ImuIncrement) -> Result<(), SimulateError> {
    let (a, v) = (imu.dtheta, imu.dv);
    o.line(format_args!(
        "{t:.6},{sow:.6},{:.12e},{:.12e},{:.12e},{:.12e},{:.12e},{:.12e}",
        a[0], a[1], a[2], v[0], v[1], v[2]
    ))
}

/// Runs `nav simulate`.
pub fn run(args: Args) -> Result<(), SimulateError> {
    let scenario_err = |source| SimulateError::Scenario {
        path: args.scenario.clone(),
        source,
    };
    let text = std::fs::read_to_string(&args.scenario).map_err(|source| SimulateError::Io {
        path: args.scenario.clone(),
        source,
    })?;
    let mut sc = Scenario::from_toml(&text).map_err(scenario_err)?;
    if let Some(seed) = args.seed {
        sc.seed = seed;
    }
    std::fs::create_dir_all(&args.out).map_err(|source| SimulateError::Io {
        path: args.out.clone(),
        source,
    })?;
    let mut truth = Out::create(&args.out, "truth.csv")?;
    truth.line(format_args!(
        "time_s,gps_sow,lat_deg,lon_deg,height_m,v_east_m_s,v_north_m_s,v_up_m_s,roll_deg,pitch_deg,yaw_deg"
    ))?;
    let mut truth_kf = Out::create(&args.out, "truth_kfgins.txt")?;
    let mut imu = Out::create(&args.out, "imu.csv")?;
    let mut ideal = Out::create(&args.out, "imu_ideal.csv")?;
    let header = "time_s,gps_sow,dtheta_x_rad,dtheta_y_rad,dtheta_z_rad,dv_x_m_s,dv_y_m_s,dv_z_m_s";
    imu.line(format_args!("{header}"))?;
    ideal.line(format_args!("{header}"))?;
    let mut imu_kf = Out::create(&args.out, "imu_kfgins.txt")?;
    let mut free = if args.free_inertial {
        let mut o = Out::create(&args.out, "free_inertial.csv")?;
        o.line(format_args!(
            "time_s,lat_deg,lon_deg,height_m,v_east_m_s,v_north_m_s,v_up_m_s,roll_deg,pitch_deg,yaw_deg,err_east_m,err_north_m,err_up_m"
        ))?;
        Some(o)
    } else {
        None
    };
    let week = sc.gps_week;
    let sow0 = sc.start_seconds_of_week;
    let mut write_truth = |t: &TruthSample| -> Result<(), SimulateError> {
        let sow = sow0 + t.t;
        let (lat, lon) = (t.lat.to_degrees(), t.lon.to_degrees());
        let (r, p, y) = (
            t.euler.roll.to_degrees(),
            t.euler.pitch.to_degrees(),
            t.euler.yaw.to_degrees(),
        );
        truth.line(format_args!(
            "{:.6},{sow:.6},{lat:.12},{lon:.12},{:.6},{:.6},{:.6},{:.6},{r:.9},{p:.9},{y:.9}",
            t.t, t.h, t.v_enu[0], t.v_enu[1], t.v_enu[2]
        ))?;
        truth_kf.line(format_args!(
            "{week} {sow:.9} {lat:.9} {lon:.9} {:.9} {:.9} {:.9} {:.9} {r:.9} {p:.9} {:.9}",
            t.h,
            t.v_enu[1],
            t.v_enu[0],
            -t.v_enu[2],
            yaw360(t.euler.yaw)
        ))
    };
    let first = sc.simulator().map_err(scenario_err)?.truth();
    write_truth(&first)?;
    let mut io_error: Option<SimulateError> = None;
    let summary: RunSummary = free_inertial_run(
        &sc,
        sc.seed,
        |t: &TruthSample, id: &ImuIncrement, me: &ImuIncrement, x: &NavState| {
            if io_error.is_some() {
                return;
            }
            let sow = sow0 + t.t;
            let mut go = || -> Result<(), SimulateError> {
                write_truth(t)?;
                imu_csv(&mut imu, t.t, sow, me)?;
                imu_csv(&mut ideal, t.t, sow, id)?;
                let (a, v) = (me.dtheta, me.dv);
                imu_kf.line(format_args!(
                    "{sow:.6} {:.10e} {:.10e} {:.10e} {:.10e} {:.10e} {:.10e}",
                    a[0], a[1], a[2], v[0], v[1], v[2]
                ))?;
                if let Some(o) = free.as_mut() {
                    let (lat, lon, _) = x.lat_lon_wander();
                    let e = x.euler();
                    let v = x.v_enu();
                    let d = x.position_error_enu(&t.nav_state(0.0));
                    o.line(format_args!(
                        "{:.6},{:.12},{:.12},{:.6},{:.6},{:.6},{:.6},{:.9},{:.9},{:.9},{:.6},{:.6},{:.6}",
                        t.t,
                        lat.to_degrees(),
                        lon.to_degrees(),
                        x.h,
                        v[0],
                        v[1],
                        v[2],
                        e.roll.to_degrees(),
                        e.pitch.to_degrees(),
                        e.yaw.to_degrees(),
                        d[0],
                        d[1],
                        d[2]
                    ))?;
                }
                Ok(())
            };
            if let Err(e) = go() {
                io_error = Some(e);
            }
        },
    )
    .map_err(scenario_err)?;
    if let Some(e) = io_error {
        return Err(e);
    }
    truth.finish()?;
    truth_kf.finish()?;
    imu.finish()?;
    ideal.finish()?;
    imu_kf.finish()?;
    let mut runs = vec![summary];
    if let Some(o) = free {
        o.finish()?;
        if sc.monte_carlo_runs > 1 {
            runs = monte_carlo(&sc).map_err(scenario_err)?;
        }
        let mut mc = Out::create(&args.out, "monte_carlo.csv")?;
        mc.line(format_args!(
            "seed,duration_s,horizontal_error_m,height_error_m,velocity_error_m_s,attitude_error_rad"
        ))?;
        for r in &runs {
            mc.line(format_args!(
                "{},{:.3},{:.6},{:.6},{:.6},{:.9}",
                r.seed,
                r.duration_s,
                r.horizontal_error_m,
                r.height_error_m,
                r.velocity_error_m_s,
                r.attitude_error_rad
            ))?;
        }
        mc.finish()?;
    }
    let waypoint_times = sc
        .trajectory()
        .map_err(scenario_err)?
        .waypoint_times()
        .to_vec();
    let json = serde_json::json!({
        "scenario": sc.name,
        "waypoint_times_s": waypoint_times,
        "imu_rate_hz": sc.imu_rate_hz,
        "seed": sc.seed,
        "free_inertial": args.free_inertial,
        "runs": runs,
    });
    let path = args.out.join("summary.json");
    std::fs::write(&path, serde_json::to_string_pretty(&json)?)
        .map_err(|source| SimulateError::Io { path, source })?;
    if args.free_inertial {
        println!(
            "{}: {:.1} s simulated; free-inertial final horizontal error {:.2} m (seed {})",
            sc.name, summary.duration_s, summary.horizontal_error_m, summary.seed
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A waypoint scenario end to end: files written, the summary names the waypoint times,
    /// the free-inertial run of a perfect IMU stays at the truth.
    #[test]
    fn waypoint_scenario_free_inertial_from_the_command_line() {
        let dir = std::env::temp_dir().join(format!("nav-simulate-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let scenario = dir.join("route.toml");
        std::fs::write(
            &scenario,
            r#"
name = "route"
imu_rate_hz = 20.0
[initial]
lat_deg = 30.0
lon_deg = 114.3
height_m = 500.0
speed_m_s = 80.0
[[waypoints]]
lat_deg = 30.2
lon_deg = 114.45
height_m = 700.0
speed_m_s = 100.0
"#,
        )
        .unwrap();
        let out = dir.join("out");
        run(Args {
            scenario: scenario.clone(),
            out: out.clone(),
            free_inertial: true,
            seed: None,
        })
        .unwrap();
        for f in [
            "truth.csv",
            "truth_kfgins.txt",
            "imu.csv",
            "imu_ideal.csv",
            "imu_kfgins.txt",
            "free_inertial.csv",
            "monte_carlo.csv",
        ] {
            assert!(out.join(f).is_file(), "{f}");
        }
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                .unwrap();
        let times = summary["waypoint_times_s"].as_array().unwrap();
        assert_eq!(times.len(), 1);
        let horizontal = summary["runs"][0]["horizontal_error_m"].as_f64().unwrap();
        assert!(horizontal < 0.5, "perfect IMU: {horizontal} m");
        // a malformed scenario is an error naming the file
        std::fs::write(&scenario, "imu_rate_hz = \"fast\"").unwrap();
        let e = run(Args {
            scenario: scenario.clone(),
            out,
            free_inertial: false,
            seed: None,
        })
        .unwrap_err();
        assert!(e.to_string().contains("route.toml"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
