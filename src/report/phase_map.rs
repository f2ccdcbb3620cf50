//! A phase map of a sweep: its runs over two axes, one cell per run, coloured by a column of the
//! results table ([`Results`]).
//!
//! - The coordinates ([`Coordinate`]) are axis keys, or components of list-valued ones:
//!   `film.stretch[0]` is lambda1 of `film.stretch = [lambda1, lambda2]`, `voltage.points[1][0]` the
//!   time of the protocol's second point; x and y may be two components of one axis. A value
//!   written with a unit (`"40 kPa"`, `voltage.points[1][0]` of `["50 s", "30 kV"]`) is its
//!   number in the unit written, the axis labelled with the unit (`film.dead_load (kPa)`); the
//!   values of one coordinate are all in one unit, or all plain numbers.
//! - The colour ([`Colour`]) is a column: categorical (`status`, `mechanism`, `pattern_kind`, `resolved`; the
//!   categories present, in alphabetical order), numeric (the others, and the physical columns of
//!   a sweep with units, `v_failure_kv`), or the ratio of two numeric columns (`e_onset/e_c`). An empty field, or a ratio with one, is no value.
//! - Each cell is centred on its run's (x, y) and reaches halfway to the neighbouring values
//!   along each axis, so cells tile a non-uniform axis too; on a logarithmic axis halfway is the
//!   geometric mean. The outer cells are as wide as the gap to their one neighbour, mirrored; a
//!   single value's cell is one unit wide (a decade on a logarithmic axis).

use thiserror::Error;

use super::results::Results;
use super::sweep_dir::COLUMNS;
use crate::io::units::read_quantity;
use crate::number::Num;
use crate::run::Physical;
use crate::study::sweep::{toml_text, Sweep};

/// The categorical columns of the results table; the rest of [`COLUMNS`] are numbers.
pub const CATEGORICAL: [&str; 4] = ["status", "mechanism", "pattern_kind", "resolved"];

/// A phase map that cannot be made.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum PhaseMapError {
    /// a coordinate that is not an axis key
    #[error("{role} key '{key}' is not an axis of the sweep; allowed: {allowed}")]
    UnknownKey {
        /// `x` or `y`
        role: &'static str,
        /// as given
        key: String,
        /// the coordinates the sweep has, comma-separated
        allowed: String,
    },
    /// a coordinate that is not a number in some run
    #[error("{role} key '{key}' is {value} in run {run}, not a number; allowed: {allowed}")]
    NotANumber {
        /// `x` or `y`
        role: &'static str,
        /// as given
        key: String,
        /// the run
        run: usize,
        /// what the key holds there (TOML), or that its index is out of range
        value: String,
        /// the coordinates the sweep has, comma-separated
        allowed: String,
    },
    /// a coordinate whose values are in two units (or a unit and a plain number)
    #[error("{role} key '{key}' is in {first} in run {first_run} but in {other} in run {other_run}: write the axis's values in one unit")]
    MixedUnits {
        /// `x` or `y`
        role: &'static str,
        /// as given
        key: String,
        /// the first run's unit (`kPa`, or `plain numbers`)
        first: String,
        /// that run
        first_run: usize,
        /// the first other unit
        other: String,
        /// its run
        other_run: usize,
    },
    /// a value that a logarithmic axis cannot show
    #[error("{role} key '{key}' is {} in run {run}: a logarithmic axis needs values > 0", Num(*value))]
    NotPositive {
        /// `x` or `y`
        role: &'static str,
        /// as given
        key: String,
        /// the run
        run: usize,
        /// the value
        value: f64,
    },
    /// a colour that is not a column, or a ratio of columns that are not numbers
    #[error("colour column '{column}' is not {why}; allowed: {}, {}, or a ratio A/B of two numeric columns (e_onset/e_c)", CATEGORICAL.join(", "), numeric_columns().join(", "))]
    UnknownColumn {
        /// as given
        column: String,
        /// what it is not
        why: &'static str,
    },
    /// a numeric field that is not a number
    #[error("run {run}: column {column} is '{value}', not a number")]
    NotANumberField {
        /// the run
        run: usize,
        /// the column
        column: String,
        /// the field
        value: String,
    },
    /// two runs on one cell: x and y do not tell the runs apart
    #[error("runs {first} and {second} are both at ({}, {}): x and y must tell the runs apart (the sweep's other axes vary: {others})", Num(*x), Num(*y))]
    SameCell {
        /// the earlier run
        first: usize,
        /// the later
        second: usize,
        /// their x
        x: f64,
        /// their y
        y: f64,
        /// the keys of the axes not plotted
        others: String,
    },
    /// a table without rows
    #[error("the results table has no runs: run the sweep, then `thinning sweep merge`")]
    Empty,
}

/// The numeric columns of the results table: those of [`COLUMNS`] that are not categories, then
/// the physical ones of a sweep with units ([`Physical::KEYS`]).
fn numeric_columns() -> Vec<&'static str> {
    let plain = COLUMNS.into_iter().filter(|c| !CATEGORICAL.contains(c));
    plain.chain(Physical::KEYS).collect()
}

/// One coordinate of a phase map: an axis key and the indices into its (nested) list values.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Coordinate {
    /// the axis key
    pub key: String,
    /// the indices, outermost first (none for a number-valued axis)
    pub indices: Vec<usize>,
    /// as given, `film.stretch[0]`
    pub text: String,
}

impl Coordinate {
    /// `KEY`, `KEY[I]`, `KEY[I][J]`...; none if the brackets do not hold whole numbers.
    pub fn parse(text: &str) -> Option<Self> {
        let (key, mut rest) = text.split_once('[').map_or((text, ""), |(k, _)| (k, &text[k.len()..]));
        let mut indices = Vec::new();
        while let Some(inner) = rest.strip_prefix('[') {
            let (index, after) = inner.split_once(']')?;
            indices.push(index.trim().parse().ok()?);
            rest = after;
        }
        (rest.is_empty() && !key.is_empty()).then(|| Self {
            key: key.trim().to_string(),
            indices,
            text: text.to_string(),
        })
    }

    /// The number this coordinate picks out of an axis value (the indexed component: an integer,
    /// a float, or a string of a number and a unit) and its unit, if it has one.
    fn number(&self, value: &toml::Value) -> Option<(f64, Option<&'static str>)> {
        let leaf = self
            .indices
            .iter()
            .try_fold(value, |v, &i| v.as_array().and_then(|a| a.get(i)))?;
        match leaf {
            toml::Value::Float(x) => Some((*x, None)),
            toml::Value::Integer(i) => Some((*i as f64, None)),
            toml::Value::String(text) => read_quantity(text).ok().map(|(x, unit)| (x, Some(unit.name))),
            _ => None,
        }
    }
}

/// The coordinates of a value: itself if a number (or a number with a unit), else its
/// components', `[I]` appended.
fn leaves(prefix: String, value: &toml::Value, out: &mut Vec<String>) {
    match value {
        toml::Value::Integer(_) | toml::Value::Float(_) => out.push(prefix),
        toml::Value::String(text) if read_quantity(text).is_ok() => out.push(prefix),
        toml::Value::Array(items) => {
            for (i, item) in items.iter().enumerate() {
                leaves(format!("{prefix}[{i}]"), item, out);
            }
        }
        _ => {}
    }
}

/// The coordinates a sweep offers (those of each axis's first value), comma-separated.
fn allowed(sweep: &Sweep) -> String {
    let mut out = Vec::new();
    for axis in &sweep.axes {
        leaves(axis.key.clone(), &axis.values[0], &mut out);
    }
    if out.is_empty() {
        return "none (the sweep has no numeric axis)".to_string();
    }
    out.join(", ")
}

/// What a phase map is coloured by.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Colour {
    /// a categorical column
    Category(String),
    /// a numeric column
    Number(String),
    /// the ratio of two numeric columns
    Ratio(String, String),
}

impl Colour {
    /// `COLUMN` or `COLUMN/COLUMN` of the results table.
    pub fn parse(text: &str) -> Result<Self, PhaseMapError> {
        let unknown = |why| PhaseMapError::UnknownColumn {
            column: text.to_string(),
            why,
        };
        let numeric = |c: &str| numeric_columns().contains(&c.trim());
        match text.split_once('/') {
            Some((a, b)) if numeric(a) && numeric(b) => Ok(Colour::Ratio(a.trim().to_string(), b.trim().to_string())),
            Some(_) => Err(unknown("a ratio of two numeric columns")),
            None if CATEGORICAL.contains(&text) => Ok(Colour::Category(text.to_string())),
            None if numeric(text) => Ok(Colour::Number(text.to_string())),
            None => Err(unknown("a column of the results table")),
        }
    }

    /// The name shown: `pattern_kind`, `e_onset/e_c`.
    pub fn label(&self) -> String {
        match self {
            Colour::Category(c) | Colour::Number(c) => c.clone(),
            Colour::Ratio(a, b) => format!("{a}/{b}"),
        }
    }
}

/// What is asked of a phase map.
#[derive(Clone, Debug, PartialEq)]
pub struct Selection {
    /// the horizontal coordinate, as given (`film.stretch[0]`)
    pub x: String,
    /// the vertical one
    pub y: String,
    /// the colour column (`pattern_kind`, `e_onset/e_c`)
    pub colour: String,
    /// a logarithmic horizontal axis
    pub log_x: bool,
    /// a logarithmic vertical axis
    pub log_y: bool,
}

/// A cell's colour value.
#[derive(Clone, Debug, PartialEq)]
pub enum Shade {
    /// the index of its category in [`Scale::Categories`]
    Category(usize),
    /// a number
    Value(f64),
    /// no value (an empty field)
    Empty,
}

/// How values become colours.
#[derive(Clone, Debug, PartialEq)]
pub enum Scale {
    /// the categories present, alphabetical
    Categories(Vec<String>),
    /// the finite values' range, `lo <= hi` (both NaN when no run has a value)
    Range(f64, f64),
}

/// One run's cell.
#[derive(Clone, Debug, PartialEq)]
pub struct Cell {
    /// the run's index
    pub run: usize,
    /// its coordinates
    pub at: (f64, f64),
    /// the cell's extent along x, (left, right)
    pub x_span: (f64, f64),
    /// along y, (bottom, top)
    pub y_span: (f64, f64),
    /// its colour value
    pub shade: Shade,
}

/// A phase map: one cell per run of the results table.
#[derive(Clone, Debug, PartialEq)]
pub struct PhaseMap {
    /// `scene: colour column`
    pub title: String,
    /// the coordinates' keys as given, each with its values' unit where they have one
    /// (`film.dead_load (kPa)`)
    pub labels: (String, String),
    /// the colour column's name
    pub colour: String,
    /// logarithmic axes (x, y)
    pub log: (bool, bool),
    /// the cells, in the table's order
    pub cells: Vec<Cell>,
    /// the colours' scale
    pub scale: Scale,
}

impl PhaseMap {
    /// The phase map of the runs in `results` (of `sweep`) as `selection` asks.
    pub fn new(sweep: &Sweep, results: &Results, selection: &Selection) -> Result<Self, PhaseMapError> {
        if results.rows.is_empty() {
            return Err(PhaseMapError::Empty);
        }
        let colour = Colour::parse(&selection.colour)?;
        let (xs, x_label) = coordinate(sweep, results, "x", &selection.x, selection.log_x)?;
        let (ys, y_label) = coordinate(sweep, results, "y", &selection.y, selection.log_y)?;
        let (shades, scale) = shades(results, &colour)?;
        let (x_edges, y_edges) = (Edges::new(&xs, selection.log_x), Edges::new(&ys, selection.log_y));
        let mut cells: Vec<Cell> = Vec::with_capacity(shades.len());
        for (k, shade) in shades.into_iter().enumerate() {
            let (run, at) = (results.rows[k].0, (xs[k], ys[k]));
            if let Some(c) = cells.iter().find(|c| c.at == at) {
                return Err(same_cell(sweep, selection, c.run, run, at));
            }
            cells.push(Cell {
                run,
                at,
                x_span: x_edges.span(at.0),
                y_span: y_edges.span(at.1),
                shade,
            });
        }
        Ok(Self {
            title: format!("{}: {}", sweep.scene, colour.label()),
            labels: (x_label, y_label),
            colour: colour.label(),
            log: (selection.log_x, selection.log_y),
            cells,
            scale,
        })
    }
}

/// The values of coordinate `text` in each row of `results`, and its label: `text`, with the
/// values' unit where they have one. Values in two units are an error naming them.
fn coordinate(
    sweep: &Sweep,
    results: &Results,
    role: &'static str,
    text: &str,
    log: bool,
) -> Result<(Vec<f64>, String), PhaseMapError> {
    let unknown = || PhaseMapError::UnknownKey {
        role,
        key: text.to_string(),
        allowed: allowed(sweep),
    };
    let c = Coordinate::parse(text).ok_or_else(unknown)?;
    let axis = sweep.axes.iter().position(|a| a.key == c.key).ok_or_else(unknown)?;
    let mut first: Option<(usize, Option<&str>)> = None;
    let mut values = Vec::with_capacity(results.rows.len());
    for &(run, _) in &results.rows {
        let value = &sweep.axes[axis].values[sweep.digits(run)[axis]];
        let (x, unit) = c.number(value).ok_or_else(|| PhaseMapError::NotANumber {
            role,
            key: text.to_string(),
            run,
            value: format!("{} = {}", c.key, toml_text(value)),
            allowed: allowed(sweep),
        })?;
        let &mut (first_run, first_unit) = first.get_or_insert((run, unit));
        if unit != first_unit {
            let name = |u: Option<&str>| u.unwrap_or("plain numbers").to_string();
            return Err(PhaseMapError::MixedUnits {
                role,
                key: text.to_string(),
                first: name(first_unit),
                first_run,
                other: name(unit),
                other_run: run,
            });
        }
        if log && x <= 0.0 {
            return Err(PhaseMapError::NotPositive {
                role,
                key: text.to_string(),
                run,
                value: x,
            });
        }
        values.push(x);
    }
    let label = match first.and_then(|(_, unit)| unit) {
        Some(unit) => format!("{text} ({unit})"),
        None => text.to_string(),
    };
    Ok((values, label))
}

/// Each row's shade, and the scale of them all.
fn shades(results: &Results, colour: &Colour) -> Result<(Vec<Shade>, Scale), PhaseMapError> {
    let column = |name: &str| {
        results.column(name).ok_or_else(|| PhaseMapError::UnknownColumn {
            column: name.to_string(),
            why: "a column of this results table",
        })
    };
    if let Colour::Category(c) = colour {
        let k = column(c)?;
        let mut categories: Vec<String> = results.rows.iter().map(|(_, row)| row[k].clone()).collect();
        categories.retain(|c| !c.is_empty());
        categories.sort();
        categories.dedup();
        let shades = results
            .rows
            .iter()
            .map(|(_, row)| {
                categories
                    .iter()
                    .position(|c| *c == row[k])
                    .map_or(Shade::Empty, Shade::Category)
            })
            .collect();
        return Ok((shades, Scale::Categories(categories)));
    }
    let (a, b) = match colour {
        Colour::Ratio(a, b) => (column(a)?, Some(column(b)?)),
        Colour::Number(a) | Colour::Category(a) => (column(a)?, None),
    };
    let number = |run: usize, row: &[String], k: usize| -> Result<Option<f64>, PhaseMapError> {
        if row[k].is_empty() {
            return Ok(None);
        }
        row[k].parse().map(Some).map_err(|_| PhaseMapError::NotANumberField {
            run,
            column: results.columns[k].clone(),
            value: row[k].clone(),
        })
    };
    let mut shades = Vec::with_capacity(results.rows.len());
    let (mut lo, mut hi) = (f64::NAN, f64::NAN);
    for (run, row) in &results.rows {
        let value = match b {
            Some(b) => number(*run, row, a)?.zip(number(*run, row, b)?).map(|(a, b)| a / b),
            None => number(*run, row, a)?,
        };
        match value.filter(|v| v.is_finite()) {
            Some(v) => {
                (lo, hi) = (lo.min(v), hi.max(v));
                shades.push(Shade::Value(v));
            }
            None => shades.push(Shade::Empty),
        }
    }
    Ok((shades, Scale::Range(lo, hi)))
}

/// The cell edges along one coordinate: halfway between neighbouring distinct values (in the
/// logarithm on a logarithmic axis).
struct Edges {
    /// the distinct values, ascending, as plotted (their logarithms on a logarithmic axis)
    nodes: Vec<f64>,
    /// nodes.len() + 1 edges, ascending
    edges: Vec<f64>,
    log: bool,
}

impl Edges {
    fn new(values: &[f64], log: bool) -> Self {
        let mut nodes: Vec<f64> = values.iter().map(|&v| if log { v.ln() } else { v }).collect();
        nodes.sort_by(f64::total_cmp);
        nodes.dedup();
        let n = nodes.len();
        let edges = if n == 1 {
            let half = if log { 0.5 * std::f64::consts::LN_10 } else { 0.5 };
            vec![nodes[0] - half, nodes[0] + half]
        } else {
            let mut edges = Vec::with_capacity(n + 1);
            edges.push(nodes[0] - 0.5 * (nodes[1] - nodes[0]));
            edges.extend(nodes.windows(2).map(|w| 0.5 * (w[0] + w[1])));
            edges.push(nodes[n - 1] + 0.5 * (nodes[n - 1] - nodes[n - 2]));
            edges
        };
        Self { nodes, edges, log }
    }

    /// The edges of the cell of `value` (one of the values given), in the values' units.
    fn span(&self, value: f64) -> (f64, f64) {
        let v = if self.log { value.ln() } else { value };
        let k = self.nodes.partition_point(|&n| n < v);
        let unlog = |e: f64| if self.log { e.exp() } else { e };
        (unlog(self.edges[k]), unlog(self.edges[k + 1]))
    }
}

/// The error of runs `first` and `second` on one cell `at`.
fn same_cell(sweep: &Sweep, selection: &Selection, first: usize, second: usize, at: (f64, f64)) -> PhaseMapError {
    let plotted = |key: &str| {
        [&selection.x, &selection.y]
            .iter()
            .any(|s| Coordinate::parse(s).is_some_and(|c| c.key == key))
    };
    let others: Vec<&str> = sweep
        .axes
        .iter()
        .map(|a| a.key.as_str())
        .filter(|k| !plotted(k))
        .collect();
    PhaseMapError::SameCell {
        first,
        second,
        x: at.0,
        y: at.1,
        others: if others.is_empty() {
            "none; the plotted components repeat".to_string()
        } else {
            others.join(", ")
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coordinates_parse_with_their_indices() {
        let c = Coordinate::parse("film.stretch[1]").unwrap();
        assert_eq!((c.key.as_str(), c.indices.as_slice()), ("film.stretch", &[1][..]));
        let c = Coordinate::parse("voltage.points[1][0]").unwrap();
        assert_eq!(c.indices, [1, 0]);
        assert_eq!(Coordinate::parse("film.beta").unwrap().indices, Vec::<usize>::new());
        for bad in ["film.stretch[x]", "film.stretch[0", "film.stretch[0]x", "[0]", "a[-1]"] {
            assert_eq!(Coordinate::parse(bad), None, "{bad}");
        }
        let value: toml::Value = toml::Value::Array(vec![toml::Value::Float(1.5), toml::Value::Integer(2)]);
        let at = |t: &str| Coordinate::parse(t).unwrap().number(&value);
        assert_eq!(
            (at("k[0]"), at("k[1]"), at("k[2]"), at("k")),
            (Some((1.5, None)), Some((2.0, None)), None, None)
        );
        // a number with a unit is its number in that unit; other strings are not numbers
        let point = toml::Value::Array(vec!["50 s".into(), "30 kV".into(), "thirty".into()]);
        let at = |t: &str| Coordinate::parse(t).unwrap().number(&point);
        assert_eq!(
            (at("p[0]"), at("p[1]"), at("p[2]")),
            (Some((50.0, Some("s"))), Some((30.0, Some("kV"))), None)
        );
    }

    #[test]
    fn colours_are_columns_or_ratios_of_numeric_ones() {
        assert_eq!(
            Colour::parse("pattern_kind").unwrap(),
            Colour::Category("pattern_kind".into())
        );
        assert_eq!(Colour::parse("e_onset").unwrap(), Colour::Number("e_onset".into()));
        assert_eq!(
            Colour::parse("v_failure_kv").unwrap(),
            Colour::Number("v_failure_kv".into())
        );
        assert_eq!(
            Colour::parse("e_onset/e_c").unwrap(),
            Colour::Ratio("e_onset".into(), "e_c".into())
        );
        assert!(matches!(
            Colour::parse("status/e_c"),
            Err(PhaseMapError::UnknownColumn { .. })
        ));
        assert!(matches!(
            Colour::parse("colour"),
            Err(PhaseMapError::UnknownColumn { .. })
        ));
        assert!(matches!(
            Colour::parse("index"),
            Err(PhaseMapError::UnknownColumn { .. })
        ));
    }

    #[test]
    fn cells_tile_a_non_uniform_axis() {
        let e = Edges::new(&[2.0, 1.0, 1.5, 2.0, 4.0], false);
        assert_eq!(e.edges, [0.75, 1.25, 1.75, 3.0, 5.0]);
        assert_eq!(e.span(1.0), (0.75, 1.25));
        assert_eq!(e.span(2.0), (1.75, 3.0));
        assert_eq!(e.span(4.0), (3.0, 5.0));
        // geometric means on a logarithmic axis: 1e-6, 1e-5, 1e-4 have edges at 10^-6.5, ...
        let e = Edges::new(&[1e-6, 1e-5, 1e-4], true);
        let (a, b) = e.span(1e-5);
        assert!(
            (a.log10() + 5.5).abs() < 1e-12 && (b.log10() + 4.5).abs() < 1e-12,
            "{a} {b}"
        );
        assert_eq!(Edges::new(&[3.0], false).span(3.0), (2.5, 3.5));
    }
}
