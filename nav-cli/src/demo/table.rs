//! The demo's table.

use super::evaluate::Outcome;
use std::io::Write;

/// One line of the table.
#[derive(Debug, Clone)]
pub struct Row {
    /// Position of the problem in the demo (rows are grouped by it).
    pub problem_index: usize,
    /// Problem name.
    pub problem: String,
    /// Filter name.
    pub filter: &'static str,
    /// Precision name.
    pub precision: &'static str,
    /// The figures.
    pub outcome: Outcome,
}

/// The column headings, also the header line tests look for.
pub const HEADER: [&str; 9] = [
    "problem",
    "filter",
    "prec",
    "RMS error",
    "mean NEES",
    "min eig(P)",
    "max|P-P'|",
    "us/step",
    "status",
];

const WIDTHS: [usize; 8] = [28, 12, 4, 10, 10, 11, 10, 8];

fn line(out: &mut impl Write, cells: &[String]) -> std::io::Result<()> {
    let mut text = String::new();
    for (i, cell) in cells.iter().enumerate() {
        match WIDTHS.get(i) {
            Some(&w) if i < 3 => text.push_str(&format!("{cell:<w$}  ")),
            Some(&w) => text.push_str(&format!("{cell:>w$}  ")),
            None => text.push_str(cell),
        }
    }
    writeln!(out, "{}", text.trim_end())
}

/// Prints the table and its legend.
pub fn print(out: &mut impl Write, rows: &[Row]) -> std::io::Result<()> {
    line(out, &HEADER.map(str::to_string))?;
    let mut previous = None;
    for row in rows {
        if previous.is_some_and(|p| p != row.problem_index) {
            writeln!(out)?;
        }
        previous = Some(row.problem_index);
        let o = &row.outcome;
        // figures exist only for completed steps
        let figure = |text: String| if o.steps > 0 { text } else { "-".to_string() };
        line(
            out,
            &[
                row.problem.clone(),
                row.filter.to_string(),
                row.precision.to_string(),
                figure(format!("{:.3e}", o.rms_error)),
                figure(
                    o.mean_nees
                        .map_or_else(|| "not PD".to_string(), |v| format!("{v:.3}")),
                ),
                figure(format!("{:.2e}", o.min_eigenvalue)),
                figure(format!("{:.1e}", o.symmetry_error)),
                format!("{:.2}", o.time_per_step.as_secs_f64() * 1e6),
                o.failure.clone().unwrap_or_else(|| "ok".to_string()),
            ],
        )?;
    }
    writeln!(out)?;
    writeln!(
        out,
        "RMS error: sqrt(mean |x_hat - x|^2) against the simulated truth over all steps and runs."
    )?;
    writeln!(
        out,
        "mean NEES: mean (x_hat - x)' P^-1 (x_hat - x); a consistent filter gives n (4 tracking, 3 ill-cond.)."
    )?;
    writeln!(
        out,
        "min eig(P), max|P-P'|: worst over all steps; us/step: one prediction and its updates."
    )?;
    Ok(())
}
