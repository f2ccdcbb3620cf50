//! `thinning sweep SWEEP.toml --out DIR [--shard I/N] [--jobs J]`: validate every run, then
//! run those of the shard whose file DIR/runs/NNNNN.json is not there yet, J at once, each on
//! its share of the cores, writing each run's file (atomically) as it ends; a sweep run whole
//! then writes DIR/results.csv from all the runs' files. A run's file that does not parse
//! (empty, cut short) counts as not there: the run is run again and its file replaced.
//!
//! On a terminal a progress bar shows the runs; elsewhere (a log, e.g. Slurm's) each ended run
//! is a line on stderr, `run NNNNN STATUS in S s (k of n)`; `--quiet` shows neither.
//!
//! Without `--shard`, under a Slurm array (SLURM_ARRAY_TASK_ID set) the shard is
//! ID - SLURM_ARRAY_TASK_MIN of SLURM_ARRAY_TASK_COUNT. The cores are RAYON_NUM_THREADS where it
//! is set, else SLURM_CPUS_PER_TASK where it is set, else the machine's.
//!
//! SIGINT, SIGTERM or SIGHUP (a Slurm time limit sends SIGTERM) stops the runs in progress
//! within one step; they write nothing, the runs that ended before keep their files, and the
//! exit code is 128 + the signal. A run ending `failed` is a result like any other (its file
//! says so); a run the library refused in its middle writes no file and makes the exit code 1.

use std::io::{IsTerminal, Write};
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::time::Duration;

use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use thinning::io::atomic::write_atomic;
use thinning::report::sweep_dir::{read_run, read_runs, run_json, run_path, write_results, Found, RESULTS_FILE};
use thinning::run::{Problem, Status};
use thinning::study::sweep::{execute, threads_per_run, Shard, Sweep};

use super::super::paths::{self, Named};
use super::super::{memory, signals, CliError};
use super::{load, prepare, ranges};

/// Arguments of `thinning sweep SWEEP.toml`.
#[derive(Debug, Args)]
pub(crate) struct RunArgs {
    /// The sweep file (TOML: scene, [set], [[axis]] key and values)
    #[arg(value_name = "SWEEP.toml", required = true)]
    sweep: Option<PathBuf>,
    /// The sweep's directory: sweep.toml, runs/NNNNN.json, results.csv (an existing one resumes)
    #[arg(long, value_name = "DIR", required = true)]
    out: Option<PathBuf>,
    /// Run only the runs whose index is I modulo N (default: the Slurm array task's, else all)
    #[arg(long, value_name = "I/N", allow_hyphen_values = true)]
    shard: Option<Shard>,
    /// Runs at once, each on its share of the cores
    #[arg(long, value_name = "J", default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..))]
    jobs: u32,
    /// No progress bar, and no line per ended run where stderr is not a terminal
    #[arg(long)]
    quiet: bool,
}

/// The Slurm array's variables that give the shard.
const ARRAY_ID: &str = "SLURM_ARRAY_TASK_ID";
const ARRAY_MIN: &str = "SLURM_ARRAY_TASK_MIN";
const ARRAY_COUNT: &str = "SLURM_ARRAY_TASK_COUNT";

/// The shard of a Slurm array task, from the environment `var`: none outside an array
/// ([`ARRAY_ID`] unset); a variable missing or not a whole number is an error naming it.
fn slurm_shard(var: &dyn Fn(&str) -> Option<String>) -> Result<Option<Shard>, CliError> {
    if var(ARRAY_ID).is_none() {
        return Ok(None);
    }
    let whole = |name: &str| -> Result<usize, CliError> {
        let value = var(name)
            .ok_or_else(|| CliError::Usage(format!("{name} is not set (under a Slurm array, with {ARRAY_ID} set)")))?;
        value
            .trim()
            .parse()
            .map_err(|_| CliError::Usage(format!("{name}='{value}': expected a whole number >= 0")))
    };
    let (id, min, count) = (whole(ARRAY_ID)?, whole(ARRAY_MIN)?, whole(ARRAY_COUNT)?);
    let index = id
        .checked_sub(min)
        .ok_or_else(|| CliError::Usage(format!("{ARRAY_ID}={id} is below {ARRAY_MIN}={min}")))?;
    Shard::new(index, count)
        .map(Some)
        .map_err(|e| CliError::Usage(format!("the shard of {ARRAY_ID}, {ARRAY_MIN} and {ARRAY_COUNT}: {e}")))
}

/// The cores a sweep shares out: RAYON_NUM_THREADS (a number >= 1), else SLURM_CPUS_PER_TASK,
/// else the threads this process may run on.
fn cores(var: &dyn Fn(&str) -> Option<String>) -> Result<usize, CliError> {
    if let Some(n) = var("RAYON_NUM_THREADS").and_then(|v| v.trim().parse::<usize>().ok()) {
        if n >= 1 {
            return Ok(n);
        }
    }
    if let Some(v) = var("SLURM_CPUS_PER_TASK") {
        return match v.trim().parse::<usize>() {
            Ok(n) if n >= 1 => Ok(n),
            _ => Err(CliError::Usage(format!(
                "SLURM_CPUS_PER_TASK='{v}': expected a whole number >= 1"
            ))),
        };
    }
    Ok(std::thread::available_parallelism().map_or(1, |n| n.get()))
}

fn env(name: &str) -> Option<String> {
    std::env::var(name).ok()
}

/// The progress bar over `runs` runs, on a terminal without `--quiet`.
fn progress(runs: usize, quiet: bool) -> Option<ProgressBar> {
    if quiet || runs == 0 || !std::io::stderr().is_terminal() {
        return None;
    }
    let bar = ProgressBar::new(runs as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} runs  {msg}  {elapsed} (ETA {eta})")
            .expect("the template is valid")
            .progress_chars("=> "),
    );
    bar.set_message("0 failed");
    bar.enable_steady_tick(Duration::from_millis(500));
    Some(bar)
}

/// What the runs of this process came to.
#[derive(Default)]
struct Tally {
    /// runs that ended and wrote their file
    written: usize,
    /// of which ended `failed`
    failed: usize,
    /// runs that wrote no file (refused in their middle, or the file could not be written)
    errors: Vec<CliError>,
}

impl Tally {
    /// Count a run that `ended` (its status and wall time, or why it wrote no file), naming it
    /// on stderr where `log`; whether to go on (not after a file that cannot be written: the
    /// next one would not be either).
    fn count(
        &mut self,
        index: usize,
        ended: Result<(Status, f64), CliError>,
        pending: usize,
        log: bool,
    ) -> ControlFlow<()> {
        if log {
            let what = match &ended {
                Ok((status, seconds)) => format!("{status} in {seconds:.1} s"),
                Err(_) => "not written".to_string(),
            };
            let k = self.written + self.errors.len() + 1;
            eprintln!("run {index:05} {what} ({k} of {pending})");
        }
        match ended {
            Ok((status, _)) => {
                self.written += 1;
                self.failed += usize::from(status == Status::Failed);
                ControlFlow::Continue(())
            }
            Err(e @ CliError::Write { .. }) => {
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

/// Run `pending`, `jobs` at once on `threads` threads each, writing each run's file into `dir`
/// as it ends; a run stopped by a signal keeps nothing.
fn execute_runs(
    dir: &Path,
    sweep: &Sweep,
    pending: &[(usize, &Problem)],
    (jobs, threads): (usize, usize),
    quiet: bool,
) -> Result<Tally, CliError> {
    let bar = progress(pending.len(), quiet);
    // one line per ended run where there is no bar (a log, e.g. Slurm's)
    let log = bar.is_none() && !quiet;
    let mut tally = Tally::default();
    execute(pending, jobs, threads, &signals::interrupted, &mut |index, result| {
        let ended = match result {
            // stopped by a signal: nothing of it is kept
            Ok(summary) if summary.status == Status::Interrupted => return ControlFlow::Continue(()),
            Ok(summary) => write_run(dir, sweep, index, &summary).map(|()| (summary.status, summary.wall_seconds)),
            Err(e) => Err(CliError::RunAt { run: index, source: e }),
        };
        let go_on = tally.count(index, ended, pending.len(), log);
        if let Some(b) = &bar {
            b.inc(1);
            b.set_message(format!("{} failed", tally.failed + tally.errors.len()));
        }
        go_on
    })?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    Ok(tally)
}

/// Run `thinning sweep SWEEP.toml --out DIR`; the exit code (0; 128 + a signal that stopped it).
pub(crate) fn run(args: &RunArgs, out: &mut dyn Write) -> Result<u8, CliError> {
    let (Some(sweep_path), Some(dir)) = (&args.sweep, &args.out) else {
        return Err(CliError::Usage(
            "thinning sweep takes SWEEP.toml and --out DIR".to_string(),
        ));
    };
    let sweep = load(sweep_path)?;
    let problems = sweep.validate(memory::limit()?)?;
    let shard = match args.shard {
        Some(s) => s,
        None => slurm_shard(&env)?.unwrap_or(Shard::WHOLE),
    };
    let jobs = args.jobs as usize;
    let threads = threads_per_run(cores(&env)?, jobs);
    prepare(dir, &sweep, sweep_path)?;
    let results = dir.join(RESULTS_FILE);
    if shard.is_whole() {
        paths::writable(Named::new("--out", &results))?;
    }
    let mine: Vec<usize> = (0..sweep.len()).filter(|&r| shard.holds(r)).collect();
    let pending: Vec<(usize, &Problem)> = not_done(dir, &sweep, &mine)?
        .into_iter()
        .map(|r| (r, &problems[r]))
        .collect();
    signals::install().map_err(CliError::Signal)?;
    let tally = execute_runs(dir, &sweep, &pending, (jobs, threads), args.quiet)?;
    let before = mine.len() - pending.len();
    writeln!(
        out,
        "sweep      {} runs, shard {shard}: {} runs, {before} done before, {} now ({} failed), {} not written",
        sweep.len(),
        mine.len(),
        tally.written,
        tally.failed,
        tally.errors.len()
    )?;
    if let Some(code) = signals::exit_code() {
        writeln!(
            out,
            "stopped    by a signal: the runs in progress wrote nothing; run again to resume"
        )?;
        return finish(tally.errors, code);
    }
    if shard.is_whole() {
        let runs = read_runs(dir, &sweep)?;
        let rows = paths::write_csv(&results, |csv| write_results(&sweep, &runs.present, csv))?;
        writeln!(out, "results    {} ({rows} rows)", results.display())?;
        if !runs.missing.is_empty() && tally.errors.is_empty() {
            writeln!(out, "missing    runs {}", ranges(&runs.missing))?;
        }
    }
    finish(tally.errors, 0)
}

/// The runs of `mine` without their file in `dir`, or whose file does not parse (named once on
/// stderr: the rerun replaces it).
fn not_done(dir: &Path, sweep: &Sweep, mine: &[usize]) -> Result<Vec<usize>, CliError> {
    let mut pending = Vec::new();
    let mut broken = Vec::new();
    for &run in mine {
        match read_run(dir, sweep, run)? {
            Found::Present(_) => {}
            Found::Missing => pending.push(run),
            Found::Broken(message) => {
                pending.push(run);
                broken.push((run, message));
            }
        }
    }
    if let Some((first, message)) = broken.first() {
        let runs: Vec<usize> = broken.iter().map(|b| b.0).collect();
        eprintln!(
            "rerun      runs {}: their files do not parse ('{}': {message})",
            ranges(&runs),
            run_path(dir, *first).display()
        );
    }
    Ok(pending)
}

/// The exit `code`, or the errors of the runs that wrote no file.
fn finish(errors: Vec<CliError>, code: u8) -> Result<u8, CliError> {
    if errors.is_empty() {
        Ok(code)
    } else {
        Err(CliError::all(errors))
    }
}

/// Write the file of run `index`, ended with `summary`.
fn write_run(dir: &Path, sweep: &Sweep, index: usize, summary: &thinning::run::Summary) -> Result<(), CliError> {
    let path = run_path(dir, index);
    let json = run_json(sweep, index, summary)?;
    write_atomic(&path, json.as_bytes()).map_err(|source| CliError::Write { path, source })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vars<'a>(pairs: &'a [(&'a str, &'a str)]) -> impl Fn(&str) -> Option<String> + 'a {
        move |name| pairs.iter().find(|(k, _)| *k == name).map(|(_, v)| v.to_string())
    }

    #[test]
    fn a_slurm_array_task_takes_its_shard_from_the_environment() {
        assert_eq!(slurm_shard(&vars(&[])).unwrap(), None);
        let task = [(ARRAY_ID, "7"), (ARRAY_MIN, "5"), (ARRAY_COUNT, "4")];
        assert_eq!(slurm_shard(&vars(&task)).unwrap(), Some(Shard { index: 2, count: 4 }));
        for (bad, named) in [
            ([(ARRAY_ID, "x"), (ARRAY_MIN, "0"), (ARRAY_COUNT, "2")], ARRAY_ID),
            ([(ARRAY_ID, "1"), (ARRAY_MIN, "-1"), (ARRAY_COUNT, "2")], ARRAY_MIN),
            ([(ARRAY_ID, "1"), (ARRAY_MIN, "2"), (ARRAY_COUNT, "2")], ARRAY_MIN),
            ([(ARRAY_ID, "3"), (ARRAY_MIN, "0"), (ARRAY_COUNT, "2")], ARRAY_COUNT),
            ([(ARRAY_ID, "0"), (ARRAY_MIN, "0"), (ARRAY_COUNT, "")], ARRAY_COUNT),
        ] {
            let e = slurm_shard(&vars(&bad)).unwrap_err().to_string();
            assert!(e.contains(named), "{bad:?}: {e}");
        }
        let e = slurm_shard(&vars(&[(ARRAY_ID, "0"), (ARRAY_MIN, "0")]))
            .unwrap_err()
            .to_string();
        assert!(e.contains(ARRAY_COUNT), "{e}");
    }

    #[test]
    fn the_cores_come_from_rayon_then_slurm_then_the_machine() {
        assert_eq!(
            cores(&vars(&[("RAYON_NUM_THREADS", "3"), ("SLURM_CPUS_PER_TASK", "5")])).unwrap(),
            3
        );
        assert_eq!(
            cores(&vars(&[("RAYON_NUM_THREADS", "0"), ("SLURM_CPUS_PER_TASK", "5")])).unwrap(),
            5
        );
        assert!(cores(&vars(&[("SLURM_CPUS_PER_TASK", "two")])).is_err());
        assert!(cores(&vars(&[])).unwrap() >= 1);
    }
}
