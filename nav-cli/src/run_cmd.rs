//! `nav run --config FILE.toml`: the closed-loop GNSS/INS integration of `nav-engine` from
//! the command line, with the summary and evaluation printed and, with `--plots`, the
//! figures drawn.

use crate::plot::run_sink::RunFigures;
use nav_engine::engine::Discard;
use nav_run::raw_run;
use nav_run::run::config::RunConfig;
use nav_run::run::{RunError, RunObserver, run_config_observed};
use std::path::PathBuf;

/// Run the closed-loop GNSS/INS integration that a configuration describes
///
/// An IMU log with GNSS (and the aids the configuration lists) in; the solution, the
/// innovations and, given a reference, the evaluation and figures out.
#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// The run's configuration (TOML; see `configs/`).
    #[arg(long)]
    pub config: PathBuf,
    /// Print the evaluation as JSON.
    #[arg(long)]
    pub json: bool,
    /// Write the figures (track, errors with ±3σ, NIS) as SVG into this folder (needs an
    /// `[evaluation]` reference).
    #[arg(long)]
    pub plots: Option<PathBuf>,
}

/// `nav run`.
pub fn run(args: Args) -> Result<(), RunError> {
    let mut figures = args.plots.as_ref().map(RunFigures::new);
    let observer: &mut dyn RunObserver = match &mut figures {
        Some(f) => f,
        None => &mut Discard,
    };
    let result = if raw_run::is_raw_config(&args.config)? {
        let raw = raw_run::run_file(&args.config, observer)?;
        print_alignment(&raw.alignment);
        raw.run
    } else {
        run_config_observed(&RunConfig::from_file(&args.config)?, observer)?
    };
    let s = &result.summary;
    println!(
        "IMU rate {:.3} Hz (measured at the start), IMU samples {}, GNSS readings skipped in outages {}",
        s.imu_rate_hz, s.imu_samples, s.gnss_in_outage
    );
    for (time, gap) in &s.imu_gaps {
        eprintln!(
            "warning: IMU gap of {gap:.3} s before the sample at {time:.3} s of week, bridged"
        );
    }
    for (name, n) in &s.aids {
        println!(
            "{name:>16} updates {} (rejected by the gate {})",
            n.accepted, n.rejected
        );
    }
    for a in &result.appended {
        println!("{:>12} = {:+.6e} ± {:.3e}", a.name, a.estimate, a.sigma);
    }
    for f in &result.files {
        println!("wrote {}", f.display());
    }
    if let Some(e) = &result.evaluation {
        if args.json {
            match serde_json::to_string_pretty(e) {
                Ok(text) => println!("{text}"),
                Err(err) => println!("{{\"error\": \"{err}\"}}"),
            }
        } else {
            print!("{}", crate::evaluate_cmd::table(e));
        }
    }
    Ok(())
}

/// The alignment a raw-file run found, and where each angle came from.
fn print_alignment(a: &raw_run::InitialAlignment) {
    let st = &a.stationary;
    println!(
        "alignment at {:.3} s of week: stationary {:.2} s ({} samples) from the start",
        a.time, st.duration, st.samples
    );
    println!(
        "  roll {:+.4}°, pitch {:+.4}° from the mean specific force over the stationary interval",
        a.roll.to_degrees(),
        a.pitch.to_degrees()
    );
    println!(
        "  yaw {:.3}° from the GNSS course {:.3}° ± {:.3}° at {:.2} m/s ({:.3} s of week), less the gyro-integrated turn {:+.3}° since the start",
        a.yaw.to_degrees(),
        a.course.heading.to_degrees(),
        a.course.sigma.to_degrees(),
        a.course.speed,
        a.course_time,
        a.heading_change.to_degrees()
    );
    let dph = a.gyro_bias.map(|w| (w * 3600.0).to_degrees());
    println!(
        "  gyro bias {:+.2}, {:+.2}, {:+.2} °/h (the mean stationary rate less the earth rate)",
        dph[0], dph[1], dph[2]
    );
}
