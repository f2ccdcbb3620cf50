//! `import thinning`: the library from Python. The native part, `thinning._thinning`: the linear
//! theory's reports and the runs as the CLI's JSON text (the package's `__init__.py` parses it,
//! so that the dicts are the CLI's `--json` output to the bit, non-finite numbers as `None`),
//! the fields of a run and of a recording as numpy arrays, sweeps run into their directories, and
//! the errors as exceptions.

mod linear;
mod recording;
mod results;
mod run;
mod sweep;

use std::fmt::Display;

use pyo3::create_exception;
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use thinning::record::RecordError;
use thinning::scene::SceneError as LibSceneError;

create_exception!(
    thinning,
    SceneError,
    PyValueError,
    "A scene that is not valid: the message names the key (and the file), as `thinning run` does."
);
create_exception!(
    thinning,
    RecordingError,
    PyOSError,
    "A recording that cannot be read (corrupt, not a thinning recording) or written."
);

/// A scene's error as [`SceneError`].
pub(crate) fn scene_error(e: LibSceneError) -> PyErr {
    SceneError::new_err(e.to_string())
}

/// A recording's error as [`RecordingError`].
pub(crate) fn recording_error(e: RecordError) -> PyErr {
    RecordingError::new_err(e.to_string())
}

/// Bad input as `ValueError`, the arguments `at` that gave it first.
pub(crate) fn value_error(at: &str, e: impl Display) -> PyErr {
    if at.is_empty() {
        PyValueError::new_err(e.to_string())
    } else {
        PyValueError::new_err(format!("{at}: {e}"))
    }
}

/// A computation that failed as `RuntimeError`.
pub(crate) fn runtime_error(e: impl Display) -> PyErr {
    PyRuntimeError::new_err(e.to_string())
}

/// JSON text of a report, as the CLI's `--json` prints it (compact).
pub(crate) fn json(value: &impl serde::Serialize) -> PyResult<String> {
    serde_json::to_string(value).map_err(runtime_error)
}

#[pymodule]
fn _thinning(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", thinning::VERSION)?;
    m.add("SceneError", py.get_type::<SceneError>())?;
    m.add("RecordingError", py.get_type::<RecordingError>())?;
    m.add_function(wrap_pyfunction!(linear::threshold, m)?)?;
    m.add_function(wrap_pyfunction!(linear::table, m)?)?;
    m.add_function(wrap_pyfunction!(linear::precursor, m)?)?;
    m.add_function(wrap_pyfunction!(linear::curve, m)?)?;
    m.add_function(wrap_pyfunction!(run::scenes, m)?)?;
    m.add_function(wrap_pyfunction!(run::scene_text, m)?)?;
    m.add_function(wrap_pyfunction!(run::run, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep, m)?)?;
    m.add_function(wrap_pyfunction!(results::read_results, m)?)?;
    m.add_class::<recording::Recording>()?;
    Ok(())
}
