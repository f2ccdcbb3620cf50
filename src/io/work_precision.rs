//! CSV and log-log plot of a work-precision ladder ([`crate::precision`]).

use std::io::Write;
use std::path::Path;

use plotters::prelude::*;

use super::plot::{register_font, PlotError, FAMILY};
use crate::precision::{Point, Reference};

/// Write the ladder as CSV: scheme, dt, tolerance, steps, rejected, wall, error, onset error.
pub fn write_csv(points: &[Point], reference: &Reference, out: &mut dyn Write) -> std::io::Result<()> {
    writeln!(
        out,
        "# reference: {} dt = {} (e_onset {:?})",
        reference.scheme, reference.dt, reference.e_onset
    )?;
    writeln!(
        out,
        "scheme,dt,tolerance,steps,rejected_steps,wall_seconds,error_l2,error_onset,completed"
    )?;
    let opt = |v: Option<f64>| v.map_or(String::new(), |x| format!("{x:e}"));
    for p in points {
        writeln!(
            out,
            "{},{},{},{},{},{:e},{:e},{},{}",
            p.scheme,
            opt(p.dt),
            opt(p.tolerance),
            p.steps,
            p.rejected_steps,
            p.wall_seconds,
            p.error,
            opt(p.onset_error),
            p.completed
        )?;
    }
    Ok(())
}

/// Series of the plot: each scheme at fixed steps, and each adaptive scheme by tolerance.
fn series(points: &[Point]) -> Vec<(String, Vec<(f64, f64)>)> {
    let mut out: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    for p in points.iter().filter(|p| p.error > 0.0 && p.wall_seconds > 0.0) {
        let label = if p.tolerance.is_some() {
            format!("{} (adaptive)", p.scheme)
        } else {
            p.scheme.clone()
        };
        match out.iter_mut().find(|s| s.0 == label) {
            Some(s) => s.1.push((p.wall_seconds, p.error)),
            None => out.push((label, vec![(p.wall_seconds, p.error)])),
        }
    }
    out
}

/// Log-log plot of wall time against the relative L2 error, PNG or SVG by extension.
pub fn plot(points: &[Point], title: &str, path: &Path) -> Result<(), PlotError> {
    register_font()?;
    let s = series(points);
    let all: Vec<(f64, f64)> = s.iter().flat_map(|x| x.1.iter().cloned()).collect();
    let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, 0.0f64, f64::INFINITY, 0.0f64);
    for &(x, y) in &all {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if all.is_empty() {
        (x0, x1, y0, y1) = (1e-3, 1.0, 1e-12, 1.0);
    }
    let backend_err = |e: String| PlotError::Backend {
        path: path.to_path_buf(),
        message: e,
    };
    let ranges = (x0 / 1.5..x1 * 1.5, y0 / 3.0..y1 * 3.0);
    if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("svg")) {
        draw(SVGBackend::new(path, SIZE).into_drawing_area(), title, &s, ranges).map_err(backend_err)
    } else {
        draw(BitMapBackend::new(path, SIZE).into_drawing_area(), title, &s, ranges).map_err(backend_err)
    }
}

/// Pixel size of the plot.
const SIZE: (u32, u32) = (1000, 700);

type Series = [(String, Vec<(f64, f64)>)];

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    s: &Series,
    (xr, yr): (std::ops::Range<f64>, std::ops::Range<f64>),
) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, (FAMILY, 28))
        .margin(20)
        .x_label_area_size(60)
        .y_label_area_size(90)
        .build_cartesian_2d(xr.log_scale(), yr.log_scale())
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("wall time (s)")
        .y_desc("relative L2 error of lambda3 at t_end")
        .label_style((FAMILY, 18))
        .axis_desc_style((FAMILY, 20))
        .x_label_formatter(&|v| format!("{v:.0e}"))
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .draw()
        .map_err(err)?;
    for (k, (label, pts)) in s.iter().enumerate() {
        let c = Palette99::pick(k).to_rgba();
        let mut pts = pts.clone();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        chart
            .draw_series(LineSeries::new(pts.clone(), c.stroke_width(2)))
            .map_err(err)?
            .label(label.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
        chart
            .draw_series(pts.iter().map(|&p| Circle::new(p, 4, c.filled())))
            .map_err(err)?;
    }
    chart
        .configure_series_labels()
        .label_font((FAMILY, 18))
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(err)?;
    root.present().map_err(err)
}
