//! The horizontal track: east and north metres from a common origin, equal scales.

use super::frame::{BUCKETS, canvas, colour, drawing, value_range};
use super::{PlotError, check_length, decimate};
use plotters::prelude::*;

/// One track: east and north coordinates \[m\] of the same points.
#[derive(Debug, Clone, Copy)]
pub struct TrackLine<'a> {
    /// Legend label, e.g. `"reference (RTK fix)"`.
    pub label: &'a str,
    /// East \[m\] from the plot's origin.
    pub east: &'a [f64],
    /// North \[m\] from the plot's origin.
    pub north: &'a [f64],
}

/// Pixel size of the track plot's square plotting area.
const SIZE: u32 = 800;

/// The SVG of the tracks, the first drawn first (below the others). Both axes have the
/// same metres per pixel, so shapes are not distorted.
pub fn track_svg(title: &str, lines: &[TrackLine<'_>]) -> Result<String, PlotError> {
    let mut thinned = Vec::with_capacity(lines.len());
    for line in lines {
        check_length(
            title,
            &format!("{} north", line.label),
            line.east.len(),
            line.north,
        )?;
        // thin by index: the track is a curve, not a function of east
        let index: Vec<f64> = (0..line.east.len()).map(|i| i as f64).collect();
        let east = decimate(&index, line.east, BUCKETS * 2);
        let points: Vec<(f64, f64)> = east
            .iter()
            .map(|&(i, e)| (e, line.north[i as usize]))
            .filter(|p| p.1.is_finite())
            .collect();
        thinned.push(points);
    }
    let east: Vec<Vec<(f64, f64)>> = thinned
        .iter()
        .map(|p| p.iter().map(|&(e, _)| (0.0, e)).collect())
        .collect();
    let north: Vec<Vec<(f64, f64)>> = thinned
        .iter()
        .map(|p| p.iter().map(|&(_, n)| (0.0, n)).collect())
        .collect();
    let empty = || PlotError::Empty {
        plot: title.to_string(),
    };
    let (e0, e1) = value_range(east.iter().map(Vec::as_slice)).ok_or_else(empty)?;
    let (n0, n1) = value_range(north.iter().map(Vec::as_slice)).ok_or_else(empty)?;
    // equal scales: widen the shorter extent about its centre
    let half = 0.5 * (e1 - e0).max(n1 - n0);
    let (ec, nc) = (0.5 * (e0 + e1), 0.5 * (n0 + n1));
    let mut svg = String::new();
    {
        let root = canvas(&mut svg, (SIZE + 90, SIZE + 80), title)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 20))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(ec - half..ec + half, nc - half..nc + half)
            .map_err(drawing(title))?;
        chart
            .configure_mesh()
            .x_desc("east [m]")
            .y_desc("north [m]")
            .draw()
            .map_err(drawing(title))?;
        for (i, (line, points)) in lines.iter().zip(&thinned).enumerate() {
            let c = colour(i);
            let width = if i == 0 { 3 } else { 1 };
            chart
                .draw_series(LineSeries::new(
                    points.iter().copied(),
                    c.stroke_width(width),
                ))
                .map_err(drawing(title))?
                .label(line.label)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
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
    use crate::plot::test_support::{count, parse, text_nodes};

    #[test]
    fn both_tracks_and_their_labels_are_drawn() {
        let angle: Vec<f64> = (0..5000).map(|i| i as f64 * 1e-3).collect();
        let east: Vec<f64> = angle.iter().map(|a| 100.0 * a.cos()).collect();
        let north: Vec<f64> = angle.iter().map(|a| 100.0 * a.sin()).collect();
        let east2: Vec<f64> = east.iter().map(|e| e + 1.0).collect();
        let svg = track_svg(
            "track",
            &[
                TrackLine {
                    label: "reference",
                    east: &east,
                    north: &north,
                },
                TrackLine {
                    label: "solution",
                    east: &east2,
                    north: &north,
                },
            ],
        )
        .unwrap();
        let doc = parse(&svg);
        let texts = text_nodes(&doc);
        for label in ["track", "reference", "solution", "east [m]", "north [m]"] {
            assert!(texts.iter().any(|x| x == label), "{label}: {texts:?}");
        }
        // two data lines (every point kept: 5000 <= 2 x buckets) besides the legend and axes
        assert!(count(&doc, "polyline") >= 4);
        let mut lengths: Vec<usize> = doc
            .descendants()
            .filter(|n| n.has_tag_name("polyline"))
            .map(|n| {
                n.attribute("points")
                    .unwrap_or("")
                    .split_whitespace()
                    .count()
            })
            .collect();
        lengths.sort_unstable();
        assert_eq!(&lengths[lengths.len() - 2..], &[5000, 5000], "{lengths:?}");
    }

    #[test]
    fn mismatched_track_is_refused() {
        let err = track_svg(
            "t",
            &[TrackLine {
                label: "ref",
                east: &[0.0, 1.0],
                north: &[0.0],
            }],
        )
        .unwrap_err();
        assert_eq!(
            err.to_string(),
            "plot `t`: ref north has 1 values, expected 2"
        );
    }
}
