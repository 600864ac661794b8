//! Line charts as SVG, drawn with plotters' SVG backend (text is emitted as
//! `<text>` elements, so no font files are needed).
//!
//! One chart kind only: several series of `(x, y)` points on linear axes,
//! each solid or dotted, coloured from a fixed palette, with a legend.

use plotters::element::DashedPathElement;
use plotters::prelude::*;
use std::path::Path;

/// An error while drawing.
pub type PlotError = Box<dyn std::error::Error + Send + Sync>;

/// Matplotlib's first colours (blue, orange, green, red, purple, brown): the
/// paper's Fig. 3 draws the smaller population blue and the larger orange.
pub const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

/// One line of a chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    /// Index into [`PALETTE`] (wraps around).
    pub colour: usize,
    pub dotted: bool,
}

/// A chart: a title, axis labels and its series.
#[derive(Debug, Clone, PartialEq)]
pub struct Chart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    /// Pixels.
    pub size: (u32, u32),
}

impl Chart {
    pub fn new(title: &str, x_label: &str, y_label: &str) -> Chart {
        Chart {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            series: Vec::new(),
            size: (800, 500),
        }
    }

    /// The x and y ranges that hold every finite point, starting at 0 on y.
    fn ranges(&self) -> (std::ops::Range<f64>, std::ops::Range<f64>) {
        let finite = || {
            self.series
                .iter()
                .flat_map(|s| s.points.iter())
                .filter(|(x, y)| x.is_finite() && y.is_finite())
        };
        let x_min = finite().map(|p| p.0).fold(f64::INFINITY, f64::min);
        let x_max = finite().map(|p| p.0).fold(f64::NEG_INFINITY, f64::max);
        let y_max = finite().map(|p| p.1).fold(0.0, f64::max);
        let x = if x_min < x_max {
            x_min..x_max
        } else if x_min.is_finite() {
            x_min - 1.0..x_min + 1.0
        } else {
            0.0..1.0
        };
        let y_top = if y_max > 0.0 {
            (y_max * 1.1).ceil()
        } else {
            1.0
        };
        (x, 0.0..y_top)
    }

    /// Draws the chart into SVG text.
    pub fn render(&self) -> Result<String, PlotError> {
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, self.size).into_drawing_area();
            self.draw(&root)?;
            root.present()?;
        }
        Ok(svg)
    }

    /// Draws the chart into an SVG file.
    pub fn write(&self, path: &Path) -> Result<(), PlotError> {
        let svg = self.render()?;
        std::fs::write(path, svg).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        Ok(())
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, plotters::coord::Shift>,
    ) -> Result<(), PlotError>
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE)?;
        let (x_range, y_range) = self.ranges();
        let y_top = y_range.end;
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(55)
            .build_cartesian_2d(x_range, y_range)?;
        chart
            .configure_mesh()
            .x_label_formatter(&|x| format!("{x:.0}"))
            .y_label_formatter(&|y| {
                if y_top >= 5.0 {
                    format!("{y:.0}")
                } else {
                    format!("{y:.1}")
                }
            })
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .axis_desc_style(("sans-serif", 16))
            .label_style(("sans-serif", 13))
            .light_line_style(WHITE.mix(0.0))
            .bold_line_style(BLACK.mix(0.08))
            .draw()?;
        for series in &self.series {
            let colour = PALETTE
                .get(series.colour % PALETTE.len())
                .copied()
                .unwrap_or(BLACK);
            let style = colour.stroke_width(2);
            let points: Vec<(f64, f64)> = series
                .points
                .iter()
                .copied()
                .filter(|(x, y)| x.is_finite() && y.is_finite())
                .collect();
            let annotation = if series.dotted {
                chart.draw_series(DashedLineSeries::new(points, 2, 5, style))?
            } else {
                chart.draw_series(LineSeries::new(points, style))?
            };
            let dotted = series.dotted;
            annotation.label(&series.label).legend(move |(x, y)| {
                let ends = vec![(x, y), (x + 24, y)];
                let element: DynElement<'static, DB, (i32, i32)> = if dotted {
                    DashedPathElement::new(ends, 2, 5, style).into_dyn()
                } else {
                    PathElement::new(ends, style).into_dyn()
                };
                element
            });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK.mix(0.4))
            .label_font(("sans-serif", 14))
            .draw()?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn chart() -> Chart {
        let mut chart = Chart::new("A title", "iteration", "mean h_abs");
        for (i, dotted) in [(0, true), (0, false), (1, true), (1, false)] {
            chart.series.push(Series {
                label: format!("series {i} {dotted}"),
                points: (1..=10)
                    .map(|x| (f64::from(x), 10.0 / f64::from(x) + i as f64))
                    .collect(),
                colour: i,
                dotted,
            });
        }
        chart
    }

    #[test]
    fn svg_has_title_axis_labels_and_legend_text() -> Result<(), PlotError> {
        let svg = chart().render()?;
        assert!(svg.starts_with("<svg"), "{}", &svg[..svg.len().min(80)]);
        for text in [
            "A title",
            "iteration",
            "mean h_abs",
            "series 0 true",
            "series 1 false",
        ] {
            assert!(svg.contains(text), "missing {text}");
        }
        assert!(svg.contains("<text"));
        Ok(())
    }

    #[test]
    fn empty_and_non_finite_series_still_render() -> Result<(), PlotError> {
        let mut chart = Chart::new("empty", "x", "y");
        chart.render()?;
        chart.series.push(Series {
            label: "nan".into(),
            points: vec![(1.0, f64::NAN)],
            colour: 9,
            dotted: true,
        });
        chart.render()?;
        Ok(())
    }
}
