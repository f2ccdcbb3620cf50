//! `thinning sweep merge DIR`: DIR/results.csv from the runs' files present, the missing runs
//! named on stderr, with the runs' files that do not parse, and the runs that ended `failed`
//! (exit code 1 when any is missing or failed; the table is written all the same).

use std::io::Write;
use std::path::PathBuf;

use clap::Args;
use thinning::report::sweep_dir::{read_runs, write_results, RESULTS_FILE, SWEEP_FILE};

use super::super::paths::{self, Named};
use super::super::CliError;
use super::{failed, load, ranges};

/// Arguments of `thinning sweep merge`.
#[derive(Debug, Args)]
pub(crate) struct MergeArgs {
    /// The sweep's directory (with sweep.toml and runs/)
    #[arg(value_name = "DIR")]
    dir: PathBuf,
}

/// Run `thinning sweep merge DIR`: 0 with every run present, 1 with some missing or failed.
pub(crate) fn run(args: &MergeArgs, out: &mut dyn Write) -> Result<u8, CliError> {
    let file = args.dir.join(SWEEP_FILE);
    if !file.is_file() {
        return Err(CliError::Usage(format!(
            "'{}' is not a sweep's directory: it has no {SWEEP_FILE} (written by `thinning sweep`)",
            args.dir.display()
        )));
    }
    let sweep = load(&file, None)?;
    let results = args.dir.join(RESULTS_FILE);
    paths::writable(Named::new("DIR", &results))?;
    let runs = read_runs(&args.dir, &sweep, 0..sweep.len())?;
    let rows = paths::write_csv(&results, |csv| write_results(&sweep, &runs.present, csv))?;
    writeln!(
        out,
        "wrote {rows} rows of {} runs to {}",
        sweep.len(),
        results.display()
    )?;
    if runs.missing.is_empty() {
        return failed(&args.dir, &runs.present, sweep.len());
    }
    let mut stderr = std::io::stderr().lock();
    writeln!(
        stderr,
        "missing: {} of {} runs: {} (run the sweep again to fill them in)",
        runs.missing.len(),
        sweep.len(),
        ranges(&runs.missing)
    )
    .map_err(CliError::Stdout)?;
    for (path, message) in &runs.broken {
        writeln!(stderr, "missing: '{}' does not parse: {message}", path.display()).map_err(CliError::Stdout)?;
    }
    drop(stderr);
    failed(&args.dir, &runs.present, sweep.len())?;
    Ok(1)
}
