//! CSV and log-log plot of a work-precision ladder ([`crate::study::precision`]).
//!
//! The plot has two panels, both wall time (s, x) against error (y), log-log: the relative L2
//! error of lambda3 at t_end (with a dashed guide at the target error, if given) and the error of
//! the onset field e_onset (left out when no run has one, e.g. no onset before t_end). One colour per scheme; fixed steps solid with circles, tolerance
//! ladders dashed with squares.

use std::io::Write;
use std::ops::Range;
use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::io::plot::{draw_png, draw_svg, register_font, PlotError, FAMILY, PALETTE};
use crate::study::precision::{Point, Reference};

/// Write the ladder as CSV: comment lines (`# ...`) with the reference and `context` (one line
/// each), then scheme, dt, tolerance, steps, rejected, wall, error, e_onset, onset error, completed.
/// An empty cell is a value that does not apply (dt of an adaptive run) or does not exist (no
/// error for a run that did not reach t_end, no onset).
pub fn write_csv(
    points: &[Point],
    reference: &Reference,
    context: &[String],
    out: &mut dyn Write,
) -> std::io::Result<()> {
    let opt = |v: Option<f64>| v.map_or(String::new(), |x| format!("{x:e}"));
    for c in context {
        writeln!(out, "# {c}")?;
    }
    writeln!(
        out,
        "# reference: {} dt = {} (order {}), e_onset = {}, wall {:.3} s; vs {} at dt = {}: relative L2 {} \
         (reference error about {})",
        reference.scheme,
        reference.dt,
        reference.order,
        opt(reference.e_onset),
        reference.wall_seconds,
        reference.scheme,
        2.0 * reference.dt,
        opt(reference.check),
        opt(reference.estimated_error()),
    )?;
    writeln!(
        out,
        "scheme,dt,tolerance,steps,rejected_steps,wall_seconds,error_l2,e_onset,error_onset,completed"
    )?;
    for p in points {
        writeln!(
            out,
            "{},{},{},{},{},{:e},{},{},{},{}",
            p.scheme,
            opt(p.dt),
            opt(p.tolerance),
            p.steps,
            p.rejected_steps,
            p.wall_seconds,
            opt(p.error),
            opt(p.e_onset),
            opt(p.onset_error),
            p.completed
        )?;
    }
    Ok(())
}

/// One line of the plot: a scheme's fixed-step or tolerance ladder.
struct Line {
    label: String,
    scheme: String,
    adaptive: bool,
    points: Vec<(f64, f64)>,
}

/// The lines of one panel, error chosen by `error`; non-positive values cannot go on a log axis
/// and are left out.
fn lines(points: &[Point], error: impl Fn(&Point) -> Option<f64>) -> Vec<Line> {
    let mut out: Vec<Line> = Vec::new();
    for p in points {
        let Some(e) = error(p).filter(|&e| e > 0.0 && p.wall_seconds > 0.0) else {
            continue;
        };
        let adaptive = p.tolerance.is_some();
        match out.iter_mut().find(|l| l.scheme == p.scheme && l.adaptive == adaptive) {
            Some(l) => l.points.push((p.wall_seconds, e)),
            None => out.push(Line {
                label: if adaptive {
                    format!("{} (tolerance)", p.scheme)
                } else {
                    format!("{} (fixed dt)", p.scheme)
                },
                scheme: p.scheme.clone(),
                adaptive,
                points: vec![(p.wall_seconds, e)],
            }),
        }
    }
    out
}

/// Pixel size of the plot (two panels side by side).
const SIZE: (u32, u32) = (1600, 700);

/// A log range covering `values` (and `extra`), padded by a factor `pad` on each side.
fn log_range(values: impl Iterator<Item = f64>, extra: Option<f64>, pad: f64) -> Range<f64> {
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for v in values.chain(extra) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !(lo.is_finite() && hi > 0.0) {
        return 1e-3..1.0;
    }
    if hi / lo < 10.0 {
        let mid = (hi * lo).sqrt();
        (lo, hi) = (mid / 3.2, mid * 3.2);
    }
    lo / pad..hi * pad
}

/// Log-log plot of wall time against the relative L2 error (left) and the onset error (right),
/// PNG or SVG by extension; `target` draws a dashed guide at that L2 error.
pub fn plot(points: &[Point], title: &str, target: Option<f64>, path: &Path) -> Result<(), PlotError> {
    register_font()?;
    let mut schemes: Vec<String> = Vec::new();
    for p in points {
        if !schemes.contains(&p.scheme) {
            schemes.push(p.scheme.clone());
        }
    }
    let panels = [
        Panel {
            lines: lines(points, |p| p.error),
            y_desc: "relative L2 error of lambda3 at t_end",
            target,
        },
        Panel {
            lines: lines(points, |p| p.onset_error),
            y_desc: "|e_onset - e_onset(reference)|",
            target: None,
        },
    ];
    // one wall-time axis for both panels
    let walls = points.iter().map(|p| p.wall_seconds).filter(|&w| w > 0.0);
    let xr = log_range(walls, None, 1.6);
    if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("svg")) {
        draw_svg(path, SIZE, |root| draw(root, title, &panels, &schemes, xr))
    } else {
        draw_png(path, SIZE, |root| draw(root, title, &panels, &schemes, xr))
    }
}

struct Panel {
    lines: Vec<Line>,
    y_desc: &'static str,
    target: Option<f64>,
}

/// A log-log chart of one panel.
type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<LogCoord<f64>, LogCoord<f64>>>;

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    panels: &[Panel],
    schemes: &[String],
    xr: Range<f64>,
) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let root = root.titled(title, (FAMILY, 26)).map_err(err)?;
    // the onset panel only if some run has an onset error
    let shown: Vec<&Panel> = panels
        .iter()
        .enumerate()
        .filter(|(k, p)| *k == 0 || !p.lines.is_empty())
        .map(|(_, p)| p)
        .collect();
    let areas = root.split_evenly((1, shown.len()));
    for (area, panel) in areas.iter().zip(shown) {
        draw_panel(area, panel, schemes, xr.clone()).map_err(err)?;
    }
    Ok(())
}

/// One panel: its axes over `xr` and the panel's errors, the target guide, the schemes' lines
/// and the legend.
fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    schemes: &[String],
    xr: Range<f64>,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let ys = panel.lines.iter().flat_map(|l| l.points.iter().map(|p| p.1));
    let yr = log_range(ys, panel.target, 2.5);
    // more than three decades: label the decades only
    let wide = yr.end / yr.start > 1e3;
    let mut chart = ChartBuilder::on(area)
        .margin(20)
        .x_label_area_size(60)
        .y_label_area_size(90)
        .build_cartesian_2d(xr.clone().log_scale(), yr.clone().log_scale())?;
    chart
        .configure_mesh()
        .x_desc("wall time (s)")
        .y_desc(panel.y_desc)
        .label_style((FAMILY, 18))
        .axis_desc_style((FAMILY, 20))
        .x_label_formatter(&|v| tick(*v, false))
        .y_label_formatter(&|v| tick(*v, wide))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;
    if let Some(t) = panel.target {
        let guide = BLACK.mix(0.6).stroke_width(1);
        chart
            .draw_series(DashedLineSeries::new(vec![(xr.start, t), (xr.end, t)], 10, 6, guide))?
            .label(format!("error {t:.0e}"))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], guide));
    }
    for line in &panel.lines {
        draw_line(&mut chart, line, schemes)?;
    }
    if panel.target.is_some() || !panel.lines.is_empty() {
        chart
            .configure_series_labels()
            .label_font((FAMILY, 18))
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()?;
    }
    Ok(())
}

/// One scheme's line in its colour (the order in which the schemes first appear): a tolerance
/// ladder dashed with squares, fixed steps solid with circles.
fn draw_line<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    line: &Line,
    schemes: &[String],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let k = schemes.iter().position(|s| *s == line.scheme).unwrap_or(0);
    let c = PALETTE[k % PALETTE.len()];
    let style = c.stroke_width(2);
    let pts = line.points.clone();
    if line.adaptive {
        chart
            .draw_series(DashedLineSeries::new(pts.clone(), 10, 5, style))?
            .label(line.label.clone())
            .legend(move |(x, y)| {
                EmptyElement::at((x, y))
                    + PathElement::new(vec![(0, 0), (24, 0)], style)
                    + Rectangle::new([(8, -4), (16, 4)], c.filled())
            });
        chart.draw_series(
            pts.iter()
                .map(|&p| EmptyElement::at(p) + Rectangle::new([(-4, -4), (4, 4)], c.filled())),
        )?;
    } else {
        chart
            .draw_series(LineSeries::new(pts.clone(), style))?
            .label(line.label.clone())
            .legend(move |(x, y)| {
                EmptyElement::at((x, y))
                    + PathElement::new(vec![(0, 0), (24, 0)], style)
                    + Circle::new((12, 0), 4, c.filled())
            });
        chart.draw_series(pts.iter().map(|&p| Circle::new(p, 4, c.filled())))?;
    }
    Ok(())
}

/// Tick label of a log axis: 1, 2 and 5 times a power of ten (only the powers if `decades`),
/// as `2e-3`; nothing at the other ticks, which would crowd.
fn tick(v: f64, decades: bool) -> String {
    let exponent = v.log10().floor();
    let mantissa = v / 10f64.powf(exponent);
    let shown: &[f64] = if decades { &[1.0, 10.0] } else { &[1.0, 2.0, 5.0, 10.0] };
    if shown.iter().any(|m| (mantissa / m - 1.0).abs() < 1e-6) {
        format!("{v:.0e}")
    } else {
        String::new()
    }
}
