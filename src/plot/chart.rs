//! Line charts: panels of curves stacked in one PNG, text in the embedded font
//! ([`super::font`]). A curve with a NaN or infinite value is an error naming the curve and
//! the plot (a figure never silently drops a bad value); marker lines at a NaN position are
//! left out (a bolus that has left the tube has no tail).

use super::font::{ensure_font, FONT};
use anyhow::{bail, Result};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// One curve.
#[derive(Clone, Debug)]
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
    pub color: RGBColor,
    /// Dashed (the second run of an overlay).
    pub dashed: bool,
}

/// A vertical marker line at `x`.
#[derive(Clone, Debug)]
pub struct Marker {
    pub name: String,
    pub x: f64,
    pub color: RGBColor,
}

/// One panel of a chart.
#[derive(Clone, Debug, Default)]
pub struct Panel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    pub markers: Vec<Marker>,
    /// The x range (else the curves').
    pub x_range: Option<(f64, f64)>,
}

/// Distinct line colours (Okabe–Ito, readable by colour-blind readers).
pub const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 0, 0),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 158, 115),
    RGBColor(213, 94, 0),
    RGBColor(0, 114, 178),
    RGBColor(204, 121, 167),
    RGBColor(120, 120, 120),
];

/// The smallest and largest of `xs`; an error naming `what` on a non-finite value or none.
pub fn finite_bounds(xs: impl IntoIterator<Item = f64>, what: &str) -> Result<(f64, f64)> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for x in xs {
        if !x.is_finite() {
            bail!("{what}: a value is {x}");
        }
        lo = lo.min(x);
        hi = hi.max(x);
    }
    if lo > hi {
        bail!("{what}: no values");
    }
    Ok((lo, hi))
}

/// The range of `xs` widened by 5 % (1 either side when flat); an error on a non-finite value.
pub fn padded_range(xs: impl IntoIterator<Item = f64>, what: &str) -> Result<(f64, f64)> {
    let (lo, hi) = finite_bounds(xs, what)?;
    let pad = if hi > lo { 0.05 * (hi - lo) } else { 1.0 };
    Ok((lo - pad, hi + pad))
}

/// The chart's legend: its curves' labels in the upper right, on a translucent white box.
pub(super) fn draw_legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font((FONT, 12))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}

/// `(lo, hi)` with a quarter more on the right, where the legend goes.
fn legend_room((lo, hi): (f64, f64)) -> (f64, f64) {
    (lo, hi + 0.25 * (hi - lo))
}

/// Renders the PNG `path` of `size` pixels atomically: a white page titled `title` (the
/// embedded font) drawn on by `draw`, written to a sibling `.partial.png` and renamed over
/// `path`, so a reader never sees half a plot.
pub(super) fn titled_png(
    path: &Path,
    size: (u32, u32),
    title: &str,
    draw: impl FnOnce(&DrawingArea<BitMapBackend<'_>, Shift>) -> Result<()>,
) -> Result<()> {
    ensure_font();
    let tmp = path.with_extension("partial.png");
    {
        let root = BitMapBackend::new(&tmp, size).into_drawing_area();
        root.fill(&WHITE)?;
        let root = root.titled(title, (FONT, 22))?;
        draw(&root)?;
        root.present()?;
    }
    std::fs::rename(&tmp, path)?;
    Ok(())
}

/// Draws `panels` stacked top to bottom into the PNG `path` of `size` pixels, written
/// atomically (a sibling `.partial.png` renamed over it).
pub fn panels_png(path: &Path, title: &str, panels: &[Panel], size: (u32, u32)) -> Result<()> {
    let what = |p: &Panel, s: &Series| format!("{}: {} / {}", path.display(), p.title, s.name);
    let mut ranges = Vec::new();
    for p in panels {
        // the curves' x range, widened on the right for the legend
        let x = match p.x_range {
            Some(r) => r,
            None => legend_room(padded_range(
                p.series.iter().flat_map(|s| s.points.iter().map(|q| q.0)),
                &format!("{}: {} (x)", path.display(), p.title),
            )?),
        };
        for s in &p.series {
            padded_range(s.points.iter().map(|q| q.1), &what(p, s))?;
        }
        let y = padded_range(
            p.series.iter().flat_map(|s| s.points.iter().map(|q| q.1)),
            &format!("{}: {}", path.display(), p.title),
        )?;
        ranges.push((x, y));
    }
    titled_png(path, size, title, |root| {
        let areas = root.split_evenly((panels.len(), 1));
        for ((p, area), (x, y)) in panels.iter().zip(&areas).zip(&ranges) {
            let mut chart = ChartBuilder::on(area)
                .caption(&p.title, (FONT, 16))
                .margin(8)
                .x_label_area_size(38)
                .y_label_area_size(64)
                .build_cartesian_2d(x.0..x.1, y.0..y.1)?;
            chart
                .configure_mesh()
                .x_desc(p.x_label.as_str())
                .y_desc(p.y_label.as_str())
                .label_style((FONT, 13))
                .light_line_style(RGBColor(235, 235, 235))
                .draw()?;
            for m in p.markers.iter().filter(|m| m.x.is_finite()) {
                let c = m.color;
                let drawn = chart.draw_series(DashedLineSeries::new(
                    [(m.x, y.0), (m.x, y.1)],
                    6,
                    4,
                    c.stroke_width(1),
                ))?;
                if !m.name.is_empty() {
                    drawn
                        .label(m.name.as_str())
                        .legend(move |(a, b)| PathElement::new([(a, b), (a + 18, b)], c));
                }
            }
            for s in &p.series {
                let c = s.color;
                let style = c.stroke_width(2);
                let drawn = if s.dashed {
                    chart.draw_series(DashedLineSeries::new(
                        s.points.iter().copied(),
                        8,
                        5,
                        style,
                    ))?
                } else {
                    chart.draw_series(LineSeries::new(s.points.iter().copied(), style))?
                };
                if !s.name.is_empty() {
                    drawn.label(s.name.as_str()).legend(move |(a, b)| {
                        PathElement::new([(a, b), (a + 18, b)], c.stroke_width(2))
                    });
                }
            }
            draw_legend(&mut chart)?;
        }
        Ok(())
    })
}
