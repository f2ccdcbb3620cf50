//! The measured points of `thinning fit`, read from CSV: a header naming the columns, then one
//! point a line; blank lines and lines starting with `#` (comments, e.g. how the data were made)
//! are skipped. Columns are found by name, in any order:
//!
//! | closure | dimensionless | physical |
//! |---|---|---|
//! | equibiaxial | `dead_load,lambda,e` | `lambda,voltage_kv` and optionally `dead_load_kpa` |
//! | fixed-lambda1 | `traction,lambda2,e` | `lambda2,voltage_kv` and optionally `traction_kpa` |
//!
//! Dimensionless loads are over mu and fields E = sqrt(eps/mu) V/h; physical loads are nominal
//! stresses (force over the undeformed cross-section) in kPa, absent meaning none, and voltages
//! in kV. Every error names the file, the line (and data row) and the column.

use std::path::{Path, PathBuf};

use thiserror::Error;

use crate::number::Num;
use crate::study::fit::{Data, FitError, Loading, Point, Quantity, Units};

/// Why a data file cannot be used.
#[derive(Debug, Error)]
pub enum FitDataError {
    /// The file cannot be read.
    #[error("cannot read data '{}': {source}", path.display())]
    Read {
        /// the file
        path: PathBuf,
        /// why
        source: std::io::Error,
    },
    /// A header that is not one of the layouts.
    #[error("data '{}' line {line}: {reason}", path.display())]
    Header {
        /// the file
        path: PathBuf,
        /// its line, from 1
        line: usize,
        /// what is wrong and what is allowed
        reason: String,
    },
    /// A bad field.
    #[error("data '{}' line {line} (row {row}), column '{column}': {reason}", path.display())]
    Field {
        /// the file
        path: PathBuf,
        /// its line, from 1
        line: usize,
        /// the data row, from 1 (the header not counted)
        row: usize,
        /// the column's name
        column: String,
        /// what is wrong and what is allowed
        reason: String,
    },
    /// A line with too few or too many fields.
    #[error("data '{}' line {line} (row {row}): {count} field(s), the header has {expected}", path.display())]
    Width {
        /// the file
        path: PathBuf,
        /// its line, from 1
        line: usize,
        /// the data row, from 1
        row: usize,
        /// fields found
        count: usize,
        /// fields in the header
        expected: usize,
    },
    /// Points that cannot be fitted as a whole (too few of them, some on no branch), or a fit
    /// of them that failed.
    #[error("data '{}': {message}", path.display())]
    Fit {
        /// the file
        path: PathBuf,
        /// why
        source: Box<FitError>,
        /// its message, each point named by its line and values ([`Table::name`])
        message: String,
    },
}

/// The columns of one layout: load (optional for physical data), stretch, value.
struct Layout {
    load: &'static str,
    stretch: &'static str,
    value: &'static str,
    physical: bool,
}

fn layouts(loading: Loading) -> [Layout; 2] {
    let (load, stretch) = match loading {
        Loading::Equibiaxial => (["dead_load", "dead_load_kpa"], "lambda"),
        Loading::FixedLambda1 { .. } => (["traction", "traction_kpa"], "lambda2"),
    };
    [
        Layout {
            load: load[0],
            stretch,
            value: "e",
            physical: false,
        },
        Layout {
            load: load[1],
            stretch,
            value: "voltage_kv",
            physical: true,
        },
    ]
}

/// The points of a data file as read, before their units are known.
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    path: PathBuf,
    /// voltages in kV and loads in kPa (mu to be fitted), rather than dimensionless
    pub physical: bool,
    loading: Loading,
    columns: [String; 3],
    /// whether each column is in the file (an optional load may be left out)
    given: [bool; 3],
    lines: Vec<usize>,
    points: Vec<Point>,
}

impl Table {
    /// The data with these units (loads in kPa become Pa); a point the fit refuses is named by
    /// its line and column.
    pub fn to_data(&self, units: Units) -> Result<Data, FitDataError> {
        let kpa = if self.physical { 1e3 } else { 1.0 };
        let points = self
            .points
            .iter()
            .map(|p| Point {
                load: p.load * kpa,
                ..*p
            })
            .collect();
        Data::new(self.loading, units, points).map_err(|e| self.located(e))
    }

    /// Point `index` as messages name it: its line and its values as the file gives them,
    /// e.g. `line 12 (dead_load 0.5, lambda 0.9, e 0.3)`.
    pub fn name(&self, index: usize) -> String {
        let p = &self.points[index];
        let values: Vec<String> = (self.columns.iter().zip([p.load, p.stretch, p.value]))
            .zip(self.given)
            .filter(|(_, given)| *given)
            .map(|((column, value), _)| format!("{column} {}", Num(value)))
            .collect();
        format!("line {} ({})", self.lines[index], values.join(", "))
    }

    /// The error `e` of the points of this file (or of a fit of them), naming the file and each
    /// point by its line: a bad number as [`FitDataError::Field`].
    pub fn located(&self, e: FitError) -> FitDataError {
        if let FitError::BadPoint {
            index,
            quantity,
            allowed,
            ..
        } = e
        {
            let column = match quantity {
                Quantity::Load => 0,
                Quantity::Stretch => 1,
                Quantity::Value => 2,
            };
            let p = &self.points[index];
            let value = [p.load, p.stretch, p.value][column];
            return FitDataError::Field {
                path: self.path.clone(),
                line: self.lines[index],
                row: index + 1,
                column: self.columns[column].clone(),
                reason: format!("{} is not allowed: {allowed}", Num(value)),
            };
        }
        FitDataError::Fit {
            path: self.path.clone(),
            message: e.describe(&|index| self.name(index)),
            source: Box::new(e),
        }
    }
}

/// Read the points of `path` for `loading`.
pub fn read_table(path: &Path, loading: Loading) -> Result<Table, FitDataError> {
    let text = std::fs::read_to_string(path).map_err(|source| FitDataError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    parse_table(&text, path, loading)
}

/// A column's name and where it is in a line (none: an optional column left out).
type Column = (&'static str, Option<usize>);

/// Parse the text of a data file (`path` names it in errors).
pub fn parse_table(text: &str, path: &Path, loading: Loading) -> Result<Table, FitDataError> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(k, l)| (k + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
    let header_error = |line, reason| FitDataError::Header {
        path: path.to_path_buf(),
        line,
        reason,
    };
    let (header_line, header) = lines
        .next()
        .ok_or_else(|| header_error(1, "no header: the file holds no data".to_string()))?;
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    let (physical, columns) = read_header(&names, loading).map_err(|reason| header_error(header_line, reason))?;
    let mut table = Table {
        path: path.to_path_buf(),
        physical,
        loading,
        columns: columns.map(|(n, _)| n.to_string()),
        given: columns.map(|(_, at)| at.is_some()),
        lines: Vec::new(),
        points: Vec::new(),
    };
    for (row, (line, text)) in lines.enumerate() {
        let point = read_point(text, names.len(), &columns).map_err(|e| e.at(path, line, row + 1))?;
        table.lines.push(line);
        table.points.push(point);
    }
    Ok(table)
}

/// The layout the header `names` is of (physical if it names a voltage) and its load, stretch
/// and value columns; or why it is none.
fn read_header(names: &[&str], loading: Loading) -> Result<(bool, [Column; 3]), String> {
    let [dimensionless, physical] = layouts(loading);
    let layout = if names.contains(&physical.value) {
        physical
    } else {
        dimensionless
    };
    let expected = if layout.physical {
        format!("{},{} and optionally {}", layout.stretch, layout.value, layout.load)
    } else {
        format!("{},{},{}", layout.load, layout.stretch, layout.value)
    };
    let closure = match loading {
        Loading::Equibiaxial => "equibiaxial",
        Loading::FixedLambda1 { .. } => "fixed-lambda1",
    };
    for (k, name) in names.iter().enumerate() {
        if ![layout.load, layout.stretch, layout.value].contains(name) {
            return Err(format!(
                "unknown column '{name}' (the {closure} closure takes {expected})"
            ));
        }
        if names[..k].contains(name) {
            return Err(format!("column '{name}' given twice"));
        }
    }
    let position = |name: &str| names.iter().position(|n| *n == name);
    let mut required = vec![layout.stretch, layout.value];
    if !layout.physical {
        required.insert(0, layout.load);
    }
    if let Some(missing) = required.iter().find(|n| position(n).is_none()) {
        return Err(format!(
            "no column '{missing}' (the {closure} closure takes {expected})"
        ));
    }
    let columns = [layout.load, layout.stretch, layout.value].map(|n| (n, position(n)));
    Ok((layout.physical, columns))
}

/// What is wrong with one data line, before its place in the file is added.
enum RowError {
    /// it has `count` fields, not `expected`
    Width { count: usize, expected: usize },
    /// a field of `column` is not a number
    Field { column: &'static str, reason: String },
}

impl RowError {
    /// The error at `line` (data row `row`) of `path`.
    fn at(self, path: &Path, line: usize, row: usize) -> FitDataError {
        let path = path.to_path_buf();
        match self {
            RowError::Width { count, expected } => FitDataError::Width {
                path,
                line,
                row,
                count,
                expected,
            },
            RowError::Field { column, reason } => FitDataError::Field {
                path,
                line,
                row,
                column: column.to_string(),
                reason,
            },
        }
    }
}

/// The point of one data line of `width` fields (a load left out is 0).
fn read_point(text: &str, width: usize, columns: &[Column; 3]) -> Result<Point, RowError> {
    let fields: Vec<&str> = text.split(',').map(str::trim).collect();
    if fields.len() != width {
        return Err(RowError::Width {
            count: fields.len(),
            expected: width,
        });
    }
    let number = |(name, at): Column| -> Result<f64, RowError> {
        let Some(at) = at else { return Ok(0.0) };
        fields[at].parse::<f64>().map_err(|_| RowError::Field {
            column: name,
            reason: format!("'{}' is not a number", fields[at]),
        })
    };
    let [load, stretch, value] = [number(columns[0])?, number(columns[1])?, number(columns[2])?];
    Ok(Point { load, stretch, value })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Table, FitDataError> {
        parse_table(text, Path::new("d.csv"), Loading::Equibiaxial)
    }

    #[test]
    fn columns_by_name_comments_and_physical_layouts() {
        let t = parse("# made by hand\nlambda,e,dead_load\n\n1.5,0.3,1\n2,0.5,1\n").unwrap();
        assert!(!t.physical);
        assert_eq!(
            t.points[1],
            Point {
                load: 1.0,
                stretch: 2.0,
                value: 0.5
            }
        );
        assert_eq!(t.lines, [4, 5]);
        let t = parse("lambda,voltage_kv\n1.5,3\n").unwrap();
        assert!(t.physical);
        assert_eq!(t.points[0].load, 0.0);
        let data = parse("dead_load_kpa,lambda,voltage_kv\n2.5,1.5,3\n")
            .unwrap()
            .to_data(Units::Physical { kv_scale: 1.0 })
            .unwrap();
        assert_eq!(data.points()[0].load, 2500.0);
    }

    #[test]
    fn errors_name_the_line_the_row_and_the_column() {
        let e = parse("dead_load,lambda,e\n1,1.5,0.3\n1,x,0.4\n")
            .unwrap_err()
            .to_string();
        assert_eq!(e, "data 'd.csv' line 3 (row 2), column 'lambda': 'x' is not a number");
        let e = parse("dead_load,lambda,e\n1,1.5,0.3\n# gap\n1,-2,0.4\n")
            .unwrap()
            .to_data(Units::Dimensionless)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("data 'd.csv' line 4 (row 2), column 'lambda': -2 is not allowed"),
            "{e}"
        );
        let e = parse("dead_load,lambda,strain\n").unwrap_err().to_string();
        assert!(e.contains("line 1: unknown column 'strain'"), "{e}");
        let e = parse("dead_load,lambda\n").unwrap_err().to_string();
        assert!(e.contains("no column 'e'"), "{e}");
        let e = parse("dead_load,lambda,e\n1,2\n").unwrap_err().to_string();
        assert!(e.contains("line 2 (row 1): 2 field(s), the header has 3"), "{e}");
        assert!(parse("# nothing\n").is_err());
    }
}
