//! The phase map of a sweep ([`PhaseMap`]), to PNG or SVG: one filled rectangle per run over
//! the two coordinates, drawn in the runs' order; beside it the legend of the categories (the
//! Tableau 10 `PALETTE`, in the categories' order) or the colour bar of a numeric column
//! (viridis over the values' range, the largest value at viridis(1)), each cell's value written
//! in it (up to `MAX_LABELLED` cells). A run without a value is light grey, crossed, with the
//! legend entry "none".

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::phase_map::{Cell, PhaseMap, Scale, Shade};
use crate::io::colormap::{Colormap, LEVELS};
use crate::io::plot::chart::{axes, colour, colour_bar, render, Coordinate, DrawResult};
use crate::io::plot::{draw_png, draw_svg, register_font, PlotError, PlotFormat, FAMILY, PALETTE};

/// Pixel size of a phase map.
const SIZE: (u32, u32) = (1100, 850);
/// Width of the legend or colour bar beside the map, pixels.
const SIDE: u32 = 240;
/// The fill of a cell without a value.
pub const EMPTY: RGBColor = RGBColor(200, 200, 200);
/// The cross drawn over a cell without a value.
const EMPTY_CROSS: RGBColor = RGBColor(120, 120, 120);
/// Legend font size and line height, pixels.
const LEGEND_FONT: i32 = 20;
const LEGEND_LINE: i32 = 34;
/// The most cells whose values are written in them.
const MAX_LABELLED: usize = 100;

/// Draw `map` into `path` as `format`.
pub fn render_phase_map(map: &PhaseMap, path: &Path, format: PlotFormat) -> Result<(), PlotError> {
    render!(path, format, SIZE, draw, map)
}

/// The colour of category `k`.
pub fn category_colour(k: usize) -> RGBColor {
    PALETTE[k % PALETTE.len()]
}

/// The colour map of a numeric scale `(lo, hi)`: over the range, or one unit above a single
/// value (which then is viridis(0)).
fn colormap(lo: f64, hi: f64) -> Colormap {
    match (lo.is_finite(), hi > lo) {
        (true, true) => Colormap::new(lo, hi),
        (true, false) => Colormap::new(lo, lo + 1.0),
        (false, _) => Colormap::new(0.0, 1.0),
    }
}

fn draw<DB: DrawingBackend>(map: &PhaseMap, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let root = root.titled(&map.title, (FAMILY, 26))?;
    let (w, _) = root.dim_in_pixel();
    let (area, side) = root.split_horizontally(w.saturating_sub(SIDE));
    let bounds = |span: fn(&Cell) -> (f64, f64)| {
        map.cells
            .iter()
            .map(span)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), s| {
                (lo.min(s.0), hi.max(s.1))
            })
    };
    let (x, y) = (bounds(|c| c.x_span), bounds(|c| c.y_span));
    match map.log {
        (false, false) => cells(map, &area, x.0..x.1, y.0..y.1)?,
        (true, false) => cells(map, &area, (x.0..x.1).log_scale(), y.0..y.1)?,
        (false, true) => cells(map, &area, x.0..x.1, (y.0..y.1).log_scale())?,
        (true, true) => cells(map, &area, (x.0..x.1).log_scale(), (y.0..y.1).log_scale())?,
    }
    let empty = map.cells.iter().any(|c| c.shade == Shade::Empty);
    match &map.scale {
        Scale::Categories(names) => {
            let mut entries: Vec<(&str, RGBColor)> = names
                .iter()
                .enumerate()
                .map(|(k, n)| (n.as_str(), category_colour(k)))
                .collect();
            if empty {
                entries.push(("none", EMPTY));
            }
            legend(&side, 70, &map.colour, &entries)
        }
        Scale::Range(lo, hi) => {
            let (bar, rest) = side.split_vertically(side.dim_in_pixel().1.saturating_sub(90));
            colour_bar(&bar, &colormap(*lo, *hi), &map.colour, false)?;
            if empty {
                legend(&rest, 20, "", &[("none", EMPTY)])?;
            }
            Ok(())
        }
    }
}

/// The cells of `map` on a chart over `x` x `y` in `area`, in the runs' order; those without a
/// value crossed.
fn cells<DB: DrawingBackend>(
    map: &PhaseMap,
    area: &DrawingArea<DB, Shift>,
    x: impl Coordinate,
    y: impl Coordinate,
) -> DrawResult<DB> {
    let mut chart = axes(area, "", x, y, (&map.labels.0, &map.labels.1), Some(&tick))?;
    let numeric = match map.scale {
        Scale::Range(lo, hi) => Some(colormap(lo, hi)),
        Scale::Categories(_) => None,
    };
    let fill = |shade: &Shade| match (shade, &numeric) {
        (Shade::Category(k), _) => category_colour(*k),
        (Shade::Value(v), Some(m)) => colour(m, *v, false),
        _ => EMPTY,
    };
    chart.draw_series(map.cells.iter().map(|c| {
        Rectangle::new(
            [(c.x_span.0, c.y_span.0), (c.x_span.1, c.y_span.1)],
            fill(&c.shade).filled(),
        )
    }))?;
    if let (Some(m), true) = (&numeric, map.cells.len() <= MAX_LABELLED) {
        chart.draw_series(map.cells.iter().filter_map(|c| match c.shade {
            Shade::Value(v) => Some(value_label(m, c, v, map.log)),
            _ => None,
        }))?;
    }
    let empty = map.cells.iter().filter(|c| c.shade == Shade::Empty);
    let cross = EMPTY_CROSS.stroke_width(2);
    chart.draw_series(empty.flat_map(|c| {
        let ((x0, x1), (y0, y1)) = (c.x_span, c.y_span);
        [
            PathElement::new(vec![(x0, y0), (x1, y1)], cross),
            PathElement::new(vec![(x0, y1), (x1, y0)], cross),
        ]
    }))?;
    Ok(())
}

/// A tick label: the value to three significant digits, in exponent form below 0.01 or from
/// 10^5 on (`1e-5`, `0.0123`, `1.25`, `320`).
fn tick(v: &f64) -> String {
    let rounded: f64 = format!("{v:.2e}").parse().unwrap_or(*v);
    if rounded != 0.0 && !(1e-2..1e5).contains(&rounded.abs()) {
        format!("{rounded:e}")
    } else {
        format!("{rounded}")
    }
}

/// The value `v` of cell `c` written at its centre (the geometric centre on a logarithmic
/// axis), in black on the light half of the colour map and white on the dark half.
fn value_label(colours: &Colormap, c: &Cell, v: f64, log: (bool, bool)) -> Text<'static, (f64, f64), String> {
    let centre = |(a, b): (f64, f64), log: bool| if log { (a * b).sqrt() } else { 0.5 * (a + b) };
    let light = f64::from(colours.level(v)) >= 0.5 * (LEVELS - 1) as f64;
    let style = TextStyle::from((FAMILY, LEGEND_FONT).into_font())
        .color(if light { &BLACK } else { &WHITE })
        .pos(Pos::new(HPos::Center, VPos::Center));
    Text::new(
        format!("{v:.4}"),
        (centre(c.x_span, log.0), centre(c.y_span, log.1)),
        style,
    )
}

/// A legend in `area`, `top` pixels down: its `title`, then a swatch and a name per entry.
fn legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    mut top: i32,
    title: &str,
    entries: &[(&str, RGBColor)],
) -> DrawResult<DB> {
    let font = (FAMILY, LEGEND_FONT).into_font();
    let left = 16;
    if !title.is_empty() {
        area.draw(&Text::new(title.to_string(), (left, top), font.clone()))?;
        top += LEGEND_LINE;
    }
    for (name, rgb) in entries {
        area.draw(&Rectangle::new([(left, top), (left + 24, top + 24)], rgb.filled()))?;
        area.draw(&Rectangle::new(
            [(left, top), (left + 24, top + 24)],
            BLACK.stroke_width(1),
        ))?;
        area.draw(&Text::new(name.to_string(), (left + 34, top + 2), font.clone()))?;
        top += LEGEND_LINE;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_have_three_significant_digits() {
        let ticks: Vec<String> = [
            9.999_999_999_999_999e-6,
            1e-3,
            0.012_34,
            1.0,
            1.25,
            320.0,
            123_456.0,
            0.0,
        ]
        .iter()
        .map(tick)
        .collect();
        assert_eq!(ticks, ["1e-5", "1e-3", "0.0123", "1", "1.25", "320", "1.23e5", "0"]);
    }
}
