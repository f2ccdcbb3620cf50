//! Plots of a [`Figure`] with plotters, to PNG or SVG.
//!
//! The font (DejaVu Sans, `assets/fonts/`, licence beside it) is compiled into the binary and
//! registered with plotters' `ab_glyph` text backend, so plotting needs no system fonts.
//! Conventions: E0 curves solid, E_c curves dashed in the colour of their branch (black when one
//! E_c curve serves every branch), measured points as dots in their branch's colour, crossings as
//! circles, Hessian peaks as crosses. Curves are
//! clipped to the figure's vertical range, so a branch that runs off towards a lock leaves the
//! top of the frame instead of squashing the rest; the legend goes where it hides the least
//! (module `legend`).

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use thiserror::Error;

use super::atomic::write_atomic;
use crate::paper::figures::{Curve, CurveKind, Figure, MarkerKind};

pub(crate) mod chart;
mod legend;
pub mod theory;

/// The bundled font.
const FONT: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");
/// The family name the bundled font is registered under.
pub(crate) const FAMILY: &str = "sans-serif";
/// Pixel size of every plot.
const SIZE: (u32, u32) = (1200, 800);
/// Stroke width of curves and markers, pixels.
const LINE_WIDTH: u32 = 2;
/// Radius of a measured point, pixels.
const DOT: u32 = 5;
/// Legend font size, pixels.
const LEGEND_FONT: u32 = 20;
/// Legend inner margin, pixels.
const LEGEND_MARGIN: f64 = 14.0;
/// Width of the legend's symbol column, pixels (plotters' default).
const LEGEND_SYMBOL: f64 = 30.0;
/// Line spacing of plotters' multi-line legend text, in font sizes.
const LINE_SPACING: f64 = 1.25;
/// Line colours (the Tableau 10 palette), one per branch or material.
pub(crate) const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// Output format, chosen by the file extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlotFormat {
    /// raster, `.png`
    Png,
    /// vector, `.svg`
    Svg,
}

impl PlotFormat {
    /// The format of `path` by its extension (case-insensitive), if it is `png` or `svg`.
    pub fn from_path(path: &Path) -> Option<Self> {
        match path.extension()?.to_str()?.to_ascii_lowercase().as_str() {
            "png" => Some(PlotFormat::Png),
            "svg" => Some(PlotFormat::Svg),
            _ => None,
        }
    }
}

/// Why a plot could not be made.
#[derive(Debug, Error)]
pub enum PlotError {
    /// The bundled font did not load (a build defect).
    #[error("the bundled font assets/fonts/DejaVuSans.ttf could not be loaded")]
    Font,
    /// The file could not be created.
    #[error("cannot write '{}': {source}", path.display())]
    Create {
        /// target file
        path: PathBuf,
        /// why
        source: std::io::Error,
    },
    /// The drawing backend failed.
    #[error("cannot plot to '{}': {message}", path.display())]
    Backend {
        /// target file
        path: PathBuf,
        /// the backend's message
        message: String,
    },
}

/// Register the bundled font once per process.
pub(crate) fn register_font() -> Result<(), PlotError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| plotters::style::register_font(FAMILY, FontStyle::Normal, FONT).is_ok());
    ok.then_some(()).ok_or(PlotError::Font)
}

/// Draw `figure` into `path` as `format`.
pub fn render(figure: &Figure, path: &Path, format: PlotFormat) -> Result<(), PlotError> {
    chart::render!(path, format, SIZE, draw, figure)
}

/// Draw with `paint` on an RGB canvas of `size` pixels and write it to `path` as a PNG (encoded by
/// the `png` crate, so plotters needs no image encoder of its own), whole: through
/// [`write_atomic`], so a failed plot leaves an earlier file at `path` as it was.
pub(crate) fn draw_png(
    path: &Path,
    size: (u32, u32),
    paint: impl FnOnce(&DrawingArea<BitMapBackend<'_>, Shift>) -> Result<(), String>,
) -> Result<(), PlotError> {
    let backend = |message: String| PlotError::Backend {
        path: path.to_path_buf(),
        message,
    };
    let mut rgb = vec![0u8; size.0 as usize * size.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
        paint(&root).map_err(backend)?;
        root.present().map_err(|e| backend(e.to_string()))?;
    }
    let mut encoded = Vec::new();
    let mut enc = png::Encoder::new(&mut encoded, size.0, size.1);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    let mut writer = enc.write_header().map_err(|e| backend(e.to_string()))?;
    writer.write_image_data(&rgb).map_err(|e| backend(e.to_string()))?;
    writer.finish().map_err(|e| backend(e.to_string()))?;
    write_atomic(path, &encoded).map_err(|source| PlotError::Create {
        path: path.to_path_buf(),
        source,
    })
}

/// Draw with `paint` on an SVG document of `size` pixels and write it to `path`, whole: through
/// [`write_atomic`], as [`draw_png`] does.
pub(crate) fn draw_svg(
    path: &Path,
    size: (u32, u32),
    paint: impl FnOnce(&DrawingArea<SVGBackend<'_>, Shift>) -> Result<(), String>,
) -> Result<(), PlotError> {
    let backend = |message: String| PlotError::Backend {
        path: path.to_path_buf(),
        message,
    };
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        paint(&root).map_err(backend)?;
        root.present().map_err(|e| backend(e.to_string()))?;
    }
    write_atomic(path, svg.as_bytes()).map_err(|source| PlotError::Create {
        path: path.to_path_buf(),
        source,
    })
}

/// Colour of each curve: by the order in which its `param` first appears; an E_c curve without a
/// parameter (shared by all branches) is black.
fn colour(figure: &Figure, curve: &Curve) -> RGBColor {
    if curve.param.is_empty() {
        return BLACK;
    }
    let mut seen: Vec<&str> = Vec::new();
    for c in &figure.curves {
        if !c.param.is_empty() && !seen.contains(&c.param.as_str()) {
            seen.push(&c.param);
        }
    }
    let k = seen.iter().position(|p| *p == curve.param).unwrap_or(0);
    PALETTE[k % PALETTE.len()]
}

/// Split `points` into runs inside `[y0, y1]`, cut exactly at the boundary by linear interpolation.
fn clip(points: &[(f64, f64)], (y0, y1): (f64, f64)) -> Vec<Vec<(f64, f64)>> {
    let inside = |y: f64| (y0..=y1).contains(&y);
    let cut = |a: (f64, f64), b: (f64, f64)| {
        let y = if a.1 > y1 || b.1 > y1 { y1 } else { y0 };
        let t = (y - a.1) / (b.1 - a.1);
        (a.0 + t * (b.0 - a.0), y)
    };
    let mut runs = Vec::new();
    let mut run: Vec<(f64, f64)> = Vec::new();
    for (k, &p) in points.iter().enumerate() {
        let prev = k.checked_sub(1).map(|j| points[j]);
        match (prev, inside(p.1)) {
            (Some(q), true) if !inside(q.1) => run.push(cut(q, p)),
            (Some(q), false) if inside(q.1) => {
                run.push(cut(q, p));
                runs.push(std::mem::take(&mut run));
            }
            _ => {}
        }
        if inside(p.1) {
            run.push(p);
        }
    }
    if run.len() > 1 {
        runs.push(run);
    }
    runs.retain(|r| r.len() > 1);
    runs
}

/// A chart over `x` x `y` of a drawing backend.
type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;
/// A drawing backend's error.
type DrawError<DB> = DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>;
/// The runs of each curve that are drawn: clipped to the window (measured points unclipped, one run).
type Runs = Vec<Vec<Vec<(f64, f64)>>>;
/// The markers drawn: each one's kind and (lambda, E).
type Shown = Vec<(MarkerKind, (f64, f64))>;

fn draw<DB: DrawingBackend>(figure: &Figure, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError<DB>> {
    root.fill(&WHITE)?;
    let ((x0, x1), (y0, y1)) = (figure.x_range, figure.y_range);
    let mut chart = ChartBuilder::on(root)
        .caption(&figure.title, (FAMILY, 30))
        .margin(24)
        .x_label_area_size(70)
        .y_label_area_size(90)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc(figure.x_label)
        .y_desc(figure.y_label)
        .axis_desc_style((FAMILY, 24))
        .label_style((FAMILY, 20))
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(205, 205, 205))
        .draw()?;
    let runs = visible_runs(figure);
    let mut labels = draw_curves(&mut chart, figure, &runs)?;
    let shown = draw_markers(&mut chart, figure, &mut labels)?;
    let font = TextStyle::from((FAMILY, LEGEND_FONT).into_font());
    let (lx, ly) = legend_position(root, &chart, figure, &runs, &shown, &labels, &font)?;
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::Coordinate(lx as i32, ly as i32))
        .margin(LEGEND_MARGIN as u32)
        .legend_area_size(LEGEND_SYMBOL as u32)
        .label_font(font.clone())
        .background_style(WHITE.mix(0.9))
        .border_style(RGBColor(120, 120, 120))
        .draw()?;
    Ok(())
}

/// Each curve's runs inside the window: measured points are not joined, so those inside the
/// window are one run, never cut; the others are clipped to the vertical range.
fn visible_runs(figure: &Figure) -> Runs {
    let ((x0, x1), (y0, y1)) = (figure.x_range, figure.y_range);
    figure
        .curves
        .iter()
        .map(|c| match c.kind {
            CurveKind::Data => {
                let inside: Vec<(f64, f64)> = c
                    .points
                    .iter()
                    .copied()
                    .filter(|p| (x0..=x1).contains(&p.0) && (y0..=y1).contains(&p.1))
                    .collect();
                vec![inside]
            }
            _ => clip(&c.points, figure.y_range),
        })
        .collect()
}

/// Draw the curves' runs, each curve's first run labelled with its legend entry; the labels.
fn draw_curves<'a, 'f, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    figure: &'f Figure,
    runs: &Runs,
) -> Result<Vec<&'f str>, DrawError<DB>> {
    let mut labels: Vec<&str> = Vec::new();
    for (curve, runs) in figure.curves.iter().zip(runs) {
        let style = colour(figure, curve).stroke_width(LINE_WIDTH);
        for (k, run) in runs.iter().enumerate() {
            let points = run.iter().copied();
            let series = match curve.kind {
                CurveKind::Ec => chart.draw_series(DashedLineSeries::new(points, 12, 8, style))?,
                CurveKind::E0 | CurveKind::EcNormalised => chart.draw_series(LineSeries::new(points, style))?,
                CurveKind::Data => chart.draw_series(points.map(|p| Circle::new(p, DOT, style.filled())))?,
            };
            if k > 0 || curve.legend.is_empty() {
                continue;
            }
            labels.push(&curve.legend);
            if curve.kind == CurveKind::Data {
                series
                    .label(curve.legend.as_str())
                    .legend(move |(x, y)| Circle::new((x + 14, y), DOT, style.filled()));
                continue;
            }
            let dashed = curve.kind == CurveKind::Ec;
            series.label(curve.legend.as_str()).legend(move |(x, y)| {
                let gap = if dashed { 6 } else { 0 };
                EmptyElement::at((x, y))
                    + PathElement::new(vec![(0, 0), (14 - gap / 2, 0)], style)
                    + PathElement::new(vec![(14 + gap / 2, 0), (28, 0)], style)
            });
        }
    }
    Ok(labels)
}

/// Draw the markers inside the window, crossings as circles and Hessian peaks as crosses, each
/// kind labelled once (its label added to `labels`); the markers drawn.
fn draw_markers<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    figure: &Figure,
    labels: &mut Vec<&str>,
) -> Result<Shown, DrawError<DB>> {
    let ((x0, x1), (y0, y1)) = (figure.x_range, figure.y_range);
    let inside = |l: f64, e: f64| (x0..=x1).contains(&l) && (y0..=y1).contains(&e);
    let shown: Shown = figure
        .markers
        .iter()
        .filter(|m| inside(m.lambda, m.e))
        .map(|m| (m.kind, (m.lambda, m.e)))
        .collect();
    for (kind, label) in [
        (MarkerKind::Crossing, "crossing E0 = E_c (catastrophic thinning)"),
        (MarkerKind::Hessian, "peak of E0 (Hessian, snap-through)"),
    ] {
        let points = shown.iter().filter(|m| m.0 == kind).map(|m| m.1);
        if points.clone().next().is_none() {
            continue;
        }
        labels.push(label);
        let style = BLACK.stroke_width(LINE_WIDTH);
        match kind {
            MarkerKind::Crossing => {
                chart
                    .draw_series(points.map(|p| Circle::new(p, 9, style)))?
                    .label(label)
                    .legend(move |(x, y)| Circle::new((x + 14, y), 8, style));
            }
            MarkerKind::Hessian => {
                chart
                    .draw_series(points.map(|p| Cross::new(p, 9, style)))?
                    .label(label)
                    .legend(move |(x, y)| Cross::new((x + 14, y), 8, style));
            }
        }
    }
    Ok(shown)
}

/// Where the legend of `labels` hides the least: its size measured in `font`, the curves and
/// markers (measured points among them) in pixels of the plotting area.
fn legend_position<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    chart: &Chart<'_, DB>,
    figure: &Figure,
    runs: &Runs,
    shown: &[(MarkerKind, (f64, f64))],
    labels: &[&str],
    font: &TextStyle,
) -> Result<(f64, f64), DrawError<DB>> {
    let mut text = (0.0f64, 0.0f64);
    for label in labels {
        let (w, h) = root.estimate_text_size(label, font)?;
        text = (text.0.max(f64::from(w)), text.1.max(f64::from(h)));
    }
    // plotters spaces legend lines LINE_SPACING font sizes apart, the last one a text box high
    let lines = labels.len().saturating_sub(1) as f64;
    let legend = (
        text.0 + LEGEND_SYMBOL + 2.0 * LEGEND_MARGIN,
        LINE_SPACING * f64::from(LEGEND_FONT) * lines + text.1 + 2.0 * LEGEND_MARGIN,
    );
    let base = chart.plotting_area().get_base_pixel();
    let (aw, ah) = chart.plotting_area().dim_in_pixel();
    let to_pixel = |p: &(f64, f64)| {
        let (x, y) = chart.as_coord_spec().translate(p);
        (f64::from(x - base.0), f64::from(y - base.1))
    };
    let is_data = |c: &Curve| c.kind == CurveKind::Data;
    let polylines: Vec<Vec<(f64, f64)>> = figure
        .curves
        .iter()
        .zip(runs)
        .filter(|(c, _)| !is_data(c))
        .flat_map(|(_, runs)| runs)
        .map(|r| r.iter().map(to_pixel).collect())
        .collect();
    // measured points count as markers
    let dots = figure
        .curves
        .iter()
        .zip(runs)
        .filter(|(c, _)| is_data(c))
        .flat_map(|(_, r)| r.iter().flatten());
    let markers: Vec<(f64, f64)> = shown
        .iter()
        .map(|m| m.1)
        .chain(dots.copied())
        .map(|p| to_pixel(&p))
        .collect();
    Ok(legend::best_position(
        (f64::from(aw), f64::from(ah)),
        legend,
        8.0,
        &polylines,
        &markers,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clipping_cuts_at_the_boundary() {
        let pts = [(0.0, 0.0), (1.0, 1.0), (2.0, 3.0), (3.0, 1.0), (4.0, 0.5)];
        let runs = clip(&pts, (0.0, 2.0));
        assert_eq!(runs.len(), 2);
        assert_eq!(runs[0], vec![(0.0, 0.0), (1.0, 1.0), (1.5, 2.0)]);
        assert_eq!(runs[1], vec![(2.5, 2.0), (3.0, 1.0), (4.0, 0.5)]);
    }

    #[test]
    fn format_by_extension() {
        assert_eq!(PlotFormat::from_path(Path::new("a/fig.PNG")), Some(PlotFormat::Png));
        assert_eq!(PlotFormat::from_path(Path::new("fig.svg")), Some(PlotFormat::Svg));
        assert_eq!(PlotFormat::from_path(Path::new("fig.jpg")), None);
        assert_eq!(PlotFormat::from_path(Path::new("fig")), None);
    }
}
