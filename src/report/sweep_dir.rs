//! The directory of a sweep ([`crate::study::sweep`]):
//!
//! - `DIR/sweep.toml`: the sweep with its scene inline ([`Sweep::to_toml`]), which the
//!   directory's runs belong to;
//! - `DIR/runs/NNNNN.json` (five digits, more past 99999): one ended run,
//!   `{"index", "overrides": {KEY: VALUE, ...}, "summary": {...}}` with the axes' values in axis
//!   order and the run's whole summary ([`crate::run::Summary`]);
//! - `DIR/results.csv`: one row per run present, in index order, columns `index`, one per axis
//!   key (the value as TOML, e.g. `[1.25, 1.0]`), then [`COLUMNS`]; an empty cell for null,
//!   numbers in Rust's shortest round-trip form.
//!
//! The CSV is made from the runs' files alone, so a sweep run whole and one merged from its
//! shards write the same results.

use std::io::{self, Write};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize, Serializer};
use thiserror::Error;

use crate::io::csv::field;
use crate::run::Summary;
use crate::study::sweep::{toml_text, Sweep};

/// The sweep file of a sweep's directory.
pub const SWEEP_FILE: &str = "sweep.toml";
/// The directory of the runs' files.
pub const RUNS_DIR: &str = "runs";
/// The results table.
pub const RESULTS_FILE: &str = "results.csv";

/// The columns of `results.csv` after `index` and the axes' keys, in order.
pub const COLUMNS: [&str; 11] = [
    "status",
    "mechanism",
    "e_c",
    "e_onset",
    "e_linear_onset",
    "e_failure",
    "pattern_kind",
    "anisotropy",
    "wavelength",
    "steps",
    "wall_seconds",
];

/// The file of run `run` in the sweep's directory `dir`.
pub fn run_path(dir: &Path, run: usize) -> PathBuf {
    dir.join(RUNS_DIR).join(format!("{run:05}.json"))
}

/// The axes' values of run `run`, serialised as a map in axis order.
struct Overrides<'a>(Vec<(&'a str, &'a toml::Value)>);

impl Serialize for Overrides<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_map(self.0.iter().copied())
    }
}

/// The file of an ended run, as written.
#[derive(Serialize)]
struct RunOut<'a> {
    index: usize,
    overrides: Overrides<'a>,
    summary: &'a Summary,
}

/// The JSON of run `run` of `sweep`, ended with `summary`.
pub fn run_json(sweep: &Sweep, run: usize, summary: &Summary) -> serde_json::Result<String> {
    serde_json::to_string_pretty(&RunOut {
        index: run,
        overrides: Overrides(sweep.overrides(run)),
        summary,
    })
}

/// What the results table reads of a run's file.
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct RunFile {
    /// the run's index
    pub index: usize,
    /// the axes' values, as JSON
    pub overrides: serde_json::Map<String, serde_json::Value>,
    /// the summary's columns
    pub summary: SummaryColumns,
}

/// The columns of a summary in the results table.
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct SummaryColumns {
    /// completed, runaway, breakdown, interrupted or failed
    pub status: String,
    /// none, localised-thinning or snap-through
    pub mechanism: String,
    /// the model's threshold
    pub e_c: Option<f64>,
    /// the amplitude onset
    pub e_onset: Option<f64>,
    /// the linear onset on the grid
    pub e_linear_onset: Option<f64>,
    /// E at the failure event
    pub e_failure: Option<f64>,
    /// the final pattern
    pub pattern: PatternColumns,
    /// accepted steps
    pub steps: u64,
    /// wall-clock seconds
    pub wall_seconds: f64,
}

/// The final pattern's columns.
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct PatternColumns {
    /// spots, stripes or none (`pattern_kind`)
    pub kind: String,
    /// <k2^2>/<k1^2>
    pub anisotropy: Option<f64>,
    /// 2 pi / |k| of the strongest mode
    pub wavelength: Option<f64>,
}

/// A sweep directory that cannot be read as the sweep's.
#[derive(Debug, Error)]
pub enum SweepDirError {
    /// a file that cannot be read
    #[error("cannot read '{}': {source}", path.display())]
    Read {
        /// the file
        path: PathBuf,
        /// why
        source: io::Error,
    },
    /// a run's file that is not one
    #[error("'{}' is not a run's file: {message}", path.display())]
    NotARun {
        /// the file
        path: PathBuf,
        /// what is wrong
        message: String,
    },
    /// a run's file of another sweep, or of another run
    #[error("'{}' is not run {run} of this sweep: it holds run {index} with {found}, run {run} is {expected}", path.display())]
    OtherRun {
        /// the file
        path: PathBuf,
        /// the run the file is named for
        run: usize,
        /// the index in the file
        index: usize,
        /// its overrides, JSON
        found: String,
        /// the run's overrides in the sweep, JSON
        expected: String,
    },
}

/// The runs of a sweep's directory.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Runs {
    /// the runs' files that are present and parse, in index order
    pub present: Vec<RunFile>,
    /// the runs without such a file (none, or one that does not parse), in index order
    pub missing: Vec<usize>,
    /// of the missing, the files that do not parse as JSON (empty, cut short), with what the
    /// parser said: a rerun of the run replaces them
    pub broken: Vec<(PathBuf, String)>,
}

/// A run's file as found in the sweep's directory.
#[derive(Clone, Debug, PartialEq)]
pub enum Found {
    /// no file
    Missing,
    /// a file that does not parse as JSON (empty, cut short), with what the parser said
    Broken(String),
    /// the run's file
    Present(RunFile),
}

/// The file of run `run` of `sweep` in its directory `dir`. A file that is JSON but not a
/// run's file, or the file of another run (another sweep's), is an error.
pub fn read_run(dir: &Path, sweep: &Sweep, run: usize) -> Result<Found, SweepDirError> {
    let path = run_path(dir, run);
    let text = match std::fs::read_to_string(&path) {
        Ok(text) => text,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(Found::Missing),
        Err(source) => return Err(SweepDirError::Read { path, source }),
    };
    let file: RunFile = match serde_json::from_str(&text) {
        Ok(file) => file,
        Err(e) if e.is_eof() || e.is_syntax() => return Ok(Found::Broken(e.to_string())),
        Err(e) => {
            return Err(SweepDirError::NotARun {
                path,
                message: e.to_string(),
            })
        }
    };
    let expected = expected_overrides(sweep, run);
    if file.index != run || file.overrides != expected {
        return Err(SweepDirError::OtherRun {
            path,
            run,
            index: file.index,
            found: serde_json::Value::Object(file.overrides).to_string(),
            expected: serde_json::Value::Object(expected).to_string(),
        });
    }
    Ok(Found::Present(file))
}

/// The runs of `sweep` in its directory `dir` ([`read_run`] of each).
pub fn read_runs(dir: &Path, sweep: &Sweep) -> Result<Runs, SweepDirError> {
    let mut runs = Runs::default();
    for run in 0..sweep.len() {
        match read_run(dir, sweep, run)? {
            Found::Present(file) => runs.present.push(file),
            Found::Missing => runs.missing.push(run),
            Found::Broken(message) => {
                runs.missing.push(run);
                runs.broken.push((run_path(dir, run), message));
            }
        }
    }
    Ok(runs)
}

/// The overrides of run `run` as its file holds them.
fn expected_overrides(sweep: &Sweep, run: usize) -> serde_json::Map<String, serde_json::Value> {
    sweep
        .overrides(run)
        .into_iter()
        .map(|(k, v)| {
            (
                k.to_string(),
                serde_json::to_value(v).unwrap_or(serde_json::Value::Null),
            )
        })
        .collect()
}

/// Write the results table of `runs` (files of `sweep`'s runs, in index order); the rows written.
pub fn write_results<W: Write>(sweep: &Sweep, runs: &[RunFile], mut out: W) -> io::Result<usize> {
    let keys = sweep.axes.iter().map(|a| field(&a.key));
    let header: Vec<String> = std::iter::once("index".to_string())
        .chain(keys)
        .chain(COLUMNS.iter().map(|c| c.to_string()))
        .collect();
    writeln!(out, "{}", header.join(","))?;
    for run in runs {
        let values = sweep
            .overrides(run.index)
            .into_iter()
            .map(|(_, v)| field(&toml_text(v)));
        let cells: Vec<String> = std::iter::once(run.index.to_string())
            .chain(values)
            .chain(columns(&run.summary))
            .collect();
        writeln!(out, "{}", cells.join(","))?;
    }
    out.flush()?;
    Ok(runs.len())
}

/// The cells of [`COLUMNS`] of a summary.
fn columns(s: &SummaryColumns) -> [String; 11] {
    let number = |x: Option<f64>| x.map_or(String::new(), |x| x.to_string());
    [
        field(&s.status),
        field(&s.mechanism),
        number(s.e_c),
        number(s.e_onset),
        number(s.e_linear_onset),
        number(s.e_failure),
        field(&s.pattern.kind),
        number(s.pattern.anisotropy),
        number(s.pattern.wavelength),
        s.steps.to_string(),
        s.wall_seconds.to_string(),
    ]
}
