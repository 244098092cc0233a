//! The demo's real-data section: the vendored drive_0708 through the 11-outage protocol
//! (`configs/drive_0708_outage.toml`) with several filter forms side by side, figures
//! written per filter.

use crate::error::CliError;
use estimation_core::filter::FilterKind;
use nav_cli::plot::run_sink::RunFigures;
use nav_run::run::config::RunConfig;
use nav_run::run::{RunResult, run_config_observed};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The shipped outage configuration.
pub fn outage_config_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs/drive_0708_outage.toml")
}

/// One filter's run.
#[derive(Debug, Clone)]
pub struct DriveRow {
    /// Filter form.
    pub filter: FilterKind,
    /// What the run produced.
    pub result: RunResult,
    /// Wall-clock seconds of the run (reading, integrating, writing, evaluating, plotting).
    pub seconds: f64,
}

/// Runs the outage configuration with each filter of `filters`, `seconds` of data (all when
/// `None`), outputs and figures under `out/<filter>/`.
pub fn run_drive(
    filters: &[FilterKind],
    seconds: Option<f64>,
    out: &Path,
) -> Result<Vec<DriveRow>, CliError> {
    let mut rows = Vec::new();
    for &filter in filters {
        let mut c =
            RunConfig::from_file(&outage_config_path()).map_err(nav_run::run::RunError::from)?;
        let dir = out.join(filter.name());
        c.filter.kind = filter;
        c.inputs.end_time = seconds.map(|s| c.inputs.start_time + s);
        // a shortened drive keeps its all-epoch figures: no skip longer than the run
        if let (Some(s), Some(e)) = (seconds, c.evaluation.as_mut())
            && e.skip >= s
        {
            e.skip = 0.0;
        }
        c.output.navresult = Some(dir.join("outage.nav"));
        c.output.solution_csv = Some(dir.join("outage_solution.csv"));
        c.output.innovations_csv = Some(dir.join("outage_innovations.csv"));
        let start = Instant::now();
        let result = run_config_observed(&c, &mut RunFigures::new(dir.join("plots")))?;
        rows.push(DriveRow {
            filter,
            result,
            seconds: start.elapsed().as_secs_f64(),
        });
    }
    Ok(rows)
}

/// Prints the drive table: per filter, the protocol's headline figures and KF-GINS's.
pub fn print(out: &mut impl Write, rows: &[DriveRow]) -> std::io::Result<()> {
    writeln!(
        out,
        "drive_0708, 11 GNSS outages of 15 s (forward filter; KF-GINS: 7.350 / 1.034 m)"
    )?;
    writeln!(
        out,
        "{:<14}{:>14}{:>14}{:>14}{:>14}{:>10}{:>9}",
        "filter",
        "rms max H [m]",
        "rms max V [m]",
        "worst H [m]",
        "rms H all [m]",
        "outages",
        "time [s]"
    )?;
    for r in rows {
        let e = r.result.evaluation.as_ref();
        let o = e.and_then(|e| e.outages_all.as_ref());
        let f = |v: Option<f64>| v.map_or_else(|| "-".to_string(), |v| format!("{v:.3}"));
        writeln!(
            out,
            "{:<14}{:>14}{:>14}{:>14}{:>14}{:>10}{:>9.2}",
            r.filter.name(),
            f(o.map(|o| o.rms_of_max_h)),
            f(o.map(|o| o.rms_of_max_v)),
            f(o.map(|o| o.max_max_h)),
            f(e.map(|e| e.all_after_skip.rms_h)),
            o.map_or(0, |o| o.n),
            r.seconds
        )?;
    }
    Ok(())
}
