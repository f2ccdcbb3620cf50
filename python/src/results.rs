//! `read_results(dir)`: a sweep's results table (DIR/results.csv), read and checked against the
//! sweep of DIR/sweep.toml by the library's reader.

use std::path::{Path, PathBuf};

use pyo3::prelude::*;
use thinning::report::results::Results;
use thinning::report::sweep_dir::SWEEP_FILE;
use thinning::study::sweep::SweepFile;

use crate::value_error;

/// The table's column names and its rows (the index and each field as written).
type Table = (Vec<String>, Vec<Vec<String>>);

/// The sweep in `dir`'s sweep file and its results table.
fn read(dir: &Path) -> Result<Table, String> {
    let file = dir.join(SWEEP_FILE);
    let text = std::fs::read_to_string(&file).map_err(|e| {
        format!(
            "'{}' is not a sweep's directory: cannot read its {SWEEP_FILE}: {e}",
            dir.display()
        )
    })?;
    let parsed = SweepFile::parse(&text).map_err(|e| e.in_file(&file).to_string())?;
    let scene = parsed.scene_text.clone().ok_or_else(|| {
        format!(
            "'{}' has no scene inline, as `thinning sweep` writes it",
            file.display()
        )
    })?;
    let sweep = parsed.with_scene(scene, None).map_err(|e| e.to_string())?;
    let results = Results::read(dir, &sweep).map_err(|e| e.to_string())?;
    Ok((
        results.columns,
        results.rows.into_iter().map(|(_, fields)| fields).collect(),
    ))
}

/// A sweep's results table: its column names and rows of text fields.
#[pyfunction]
pub(crate) fn read_results(py: Python<'_>, dir: PathBuf) -> PyResult<Table> {
    py.allow_threads(|| read(&dir)).map_err(|e| value_error("", e))
}
