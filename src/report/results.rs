//! A sweep's results table, `DIR/results.csv` ([`crate::report::sweep_dir`] writes it), read back: the
//! header checked against the sweep (`index`, one column per axis key, then [`COLUMNS`], then the
//! physical columns [`Physical::KEYS`] where the runs have units), each row's fields as written (an
//! empty field is null).

use std::io;
use std::path::{Path, PathBuf};

use thiserror::Error;

use super::sweep_dir::{physical_columns, COLUMNS, RESULTS_FILE};
use crate::io::csv::records;
#[cfg(doc)]
use crate::run::Physical;
use crate::study::sweep::Sweep;

/// A results table that cannot be read as the sweep's.
#[derive(Debug, Error)]
pub enum ResultsError {
    /// no results.csv in the directory
    #[error("'{}' has no {RESULTS_FILE}: run `thinning sweep merge {}` to build it from the runs present", dir.display(), dir.display())]
    Missing {
        /// the sweep's directory
        dir: PathBuf,
    },
    /// a results.csv that cannot be read
    #[error("cannot read '{}': {source}", path.display())]
    Read {
        /// the file
        path: PathBuf,
        /// why
        source: io::Error,
    },
    /// a results.csv that is not the sweep's table
    #[error("'{}' line {line}: {message}; run `thinning sweep merge` to write it again", path.display())]
    Malformed {
        /// the file
        path: PathBuf,
        /// the line (from 1)
        line: usize,
        /// what is wrong
        message: String,
    },
}

/// The rows of a results table.
#[derive(Clone, Debug, PartialEq)]
pub struct Results {
    /// the column names: `index`, the axes' keys, [`COLUMNS`] (and [`Physical::KEYS`])
    pub columns: Vec<String>,
    /// one row per run, in the file's order: the run's index and its fields (the `index` field
    /// included, in column order)
    pub rows: Vec<(usize, Vec<String>)>,
    /// the file read
    pub path: PathBuf,
}

impl Results {
    /// The results table of `sweep` in its directory `dir`.
    pub fn read(dir: &Path, sweep: &Sweep) -> Result<Self, ResultsError> {
        let path = dir.join(RESULTS_FILE);
        let text = match std::fs::read_to_string(&path) {
            Ok(text) => text,
            Err(e) if e.kind() == io::ErrorKind::NotFound => {
                return Err(ResultsError::Missing { dir: dir.to_path_buf() })
            }
            Err(source) => return Err(ResultsError::Read { path, source }),
        };
        Self::parse(&text, sweep, path)
    }

    /// The table `text` (of the file `path`) of `sweep`: its header is `index`, the sweep's axis
    /// keys in order, then [`COLUMNS`], with or without [`Physical::KEYS`] after them; every row
    /// has that many fields and a whole-number index below the sweep's number of runs.
    pub fn parse(text: &str, sweep: &Sweep, path: PathBuf) -> Result<Self, ResultsError> {
        let malformed = |line: usize, message: String| ResultsError::Malformed {
            path: path.clone(),
            line,
            message,
        };
        let mut lines = records(text).map_err(|e| malformed(e.line, e.to_string()))?.into_iter();
        let columns = |physical: bool| -> Vec<String> {
            std::iter::once("index")
                .chain(sweep.axes.iter().map(|a| a.key.as_str()))
                .chain(COLUMNS)
                .chain(physical_columns(physical).iter().copied())
                .map(str::to_string)
                .collect()
        };
        let header = lines.next().unwrap_or_default();
        let Some(columns) = [columns(false), columns(true)].into_iter().find(|c| *c == header) else {
            return Err(malformed(
                1,
                format!(
                    "the header is '{}', the sweep's table has '{}' (and {} where its runs have units)",
                    header.join(","),
                    columns(false).join(","),
                    physical_columns(true).join(",")
                ),
            ));
        };
        let mut rows = Vec::new();
        for (k, fields) in lines.enumerate() {
            // records skip blank lines: the line number is the record's, counting the header
            let line = k + 2;
            if fields.len() != columns.len() {
                return Err(malformed(
                    line,
                    format!("{} fields, the header has {}", fields.len(), columns.len()),
                ));
            }
            let index = fields[0]
                .parse::<usize>()
                .ok()
                .filter(|&i| i < sweep.len())
                .ok_or_else(|| {
                    malformed(
                        line,
                        format!(
                            "index '{}' is not a run of the sweep (0 to {})",
                            fields[0],
                            sweep.len() - 1
                        ),
                    )
                })?;
            rows.push((index, fields));
        }
        Ok(Self { columns, rows, path })
    }

    /// The position of the column `name`.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::sweep::SweepFile;

    const BASE: &str = "index,film.beta,status,mechanism,e_c,e_onset,e_linear_onset,e_failure,e_fold,\
                        pattern_kind,anisotropy,wavelength,resolved,steps,wall_seconds";
    const ROW: &str = "1,2,runaway,snap-through,0.2,,,0.3,0.3,none,1,2,true,9,0.1";

    fn sweep() -> Sweep {
        let file = SweepFile::parse("scene = \"s\"\n[[axis]]\nkey = \"film.beta\"\nvalues = [1, 2]\n").unwrap();
        file.with_scene(String::new(), None).unwrap()
    }

    #[test]
    fn the_table_is_read_with_or_without_the_physical_columns_but_not_with_some() {
        let plain = Results::parse(&format!("{BASE}\n{ROW}\n"), &sweep(), PathBuf::new()).unwrap();
        assert_eq!((plain.columns.len(), plain.column("v_failure_kv")), (15, None));
        let units = format!(
            "{BASE},{}\n{ROW},6.2,6.2,,,9.3,9.1,9.3,9.6\n",
            physical_columns(true).join(",")
        );
        let with = Results::parse(&units, &sweep(), PathBuf::new()).unwrap();
        assert_eq!(with.column("v_failure_kv"), Some(19));
        assert_eq!(with.rows[0].1[19], "9.3");
        let some = format!("{BASE},v_c_kv\n{ROW},6.2\n");
        let e = Results::parse(&some, &sweep(), PathBuf::new()).unwrap_err().to_string();
        assert!(e.contains("line 1: the header is"), "{e}");
        assert!(e.contains("(and v_c_kv,e_c_mv_per_m,v_onset_kv"), "{e}");
    }
}
