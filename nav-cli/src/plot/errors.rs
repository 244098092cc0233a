//! Errors against the reference with their ±3σ envelopes, one panel per axis.

use super::frame::{
    BUCKETS, canvas, colour, drawing, shade_outages, time_axis, time_span, value_range,
};
use super::{PlotError, check_length, decimate};
use plotters::prelude::*;

/// One axis of an error plot: the error and, optionally, the filter's standard deviation
/// of it at the same times.
#[derive(Debug, Clone, Copy)]
pub struct AxisError<'a> {
    /// Axis name, e.g. `"north"`.
    pub label: &'a str,
    /// Estimate minus reference, one per time.
    pub error: &'a [f64],
    /// The filter's standard deviation of the error, one per time.
    pub sigma: Option<&'a [f64]>,
}

/// An error plot: one panel per axis, outage windows shaded.
#[derive(Debug, Clone, Copy)]
pub struct ErrorPlot<'a> {
    /// Title, e.g. `"position error"`.
    pub title: &'a str,
    /// Unit of the errors, e.g. `"m"`.
    pub unit: &'a str,
    /// Times \[s\] (GPS seconds of week or any other time scale).
    pub time: &'a [f64],
    /// The axes.
    pub axes: &'a [AxisError<'a>],
    /// GNSS outage windows `[start, end)` in the same time scale.
    pub outages: &'a [(f64, f64)],
}

/// The SVG of an error plot: per axis, the error (line), the ±3σ envelope (shaded band
/// with its edges) and the outage windows.
pub fn error_svg(plot: &ErrorPlot<'_>) -> Result<String, PlotError> {
    let title = plot.title;
    for axis in plot.axes {
        check_length(title, axis.label, plot.time.len(), axis.error)?;
        if let Some(sigma) = axis.sigma {
            check_length(
                title,
                &format!("{} sigma", axis.label),
                plot.time.len(),
                sigma,
            )?;
        }
    }
    if plot.axes.is_empty() {
        return Err(PlotError::Empty {
            plot: title.to_string(),
        });
    }
    let (t0, time_caption) = time_axis(plot.time);
    let shifted: Vec<f64> = plot.time.iter().map(|t| t - t0).collect();
    let (first, last) = time_span(&shifted).ok_or_else(|| PlotError::Empty {
        plot: title.to_string(),
    })?;
    let mut svg = String::new();
    {
        let height = 260 * plot.axes.len() as u32 + 40;
        let root = canvas(&mut svg, (900, height), title)?;
        let root = root
            .titled(title, ("sans-serif", 20))
            .map_err(drawing(title))?;
        let panels = root.split_evenly((plot.axes.len(), 1));
        for (i, (axis, area)) in plot.axes.iter().zip(panels.iter()).enumerate() {
            let line = decimate(&shifted, axis.error, BUCKETS);
            let envelope = axis.sigma.map(|sigma| {
                let upper: Vec<f64> = sigma.iter().map(|s| 3.0 * s).collect();
                let lower: Vec<f64> = sigma.iter().map(|s| -3.0 * s).collect();
                (
                    decimate(&shifted, &upper, BUCKETS),
                    decimate(&shifted, &lower, BUCKETS),
                )
            });
            let mut all = vec![line.as_slice()];
            if let Some((u, l)) = &envelope {
                all.push(u);
                all.push(l);
            }
            let range = value_range(all).ok_or_else(|| PlotError::Empty {
                plot: format!("{title} / {}", axis.label),
            })?;
            let mut chart = ChartBuilder::on(area)
                .margin(8)
                .x_label_area_size(36)
                .y_label_area_size(70)
                .build_cartesian_2d(first..last, range.0..range.1)
                .map_err(drawing(title))?;
            chart
                .configure_mesh()
                .x_desc(time_caption.as_str())
                .y_desc(format!("{} [{}]", axis.label, plot.unit))
                .light_line_style(WHITE)
                .draw()
                .map_err(drawing(title))?;
            shade_outages(&mut chart, plot.outages, t0, range, title)?;
            let c = colour(i);
            if let Some((upper, lower)) = &envelope {
                let band: Vec<(f64, f64)> =
                    upper.iter().chain(lower.iter().rev()).copied().collect();
                chart
                    .draw_series(std::iter::once(Polygon::new(band, c.mix(0.15).filled())))
                    .map_err(drawing(title))?;
                for edge in [upper, lower] {
                    chart
                        .draw_series(LineSeries::new(
                            edge.iter().copied(),
                            c.mix(0.6).stroke_width(1),
                        ))
                        .map_err(drawing(title))?;
                }
                chart
                    .draw_series(std::iter::empty::<Circle<(f64, f64), u32>>())
                    .map_err(drawing(title))?
                    .label("±3σ")
                    .legend(move |(x, y)| {
                        Rectangle::new([(x, y - 4), (x + 20, y + 4)], c.mix(0.3).filled())
                    });
            }
            chart
                .draw_series(LineSeries::new(line.iter().copied(), c.stroke_width(1)))
                .map_err(drawing(title))?
                .label(format!("{} error", axis.label))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                });
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .draw()
                .map_err(drawing(title))?;
        }
        root.present().map_err(drawing(title))?;
    }
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::test_support::{count, parse, text_nodes};

    fn series() -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let t: Vec<f64> = (0..20_000).map(|i| 243_000.0 + i as f64 * 0.01).collect();
        let e: Vec<f64> = t.iter().map(|t| (t * 0.3).sin()).collect();
        let s: Vec<f64> = t.iter().map(|t| 0.5 + 0.1 * (t * 0.01).cos()).collect();
        (t, e, s)
    }

    #[test]
    fn panels_envelopes_and_outages_are_in_the_svg() {
        let (t, e, s) = series();
        let axes = [
            AxisError {
                label: "north",
                error: &e,
                sigma: Some(&s),
            },
            AxisError {
                label: "east",
                error: &e,
                sigma: Some(&s),
            },
            AxisError {
                label: "down",
                error: &e,
                sigma: None,
            },
        ];
        let outages = [(243_020.0, 243_035.0), (243_065.0, 243_080.0)];
        let svg = error_svg(&ErrorPlot {
            title: "position error",
            unit: "m",
            time: &t,
            axes: &axes,
            outages: &outages,
        })
        .unwrap();
        let doc = parse(&svg);
        let texts = text_nodes(&doc);
        for label in [
            "position error",
            "north error",
            "east error",
            "down error",
            "±3σ",
            "north [m]",
        ] {
            assert!(
                texts.iter().any(|x| x == label),
                "{label} missing: {texts:?}"
            );
        }
        // one band polygon per axis with sigma; error line + 2 edges, + 1 error line
        assert_eq!(count(&doc, "polygon"), 2);
        assert!(count(&doc, "polyline") > 2 * 3);
        // the outage fill appears once per window and panel
        let fill = "#FFE0B2";
        let shaded = doc
            .descendants()
            .filter(|n| {
                n.has_tag_name("rect")
                    && n.attribute("fill")
                        .is_some_and(|f| f.eq_ignore_ascii_case(fill))
            })
            .count();
        assert_eq!(shaded, outages.len() * axes.len());
    }

    #[test]
    fn a_short_series_is_refused_with_its_name() {
        let (t, e, s) = series();
        let axes = [AxisError {
            label: "up",
            error: &e[..10],
            sigma: Some(&s),
        }];
        let err = error_svg(&ErrorPlot {
            title: "velocity error",
            unit: "m/s",
            time: &t,
            axes: &axes,
            outages: &[],
        })
        .unwrap_err();
        assert_eq!(
            err.to_string(),
            "plot `velocity error`: up has 10 values, expected 20000"
        );
        let nan = vec![f64::NAN; t.len()];
        let axes = [AxisError {
            label: "up",
            error: &nan,
            sigma: None,
        }];
        let err = error_svg(&ErrorPlot {
            title: "v",
            unit: "m/s",
            time: &t,
            axes: &axes,
            outages: &[],
        })
        .unwrap_err();
        assert!(matches!(err, PlotError::Empty { .. }), "{err}");
    }
}
