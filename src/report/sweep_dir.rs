//! The directory of a sweep ([`crate::study::sweep`]):
//!
//! - `DIR/sweep.toml`: the sweep with its scene inline ([`Sweep::to_toml`]), which the
//!   directory's runs belong to;
//! - `DIR/runs/NNNNN.json` (five digits, more past 99999): one ended run,
//!   `{"index", "overrides": {KEY: VALUE, ...}, "summary": {...}}` with the axes' values in axis
//!   order and the run's whole summary ([`crate::run::Summary`]);
//! - `DIR/results.csv`: one row per run present, in index order, columns `index`, one per axis
//!   key (the value as TOML, e.g. `[1.25, 1.0]`), then [`COLUMNS`], then, when a run's summary
//!   has them (a scene with `[units]`), the physical columns [`Physical::KEYS`] (kV, MV/m, s); an
//!   empty cell for null, numbers in Rust's shortest round-trip form;
//! - `DIR/sweep.lock`: the directory's advisory lock ([`DirLock`]), held shared by every
//!   process running the sweep, exclusively by the one that writes `sweep.toml`;
//! - `DIR/runs/NNNNN.lock`: the claim of a run in progress ([`DirLock::claim`]), locked by the
//!   process running it, removed when it lets go of the run.
//!
//! The CSV is made from the runs' files alone, so a sweep run whole and one merged from its
//! shards write the same results.
//!
//! The locks are `flock`s: they end with the process that holds them, however it ends. Where
//! the file system has none, nothing is locked ([`DirLock::unlocked`] says why).

use std::fs::{File, OpenOptions, TryLockError};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::time::Duration;

use serde::{Deserialize, Serialize, Serializer};
use thiserror::Error;

use crate::io::csv::field;
use crate::run::{Physical, Summary};
use crate::study::sweep::{toml_text, Sweep};

/// The sweep file of a sweep's directory.
pub const SWEEP_FILE: &str = "sweep.toml";
/// The directory of the runs' files.
pub const RUNS_DIR: &str = "runs";
/// The results table.
pub const RESULTS_FILE: &str = "results.csv";
/// The directory's lock.
pub const LOCK_FILE: &str = "sweep.lock";

/// The columns of `results.csv` after `index` and the axes' keys, in order.
pub const COLUMNS: [&str; 13] = [
    "status",
    "mechanism",
    "e_c",
    "e_onset",
    "e_linear_onset",
    "e_failure",
    "e_fold",
    "pattern_kind",
    "anisotropy",
    "wavelength",
    "resolved",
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
    /// none, localised-thinning, snap-through or breakdown
    pub mechanism: String,
    /// the model's threshold
    pub e_c: Option<f64>,
    /// the amplitude onset
    pub e_onset: Option<f64>,
    /// the linear onset on the grid
    pub e_linear_onset: Option<f64>,
    /// E at the failure event
    pub e_failure: Option<f64>,
    /// E past the fold (missing in the files of runs made before the summary had it)
    pub e_fold: Option<f64>,
    /// whether the grid resolved the fastest mode (missing likewise: an empty cell)
    pub resolved: Option<bool>,
    /// the final pattern
    pub pattern: PatternColumns,
    /// the results in physical units (a scene with `[units]`), the columns [`Physical::KEYS`]
    pub physical: Option<Physical>,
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
    /// a lock that cannot be taken
    #[error("cannot lock '{}': {source}", path.display())]
    Lock {
        /// the lock file
        path: PathBuf,
        /// why
        source: io::Error,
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
    Present(Box<RunFile>),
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
    Ok(Found::Present(Box::new(file)))
}

/// The runs `which` (in index order) of `sweep` in its directory `dir` ([`read_run`] of each).
pub fn read_runs(dir: &Path, sweep: &Sweep, which: impl IntoIterator<Item = usize>) -> Result<Runs, SweepDirError> {
    let mut runs = Runs::default();
    for run in which {
        match read_run(dir, sweep, run)? {
            Found::Present(file) => runs.present.push(*file),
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
/// The physical columns follow [`COLUMNS`] when any run has them (empty cells in a run without).
pub fn write_results<W: Write>(sweep: &Sweep, runs: &[RunFile], mut out: W) -> io::Result<usize> {
    let physical = runs.iter().any(|r| r.summary.physical.is_some());
    let keys = sweep.axes.iter().map(|a| field(&a.key));
    let header: Vec<String> = std::iter::once("index".to_string())
        .chain(keys)
        .chain(COLUMNS.iter().map(|c| c.to_string()))
        .chain(physical_columns(physical).iter().map(|c| c.to_string()))
        .collect();
    writeln!(out, "{}", header.join(","))?;
    for run in runs {
        let values = sweep
            .overrides(run.index)
            .into_iter()
            .map(|(_, v)| field(&toml_text(v)));
        let units = physical.then(|| run.summary.physical.unwrap_or_default().values().map(number));
        let cells: Vec<String> = std::iter::once(run.index.to_string())
            .chain(values)
            .chain(columns(&run.summary))
            .chain(units.into_iter().flatten())
            .collect();
        writeln!(out, "{}", cells.join(","))?;
    }
    out.flush()?;
    Ok(runs.len())
}

/// The physical columns of a table: [`Physical::KEYS`] where it has them, else none.
pub fn physical_columns(present: bool) -> &'static [&'static str] {
    if present {
        &Physical::KEYS
    } else {
        &[]
    }
}

/// A number's cell: Rust's shortest round-trip form, empty for null.
fn number(x: Option<f64>) -> String {
    x.map_or(String::new(), |x| x.to_string())
}

/// The cells of [`COLUMNS`] of a summary.
fn columns(s: &SummaryColumns) -> [String; 13] {
    [
        field(&s.status),
        field(&s.mechanism),
        number(s.e_c),
        number(s.e_onset),
        number(s.e_linear_onset),
        number(s.e_failure),
        number(s.e_fold),
        field(&s.pattern.kind),
        number(s.pattern.anisotropy),
        number(s.pattern.wavelength),
        s.resolved.map_or(String::new(), |r| r.to_string()),
        s.steps.to_string(),
        s.wall_seconds.to_string(),
    ]
}

/// The lock of a sweep's directory, held until dropped: exclusive when taken alone
/// ([`DirLock::take`]), shared after [`DirLock::share`].
#[derive(Debug)]
pub struct DirLock {
    /// the locked `DIR/sweep.lock` and its path; `None` where the file system has no locks
    file: Option<(File, PathBuf)>,
    /// why nothing is locked
    unlocked: Option<io::Error>,
}

impl DirLock {
    /// Lock the sweep's directory `dir` (which exists): exclusively when no other process holds
    /// its lock, so that the holder may write `sweep.toml`; else shared, waiting while another
    /// process holds it exclusively, once `sweep.toml` is there (the holder may only read it: no
    /// process writes it while another holds the lock). Where the file system has no locks
    /// (`flock` fails with other than "would block"), nothing is locked.
    pub fn take(dir: &Path) -> Result<Self, SweepDirError> {
        let path = dir.join(LOCK_FILE);
        let lock_error = |source| SweepDirError::Lock {
            path: path.clone(),
            source,
        };
        let file = open_lock(&path).map_err(lock_error)?;
        loop {
            match file.try_lock() {
                Ok(()) => break,
                Err(TryLockError::WouldBlock) => {}
                Err(TryLockError::Error(e)) => {
                    return Ok(DirLock {
                        file: None,
                        unlocked: Some(e),
                    })
                }
            }
            file.lock_shared().map_err(lock_error)?;
            if dir.join(SWEEP_FILE).is_file() {
                break;
            }
            // the exclusive holder ended without writing sweep.toml: try again
            file.unlock().map_err(lock_error)?;
            std::thread::sleep(Duration::from_millis(50));
        }
        Ok(DirLock {
            file: Some((file, path)),
            unlocked: None,
        })
    }

    /// Hold the lock shared from now on (the directory's `sweep.toml` is settled).
    pub fn share(&self) -> Result<(), SweepDirError> {
        match &self.file {
            Some((file, path)) => file.lock_shared().map_err(|source| SweepDirError::Lock {
                path: path.clone(),
                source,
            }),
            None => Ok(()),
        }
    }

    /// Why nothing is locked, where the file system has no locks.
    pub fn unlocked(&self) -> Option<&io::Error> {
        self.unlocked.as_ref()
    }

    /// Claim run `run` of `sweep` in its directory `dir` (this lock's): [`Claimed::Busy`] while
    /// another process holds its claim, [`Claimed::Done`] once its file is there, else the
    /// claim, held until dropped. Without locks every run not done is [`Claimed::Mine`].
    pub fn claim(&self, dir: &Path, sweep: &Sweep, run: usize) -> Result<Claimed, SweepDirError> {
        let claim = match self.file {
            Some(_) => match lock_claim(&claim_path(dir, run))? {
                Some(claim) => claim,
                None => return Ok(Claimed::Busy),
            },
            None => Claim { file: None },
        };
        match read_run(dir, sweep, run)? {
            Found::Present(found) => Ok(Claimed::Done(found)),
            Found::Missing | Found::Broken(_) => Ok(Claimed::Mine(claim)),
        }
    }
}

/// The claim file `path` locked, `None` while another process holds it. A file locked after
/// its holder removed it (opened before, locked after) is no claim: it is opened again.
fn lock_claim(path: &Path) -> Result<Option<Claim>, SweepDirError> {
    let lock_error = |source| SweepDirError::Lock {
        path: path.to_path_buf(),
        source,
    };
    loop {
        let file = open_lock(path).map_err(lock_error)?;
        match file.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => return Ok(None),
            Err(TryLockError::Error(e)) => return Err(lock_error(e)),
        }
        if still_at(&file, path).map_err(lock_error)? {
            return Ok(Some(Claim {
                file: Some((file, path.to_path_buf())),
            }));
        }
    }
}

/// Whether the open `file` is still the one at `path` (not removed or replaced since).
#[cfg(unix)]
fn still_at(file: &File, path: &Path) -> io::Result<bool> {
    use std::os::unix::fs::MetadataExt;
    let open = file.metadata()?;
    match std::fs::metadata(path) {
        Ok(there) => Ok((there.dev(), there.ino()) == (open.dev(), open.ino())),
        Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(false),
        Err(e) => Err(e),
    }
}

/// Whether the open `file` is still the one at `path`: elsewhere an open file cannot be removed.
#[cfg(not(unix))]
fn still_at(_: &File, _: &Path) -> io::Result<bool> {
    Ok(true)
}

/// `path` opened for a lock, created where it is not there.
fn open_lock(path: &Path) -> io::Result<File> {
    OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(path)
}

/// The claim file of run `run` in the sweep's directory `dir`.
pub fn claim_path(dir: &Path, run: usize) -> PathBuf {
    dir.join(RUNS_DIR).join(format!("{run:05}.lock"))
}

/// What claiming a run found.
#[derive(Debug)]
pub enum Claimed {
    /// the run is this process's to run, until the claim is dropped
    Mine(Claim),
    /// another process is running it
    Busy,
    /// its file is there (written by another process since it was looked for)
    Done(Box<RunFile>),
}

/// The claim of a run in progress: its lock file locked; dropped, the file is removed, then
/// unlocked (so a claim file is there only while its run is claimed, or after a process that
/// could not remove it, which the next claim locks as any other).
#[derive(Debug)]
pub struct Claim {
    /// the locked file and its path; `None` without locks
    file: Option<(File, PathBuf)>,
}

impl Drop for Claim {
    fn drop(&mut self) {
        if let Some((_, path)) = &self.file {
            // a file left behind is harmless: the next claim locks it
            let _ = std::fs::remove_file(path);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::sweep::SweepFile;

    /// A fresh directory `name` (with runs/) under the system's temporary directory.
    fn fresh(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("thinning-sweep-dir-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join(RUNS_DIR)).unwrap();
        dir
    }

    fn sweep() -> Sweep {
        let file = SweepFile::parse("scene = \"s\"\n[[axis]]\nkey = \"film.beta\"\nvalues = [1, 2]\n").unwrap();
        file.with_scene(String::new(), None).unwrap()
    }

    /// The file of run `index` of [`sweep`] with `physical` (JSON) in its summary, if given.
    fn run_file(index: usize, physical: Option<&str>) -> RunFile {
        let physical = physical.map_or(String::new(), |p| format!(r#", "physical": {p}"#));
        let text = format!(
            r#"{{"index": {index}, "overrides": {{"film.beta": {}}}, "summary": {{"status": "runaway",
            "mechanism": "snap-through", "e_c": 0.25, "e_onset": null, "e_linear_onset": null,
            "e_failure": 0.5, "e_fold": 0.5, "resolved": true, "pattern": {{"kind": "none",
            "anisotropy": null, "wavelength": null}}, "steps": 3, "wall_seconds": 0.5{physical}}}}}"#,
            index + 1
        );
        serde_json::from_str(&text).unwrap()
    }

    #[test]
    fn the_physical_columns_follow_when_a_run_has_them_and_are_empty_in_one_without() {
        let plain = [run_file(0, None), run_file(1, None)];
        let mut out = Vec::new();
        write_results(&sweep(), &plain, &mut out).unwrap();
        let text = String::from_utf8(out).unwrap();
        assert!(text.starts_with("index,film.beta,status,"), "{text}");
        assert!(text.lines().next().unwrap().ends_with(",steps,wall_seconds"), "{text}");
        let physical = r#"{"v_c_kv": 7.5, "e_c_mv_per_m": 7.5, "v_onset_kv": null, "t_onset_s": null,
            "v_failure_kv": 15.0, "t_failure_s": 2.5, "v_final_kv": 15.0, "t_final_s": null}"#;
        let runs = [run_file(0, Some(physical)), run_file(1, None)];
        let mut out = Vec::new();
        write_results(&sweep(), &runs, &mut out).unwrap();
        let text = String::from_utf8(out).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert!(
            lines[0].ends_with(&format!(",wall_seconds,{}", Physical::KEYS.join(","))),
            "{text}"
        );
        assert!(lines[1].ends_with(",0.5,7.5,7.5,,,15,2.5,15,"), "{text}");
        assert!(lines[2].ends_with(",0.5,,,,,,,,"), "{text}");
    }

    #[test]
    fn a_run_is_claimed_by_one_holder_at_a_time_and_its_claim_goes_with_it() {
        let dir = fresh("claims");
        let sweep = sweep();
        let first = DirLock::take(&dir).unwrap();
        std::fs::write(dir.join(SWEEP_FILE), sweep.to_toml()).unwrap();
        first.share().unwrap();
        // a second holder (another open file, as another process) shares the lock
        let second = DirLock::take(&dir).unwrap();
        let Claimed::Mine(claim) = first.claim(&dir, &sweep, 1).unwrap() else {
            panic!("run 1 is free")
        };
        assert!(claim_path(&dir, 1).is_file());
        assert!(matches!(second.claim(&dir, &sweep, 1).unwrap(), Claimed::Busy));
        drop(claim);
        assert!(!claim_path(&dir, 1).exists());
        // once the run's file is there, the run is done for whoever comes to it
        let summary = r#"{"status": "failed", "mechanism": "none", "e_c": null, "e_onset": null,
            "e_linear_onset": null, "e_failure": null, "e_fold": null, "resolved": true, "pattern": {"kind": "none", "anisotropy": null,
            "wavelength": null}, "steps": 3, "wall_seconds": 0.5}"#;
        let run = format!(r#"{{"index": 1, "overrides": {{"film.beta": 2}}, "summary": {summary}}}"#);
        std::fs::write(run_path(&dir, 1), run).unwrap();
        let Claimed::Done(found) = second.claim(&dir, &sweep, 1).unwrap() else {
            panic!("run 1 is done")
        };
        assert_eq!((found.index, found.summary.steps), (1, 3));
        assert!(!claim_path(&dir, 1).exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
