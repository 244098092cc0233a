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
        raw_run::run_file(&args.config, observer)?
    } else {
        run_config_observed(&RunConfig::from_file(&args.config)?, observer)?
    };
    let s = &result.summary;
    println!(
        "IMU rate {:.3} Hz (measured at the start), IMU samples {}, GNSS readings skipped in outages {}",
        s.imu_rate_hz, s.imu_samples, s.gnss_in_outage
    );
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
