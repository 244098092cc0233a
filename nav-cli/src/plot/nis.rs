//! The normalized innovation squared of the aiding updates with its χ² acceptance band.
//!
//! For a consistent filter the NIS `νᵀ S⁻¹ ν` of an `m`-dimensional update is χ²(m)
//! distributed (Bar-Shalom, Li & Kirubarajan, *Estimation with Applications to Tracking and
//! Navigation*, §5.4.2), so a fraction `p` of the epochs falls inside
//! `[χ²_m((1−p)/2), χ²_m((1+p)/2)]`.

use super::frame::{BUCKETS, canvas, colour, drawing, shade_outages, time_axis, time_span};
use super::{PlotError, check_length, decimate};
use estimation_core::filter::chi_square_quantile;
use plotters::prelude::*;

/// An NIS plot.
#[derive(Debug, Clone, Copy)]
pub struct NisPlot<'a> {
    /// Title, e.g. `"GNSS position NIS"`.
    pub title: &'a str,
    /// Times of the updates \[s\].
    pub time: &'a [f64],
    /// The NIS of each update.
    pub nis: &'a [f64],
    /// Dimension of each update (the χ² degrees of freedom).
    pub dof: usize,
    /// Two-sided probability of the band, e.g. 0.95.
    pub probability: f64,
    /// GNSS outage windows `[start, end)`.
    pub outages: &'a [(f64, f64)],
}

/// The two-sided χ² band `[χ²_dof((1−p)/2), χ²_dof((1+p)/2)]`.
pub fn nis_band(dof: usize, probability: f64) -> Option<(f64, f64)> {
    if !(probability > 0.0 && probability < 1.0) {
        return None;
    }
    let low = chi_square_quantile(0.5 * (1.0 - probability), dof).ok()?;
    let high = chi_square_quantile(0.5 * (1.0 + probability), dof).ok()?;
    Some((low, high))
}

/// The SVG of an NIS plot: the NIS per update, the band shaded, its mean and the fraction
/// of updates inside the band in the legend. Values above the top of the axis (ten times
/// the band's upper edge) are drawn at the top.
pub fn nis_svg(plot: &NisPlot<'_>) -> Result<String, PlotError> {
    let title = plot.title;
    check_length(title, "NIS", plot.time.len(), plot.nis)?;
    let (low, high) =
        nis_band(plot.dof, plot.probability).ok_or_else(|| PlotError::InvalidParameter {
            plot: title.to_string(),
            what: "χ² band",
            reason: format!(
                "needs dof > 0 and 0 < probability < 1 (dof {}, probability {})",
                plot.dof, plot.probability
            ),
        })?;
    let finite: Vec<f64> = plot.nis.iter().copied().filter(|v| v.is_finite()).collect();
    if finite.is_empty() {
        return Err(PlotError::Empty {
            plot: title.to_string(),
        });
    }
    let mean = finite.iter().sum::<f64>() / finite.len() as f64;
    let inside =
        finite.iter().filter(|v| (low..=high).contains(*v)).count() as f64 / finite.len() as f64;
    let top = finite
        .iter()
        .copied()
        .fold(2.0 * high, f64::max)
        .min(10.0 * high);
    let (t0, time_caption) = time_axis(plot.time);
    let shifted: Vec<f64> = plot.time.iter().map(|t| t - t0).collect();
    let clipped: Vec<f64> = plot.nis.iter().map(|v| v.min(top)).collect();
    let points = decimate(&shifted, &clipped, BUCKETS);
    let (first, last) = time_span(&shifted).ok_or_else(|| PlotError::Empty {
        plot: title.to_string(),
    })?;
    let mut svg = String::new();
    {
        let root = canvas(&mut svg, (900, 360), title)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 20))
            .margin(8)
            .x_label_area_size(36)
            .y_label_area_size(60)
            .build_cartesian_2d(first..last, 0.0..top * 1.02)
            .map_err(drawing(title))?;
        chart
            .configure_mesh()
            .x_desc(time_caption.as_str())
            .y_desc(format!("NIS (χ², {} dof)", plot.dof))
            .light_line_style(WHITE)
            .draw()
            .map_err(drawing(title))?;
        shade_outages(&mut chart, plot.outages, t0, (0.0, top * 1.02), title)?;
        let band = RGBColor(0, 158, 115);
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(first, low), (last, high)],
                band.mix(0.2).filled(),
            )))
            .map_err(drawing(title))?
            .label(format!(
                "{:.0} % band [{low:.2}, {high:.2}]: {:.1} % inside",
                100.0 * plot.probability,
                100.0 * inside
            ))
            .legend(move |(x, y)| {
                Rectangle::new([(x, y - 4), (x + 20, y + 4)], band.mix(0.4).filled())
            });
        let c = colour(0);
        chart
            .draw_series(LineSeries::new(points.iter().copied(), c.stroke_width(1)))
            .map_err(drawing(title))?
            .label(format!("NIS (mean {mean:.2}, expected {})", plot.dof))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::test_support::{parse, text_nodes};

    #[test]
    fn band_is_the_two_sided_chi_square_interval() {
        // χ²(3): 2.5 % and 97.5 % points 0.2158, 9.3484 (Abramowitz & Stegun, table 26.8)
        let (low, high) = nis_band(3, 0.95).unwrap();
        assert!((low - 0.215_795).abs() < 1e-4, "{low}");
        assert!((high - 9.348_404).abs() < 1e-4, "{high}");
        assert!(nis_band(0, 0.95).is_none());
        assert!(nis_band(3, 1.0).is_none());
    }

    #[test]
    fn nis_svg_has_the_series_the_band_and_its_statistics() {
        let t: Vec<f64> = (0..2000).map(|i| 1000.0 + 0.25 * i as f64).collect();
        // alternating 1 and 5: mean 3 = dof, every value inside the 95 % band of χ²(3)
        let nis: Vec<f64> = (0..2000)
            .map(|i| if i % 2 == 0 { 1.0 } else { 5.0 })
            .collect();
        let svg = nis_svg(&NisPlot {
            title: "GNSS NIS",
            time: &t,
            nis: &nis,
            dof: 3,
            probability: 0.95,
            outages: &[(1100.0, 1115.0)],
        })
        .unwrap();
        let doc = parse(&svg);
        let texts = text_nodes(&doc);
        assert!(texts.iter().any(|x| x == "GNSS NIS"), "{texts:?}");
        assert!(
            texts.iter().any(|x| x == "NIS (mean 3.00, expected 3)"),
            "{texts:?}"
        );
        assert!(
            texts
                .iter()
                .any(|x| x == "95 % band [0.22, 9.35]: 100.0 % inside"),
            "{texts:?}"
        );
        let err = nis_svg(&NisPlot {
            title: "x",
            time: &t,
            nis: &nis,
            dof: 0,
            probability: 0.95,
            outages: &[],
        })
        .unwrap_err();
        assert!(matches!(err, PlotError::InvalidParameter { .. }), "{err}");
    }
}
