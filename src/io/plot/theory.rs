//! Plots of the linear theory's figures ([`crate::paper::theory`]), to PNG or SVG:
//! - the precursor: the field w(X1, X2) in the colour map (J0 rings or cosine stripes over
//!   [`PRECURSOR_WAVELENGTHS`] wavelengths) beside sigma(k) along the unstable direction, its
//!   neutral wavenumber and, with beta, its maximum marked;
//! - the landscape: one shaded contour panel of psi/mu over (lambda3, |grad lambda3|) per field,
//!   on one colour scale, the Hessian plane |grad lambda3| = 0 drawn and the homogeneous state marked;
//! - the threshold map: E_c as a heatmap over (lambda1, lambda2) with its contours, the diagonal of
//!   spots and the two regions of stripes labelled;
//! - the failure map: the failure field of an unconstrained film over (dead load, material
//!   parameter), the cells where snap-through comes first crossed, grey where there is no onset.
//!
//! Conventions: colours are viridis ([`Colormap`]); shaded contours are the colour map in
//! bands (`plot::chart::colour`).

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::chart::{chart, colour_bar, raster, render, Chart, DrawResult};
use super::{draw_png, draw_svg, register_font, PlotError, PlotFormat, FAMILY, PALETTE};
use crate::io::colormap::Colormap;
use crate::model::Mechanism;
use crate::model::{Direction, Shape};
use crate::paper::theory::{FailureMap, Landscape, PrecursorFigure, ThresholdMap, PRECURSOR_WAVELENGTHS};
use crate::paper::units::{field_in, load_in};

/// Cells per side of the precursor's field panel.
const FIELD_CELLS: usize = 160;
/// Samples of the dispersion curve.
const DISPERSION_POINTS: usize = 400;

/// The precursor figure: field panel, colour bar, dispersion panel.
pub fn render_precursor(figure: &PrecursorFigure, path: &Path, format: PlotFormat) -> Result<(), PlotError> {
    render!(path, format, (1700, 760), draw_precursor, figure)
}

fn draw_precursor<DB: DrawingBackend>(figure: &PrecursorFigure, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let root = root.titled(&figure.title, (FAMILY, 28))?;
    let (field_area, rest) = root.split_horizontally(760);
    let (bar_area, sigma_area) = rest.split_horizontally(130);
    draw_field(figure, &field_area, &bar_area)?;
    draw_dispersion(figure, &sigma_area)
}

fn draw_field<DB: DrawingBackend>(
    figure: &PrecursorFigure,
    area: &DrawingArea<DB, Shift>,
    bar: &DrawingArea<DB, Shift>,
) -> DrawResult<DB> {
    let p = &figure.precursor;
    let (Some((k, which)), Some(shape)) = (figure.shown_wavenumber(), p.shape) else {
        let mut c = chart(area, "no precursor", (-1.0, 1.0), (-1.0, 1.0), ("X1 / h", "X2 / h"))?;
        c.draw_series(std::iter::once(Text::new(
            "a1, a2 >= 0: every mode decays",
            (-0.6, 0.0),
            (FAMILY, 22).into_font(),
        )))?;
        return Ok(());
    };
    let half = 0.5 * PRECURSOR_WAVELENGTHS * std::f64::consts::TAU / k;
    let nodes: Vec<f64> = (0..FIELD_CELLS)
        .map(|i| -half + (i as f64 + 0.5) * 2.0 * half / FIELD_CELLS as f64)
        .collect();
    let formula = match (shape, p.direction) {
        (Shape::BesselJ0, _) => "w = J0(k ρ)",
        (Shape::Cosine, Direction::X2) => "w = cos(k X2)",
        (Shape::Cosine, _) => "w = cos(k X1)",
    };
    let caption = format!("precursor {formula}, k = {k:.4} ({which})");
    let mut c = chart(area, &caption, (-half, half), (-half, half), ("X1 / h", "X2 / h"))?;
    let map = Colormap::new(-1.0, 1.0);
    raster(
        &mut c,
        &nodes,
        &nodes,
        |i, j| shape.field(p.direction, k, nodes[i], nodes[j]),
        &map,
        false,
    )?;
    colour_bar(bar, &map, "w / C", false)
}

fn draw_dispersion<DB: DrawingBackend>(figure: &PrecursorFigure, area: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
    let p = &figure.precursor;
    let lin = p.linearisation();
    let points = figure.dispersion(DISPERSION_POINTS);
    let (lo, hi) = points.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), q| {
        (lo.min(q.1), hi.max(q.1))
    });
    let pad = 0.08 * (hi - lo).max(1e-9);
    let (lo, hi) = (lo.min(0.0) - pad, hi.max(0.0) + pad);
    let k_max = points.last().map_or(1.0, |q| q.0);
    let axis = match p.direction {
        Direction::X2 => "k along X2",
        Direction::X1 => "k along X1",
        Direction::Both => "|k| (any direction)",
    };
    let caption = format!("σ(k) = -(φ'' + 2a k² + 2β k⁴), β = {}", figure.beta);
    let mut c = chart(area, &caption, (0.0, k_max), (lo, hi), (axis, "growth rate σ"))?;
    c.draw_series(LineSeries::new([(0.0, 0.0), (k_max, 0.0)], RGBColor(120, 120, 120)))?;
    let style = PALETTE[0].stroke_width(3);
    c.draw_series(LineSeries::new(points, style))?
        .label("σ(k) along the unstable direction")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 28, y)], style));
    let mark = BLACK.stroke_width(2);
    // k_n is the zero of the beta = 0 curve: marked on that curve only
    if let Some(k_n) = p.neutral_wavenumber.filter(|&k| k <= k_max && figure.beta == 0.0) {
        let s = lin.sigma_along(figure.beta, k_n);
        c.draw_series(std::iter::once(Circle::new((k_n, s), 8, mark)))?
            .label(format!("neutral k_n = {k_n:.4}"))
            .legend(move |(x, y)| Circle::new((x + 14, y), 7, mark));
    }
    if let Some(f) = lin.fastest(figure.beta) {
        let red = PALETTE[3].stroke_width(3);
        c.draw_series(std::iter::once(Cross::new((f.wavenumber, f.growth_rate), 10, red)))?
            .label(format!("fastest k_f = {:.4}, σ = {:.4}", f.wavenumber, f.growth_rate))
            .legend(move |(x, y)| Cross::new((x + 14, y), 8, red));
    }
    // sigma rises to the right only for beta = 0 above E_c: the legend goes where the curve is not
    let corner = if figure.beta == 0.0 && lin.unstable_coefficient() < 0.0 {
        SeriesLabelPosition::UpperLeft
    } else {
        SeriesLabelPosition::LowerLeft
    };
    legend(&mut c, corner, 18)
}

/// The landscape: one panel per field, one colour bar.
pub fn render_landscape(landscape: &Landscape, path: &Path, format: PlotFormat) -> Result<(), PlotError> {
    let width = 560 * landscape.panels.len() as u32 + 140;
    render!(path, format, (width, 700), draw_landscape, landscape)
}

fn draw_landscape<DB: DrawingBackend>(landscape: &Landscape, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let root = root.titled(&landscape.title, (FAMILY, 26))?;
    let (w, _) = root.dim_in_pixel();
    let (panels, bar) = root.split_horizontally(w.saturating_sub(140));
    let (lo, hi) = landscape
        .panels
        .iter()
        .flat_map(|p| p.psi.iter())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    let map = Colormap::new(lo, if hi > lo { hi } else { lo + 1.0 });
    let (xs, gs) = (&landscape.lambda3, &landscape.grad);
    let x = (xs[0], xs[xs.len() - 1]);
    let g = (gs[0], gs[gs.len() - 1]);
    for (p, area) in landscape
        .panels
        .iter()
        .zip(panels.split_evenly((1, landscape.panels.len())))
    {
        let grad_label = match p.direction {
            Direction::X2 => "|∂λ3/∂X2|",
            Direction::X1 => "|∂λ3/∂X1|",
            Direction::Both => "|∇λ3|",
        };
        let side = if p.e > landscape.e_c { ">" } else { "≤" };
        let caption = format!("E = {} ({side} E_c = {:.4})", p.e, landscape.e_c);
        let mut c = chart(&area, &caption, x, g, ("λ3", grad_label))?;
        raster(&mut c, xs, gs, |i, j| p.psi[j * xs.len() + i], &map, true)?;
        let plane = RGBColor(214, 39, 40).stroke_width(5);
        c.draw_series(LineSeries::new([(x.0, g.0), (x.1, g.0)], plane))?
            .label("Hessian plane |∇λ3| = 0")
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 28, y)], plane));
        let dot = WHITE.stroke_width(3);
        c.draw_series(std::iter::once(Circle::new((p.lambda3_0, g.0), 9, dot)))?
            .label("homogeneous state λ3⁰")
            .legend(move |(x, y)| Circle::new((x + 14, y), 7, dot));
        legend(&mut c, SeriesLabelPosition::UpperRight, 16)?;
    }
    colour_bar(&bar, &map, "ψ / μ", true)
}

/// The threshold map: E_c heatmap, colour bar, regions labelled.
pub fn render_map(map: &ThresholdMap, path: &Path, format: PlotFormat) -> Result<(), PlotError> {
    render!(path, format, (1100, 900), draw_map, map)
}

fn draw_map<DB: DrawingBackend>(map: &ThresholdMap, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
    let values: Vec<f64> = map.points.iter().map(|p| field_in(map.units, p.e_c)).collect();
    let axes = (&map.lambda1[..], &map.lambda2[..]);
    heatmap(
        root,
        &map.title,
        axes,
        ("pre-stretch λ1", "pre-stretch λ2"),
        &values,
        if map.units.is_some() { "V_c (kV)" } else { "E_c" },
        |c| {
            let (l1, l2) = axes;
            let (x, y) = ((l1[0], l1[l1.len() - 1]), (l2[0], l2[l2.len() - 1]));
            // the diagonal lambda1 = lambda2 where it crosses the window
            let (d0, d1) = (x.0.max(y.0), x.1.min(y.1));
            let font = (FAMILY, 22).into_font().color(&WHITE);
            if d0 < d1 {
                let style = WHITE.stroke_width(4);
                c.draw_series(DashedLineSeries::new([(d0, d0), (d1, d1)], 14, 8, style))?;
                let t = d0 + 0.55 * (d1 - d0);
                c.draw_series(std::iter::once(Text::new(
                    "spots (λ1 = λ2, J0 rings)",
                    (t, t),
                    font.clone(),
                )))?;
            }
            for (direction, label) in [
                (Direction::X2, "stripes along X1 (λ1 > λ2)"),
                (Direction::X1, "stripes along X2 (λ2 > λ1)"),
            ] {
                let at: Vec<&_> = map.points.iter().filter(|p| p.direction == direction).collect();
                if at.is_empty() {
                    continue;
                }
                let n = at.len() as f64;
                let (cx, cy) = at
                    .iter()
                    .fold((0.0, 0.0), |(a, b), p| (a + p.lambda1 / n, b + p.lambda2 / n));
                c.draw_series(std::iter::once(Text::new(label, (cx, cy), font.clone())))?;
            }
            Ok(())
        },
    )
}

/// A titled heatmap of `values` (index j * xs.len() + i, NaN for none) over the nodes `axes`, in
/// banded colours over their finite range, with its colour bar, and `overlay` drawn on top.
fn heatmap<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    (xs, ys): (&[f64], &[f64]),
    labels: (&str, &str),
    values: &[f64],
    bar_label: &str,
    overlay: impl FnOnce(&mut Chart<'_, DB>) -> DrawResult<DB>,
) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let root = root.titled(title, (FAMILY, 24))?;
    let (w, _) = root.dim_in_pixel();
    let (area, bar) = root.split_horizontally(w.saturating_sub(140));
    let (lo, hi) = values
        .iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    let (lo, hi) = if lo < hi {
        (lo, hi)
    } else {
        (lo.min(0.0), lo.max(0.0) + 1.0)
    };
    let colours = Colormap::new(lo, hi);
    let x = (xs[0], xs[xs.len() - 1]);
    let y = (ys[0], ys[ys.len() - 1]);
    let mut c = chart(&area, "", x, y, labels)?;
    raster(&mut c, xs, ys, |i, j| values[j * xs.len() + i], &colours, true)?;
    overlay(&mut c)?;
    colour_bar(&bar, &colours, bar_label, true)
}

/// The failure map: heatmap of the failure field, snap-through cells crossed.
pub fn render_failure_map(map: &FailureMap, path: &Path, format: PlotFormat) -> Result<(), PlotError> {
    render!(path, format, (1100, 900), draw_failure_map, map)
}

fn draw_failure_map<DB: DrawingBackend>(map: &FailureMap, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
    let values: Vec<f64> = map
        .points
        .iter()
        .map(|p| p.e_failure().map_or(f64::NAN, |e| field_in(map.units, e)))
        .collect();
    let loads: Vec<f64> = map.dead_load.iter().map(|&s| load_in(map.units, s)).collect();
    let axes = (&loads[..], &map.parameters[..]);
    let (load_label, bar_label) = if map.units.is_some() {
        ("dead load S (kPa)", "V at failure (kV)")
    } else {
        ("dead load s", "E at failure")
    };
    let labels = (load_label, map.parameter.as_str());
    let title = format!("{} (×: snap-through first)", map.title);
    heatmap(root, &title, axes, labels, &values, bar_label, |c| {
        let snap: Vec<(f64, f64)> = map
            .points
            .iter()
            .filter(|p| p.onset.is_some_and(|o| o.mechanism == Mechanism::SnapThrough))
            .map(|p| (load_in(map.units, p.dead_load), p.parameter))
            .collect();
        if snap.is_empty() {
            return Ok(());
        }
        let mark = WHITE.stroke_width(2);
        c.draw_series(snap.into_iter().map(|p| Cross::new(p, 5, mark)))?;
        Ok(())
    })
}

/// The series labels of `c` in a framed box at `position`, font `size` pixels.
fn legend<'a, DB: DrawingBackend + 'a>(
    c: &mut Chart<'a, DB>,
    position: SeriesLabelPosition,
    size: u32,
) -> DrawResult<DB> {
    c.configure_series_labels()
        .position(position)
        .label_font((FAMILY, size))
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(120, 120, 120))
        .draw()?;
    Ok(())
}
