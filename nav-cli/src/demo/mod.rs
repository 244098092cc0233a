//! `nav demo`: the real drive, a simulated flight with truth and the built-in linear problems,
//! in one run.
//!
//! 1. **drive_0708**: the vendored car drive through the 11-outage protocol
//!    (`configs/drive_0708_outage.toml`) with the Joseph and the UD filter side by side, the
//!    protocol's figures in one table, outputs and SVG figures under `--out` (default
//!    `target/demo`), one folder per filter.
//! 2. **Simulated flight with truth** ([`nav_run::flight`]): take-off, climb, turns and
//!    cruise with a seeded tactical-grade IMU and GNSS fixes, through the same engine with
//!    the same two filters; errors against the truth (RMS and maximum, horizontal and
//!    vertical) and the consistency of the standard deviations (NEES, NIS, share in 3σ).
//! 3. **Linear problems**: every available filter in `f64` and `f32`. The problems are a
//!    seeded constant-velocity tracking simulation and the classic ill-conditioned
//!    measurement problem (as one 2-vector update and as two scalar updates). The filters
//!    are every [`FilterKind`] that [`build`](crate::filters::build) provides, so a filter
//!    wired in there appears here without a change to this module.

mod drive;
mod evaluate;
mod flight;
mod scenario;
mod table;

use crate::error::CliError;
use crate::filters::Precision;
use clap::ValueEnum;
use estimation_core::Real;
use estimation_core::filter::FilterKind;
use evaluate::evaluate;
use scenario::{Scenario, ill_conditioning_delta};
use std::io::Write;
use table::Row;

/// Run the built-in problems through every available filter and print one table.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Seed of the simulations.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Folder of the drive's outputs and figures.
    #[arg(long, default_value = "target/demo")]
    pub out: std::path::PathBuf,
    /// Use only this many seconds of the drive (default: all 548 s).
    #[arg(long)]
    pub drive_seconds: Option<f64>,
    /// Leave the drive out.
    #[arg(long)]
    pub no_drive: bool,
    /// Leave the simulated flight out.
    #[arg(long)]
    pub no_flight: bool,
}

/// The problems for precision `T` (the ill-conditioned one depends on its round-off).
fn scenarios<T: Real>(seed: u64) -> Vec<Scenario> {
    let delta = ill_conditioning_delta(T::unit_roundoff().to_f64_lossless());
    vec![
        Scenario::tracking(seed),
        Scenario::ill_conditioned(delta, true, seed + 1),
        Scenario::ill_conditioned(delta, false, seed + 1),
    ]
}

fn rows<T: Real>(seed: u64) -> Result<Vec<Row>, CliError> {
    let mut rows = Vec::new();
    for (problem_index, scenario) in scenarios::<T>(seed).into_iter().enumerate() {
        for choice in FilterKind::ALL {
            let outcome = evaluate::<T>(&scenario, choice)?;
            rows.push(Row {
                problem_index,
                problem: scenario.name.clone(),
                filter: choice.name(),
                precision: T::NAME,
                outcome,
            });
        }
    }
    Ok(rows)
}

/// Runs `nav demo`.
pub fn run(args: Args) -> Result<(), CliError> {
    let mut all = Vec::new();
    for precision in Precision::value_variants() {
        all.extend(match precision {
            Precision::F64 => rows::<f64>(args.seed)?,
            Precision::F32 => rows::<f32>(args.seed)?,
        });
    }
    // problem-major order: each problem's rows together, f64 then f32
    all.sort_by_key(|r| r.problem_index);
    let filters = [FilterKind::Joseph, FilterKind::Ud];
    let drive = if args.no_drive {
        Vec::new()
    } else {
        drive::run_drive(&filters, args.drive_seconds, &args.out)?
    };
    let flight = if args.no_flight {
        Vec::new()
    } else {
        flight::run_flight(&filters, args.seed)?
    };
    let mut out = std::io::stdout().lock();
    let write = |source| CliError::Write {
        target: "standard output".to_string(),
        source,
    };
    if !drive.is_empty() {
        drive::print(&mut out, &drive).map_err(write)?;
        writeln!(out, "outputs and figures: {}/<filter>/", args.out.display()).map_err(write)?;
        writeln!(out).map_err(write)?;
    }
    if !flight.is_empty() {
        flight::print(&mut out, &flight).map_err(write)?;
        writeln!(out).map_err(write)?;
    }
    writeln!(out, "linear problems, every filter in f64 and f32").map_err(write)?;
    table::print(&mut out, &all).map_err(write)
}
