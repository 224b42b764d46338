//! Colour maps of a field over a plane: filled rectangles coloured by a scale, a colour bar,
//! isolines and overlaid curves, text in the embedded font. Scales are perceptually ordered:
//! viridis for a magnitude (the manometry map), a blue–white–red diverging scale symmetric
//! about 0 for a signed field (`u_z`, `p`).

use super::chart::{draw_legend, finite_bounds, padded_range, titled_png, Series};
use super::font::FONT;
use anyhow::{bail, Result};
use plotters::prelude::*;
use std::path::Path;

/// How values map to colours.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Scale {
    /// Viridis over `[lo, hi]`.
    Viridis { lo: f64, hi: f64 },
    /// Blue (−m) – white (0) – red (+m).
    Diverging { m: f64 },
}

impl Scale {
    /// The diverging scale of `values` (symmetric, the largest magnitude); an error on a
    /// non-finite value.
    pub fn diverging(values: impl IntoIterator<Item = f64>, what: &str) -> Result<Scale> {
        let mut m: f64 = 0.0;
        for v in values {
            if !v.is_finite() {
                bail!("{what}: a value is {v}");
            }
            m = m.max(v.abs());
        }
        Ok(Scale::Diverging {
            m: if m > 0.0 { m } else { 1.0 },
        })
    }
    /// `(lo, hi)`.
    pub fn range(&self) -> (f64, f64) {
        match *self {
            Scale::Viridis { lo, hi } => (lo, hi),
            Scale::Diverging { m } => (-m, m),
        }
    }
    /// The colour of `v` (clamped to the range).
    pub fn color(&self, v: f64) -> RGBColor {
        let (lo, hi) = self.range();
        let s = ((v - lo) / (hi - lo)).clamp(0.0, 1.0);
        match self {
            Scale::Viridis { .. } => ViridisRGB::get_color_normalized(s, 0.0, 1.0),
            Scale::Diverging { .. } => {
                // blue (59, 76, 192) – white – red (180, 4, 38), linear in each half
                let (a, b) = if s < 0.5 {
                    ((59.0, 76.0, 192.0), (247.0, 247.0, 247.0))
                } else {
                    ((247.0, 247.0, 247.0), (180.0, 4.0, 38.0))
                };
                let w = if s < 0.5 { 2.0 * s } else { 2.0 * s - 1.0 };
                let mix = |x: f64, y: f64| (x + w * (y - x)).round() as u8;
                RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
            }
        }
    }
}

/// A rectangle `[x0, x1] x [y0, y1]` with its value.
#[derive(Clone, Copy, Debug)]
pub struct Rect {
    pub x: [f64; 2],
    pub y: [f64; 2],
    pub value: f64,
}

/// An isoline to draw: its name, segments and colour.
#[derive(Clone, Debug)]
pub struct Isoline {
    pub name: String,
    pub segments: Vec<[(f64, f64); 2]>,
    pub color: RGBColor,
}

/// One map panel.
#[derive(Clone, Debug)]
pub struct MapPanel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    /// The colour bar's label.
    pub value_label: String,
    pub rects: Vec<Rect>,
    pub scale: Scale,
    pub isolines: Vec<Isoline>,
    /// Curves drawn over the map.
    pub overlay: Vec<Series>,
}

/// Draws `panels` side by side into the PNG `path` of `size` pixels (atomically, as
/// [`super::chart::panels_png`]); a NaN value of a rectangle is an error.
pub fn maps_png(path: &Path, title: &str, panels: &[MapPanel], size: (u32, u32)) -> Result<()> {
    let mut ranges = Vec::new();
    for p in panels {
        let what = format!("{}: {}", path.display(), p.title);
        padded_range(p.rects.iter().map(|r| r.value), &what)?;
        let x = bounds(p.rects.iter().flat_map(|r| r.x), &what)?;
        let y = bounds(p.rects.iter().flat_map(|r| r.y), &what)?;
        ranges.push((x, y));
    }
    titled_png(path, size, title, |root| {
        let areas = root.split_evenly((1, panels.len()));
        for ((p, area), (x, y)) in panels.iter().zip(&areas).zip(&ranges) {
            let (main, bar) = area.split_horizontally(area.dim_in_pixel().0.saturating_sub(140));
            let mut chart = ChartBuilder::on(&main)
                .caption(&p.title, (FONT, 16))
                .margin(8)
                .x_label_area_size(38)
                .y_label_area_size(56)
                .build_cartesian_2d(x.0..x.1, y.0..y.1)?;
            chart
                .configure_mesh()
                .disable_mesh()
                .x_desc(p.x_label.as_str())
                .y_desc(p.y_label.as_str())
                .label_style((FONT, 13))
                .draw()?;
            chart.draw_series(p.rects.iter().map(|r| {
                Rectangle::new(
                    [(r.x[0], r.y[0]), (r.x[1], r.y[1])],
                    p.scale.color(r.value).filled(),
                )
            }))?;
            for iso in &p.isolines {
                let c = iso.color;
                chart
                    .draw_series(
                        iso.segments
                            .iter()
                            .map(|s| PathElement::new(s.to_vec(), c.stroke_width(2))),
                    )?
                    .label(iso.name.as_str())
                    .legend(move |(a, b)| {
                        PathElement::new([(a, b), (a + 18, b)], c.stroke_width(2))
                    });
            }
            for s in &p.overlay {
                let c = s.color;
                let drawn = chart
                    .draw_series(LineSeries::new(s.points.iter().copied(), c.stroke_width(2)))?;
                if !s.name.is_empty() {
                    drawn.label(s.name.as_str()).legend(move |(a, b)| {
                        PathElement::new([(a, b), (a + 18, b)], c.stroke_width(2))
                    });
                }
            }
            if !p.isolines.is_empty() || !p.overlay.is_empty() {
                draw_legend(&mut chart)?;
            }
            colour_bar(&bar, &p.scale, &p.value_label)?;
        }
        Ok(())
    })
}

/// The extent of `xs` (an error when not finite, empty or of zero length).
fn bounds(xs: impl IntoIterator<Item = f64>, what: &str) -> Result<(f64, f64)> {
    let (lo, hi) = finite_bounds(xs, what)?;
    if lo >= hi {
        bail!("{what}: an empty extent");
    }
    Ok((lo, hi))
}

/// A vertical colour bar of `scale` labelled `label`.
fn colour_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    scale: &Scale,
    label: &str,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let (lo, hi) = scale.range();
    let mut chart = ChartBuilder::on(area)
        .margin_top(40)
        .margin_bottom(46)
        .margin_left(6)
        .margin_right(24)
        .y_label_area_size(72)
        .build_cartesian_2d(0.0..1.0, lo..hi)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc(label)
        .label_style((FONT, 12))
        .draw()?;
    let n = 128;
    chart.draw_series((0..n).map(|i| {
        let (a, b) = (
            lo + (hi - lo) * i as f64 / n as f64,
            lo + (hi - lo) * (i + 1) as f64 / n as f64,
        );
        Rectangle::new([(0.0, a), (1.0, b)], scale.color(0.5 * (a + b)).filled())
    }))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_scales_are_ordered_and_the_diverging_one_is_white_at_zero() {
        let d = Scale::diverging([-3.0, 1.0], "t").unwrap();
        assert_eq!(d.color(0.0), RGBColor(247, 247, 247));
        assert_eq!(d.color(-3.0), RGBColor(59, 76, 192));
        assert_eq!(d.color(9.0), RGBColor(180, 4, 38));
        assert!(Scale::diverging([f64::NAN], "t").is_err());
        // viridis gets lighter from low to high (its defining property)
        let v = Scale::Viridis { lo: 0.0, hi: 1.0 };
        let luma = |c: RGBColor| 0.299 * c.0 as f64 + 0.587 * c.1 as f64 + 0.114 * c.2 as f64;
        let l: Vec<f64> = (0..=10).map(|i| luma(v.color(i as f64 / 10.0))).collect();
        assert!(l.windows(2).all(|w| w[1] > w[0]), "{l:?}");
    }
}
