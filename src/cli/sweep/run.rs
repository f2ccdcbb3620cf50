//! `thinning sweep SWEEP.toml --out DIR [--shard I/N] [--jobs J]`: count the runs (at most
//! `--max-runs`, else the file's `max_runs`, else 100,000), validate every run, then lock DIR
//! and run those of the shard whose file DIR/runs/NNNNN.json is not there yet, J at once, each
//! on its share of the cores and of the memory, writing each run's file (atomically) as it
//! ends; a sweep run whole then writes DIR/results.csv from all the runs' files. A run's file
//! that does not parse (empty, cut short) counts as not there: the run is run again and its
//! file replaced. The exit code is 1 when a run of the shard ended `failed` (named on stderr).
//!
//! Processes of one sweep share DIR (its lock is held shared; a sweep of another definition is
//! refused before it runs anything): each claims a run before it runs it, skips a run another
//! process is running, and at the end waits for those and runs any that their process left
//! unwritten (stopped by a signal), so two processes of one shard share its runs and each ends
//! with all of them written.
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
use std::path::{Path, PathBuf};
use std::time::Duration;

use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use thinning::report::sweep_dir::{read_runs, run_path, RESULTS_FILE};
use thinning::report::sweep_run::{self, Place, Step, SweepRunError, Tally};
use thinning::study::sweep::{threads_per_run, Shard, Sweep};

use super::super::paths::{self, Named};
use super::super::{memory, signals, CliError};
use super::{failed, load, prepare, ranges, validate};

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
    /// Runs at once, each on its share of the cores and of the memory
    #[arg(long, value_name = "J", default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..))]
    jobs: u32,
    /// The most runs the sweep may have (default: the sweep file's max_runs, else 100000)
    #[arg(long = "max-runs", value_name = "N", value_parser = max_runs)]
    max_runs: Option<usize>,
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

/// A `--max-runs`: a whole number >= 1.
pub(super) fn max_runs(v: &str) -> Result<usize, String> {
    match v.trim().parse::<usize>() {
        Ok(n) if n >= 1 => Ok(n),
        _ => Err(format!("'{v}' is not a number of runs: expected a whole number >= 1")),
    }
}

/// The cores a sweep shares out ([`thinning::study::sweep::cores`]); a bad SLURM_CPUS_PER_TASK is
/// bad input.
pub(super) fn cores(var: &dyn Fn(&str) -> Option<String>) -> Result<usize, CliError> {
    thinning::study::sweep::cores(var).map_err(|e| CliError::Usage(e.to_string()))
}

pub(super) fn env(name: &str) -> Option<String> {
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

/// Run `pending` ([`Place::execute_runs`]), showing a bar over them or, where there is none and
/// not `quiet`, a line per ended run on stderr (a log, e.g. Slurm's).
fn execute_runs(
    place: &Place,
    pending: &[usize],
    jobs_threads: (usize, usize),
    quiet: bool,
) -> Result<Tally, CliError> {
    let bar = progress(pending.len(), quiet);
    let log = bar.is_none() && !quiet;
    let tally = place.execute_runs(
        pending,
        jobs_threads,
        &signals::interrupted,
        &mut |step, tally| match step {
            Step::Ended { index, written } => {
                if log {
                    let what = match written {
                        Some((status, seconds)) => format!("{status} in {seconds:.1} s"),
                        None => "not written".to_string(),
                    };
                    let k = tally.written + tally.errors.len();
                    eprintln!("run {index:05} {what} ({k} of {})", pending.len());
                }
                if let Some(b) = &bar {
                    b.inc(1);
                    b.set_message(format!("{} failed", tally.failed + tally.errors.len()));
                }
            }
            Step::Elsewhere(n) => {
                if let Some(b) = &bar {
                    b.inc(n as u64);
                }
            }
        },
    )?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    Ok(tally)
}

/// Run `thinning sweep SWEEP.toml --out DIR`; the exit code (0; 1 with runs ended `failed`;
/// 128 + a signal that stopped it).
pub(crate) fn run(args: &RunArgs, out: &mut dyn Write) -> Result<u8, CliError> {
    let (Some(sweep_path), Some(dir)) = (&args.sweep, &args.out) else {
        return Err(CliError::Usage(
            "thinning sweep takes SWEEP.toml and --out DIR".to_string(),
        ));
    };
    let sweep = load(sweep_path, args.max_runs)?;
    let shard = match args.shard {
        Some(s) => s,
        None => slurm_shard(&env)?.unwrap_or(Shard::WHOLE),
    };
    let jobs = args.jobs as usize;
    let cores = cores(&env)?;
    let memory = validate(&sweep, memory::limit()?, jobs, cores)?;
    let lock = prepare(dir, &sweep, sweep_path)?;
    let results = dir.join(RESULTS_FILE);
    if shard.is_whole() {
        paths::writable(Named::new("--out", &results))?;
    }
    let mine: Vec<usize> = (0..sweep.len()).filter(|&r| shard.holds(r)).collect();
    let pending = not_done(dir, &sweep, &mine)?;
    signals::install().map_err(CliError::Signal)?;
    let place = Place {
        dir,
        sweep: &sweep,
        lock: &lock,
        memory,
    };
    let tally = execute_runs(&place, &pending, (jobs, threads_per_run(cores, jobs)), args.quiet)?;
    let before = mine.len() - pending.len();
    let elsewhere = match tally.elsewhere {
        0 => String::new(),
        n => format!(", {n} by another process"),
    };
    writeln!(
        out,
        "sweep      {} runs, shard {shard}: {} runs, {before} done before, {} now ({} failed), {} not written{elsewhere}",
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
    let runs = read_runs(dir, &sweep, mine.iter().copied())?;
    if shard.is_whole() {
        let rows = sweep_run::write_table(&results, &sweep, &runs.present)?;
        writeln!(out, "results    {} ({rows} rows)", results.display())?;
        if !runs.missing.is_empty() && tally.errors.is_empty() {
            writeln!(out, "missing    runs {}", ranges(&runs.missing))?;
        }
    }
    let code = failed(dir, &runs.present, mine.len())?;
    finish(tally.errors, code)
}

/// The runs of `mine` not done ([`sweep_run::not_done`]), those whose file does not parse named
/// once on stderr (the rerun replaces it).
fn not_done(dir: &Path, sweep: &Sweep, mine: &[usize]) -> Result<Vec<usize>, CliError> {
    let sweep_run::NotDone { pending, broken } = sweep_run::not_done(dir, sweep, mine)?;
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
fn finish(errors: Vec<SweepRunError>, code: u8) -> Result<u8, CliError> {
    if errors.is_empty() {
        Ok(code)
    } else {
        Err(CliError::all(errors.into_iter().map(CliError::from).collect()))
    }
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
}
