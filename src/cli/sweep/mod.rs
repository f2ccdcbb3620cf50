//! `thinning sweep SWEEP.toml --out DIR` ([`run`]): the runs of a sweep
//! ([`thinning::study::sweep`]), resumable, sharded, several at once; `thinning sweep merge DIR`
//! ([`merge`]): the results table from the runs present; `thinning sweep slurm` ([`slurm`]): the
//! batch scripts of a Slurm array job running the shards, and of the merge after it;
//! `thinning sweep plot DIR` ([`plot`]): a phase map of the results. The
//! directory's files are [`thinning::report::sweep_dir`]'s.

mod merge;
mod plot;
mod run;
mod slurm;

use std::io::Write;
use std::path::Path;

use clap::{Args, Subcommand};
use rayon::ThreadPoolBuilder;
use thinning::engine::memory::{bytes, Limit};
use thinning::report::sweep_dir::{run_path, DirLock, RunFile, LOCK_FILE};
use thinning::report::sweep_run;
use thinning::run::Status;
use thinning::study::sweep::Sweep;

use super::CliError;

/// Arguments of `thinning sweep`: a sweep to run, or one of the subcommands.
/// (the command's settings, `args_conflicts_with_subcommands` and `subcommand_negates_reqs`, are
/// on its variant in [`super::Command`]: `sweep FILE --out DIR` and `sweep merge DIR` both parse)
#[derive(Debug, Args)]
pub(crate) struct SweepArgs {
    #[command(subcommand)]
    command: Option<SweepCommand>,
    #[command(flatten)]
    run: run::RunArgs,
}

/// What `thinning sweep` does besides running a sweep.
#[derive(Debug, Subcommand)]
enum SweepCommand {
    /// The results table DIR/results.csv from the runs present in DIR; names the runs missing
    ///
    /// Reads DIR/sweep.toml and every DIR/runs/NNNNN.json of it; writes DIR/results.csv with one
    /// row per run present, in index order. Missing runs are named on stderr and the exit code is
    /// 1 (the table is written all the same); rerun the sweep (or its shards) to fill them in.
    #[command(
        verbatim_doc_comment,
        after_help = "Examples:
  thinning sweep merge out/sweep"
    )]
    Merge(merge::MergeArgs),
    /// Slurm batch scripts: DIR/sweep.sbatch (an array job, one shard a task) and DIR/merge.sbatch
    ///
    /// Validates the sweep, prepares DIR (sweep.toml, runs/, logs/) and writes the two scripts;
    /// array task I runs `thinning sweep DIR/sweep.toml --out DIR --shard I/N` (the copy of the
    /// sweep with its scene inline: the tasks need not see SWEEP.toml), so a task resubmitted
    /// alone (sbatch --array=I) runs its own shard; the merge is to run once all of them have
    /// ended (--dependency=afterany). Prints the two sbatch commands. Paths in the scripts are
    /// absolute (this binary's own, DIR's); every value that goes into them is one line of text.
    #[command(
        verbatim_doc_comment,
        after_help = "Examples:
  thinning sweep slurm prestretch.toml --out /scratch/prestretch --array 8 --time 02:00:00 --cpus-per-task 4
  thinning sweep slurm ci.toml --out out/ci --array 2 --partition debug"
    )]
    Slurm(slurm::SlurmArgs),
    /// A phase map: the runs of DIR/results.csv over two coordinates, coloured by a column
    ///
    /// One cell per run, centred on its (x, y) and reaching halfway to the neighbouring values.
    /// KEY is an axis key of DIR/sweep.toml, or a component of a list-valued one (film.stretch[0],
    /// voltage.points[1][0]). COLUMN is pattern_kind, mechanism, status or resolved (a legend of the
    /// categories), a numeric column (viridis, a colour bar), or a ratio of two (e_onset/e_c);
    /// runs without a value are grey, crossed ("none").
    #[command(
        verbatim_doc_comment,
        after_help = "Examples:
  thinning sweep plot out/prestretch --x film.stretch[0] --y film.stretch[1] --out map.png
  thinning sweep plot out/onset --x film.beta --log-x --y voltage.points[1][0] --color e_onset/e_c --out onset.svg"
    )]
    Plot(plot::PlotArgs),
}

/// Run `thinning sweep ...`; the exit code of a sweep that did its work (0, or 128 + the signal
/// that stopped it; 1 for `merge` with runs missing).
pub(crate) fn run(args: &SweepArgs, out: &mut dyn Write) -> Result<u8, CliError> {
    match &args.command {
        None => run::run(&args.run, out),
        Some(SweepCommand::Merge(a)) => merge::run(a, out),
        Some(SweepCommand::Slurm(a)) => slurm::run(a, out).map(|()| 0),
        Some(SweepCommand::Plot(a)) => plot::run(a, out).map(|()| 0),
    }
}

/// The sweep of the file `path` ([`thinning::report::sweep_run::load`]), a scene file beside it
/// read as `thinning run` reads one; its runs within `max_runs` (`--max-runs`) where given.
fn load(path: &Path, max_runs: Option<usize>) -> Result<Sweep, CliError> {
    sweep_run::load(path, max_runs, &super::run::scene_text)
}

/// The share of `memory` that each of `jobs` runs at once may use.
const SHARE: &str = "each run's share of the memory under --jobs";

/// Check every run of `sweep` against its share of `memory` with `jobs` runs at once, on a pool
/// of `cores` threads; the share. A run that fits `memory` but not its share is an error naming
/// --jobs and the share.
fn validate(sweep: &Sweep, memory: Limit, jobs: usize, cores: usize) -> Result<Limit, CliError> {
    let share = match jobs {
        0 | 1 => memory,
        _ => Limit {
            bytes: memory.bytes / jobs as u64,
            source: SHARE,
        },
    };
    let pool = ThreadPoolBuilder::new().num_threads(cores).build()?;
    pool.install(|| match sweep.validate(share) {
        Err(e) if share != memory && sweep.validate(memory).is_ok() => Err(CliError::Usage(format!(
            "--jobs {jobs}: each of the {jobs} runs at once may use {}, 1/{jobs} of the {} available ({}): {e}; \
             give fewer --jobs",
            bytes(share.bytes),
            bytes(memory.bytes),
            memory.source
        ))),
        result => result.map_err(CliError::from),
    })?;
    Ok(share)
}

/// Make the sweep's directory `dir` ready for `sweep` under its lock
/// ([`thinning::report::sweep_run::prepare`]), warning on stderr where it cannot be locked.
fn prepare(dir: &Path, sweep: &Sweep, sweep_path: &Path) -> Result<DirLock, CliError> {
    sweep_run::prepare(dir, (sweep, sweep_path), &super::run::scene_text, &mut |e| {
        eprintln!(
            "warning: '{}' cannot be locked ({e}): sweeps started into '{}' at the same time are not kept apart",
            dir.join(LOCK_FILE).display(),
            dir.display()
        );
    })
}

/// Name the runs of `present` (of `of` runs) that ended `failed` on stderr; the exit code: 1
/// with any, else 0.
fn failed(dir: &Path, present: &[RunFile], of: usize) -> Result<u8, CliError> {
    let status = Status::Failed.to_string();
    let failed: Vec<usize> = present
        .iter()
        .filter(|r| r.summary.status == status)
        .map(|r| r.index)
        .collect();
    let Some(&first) = failed.first() else {
        return Ok(0);
    };
    writeln!(
        std::io::stderr().lock(),
        "failed: {} of {of} runs ended failed: {} (each file says why, e.g. '{}')",
        failed.len(),
        ranges(&failed),
        run_path(dir, first).display()
    )
    .map_err(CliError::Stdout)?;
    Ok(1)
}

/// The most ranges [`ranges`] writes.
const RANGES: usize = 20;

/// Indices as ranges: `3, 5-7, 9`; past [`RANGES`] ranges, the first of them and how many
/// indices are left (`..., 40 (and 17 more)`).
fn ranges(indices: &[usize]) -> String {
    let mut parts: Vec<String> = Vec::new();
    let mut k = 0;
    while k < indices.len() {
        if parts.len() == RANGES {
            parts.push(format!("... (and {} more)", indices.len() - k));
            break;
        }
        let start = indices[k];
        while k + 1 < indices.len() && indices[k + 1] == indices[k] + 1 {
            k += 1;
        }
        parts.push(if indices[k] == start {
            start.to_string()
        } else {
            format!("{start}-{}", indices[k])
        });
        k += 1;
    }
    parts.join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn indices_read_as_ranges() {
        assert_eq!(ranges(&[]), "");
        assert_eq!(ranges(&[4]), "4");
        assert_eq!(ranges(&[0, 1, 2, 5, 7, 8]), "0-2, 5, 7-8");
        let odd: Vec<usize> = (0..100).map(|k| 2 * k + 1).collect();
        let first: Vec<String> = odd[..RANGES].iter().map(ToString::to_string).collect();
        assert_eq!(ranges(&odd), format!("{}, ... (and 80 more)", first.join(", ")));
    }
}
