//! The house charts of the plots: axes over linear or logarithmic coordinates, colour maps in
//! bands, rasters of cells, colour bars, and `render!`, which draws a figure to PNG or SVG. The
//! linear theory's plots ([`super::theory`]) and the sweeps' phase maps draw with them.

use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::FAMILY;
use crate::io::colormap::Colormap;

/// Number of colour bands of a shaded contour plot.
const BANDS: usize = 14;

/// A chart over two linear coordinates.
pub(crate) type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;
/// What drawing returns: nothing, or the backend's error.
pub(crate) type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;
/// A coordinate of a chart over numbers, whose tick values can be written: a linear range
/// `a..b`, or a logarithmic one `(a..b).log_scale()`.
pub(crate) trait Coordinate: AsRangedCoord<Value = f64, CoordDescType: ValueFormatter<f64>> {}
impl<C: AsRangedCoord<Value = f64, CoordDescType: ValueFormatter<f64>>> Coordinate for C {}
/// A chart over the coordinates `X` x `Y`, or the backend's error.
type Axes<'a, DB, X, Y> = Result<
    ChartContext<'a, DB, Cartesian2d<<X as AsRangedCoord>::CoordDescType, <Y as AsRangedCoord>::CoordDescType>>,
    DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>,
>;

/// Draw `$what` with `$draw` (generic over the backend) into `$path` as `$format`, `$size` pixels.
macro_rules! render {
    ($path:expr, $format:expr, $size:expr, $draw:ident, $what:expr) => {{
        register_font()?;
        match $format {
            PlotFormat::Png => draw_png($path, $size, |root| $draw($what, root).map_err(|e| e.to_string())),
            PlotFormat::Svg => draw_svg($path, $size, |root| $draw($what, root).map_err(|e| e.to_string())),
        }
    }};
}
pub(crate) use render;

/// The colour of `v` on `map`, in [`BANDS`] bands if `banded`; grey for no value (NaN).
pub(crate) fn colour(map: &Colormap, v: f64, banded: bool) -> RGBColor {
    if !v.is_finite() {
        return RGBColor(200, 200, 200);
    }
    let v = if banded {
        let t = ((v - map.lo) / (map.hi - map.lo)).clamp(0.0, 1.0 - 1e-12);
        map.lo + ((t * BANDS as f64).floor() + 0.5) / BANDS as f64 * (map.hi - map.lo)
    } else {
        v
    };
    let [r, g, b] = map.rgb(v);
    RGBColor(r, g, b)
}

/// Fill the cells around the nodes `xs` x `ys` (values `value(i, j)`) with their colours.
pub(crate) fn raster<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    xs: &[f64],
    ys: &[f64],
    value: impl Fn(usize, usize) -> f64,
    map: &Colormap,
    banded: bool,
) -> DrawResult<DB> {
    let edges = |v: &[f64], k: usize| {
        let h = if v.len() > 1 { v[1] - v[0] } else { 1.0 };
        (v[k] - 0.5 * h, v[k] + 0.5 * h)
    };
    let mut cells = Vec::with_capacity(xs.len() * ys.len());
    for j in 0..ys.len() {
        let (y0, y1) = edges(ys, j);
        for i in 0..xs.len() {
            let (x0, x1) = edges(xs, i);
            cells.push(Rectangle::new(
                [(x0, y0), (x1, y1)],
                colour(map, value(i, j), banded).filled(),
            ));
        }
    }
    chart.draw_series(cells)?;
    Ok(())
}

/// A vertical colour bar of `map` in `area`, labelled `label`.
pub(crate) fn colour_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    map: &Colormap,
    label: &str,
    banded: bool,
) -> DrawResult<DB> {
    let mut chart = ChartBuilder::on(area)
        .margin_top(60)
        .margin_bottom(80)
        .margin_right(10)
        .y_label_area_size(80)
        .build_cartesian_2d(0.0..1.0, map.lo..map.hi)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .disable_y_mesh()
        .disable_x_axis()
        .y_desc(label)
        .axis_desc_style((FAMILY, 20))
        .label_style((FAMILY, 16))
        .draw()?;
    let n = 200;
    let h = (map.hi - map.lo) / n as f64;
    chart.draw_series((0..n).map(|k| {
        let v = map.lo + (k as f64 + 0.5) * h;
        Rectangle::new(
            [(0.0, map.lo + k as f64 * h), (1.0, map.lo + (k + 1) as f64 * h)],
            colour(map, v, banded).filled(),
        )
    }))?;
    Ok(())
}

/// A chart on `area` over `x` x `y` with the house axes.
pub(crate) fn chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    caption: &str,
    x: (f64, f64),
    y: (f64, f64),
    labels: (&str, &str),
) -> Result<Chart<'a, DB>, DrawingAreaErrorKind<DB::ErrorType>> {
    axes(area, caption, x.0..x.1, y.0..y.1, labels, None)
}

/// A chart on `area` over the coordinates `x` x `y` (linear ranges, or logarithmic ones:
/// `(a..b).log_scale()`) with the house axes, the tick labels written by `tick` if given.
pub(crate) fn axes<'a, DB, X, Y>(
    area: &'a DrawingArea<DB, Shift>,
    caption: &str,
    x: X,
    y: Y,
    labels: (&str, &str),
    tick: Option<&dyn Fn(&f64) -> String>,
) -> Axes<'a, DB, X, Y>
where
    DB: DrawingBackend,
    X: Coordinate,
    Y: Coordinate,
{
    let mut chart = ChartBuilder::on(area)
        .caption(caption, (FAMILY, 22))
        .margin(16)
        .x_label_area_size(56)
        .y_label_area_size(76)
        .build_cartesian_2d(x, y)?;
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(labels.0)
        .y_desc(labels.1)
        .axis_desc_style((FAMILY, 20))
        .label_style((FAMILY, 16))
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(205, 205, 205));
    if let Some(tick) = tick {
        mesh.x_label_formatter(tick).y_label_formatter(tick);
    }
    mesh.draw()?;
    Ok(chart)
}
