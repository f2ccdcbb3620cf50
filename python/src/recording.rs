//! `Recording(path)`: a recording's outputs as numpy arrays, read by the library's reader
//! ([`thinning::record::export::load`], what `thinning export --format npz` writes). Opening
//! reads the whole recording once: the times, fields E, scene and end record, and the fields
//! when they total at most [`FIELDS_AT_OPEN`] values (then kept: `.fields` and `.field(i)`
//! cost nothing more). The fields of a larger recording are read on the first use of `.fields`
//! (all of them, kept) or one at a time by `.field(i)` (read again each call until `.fields`
//! has been used).

use std::collections::BTreeMap;
use std::path::PathBuf;

use numpy::{PyArray1, PyArray2, PyArray3, PyArrayMethods};
use pyo3::exceptions::PyIndexError;
use pyo3::prelude::*;
use thinning::record::export::{load, load_within};
use thinning::record::reader::scene_source;

use crate::recording_error;

/// The most field values (float32, 4 bytes each: 1 GiB) a recording's opening reads and keeps.
const FIELDS_AT_OPEN: usize = 1 << 28;

/// A recording of a run (MCAP), read with the library's reader: an unfinished one up to its
/// last whole chunk, a corrupt one (or a file that is not a thinning recording) raises
/// RecordingError.
#[pyclass(module = "thinning")]
pub(crate) struct Recording {
    path: PathBuf,
    t: Vec<f64>,
    e: Vec<f64>,
    n: [usize; 2],
    scene: String,
    end: Option<BTreeMap<String, String>>,
    fields: Option<Py<PyArray3<f32>>>,
}

#[pymethods]
impl Recording {
    #[new]
    fn new(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let (scene, loaded) = py
            .allow_threads(|| {
                let scene = scene_source(&path)?;
                load_within(&path, FIELDS_AT_OPEN).map(|l| (scene, l))
            })
            .map_err(recording_error)?;
        let [nx, ny] = loaded.n;
        let count = loaded.t.len();
        let fields = match loaded.kept.len() == count {
            true => Some(
                PyArray1::from_vec(py, loaded.lambda3)
                    .reshape([count, ny, nx])?
                    .unbind(),
            ),
            false => None,
        };
        Ok(Recording {
            path,
            t: loaded.t,
            e: loaded.e,
            n: loaded.n,
            scene,
            end: loaded.end,
            fields,
        })
    }

    /// The time t of each output (float64).
    #[getter]
    fn times<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.t)
    }

    /// The field E of each output (float64).
    #[getter]
    fn e<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.e)
    }

    /// Every output's lambda3, float32 `(outputs, ny, nx)`: read when the recording opened if they
    /// total at most 1 GiB, else on first use, then kept.
    #[getter]
    fn fields<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<f32>>> {
        if let Some(f) = &self.fields {
            return Ok(f.bind(py).clone());
        }
        let path = &self.path;
        let loaded = py
            .allow_threads(|| load(path, 0..usize::MAX))
            .map_err(recording_error)?;
        let [nx, ny] = loaded.n;
        let count = loaded.kept.len();
        let array = PyArray1::from_vec(py, loaded.lambda3).reshape([count, ny, nx])?;
        self.fields = Some(array.clone().unbind());
        Ok(array)
    }

    /// Output `i`'s lambda3, float32 `(ny, nx)` (negative `i` from the end).
    fn field<'py>(&self, py: Python<'py>, i: isize) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let count = self.t.len();
        let k = if i < 0 { count as isize + i } else { i };
        if k < 0 || k as usize >= count {
            return Err(PyIndexError::new_err(format!("output {i} of a recording of {count}")));
        }
        let k = k as usize;
        let [nx, ny] = self.n;
        if let Some(f) = &self.fields {
            let one = f
                .bind(py)
                .readonly()
                .as_array()
                .index_axis(numpy::ndarray::Axis(0), k)
                .to_owned();
            return Ok(PyArray2::from_owned_array(py, one));
        }
        let path = &self.path;
        let loaded = py.allow_threads(|| load(path, k..k + 1)).map_err(recording_error)?;
        PyArray1::from_vec(py, loaded.lambda3).reshape([ny, nx])
    }

    /// The scene the run ran, with its overrides (TOML text).
    #[getter]
    fn scene(&self) -> &str {
        &self.scene
    }

    /// How the run ended (`completed`, `runaway`, ...), or `unfinished` for a recording without
    /// its end record.
    #[getter]
    fn status(&self) -> &str {
        self.end
            .as_ref()
            .and_then(|m| m.get("status"))
            .map_or("unfinished", String::as_str)
    }

    /// The end record (status, reason, the failure verdict, steps, final time and field) as a
    /// dict of strings, or None for an unfinished recording.
    #[getter]
    fn summary(&self) -> Option<BTreeMap<String, String>> {
        self.end.clone()
    }

    /// The recording's file.
    #[getter]
    fn path(&self) -> PathBuf {
        self.path.clone()
    }

    fn __len__(&self) -> usize {
        self.t.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Recording('{}': {} outputs of {}x{}, {})",
            self.path.display(),
            self.t.len(),
            self.n[0],
            self.n[1],
            self.status()
        )
    }
}
