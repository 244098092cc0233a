//! The demo's simulated section: a short flight with truth ([`nav_run::flight`]) through
//! the same engine with several filter forms side by side, errors against the truth.

use crate::error::CliError;
use estimation_core::filter::FilterKind;
use nav_run::flight::{FlightReport, FlightSpec, fly};
use std::io::Write;
use std::time::Instant;

/// One filter's flight.
#[derive(Debug, Clone)]
pub struct FlightRow {
    /// Filter form.
    pub filter: FilterKind,
    /// What the flight measured.
    pub report: FlightReport,
    /// Wall-clock seconds (simulation and filtering).
    pub seconds: f64,
}

/// Flies the demo flight with each filter of `filters`, IMU errors seeded by `seed`.
pub fn run_flight(filters: &[FilterKind], seed: u64) -> Result<Vec<FlightRow>, CliError> {
    let mut rows = Vec::new();
    for &filter in filters {
        let spec = FlightSpec {
            seed,
            filter,
            ..FlightSpec::default()
        };
        let start = Instant::now();
        let report = fly(&spec)?;
        rows.push(FlightRow {
            filter,
            report,
            seconds: start.elapsed().as_secs_f64(),
        });
    }
    Ok(rows)
}

/// Prints the flight table: per filter, errors against the truth and their consistency.
pub fn print(out: &mut impl Write, rows: &[FlightRow]) -> std::io::Result<()> {
    let spec = FlightSpec::default();
    let Some(first) = rows.first() else {
        return Ok(());
    };
    let r = &first.report;
    writeln!(
        out,
        "simulated flight with truth: {:.0} s (take-off, climb, turns, cruise), {:?} IMU at {:.0} Hz, GNSS fixes at {:.0} Hz, sigma N/E/D {:.1}/{:.1}/{:.1} m ({} used, {} rejected)",
        r.duration_s,
        spec.grade,
        spec.imu_rate_hz,
        spec.imu_rate_hz / spec.samples_per_fix as f64,
        spec.sigma_fix_ned[0],
        spec.sigma_fix_ned[1],
        spec.sigma_fix_ned[2],
        r.fixes_used,
        r.fixes_rejected,
    )?;
    writeln!(
        out,
        "{:<14}{:>12}{:>12}{:>12}{:>12}{:>11}{:>11}{:>10}{:>9}",
        "filter",
        "rms H [m]",
        "max H [m]",
        "rms V [m]",
        "max V [m]",
        "NEES/dof",
        "NIS/dof",
        "in 3σ",
        "time [s]"
    )?;
    for row in rows {
        let e = &row.report.errors;
        writeln!(
            out,
            "{:<14}{:>12.3}{:>12.3}{:>12.3}{:>12.3}{:>11.2}{:>11.2}{:>9.1}%{:>9.2}",
            row.filter.name(),
            e.rms_h,
            e.max_h,
            e.rms_v,
            e.max_v,
            e.nees_per_dof,
            e.nis_per_dof,
            100.0 * e.within_3_sigma,
            row.seconds
        )?;
    }
    Ok(())
}
