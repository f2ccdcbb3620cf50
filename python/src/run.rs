//! `scenes`, `scene_text` and `run`: a scene parsed as `thinning run` parses it, run on a pool of
//! its own with the GIL released, recorded where asked, each output handed to a Python callback.
//!
//! Ctrl-C: the run steps on a worker of the pool while the calling (main) thread waits for it
//! ([`waiting`]), taking the GIL every [`SIGNAL_POLL`] to let Python's signal handlers run
//! (`Python::check_signals`); a KeyboardInterrupt (or any exception a handler raises) stops the
//! run before its next step, the recording is finished, and then the exception is raised.

use std::ops::ControlFlow;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{channel, RecvTimeoutError};
use std::sync::{Mutex, PoisonError};
use std::time::Duration;

use numpy::PyArray2;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use thinning::record::recorded::{run_recorded, RecordedRun};
use thinning::record::Recorder;
use thinning::run::Frame;
use thinning::scene::{built_in, Scene, BUILT_IN};

use crate::{json, recording_error, runtime_error, scene_error, value_error};

/// How often the waiting thread lets Python's signal handlers run.
const SIGNAL_POLL: Duration = Duration::from_millis(5);

/// The built-in scenes: name -> what each shows (`thinning scenes`).
#[pyfunction]
pub(crate) fn scenes(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let out = PyDict::new(py);
    for s in &BUILT_IN {
        out.set_item(s.name, s.description)?;
    }
    Ok(out)
}

/// A built-in scene's TOML text (`thinning scenes show NAME`).
#[pyfunction]
pub(crate) fn scene_text(name: &str) -> PyResult<&'static str> {
    built_in(name).ok_or_else(|| {
        let names: Vec<&str> = BUILT_IN.iter().map(|s| s.name).collect();
        value_error(
            "",
            format!("'{name}' is not a built-in scene (known: {})", names.join(", ")),
        )
    })
}

/// The exception that stops the run, if any: the first one kept.
#[derive(Default)]
pub(crate) struct Stop {
    /// whether one was raised: the work stops before its next step
    pub(crate) asked: AtomicBool,
    error: Mutex<Option<PyErr>>,
}

impl Stop {
    fn raise(&self, e: PyErr) {
        self.error
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .get_or_insert(e);
        self.asked.store(true, Ordering::SeqCst);
    }

    pub(crate) fn taken(&self) -> Option<PyErr> {
        self.error.lock().unwrap_or_else(PoisonError::into_inner).take()
    }
}

/// Do `work` on a thread of its own while this one (without the GIL) waits for it, taking the
/// GIL every [`SIGNAL_POLL`] to let Python's signal handlers run; an exception they raise is
/// kept in `stop`, which `work` is to heed.
pub(crate) fn waiting<T: Send>(stop: &Stop, work: impl FnOnce() -> T + Send) -> T {
    let (done, wait) = channel();
    std::thread::scope(|s| {
        s.spawn(move || {
            // a closed channel: the waiting thread is gone, and nobody wants the result
            let _ = done.send(work());
        });
        loop {
            match wait.recv_timeout(SIGNAL_POLL) {
                Ok(result) => return result,
                Err(RecvTimeoutError::Timeout) => {
                    if let Err(e) = Python::with_gil(|py| py.check_signals()) {
                        stop.raise(e);
                    }
                }
                Err(RecvTimeoutError::Disconnected) => panic!("the worker ended without a result"),
            }
        }
    })
}

/// Hand output `f` to `callback(t, e, field)`, `field` a float64 array `(ny, nx)`; `False` from it
/// stops the run, an exception stops it and is raised after it.
fn call_back(callback: &Py<PyAny>, f: &Frame<'_>, stop: &Stop) -> ControlFlow<()> {
    Python::with_gil(|py| {
        let d = &f.output.diagnostics;
        let field = PyArray2::from_array(py, &f.lambda3);
        match callback.call1(py, (d.t, d.e, field)) {
            Ok(r) if r.bind(py).is(&*pyo3::types::PyBool::new(py, false)) => ControlFlow::Break(()),
            Ok(_) => ControlFlow::Continue(()),
            Err(e) => {
                stop.raise(e);
                ControlFlow::Break(())
            }
        }
    })
}

/// Run `scene` (TOML text, read from `file` if given: errors name it) with the overrides `sets`,
/// recorded to `mcap` (else the scene's `output.mcap`, if any); `callback` at every `every`-th
/// output. The summary as JSON text, as `thinning run --json` prints it.
#[pyfunction]
#[pyo3(signature = (text, sets, file=None, mcap=None, overwrite=false, callback=None, every=1))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn run(
    py: Python<'_>,
    text: &str,
    sets: Vec<String>,
    file: Option<PathBuf>,
    mcap: Option<PathBuf>,
    overwrite: bool,
    callback: Option<Py<PyAny>>,
    every: usize,
) -> PyResult<String> {
    if every == 0 {
        return Err(value_error("", "every=0 is not allowed: every must be at least 1"));
    }
    let scene = Scene::parse(text, &sets).map_err(|e| {
        scene_error(match &file {
            Some(f) => e.in_file(f),
            None => e,
        })
    })?;
    let mcap = mcap.or_else(|| scene.mcap.clone());
    let recorder = mcap
        .as_deref()
        .map(|p| Recorder::create(p, &scene, overwrite))
        .transpose()
        .map_err(recording_error)?;
    let stop = Stop::default();
    let pool = rayon::ThreadPoolBuilder::new().build().map_err(runtime_error)?;
    let (problem, stop) = (&scene.problem, &stop);
    let RecordedRun { result, recorded } = py.allow_threads(|| {
        waiting(stop, move || {
            // on a worker of the pool: the run's parallel work stays in it
            pool.install(move || {
                let mut seen = 0usize;
                let observer = &mut |f: &Frame<'_>| {
                    seen += 1;
                    match &callback {
                        Some(c) if (seen - 1).is_multiple_of(every) => call_back(c, f, stop),
                        _ => ControlFlow::Continue(()),
                    }
                };
                let interrupted = || stop.asked.load(Ordering::SeqCst);
                run_recorded(problem, recorder, observer, &interrupted)
            })
        })
    });
    if let Some(e) = stop.taken() {
        return Err(e);
    }
    recorded.map_err(recording_error)?;
    json(&result.map_err(runtime_error)?)
}
