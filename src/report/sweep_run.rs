//! A sweep run into its directory ([`crate::report::sweep_dir`]): the sweep file read
//! ([`load`]), the directory made ready under its lock ([`prepare`]), the runs not done found
//! ([`not_done`]), then each run claimed, run unless another process runs it or its file is
//! there, and its file written (atomically) as it ends ([`Place::execute_runs`]); a run stopped
//! by `interrupted` keeps nothing; then the results table, written atomically ([`write_table`]). What each ended run came to is handed to the caller's
//! `progress` (a bar, a log line): nothing is printed here.

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, PoisonError};
use std::time::Duration;

use rayon::ThreadPoolBuildError;
use thiserror::Error;

use crate::engine::memory::Limit;
use crate::io::atomic::{create_dirs, write_atomic};
use crate::report::sweep_dir::{
    read_run, run_json, run_path, write_results, Claim, Claimed, DirLock, Found, RunFile, SweepDirError, RUNS_DIR,
    SWEEP_FILE,
};
use crate::run::{Problem, RunError, Status, Summary};
use crate::scene::built_in;
use crate::study::sweep::{execute, Sweep, SweepError, SweepFile};

/// A sweep that cannot be run into its directory, or a run of it that wrote no file.
#[derive(Debug, Error)]
pub enum SweepRunError {
    /// A sweep file that cannot be read.
    #[error("cannot read sweep '{}': {source}", path.display())]
    ReadSweep {
        /// the file
        path: PathBuf,
        /// why
        source: std::io::Error,
    },
    /// The sweep's directory cannot be created or written into.
    #[error("output '{}' cannot be written: {source}", path.display())]
    OutputDir {
        /// the directory
        path: PathBuf,
        /// why
        source: std::io::Error,
    },
    /// The directory holds the runs of another sweep.
    #[error(
        "--out '{}' holds another sweep: its {SWEEP_FILE} is not the sweep of '{}' (its {part} differs); \
         give another directory",
        dir.display(),
        sweep.display()
    )]
    OtherSweep {
        /// the directory
        dir: PathBuf,
        /// the sweep file run into it
        sweep: PathBuf,
        /// the part of the sweep that differs
        part: &'static str,
    },
    /// A run's file could not be written.
    #[error("cannot write '{}': {source}", path.display())]
    Write {
        /// the file
        path: PathBuf,
        /// why
        source: std::io::Error,
    },
    /// A run's file could not be encoded.
    #[error("cannot encode JSON: {0}")]
    Json(#[from] serde_json::Error),
    /// A run that failed in its middle.
    #[error("sweep run {run}: {source}")]
    RunAt {
        /// the run's index
        run: usize,
        /// what the run said
        source: RunError,
    },
    /// A run whose problem could not be made.
    #[error(transparent)]
    Sweep(#[from] SweepError),
    /// The directory's claims could not be taken or read.
    #[error(transparent)]
    Dir(#[from] SweepDirError),
}

/// What the runs of this process came to.
#[derive(Debug, Default)]
pub struct Tally {
    /// runs that ended and wrote their file
    pub written: usize,
    /// of which ended `failed`
    pub failed: usize,
    /// runs whose file another process wrote while this one ran
    pub elsewhere: usize,
    /// runs that wrote no file (refused in their middle, or the file could not be written)
    pub errors: Vec<SweepRunError>,
}

/// What [`Place::execute_runs`] hands its `progress` as runs end.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Step {
    /// run `index` ended: its status and wall seconds, or `None` where it wrote no file
    Ended {
        /// the run
        index: usize,
        /// its status and wall-clock seconds, if its file was written
        written: Option<(Status, f64)>,
    },
    /// that many runs were found written by another process
    Elsewhere(usize),
}

impl Tally {
    /// Count a run that `ended`; whether to go on (not after a file that cannot be written: the
    /// next one would not be either).
    fn count(&mut self, ended: Result<Status, SweepRunError>) -> ControlFlow<()> {
        match ended {
            Ok(status) => {
                self.written += 1;
                self.failed += usize::from(status == Status::Failed);
                ControlFlow::Continue(())
            }
            Err(e @ SweepRunError::Write { .. }) => {
                self.errors.push(e);
                ControlFlow::Break(())
            }
            Err(e) => {
                self.errors.push(e);
                ControlFlow::Continue(())
            }
        }
    }
}

/// What the workers found of the runs they came to, besides the runs they ran.
#[derive(Default)]
struct Skipped {
    /// runs another process was running
    busy: Vec<usize>,
    /// runs whose file another process had written
    elsewhere: usize,
    /// the first run that could not be claimed or made; no run starts after it
    error: Option<SweepRunError>,
}

/// Where a pass over the runs reads and writes: the sweep, its directory and its lock, and each
/// run's share of the memory.
pub struct Place<'a> {
    /// the sweep's directory
    pub dir: &'a Path,
    /// the sweep
    pub sweep: &'a Sweep,
    /// the directory's lock, held shared
    pub lock: &'a DirLock,
    /// each run's share of the memory
    pub memory: Limit,
}

impl Place<'_> {
    /// The problem of run `run` and its claim, if this process is to run it: not while another
    /// process runs it (noted in `skipped`, or, where `wait`, waited for), nor once its file is
    /// there.
    fn start(
        &self,
        run: usize,
        wait: bool,
        skipped: &Mutex<Skipped>,
        interrupted: &dyn Fn() -> bool,
    ) -> Option<(Problem, Claim)> {
        let skipped = || skipped.lock().unwrap_or_else(PoisonError::into_inner);
        if skipped().error.is_some() {
            return None;
        }
        let made = self.claim(run, wait, interrupted).and_then(|claimed| match claimed {
            Claimed::Mine(claim) => Ok(Some((self.sweep.problem(run, self.memory)?, claim))),
            Claimed::Busy => {
                skipped().busy.push(run);
                Ok(None)
            }
            Claimed::Done(_) => {
                skipped().elsewhere += 1;
                Ok(None)
            }
        });
        made.unwrap_or_else(|e| {
            skipped().error.get_or_insert(e);
            None
        })
    }

    /// The claim of run `run`; where `wait`, none is busy: it is tried again every 0.1 s until
    /// its process lets go of it (or `interrupted` says true).
    fn claim(&self, run: usize, wait: bool, interrupted: &dyn Fn() -> bool) -> Result<Claimed, SweepRunError> {
        loop {
            match self.lock.claim(self.dir, self.sweep, run)? {
                Claimed::Busy if wait && !interrupted() => std::thread::sleep(Duration::from_millis(100)),
                claimed => return Ok(claimed),
            }
        }
    }

    /// Write the file of run `index`, ended with `summary`.
    fn write_run(&self, index: usize, summary: &Summary) -> Result<(), SweepRunError> {
        let path = run_path(self.dir, index);
        let json = run_json(self.sweep, index, summary)?;
        write_atomic(&path, json.as_bytes()).map_err(|source| SweepRunError::Write { path, source })
    }

    /// Run `pending`, `jobs` at once on `threads` threads each, writing each run's file as it
    /// ends and handing `progress` each step with the tally so far; a run stopped by
    /// `interrupted` keeps nothing. The runs another process is running are skipped, then
    /// waited for, and run where their file is not there when their process lets go of them.
    pub fn execute_runs(
        &self,
        pending: &[usize],
        (jobs, threads): (usize, usize),
        interrupted: &(dyn Fn() -> bool + Sync),
        progress: &mut dyn FnMut(Step, &Tally),
    ) -> Result<Tally, ThreadPoolBuildError> {
        let mut tally = Tally::default();
        let mut todo = pending.to_vec();
        for wait in [false, true] {
            let skipped = Mutex::new(Skipped::default());
            let start = |run| self.start(run, wait, &skipped, interrupted);
            // the claim of each run is let go of once its file is written, or it wrote none
            execute(
                &todo,
                (jobs, threads),
                interrupted,
                &start,
                &mut |index, result, _claim| {
                    let ended = match result {
                        // stopped by `interrupted`: nothing of it is kept
                        Ok(summary) if summary.status == Status::Interrupted => return ControlFlow::Continue(()),
                        Ok(summary) => self
                            .write_run(index, &summary)
                            .map(|()| (summary.status, summary.wall_seconds)),
                        Err(e) => Err(SweepRunError::RunAt { run: index, source: e }),
                    };
                    let written = ended.as_ref().ok().copied();
                    let go_on = tally.count(ended.map(|(status, _)| status));
                    progress(Step::Ended { index, written }, &tally);
                    go_on
                },
            )?;
            let skipped = skipped.into_inner().unwrap_or_else(PoisonError::into_inner);
            tally.elsewhere += skipped.elsewhere;
            progress(Step::Elsewhere(skipped.elsewhere), &tally);
            tally.errors.extend(skipped.error);
            todo = skipped.busy;
            if todo.is_empty() || interrupted() || !tally.errors.is_empty() {
                break;
            }
        }
        Ok(tally)
    }
}

/// The runs of a sweep not done: those without their file, and those whose file does not parse
/// (with why; a rerun replaces it), which are pending too.
#[derive(Debug, Default, PartialEq)]
pub struct NotDone {
    /// the runs to run, in order
    pub pending: Vec<usize>,
    /// of which those whose file does not parse, with why
    pub broken: Vec<(usize, String)>,
}

/// The runs of `mine` not done in `dir`.
pub fn not_done(dir: &Path, sweep: &Sweep, mine: &[usize]) -> Result<NotDone, SweepDirError> {
    let mut runs = NotDone::default();
    for &run in mine {
        match read_run(dir, sweep, run)? {
            Found::Present(_) => {}
            Found::Missing => runs.pending.push(run),
            Found::Broken(message) => {
                runs.pending.push(run);
                runs.broken.push((run, message));
            }
        }
    }
    Ok(runs)
}

/// The sweep of the file `path`, its scene resolved: the inline `scene_text`, else a scene file
/// at `scene` relative to the sweep file's directory (read by `scene_file`, which also takes
/// a built-in scene's name), else the built-in scene of that name; its runs counted, within
/// `max_runs` where given, else the file's own limit.
pub fn load<E: From<SweepRunError>>(
    path: &Path,
    max_runs: Option<usize>,
    scene_file: &dyn Fn(&Path) -> Result<String, E>,
) -> Result<Sweep, E> {
    let text = std::fs::read_to_string(path).map_err(|source| SweepRunError::ReadSweep {
        path: path.to_path_buf(),
        source,
    })?;
    let file = SweepFile::parse(&text).map_err(|e| SweepRunError::Sweep(e.in_file(path)))?;
    let scene_text = match &file.scene_text {
        Some(text) => text.clone(),
        None => {
            let beside = path.parent().unwrap_or(Path::new("")).join(&file.scene);
            match built_in(&file.scene) {
                Some(text) if !beside.is_file() => text.to_string(),
                _ => scene_file(&beside)?,
            }
        }
    };
    Ok(file.with_scene(scene_text, max_runs).map_err(SweepRunError::Sweep)?)
}

/// Make the sweep's directory `dir` (with runs/) ready for `sweep` (of the file `sweep_path`),
/// under its lock (held, shared, until the returned lock is dropped): its sweep.toml written,
/// or, where there is one, the same sweep (else [`SweepRunError::OtherSweep`]). The definition
/// is settled under the lock, so of two sweeps started into one directory at once the second is
/// refused before it runs anything, and the processes of one sweep hold it side by side. Where
/// the directory cannot be locked, `unlocked` is told why before anything is settled.
pub fn prepare<E: From<SweepRunError>>(
    dir: &Path,
    (sweep, sweep_path): (&Sweep, &Path),
    scene_file: &dyn Fn(&Path) -> Result<String, E>,
    unlocked: &mut dyn FnMut(&std::io::Error),
) -> Result<DirLock, E> {
    let runs = dir.join(RUNS_DIR);
    create_dirs(&runs).map_err(|source| SweepRunError::OutputDir { path: runs, source })?;
    let lock = DirLock::take(dir).map_err(SweepRunError::Dir)?;
    if let Some(e) = lock.unlocked() {
        unlocked(e);
    }
    settle(dir, (sweep, sweep_path), scene_file)?;
    lock.share().map_err(SweepRunError::Dir)?;
    Ok(lock)
}

/// Write DIR/sweep.toml, or check that the one there is `sweep`'s (the caller holds the lock).
fn settle<E: From<SweepRunError>>(
    dir: &Path,
    (sweep, sweep_path): (&Sweep, &Path),
    scene_file: &dyn Fn(&Path) -> Result<String, E>,
) -> Result<(), E> {
    let file = dir.join(SWEEP_FILE);
    if file.exists() {
        let there = load(&file, sweep.max_runs, scene_file)?;
        if let Some(part) = there.differs_from(sweep) {
            return Err(SweepRunError::OtherSweep {
                dir: dir.to_path_buf(),
                sweep: sweep_path.to_path_buf(),
                part,
            }
            .into());
        }
        return Ok(());
    }
    let text = format!(
        "# the sweep of this directory's runs, its scene inline (written by `thinning sweep`)\n{}",
        sweep.to_toml()
    );
    write_atomic(&file, text.as_bytes()).map_err(|source| SweepRunError::Write { path: file, source }.into())
}

/// Write the results table `path` of `sweep` from the runs `present` ([`write_results`]) at
/// once, replacing the file whole; its rows.
pub fn write_table(path: &Path, sweep: &Sweep, present: &[RunFile]) -> Result<usize, SweepRunError> {
    let mut csv = Vec::new();
    let written = write_results(sweep, present, &mut csv).and_then(|rows| write_atomic(path, &csv).map(|()| rows));
    written.map_err(|source| SweepRunError::Write {
        path: path.to_path_buf(),
        source,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_table_is_written_whole_or_names_its_file() {
        let file =
            SweepFile::parse("scene = \"creasing-spots\"\n[[axis]]\nkey = \"film.beta\"\nvalues = [1e-3]\n").unwrap();
        let sweep = file
            .with_scene(built_in("creasing-spots").unwrap().to_string(), None)
            .unwrap();
        let dir = std::env::temp_dir().join(format!("thinning-sweep-run-{}", std::process::id()));
        create_dirs(&dir).unwrap();
        let path = dir.join("results.csv");
        assert_eq!(write_table(&path, &sweep, &[]).unwrap(), 0);
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.starts_with("index,film.beta,status,"), "{text}");
        let missing = dir.join("no-such-dir").join("results.csv");
        let e = write_table(&missing, &sweep, &[]).unwrap_err();
        assert!(matches!(e, SweepRunError::Write { .. }), "{e:?}");
        assert!(
            e.to_string()
                .starts_with(&format!("cannot write '{}': ", missing.display())),
            "{e}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
