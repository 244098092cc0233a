//! `nav allan`: the Allan deviation of each gyro and accelerometer axis of a static IMU
//! log, the noise terms read from it (`ins_models::allan`), and the `[imu_noise]` values of
//! a `nav run` configuration that follow, with an SVG of the curves.

use crate::plot::{AllanCurve, PlotError, allan_svg, write_svg};
use ins_models::allan::{AllanPoint, NoiseTerms, allan_deviation, noise_terms};
use nav_engine::io::IoError;
use nav_engine::io::kfgins_imu::KfGinsImuReader;
use std::fmt::Write as _;
use std::path::PathBuf;

/// Allan deviation of a static IMU log: angle and velocity random walk, bias instability.
///
/// The log must be at rest for its whole span (or between `--start` and `--end`): motion
/// shows as a rise of the curves. The values printed for `[imu_noise]` come from this data.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// KF-GINS IMU file (plain or gzip).
    #[arg(long)]
    pub imu: PathBuf,
    /// First sample time used \[s of week\].
    #[arg(long)]
    pub start: Option<f64>,
    /// Last sample time used \[s of week\].
    #[arg(long)]
    pub end: Option<f64>,
    /// Write the curves as an SVG here.
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

/// Why `nav allan` failed.
#[derive(Debug, thiserror::Error)]
pub enum AllanError {
    /// The log could not be read.
    #[error(transparent)]
    Io(#[from] IoError),
    /// The figure could not be drawn or written.
    #[error(transparent)]
    Plot(#[from] PlotError),
    /// Too few samples for a curve.
    #[error("{found} IMU samples in the span: an Allan deviation needs at least 30")]
    TooShort {
        /// Samples read.
        found: usize,
    },
}

/// One axis: its curve and terms.
#[derive(Debug, Clone)]
pub struct AxisAllan {
    /// `gyro x`, …, `accel z`.
    pub name: &'static str,
    /// The curve.
    pub curve: Vec<AllanPoint>,
    /// The terms.
    pub terms: Option<NoiseTerms>,
}

/// The six axes of a log and its sample interval.
#[derive(Debug, Clone)]
pub struct ImuAllan {
    /// Median sample interval \[s\].
    pub dt: f64,
    /// Samples used.
    pub samples: usize,
    /// Gyro x, y, z, then accelerometer x, y, z.
    pub axes: Vec<AxisAllan>,
}

const NAMES: [&str; 6] = [
    "gyro x", "gyro y", "gyro z", "accel x", "accel y", "accel z",
];

/// Reads the log and computes the six curves.
pub fn analyse(args: &Args) -> Result<ImuAllan, AllanError> {
    let mut times = Vec::new();
    let mut sums = vec![vec![0.0]; 6];
    for sample in KfGinsImuReader::open(&args.imu)? {
        let s = sample?;
        if args.start.is_some_and(|t| s.time < t) {
            continue;
        }
        if args.end.is_some_and(|t| s.time > t) {
            break;
        }
        times.push(s.time);
        for (k, v) in s
            .delta_angle
            .iter()
            .chain(s.delta_velocity.iter())
            .enumerate()
        {
            let last = sums[k].last().copied().unwrap_or(0.0);
            sums[k].push(last + v);
        }
    }
    if times.len() < 30 {
        return Err(AllanError::TooShort { found: times.len() });
    }
    let dt = 1.0 / nav_engine::engine::RunStart::measured_rate(&times);
    let axes = NAMES
        .iter()
        .zip(&sums)
        .map(|(name, theta)| {
            let curve = allan_deviation(theta, dt, 10);
            AxisAllan {
                name,
                terms: noise_terms(&curve),
                curve,
            }
        })
        .collect();
    Ok(ImuAllan {
        dt,
        samples: times.len(),
        axes,
    })
}

const DEG_PER_HOUR: f64 = std::f64::consts::PI / 180.0 / 3600.0;

/// The report: per axis the terms in the units of `[imu_noise]`, then the suggested table
/// (the largest axis of each kind).
pub fn report(a: &ImuAllan) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{} samples at {:.3} Hz ({:.1} s)",
        a.samples,
        1.0 / a.dt,
        a.samples as f64 * a.dt
    );
    let _ = writeln!(
        s,
        "axis      random walk                 bias instability (at τ)"
    );
    let mut worst = [(0.0f64, 0.0f64, 0.0f64); 2];
    for (k, axis) in a.axes.iter().enumerate() {
        let Some(t) = axis.terms else {
            let _ = writeln!(s, "{:<8}  no curve", axis.name);
            continue;
        };
        let gyro = k < 3;
        let (walk, bias) = if gyro {
            (
                format!("{:.4} deg/√h", t.random_walk.to_degrees() * 60.0),
                format!("{:.3} deg/h", t.bias_instability / DEG_PER_HOUR),
            )
        } else {
            (
                format!("{:.4} m/s/√h", t.random_walk * 60.0),
                format!("{:.1} mGal", t.bias_instability / 1e-5),
            )
        };
        let _ = writeln!(
            s,
            "{:<8}  {walk:<26}  {bias} (τ {:.1} s)",
            axis.name, t.bias_instability_tau
        );
        let w = &mut worst[usize::from(!gyro)];
        w.0 = w.0.max(t.random_walk);
        w.1 = w.1.max(t.bias_instability);
        w.2 = w.2.max(t.bias_instability_tau);
    }
    let _ = writeln!(s, "\n# from this log (the largest axis of each triad):");
    let _ = writeln!(s, "[imu_noise]");
    let _ = writeln!(s, "arw = {:.4}", worst[0].0.to_degrees() * 60.0);
    let _ = writeln!(s, "vrw = {:.4}", worst[1].0 * 60.0);
    let _ = writeln!(s, "gyro_bias_std = {:.3}", worst[0].1 / DEG_PER_HOUR);
    let _ = writeln!(s, "accel_bias_std = {:.1}", worst[1].1 / 1e-5);
    let _ = writeln!(
        s,
        "# the bias instability's τ bounds its correlation time from below: {:.1} s",
        worst[0].2.max(worst[1].2)
    );
    s
}

/// `nav allan`.
pub fn run(args: Args) -> Result<(), AllanError> {
    let a = analyse(&args)?;
    print!("{}", report(&a));
    if let Some(path) = &args.plot {
        let points: Vec<Vec<(f64, f64)>> = a
            .axes
            .iter()
            .map(|x| x.curve.iter().map(|p| (p.tau, p.deviation)).collect())
            .collect();
        let curves = |range: std::ops::Range<usize>| {
            range
                .map(|k| AllanCurve {
                    label: a.axes[k].name,
                    points: &points[k],
                })
                .collect::<Vec<_>>()
        };
        let gyro = allan_svg("Allan deviation: gyros", "σ(τ) [rad/s]", &curves(0..3))?;
        let accel = allan_svg(
            "Allan deviation: accelerometers",
            "σ(τ) [m/s²]",
            &curves(3..6),
        )?;
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|source| IoError::Open {
                path: dir.to_path_buf(),
                source,
            })?;
        }
        let gyro_path = path.with_extension("gyro.svg");
        let accel_path = path.with_extension("accel.svg");
        println!("wrote {}", write_svg(&gyro_path, &gyro)?.display());
        println!("wrote {}", write_svg(&accel_path, &accel)?.display());
    }
    Ok(())
}
