//! The standard figures of a run written into one folder.

use super::{
    AxisError, ErrorPlot, NisPlot, PlotError, ReferenceErrors, TrackLine, error_svg, nis_svg,
    track_svg, write_svg,
};
use std::path::{Path, PathBuf};

/// The NIS of one kind of update (e.g. all GNSS position updates).
#[derive(Debug, Clone, Copy)]
pub struct NisSeries<'a> {
    /// Name in the title and the file name, e.g. `"gnss_position"`.
    pub name: &'a str,
    /// Update times \[s\].
    pub time: &'a [f64],
    /// NIS values.
    pub nis: &'a [f64],
    /// Measurement dimension.
    pub dof: usize,
}

/// Writes `track.svg`, `position_error.svg`, `velocity_error.svg` (when the reference has
/// velocities) and one `nis_<name>.svg` per series into `dir` (created if needed), titled
/// with `label`; returns the files written.
pub fn write_run_figures(
    dir: &Path,
    label: &str,
    errors: &ReferenceErrors,
    nis: &[NisSeries<'_>],
    outages: &[(f64, f64)],
) -> Result<Vec<PathBuf>, PlotError> {
    std::fs::create_dir_all(dir).map_err(|source| {
        PlotError::Io(nav_engine::io::IoError::Write {
            path: dir.to_path_buf(),
            source,
        })
    })?;
    let mut files = Vec::new();
    let title = format!("{label}: track (antenna)");
    let track = track_svg(
        &title,
        &[
            TrackLine {
                label: "reference",
                east: &errors.reference_en[0],
                north: &errors.reference_en[1],
            },
            TrackLine {
                label: "solution",
                east: &errors.solution_en[0],
                north: &errors.solution_en[1],
            },
        ],
    )?;
    files.push(write_svg(dir.join("track.svg"), &track)?);
    let names = ["north", "east", "down"];
    let position: Vec<AxisError<'_>> = (0..3)
        .map(|i| AxisError {
            label: names[i],
            error: &errors.position[i],
            sigma: Some(&errors.position_sd[i]),
        })
        .collect();
    let title = format!("{label}: position error (antenna) with ±3σ");
    let svg = error_svg(&ErrorPlot {
        title: &title,
        unit: "m",
        time: &errors.time,
        axes: &position,
        outages,
    })?;
    files.push(write_svg(dir.join("position_error.svg"), &svg)?);
    if errors.velocity[0].iter().any(|v| v.is_finite()) {
        let velocity: Vec<AxisError<'_>> = (0..3)
            .map(|i| AxisError {
                label: names[i],
                error: &errors.velocity[i],
                sigma: Some(&errors.velocity_sd[i]),
            })
            .collect();
        let title = format!("{label}: velocity error with ±3σ");
        let svg = error_svg(&ErrorPlot {
            title: &title,
            unit: "m/s",
            time: &errors.time,
            axes: &velocity,
            outages,
        })?;
        files.push(write_svg(dir.join("velocity_error.svg"), &svg)?);
    }
    for series in nis {
        let title = format!("{label}: NIS of {}", series.name);
        let svg = nis_svg(&NisPlot {
            title: &title,
            time: series.time,
            nis: series.nis,
            dof: series.dof,
            probability: 0.95,
            outages,
        })?;
        files.push(write_svg(
            dir.join(format!("nis_{}.svg", series.name)),
            &svg,
        )?);
    }
    Ok(files)
}
