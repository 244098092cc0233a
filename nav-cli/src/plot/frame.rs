//! What every time plot shares: the value range, the outage shading, the palette, and the
//! translation of the drawing library's errors.

use super::PlotError;
use plotters::coord::Shift;
use plotters::prelude::*;

/// Buckets per series for [`super::decimate`]: up to ~3,000 points per line.
pub const BUCKETS: usize = 1500;

/// Fill of an outage window.
pub const OUTAGE_FILL: RGBColor = RGBColor(255, 224, 178);

/// Series colours, in order (Okabe–Ito, readable by colour-blind readers).
pub const PALETTE: [RGBColor; 6] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
];

/// The colour of series `i`.
pub fn colour(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// Maps a drawing error to [`PlotError::Drawing`].
pub fn drawing<E: std::fmt::Display>(plot: &str) -> impl Fn(E) -> PlotError + '_ {
    move |e| PlotError::Drawing {
        plot: plot.to_string(),
        message: e.to_string(),
    }
}

/// The smallest and largest finite value of all `series`, widened by 5 % (and to a unit
/// interval around a constant), or `None` when nothing is finite.
pub fn value_range<'a>(series: impl IntoIterator<Item = &'a [(f64, f64)]>) -> Option<(f64, f64)> {
    let mut low = f64::INFINITY;
    let mut high = f64::NEG_INFINITY;
    for s in series {
        for &(_, v) in s {
            low = low.min(v);
            high = high.max(v);
        }
    }
    if !(low.is_finite() && high.is_finite()) {
        return None;
    }
    let pad = if high > low {
        0.05 * (high - low)
    } else {
        0.5 * low.abs().max(1.0)
    };
    Some((low - pad, high + pad))
}

/// Time origin and the axis caption for times in GPS seconds of week: plots show seconds
/// since the first sample.
pub fn time_axis(time: &[f64]) -> (f64, String) {
    let t0 = time.iter().copied().find(|t| t.is_finite()).unwrap_or(0.0);
    (t0, format!("time since {t0:.3} s of GPS week [s]"))
}

/// The first and last finite time (a unit span around a single time), or `None`.
pub fn time_span(time: &[f64]) -> Option<(f64, f64)> {
    let first = time.iter().copied().find(|t| t.is_finite())?;
    let last = time.iter().rev().copied().find(|t| t.is_finite())?;
    Some(if last > first {
        (first, last)
    } else {
        (first - 0.5, first + 0.5)
    })
}

/// Shades the outage windows (given in the same time as the series, before the origin
/// shift) over the full height of `chart`.
pub fn shade_outages<DB: DrawingBackend>(
    chart: &mut ChartContext<
        '_,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    outages: &[(f64, f64)],
    t0: f64,
    (low, high): (f64, f64),
    plot: &str,
) -> Result<(), PlotError> {
    chart
        .draw_series(
            outages.iter().map(|&(a, b)| {
                Rectangle::new([(a - t0, low), (b - t0, high)], OUTAGE_FILL.filled())
            }),
        )
        .map_err(drawing(plot))?;
    Ok(())
}

/// A white SVG canvas of `size` pixels drawing into `svg`.
pub fn canvas<'a>(
    svg: &'a mut String,
    size: (u32, u32),
    plot: &str,
) -> Result<DrawingArea<SVGBackend<'a>, Shift>, PlotError> {
    let root = SVGBackend::with_string(svg, size).into_drawing_area();
    root.fill(&WHITE).map_err(drawing(plot))?;
    Ok(root)
}
