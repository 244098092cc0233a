//! The Allan deviation curves of an IMU, log–log, one line per axis.

use super::PlotError;
use super::frame::{canvas, colour, drawing};
use plotters::prelude::*;

/// One curve: its label and its points `(τ [s], σ(τ))`.
#[derive(Debug, Clone, Copy)]
pub struct AllanCurve<'a> {
    /// Legend text.
    pub label: &'a str,
    /// The points.
    pub points: &'a [(f64, f64)],
}

/// The SVG of `curves` on log–log axes with the value axis titled `unit`.
pub fn allan_svg(title: &str, unit: &str, curves: &[AllanCurve<'_>]) -> Result<String, PlotError> {
    let finite = || {
        curves
            .iter()
            .flat_map(|c| c.points.iter())
            .filter(|(t, v)| t.is_finite() && v.is_finite() && *t > 0.0 && *v > 0.0)
    };
    let (mut t_lo, mut t_hi, mut v_lo, mut v_hi) = (f64::MAX, 0.0_f64, f64::MAX, 0.0_f64);
    for &(t, v) in finite() {
        t_lo = t_lo.min(t);
        t_hi = t_hi.max(t);
        v_lo = v_lo.min(v);
        v_hi = v_hi.max(v);
    }
    if t_hi <= 0.0 || v_hi <= 0.0 {
        return Err(PlotError::Empty {
            plot: title.to_string(),
        });
    }
    let mut svg = String::new();
    {
        let root = canvas(&mut svg, (800, 520), title)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 20))
            .margin(8)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(
                (t_lo * 0.8..t_hi * 1.25).log_scale(),
                (v_lo * 0.8..v_hi * 1.25).log_scale(),
            )
            .map_err(drawing(title))?;
        chart
            .configure_mesh()
            .x_desc("cluster time τ [s]")
            .y_desc(unit)
            .draw()
            .map_err(drawing(title))?;
        for (i, c) in curves.iter().enumerate() {
            let col = colour(i);
            chart
                .draw_series(LineSeries::new(
                    c.points
                        .iter()
                        .copied()
                        .filter(|(t, v)| *t > 0.0 && *v > 0.0),
                    col.stroke_width(2),
                ))
                .map_err(drawing(title))?
                .label(c.label)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(drawing(title))?;
        root.present().map_err(drawing(title))?;
    }
    Ok(svg)
}
