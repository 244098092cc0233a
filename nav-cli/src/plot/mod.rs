//! SVG plots of a navigation run: the track, the errors with their ±3σ envelopes, the NIS
//! with its χ² band, GNSS outage windows shaded.
//!
//! Every plot is a plain function over slices (times, values, standard deviations), so any
//! producer of a solution — the integration engine, the demo, a test — plugs in without an
//! adapter. Each returns the SVG text ([`track_svg`], [`error_svg`], [`nis_svg`]);
//! [`write_svg`] stores it through a temporary file, so a failed run never leaves a
//! half-written plot. Only the `plotters` SVG backend is used: no fonts, bitmaps or GUI
//! libraries (text sizes are estimated, the viewer renders the text).
//!
//! Long series are thinned by [`decimate`], which keeps the minimum and the maximum of each
//! bucket of samples, so the envelope of a 100 Hz run (spikes included) survives in a few
//! thousand points.

mod allan;
mod decimate;
mod errors;
mod figures;
mod frame;
mod nis;
mod reference_errors;
pub mod run_sink;
mod track;

pub use allan::{AllanCurve, allan_svg};
pub use decimate::decimate;
pub use errors::{AxisError, ErrorPlot, error_svg};
pub use figures::{NisSeries, write_run_figures};
pub use nis::{NisPlot, nis_band, nis_svg};
pub use reference_errors::{ReferenceErrorCollector, ReferenceErrors, SolutionPoint};
pub use track::{TrackLine, track_svg};

use nav_engine::io::{AtomicFile, IoError};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Why a plot could not be drawn or written.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// A series does not have one value per time.
    #[error("plot `{plot}`: {what} has {found} values, expected {expected}")]
    LengthMismatch {
        /// The plot's title.
        plot: String,
        /// Which series.
        what: String,
        /// The number of times.
        expected: usize,
        /// The number of values.
        found: usize,
    },
    /// Nothing finite to draw.
    #[error("plot `{plot}`: no finite points to draw")]
    Empty {
        /// The plot's title.
        plot: String,
    },
    /// A parameter (probability, degrees of freedom) is out of range.
    #[error("plot `{plot}`: invalid {what}: {reason}")]
    InvalidParameter {
        /// The plot's title.
        plot: String,
        /// Which parameter.
        what: &'static str,
        /// Why.
        reason: String,
    },
    /// The drawing library failed.
    #[error("plot `{plot}`: drawing failed: {message}")]
    Drawing {
        /// The plot's title.
        plot: String,
        /// The library's message.
        message: String,
    },
    /// The SVG file could not be written.
    #[error(transparent)]
    Io(#[from] IoError),
}

/// Writes `svg` to `path` (through a temporary `.partial` file beside it, renamed when
/// complete).
pub fn write_svg(path: impl AsRef<Path>, svg: &str) -> Result<PathBuf, PlotError> {
    let mut file = AtomicFile::create(path)?;
    let target = file.target().to_path_buf();
    file.writer()?
        .write_all(svg.as_bytes())
        .map_err(|source| IoError::Write {
            path: target,
            source,
        })?;
    Ok(file.commit()?)
}

/// Checks that `values` has `expected` entries.
fn check_length(plot: &str, what: &str, expected: usize, values: &[f64]) -> Result<(), PlotError> {
    if values.len() == expected {
        Ok(())
    } else {
        Err(PlotError::LengthMismatch {
            plot: plot.to_string(),
            what: what.to_string(),
            expected,
            found: values.len(),
        })
    }
}

#[cfg(test)]
pub(crate) mod test_support;
