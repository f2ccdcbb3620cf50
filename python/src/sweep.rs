//! `sweep(sweep_file, out, jobs)`: a sweep run into its directory by the library's
//! [`thinning::report::sweep_run`], as `thinning sweep SWEEP --out OUT --jobs J` runs it (the
//! directory's lock, the runs already written kept, the results table written atomically), with
//! the GIL released. Ctrl-C stops the runs in progress before their next step; they write
//! nothing, so the directory resumes, and KeyboardInterrupt is raised.

use std::path::{Path, PathBuf};
use std::sync::atomic::Ordering;

use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use thinning::engine::memory::Limit;
use thinning::report::sweep_dir::{read_runs, SweepDirError, RESULTS_FILE};
use thinning::report::sweep_run::{self, Place, SweepRunError};
use thinning::scene::{built_in, BUILT_IN};
use thinning::study::sweep::{threads_per_run, Sweep};

use crate::run::{waiting, Stop};
use crate::{runtime_error, value_error, SceneError};

/// The memory each run may use: the module checks no run's memory (as `run` does not).
const UNLIMITED: Limit = Limit {
    bytes: u64::MAX,
    source: "no limit from Python",
};

/// A failure of the sweep as the exception it raises.
struct Failed(PyErr);

impl From<SweepRunError> for Failed {
    fn from(e: SweepRunError) -> Self {
        let message = e.to_string();
        Failed(match e {
            SweepRunError::ReadSweep { .. }
            | SweepRunError::OutputDir { .. }
            | SweepRunError::Write { .. }
            | SweepRunError::Dir(SweepDirError::Read { .. } | SweepDirError::Lock { .. }) => {
                PyOSError::new_err(message)
            }
            SweepRunError::Sweep(_) => SceneError::new_err(message),
            SweepRunError::OtherSweep { .. } | SweepRunError::Dir(_) => PyValueError::new_err(message),
            SweepRunError::Json(_) | SweepRunError::RunAt { .. } => runtime_error(message),
        })
    }
}

/// The scene file `path` of a sweep, or the built-in scene of that name.
fn scene_file(path: &Path) -> Result<String, Failed> {
    if path.is_file() {
        return std::fs::read_to_string(path).map_err(|e| {
            Failed(PyOSError::new_err(format!(
                "cannot read scene '{}': {e}",
                path.display()
            )))
        });
    }
    if let Some(text) = path.to_str().and_then(built_in) {
        return Ok(text.to_string());
    }
    let names: Vec<&str> = BUILT_IN.iter().map(|s| s.name).collect();
    Err(Failed(SceneError::new_err(format!(
        "scene '{}': no such file, and not a built-in scene ({})",
        path.display(),
        names.join(", ")
    ))))
}

/// Run the sweep of `file` into `dir`, `jobs` at once, until `stop` is asked.
fn run_sweep(file: &Path, dir: &Path, jobs: usize, stop: &Stop) -> Result<(), Failed> {
    // the CLI's rule, checked before anything is written: RAYON_NUM_THREADS, else a Slurm job's
    // SLURM_CPUS_PER_TASK, else the machine's
    let cores = thinning::study::sweep::cores(&|name| std::env::var(name).ok())
        .map_err(|e| Failed(PyValueError::new_err(e.to_string())))?;
    let sweep: Sweep = sweep_run::load(file, None, &scene_file)?;
    sweep.validate(UNLIMITED).map_err(SweepRunError::Sweep)?;
    let lock = sweep_run::prepare(dir, (&sweep, file), &scene_file, &mut |_| {})?;
    let all: Vec<usize> = (0..sweep.len()).collect();
    let pending = sweep_run::not_done(dir, &sweep, &all)
        .map_err(SweepRunError::Dir)?
        .pending;
    let place = Place {
        dir,
        sweep: &sweep,
        lock: &lock,
        memory: UNLIMITED,
    };
    let interrupted = || stop.asked.load(Ordering::SeqCst);
    let tally = place
        .execute_runs(
            &pending,
            (jobs, threads_per_run(cores, jobs)),
            &interrupted,
            &mut |_, _| {},
        )
        .map_err(|e| Failed(runtime_error(e)))?;
    if interrupted() {
        return Ok(());
    }
    let runs = read_runs(dir, &sweep, all).map_err(SweepRunError::Dir)?;
    sweep_run::write_table(&dir.join(RESULTS_FILE), &sweep, &runs.present)?;
    match tally.errors.into_iter().next() {
        Some(e) => Err(e.into()),
        None => Ok(()),
    }
}

/// Run the sweep of the file `sweep_file` into the directory `out`, `jobs` runs at once.
#[pyfunction]
#[pyo3(signature = (sweep_file, out, jobs=None))]
pub(crate) fn sweep(py: Python<'_>, sweep_file: PathBuf, out: PathBuf, jobs: Option<usize>) -> PyResult<()> {
    let jobs = jobs.unwrap_or(1);
    if jobs == 0 {
        return Err(value_error("", "jobs=0 is not allowed: jobs must be at least 1"));
    }
    let stop = Stop::default();
    let done = py.allow_threads(|| waiting(&stop, || run_sweep(&sweep_file, &out, jobs, &stop)));
    if let Some(e) = stop.taken() {
        return Err(e);
    }
    done.map_err(|Failed(e)| e)
}
