//! `thinning bench fft`: the transform-pair table of [`thinning::study::fft_timing`] (the least
//! and the median of interleaved rounds, no criterion), printed in seconds per pair with GFLOP/s, the speedup over
//! one thread, the ratio to our fastest pair and, with `--fftw`, to FFTW's; the solver's steps
//! (`--steps`) are rows in the same units, so that those ratios are a step's cost in pair-times;
//! with `--json`, the table as JSON.

use std::io::Write;
use std::time::Duration;

use clap::Args;
use thinning::engine::fft::{Strategy, KERNELS};
use thinning::engine::lookup;
use thinning::number::Num;
use thinning::study::fft_timing::{default_subjects, pair_table, Subject, Table};

use crate::cli::CliError;

/// The long help of `--strategies`: the syntax, then one line per kernel of the table.
fn strategies_help() -> String {
    let kernels: Vec<String> = KERNELS
        .iter()
        .map(|k| format!("  {:<11} {}", k.name, k.description))
        .collect();
    format!(
        "Strategies (KERNEL[/bBLOCK][/serial]), comma-separated; default: every kernel at a few blocks\n\nKERNEL:\n{}",
        kernels.join("\n")
    )
}

/// Arguments of `thinning bench fft`.
#[derive(Debug, Args)]
pub(crate) struct FftArgs {
    /// Grid edges N (N x N), comma-separated
    #[arg(long = "n", value_delimiter = ',', allow_hyphen_values = true, default_values_t = [64u64, 128, 256, 512, 1024],
          value_parser = clap::value_parser!(u64).range(1..=8192))]
    n: Vec<u64>,
    /// Rayon pool sizes, comma-separated
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, default_values_t = [1u64, 2], value_parser = clap::value_parser!(u64).range(1..=256))]
    threads: Vec<u64>,
    /// Strategies (KERNEL[/bBLOCK][/serial]), comma-separated; default: every kernel at a few blocks
    #[arg(long, value_delimiter = ',', long_help = strategies_help())]
    strategies: Vec<Strategy>,
    /// Interleaved rounds per (N, threads); the table gives the least, the median and the quartiles over them
    #[arg(long, default_value_t = 15, value_parser = clap::value_parser!(u64).range(1..=10000))]
    rounds: u64,
    /// Shortest sample, in milliseconds (back-to-back pairs are timed together up to this)
    #[arg(long = "sample-ms", default_value_t = 5.0)]
    sample_ms: f64,
    /// Schemes whose whole step (the staged evaluations, the pointwise pass in this CPU's widest
    /// SIMD loop, the scheme's update) is timed as a row beside the pairs, comma-separated, or
    /// `none`; the problem is the creasing-spots film at E = 0.7 (benches/step.rs)
    #[arg(long, value_delimiter = ',', default_values_t = ["euler".to_string()])]
    steps: Vec<String>,
    /// Add FFTW 3 (FFTW_MEASURE, threads) as a row (needs a build with --features fftw)
    #[arg(long)]
    fftw: bool,
    /// The table as JSON on stdout: `rounds` and `rows`, one object per strategy, N and thread
    /// count (`n`, `threads`, `subject`, `median`, `q1`, `q3` in seconds per pair, `reps`)
    #[arg(long)]
    json: bool,
}

/// Run `thinning bench fft`.
pub(super) fn run(args: &FftArgs, out: &mut dyn Write) -> Result<(), CliError> {
    if !(args.sample_ms.is_finite() && args.sample_ms >= 0.0) {
        return Err(CliError::Usage(format!(
            "--sample-ms must be finite and >= 0 (got {})",
            Num(args.sample_ms)
        )));
    }
    let ours: Vec<Subject> = if args.strategies.is_empty() {
        default_subjects()
            .into_iter()
            .filter(|s| matches!(s, Subject::Ours(_)))
            .collect()
    } else {
        args.strategies.iter().map(|&s| Subject::Ours(s)).collect()
    };
    let subjects: Vec<Subject> = ours
        .into_iter()
        .chain(fftw_row(args.fftw)?)
        .chain(step_rows(&args.steps)?)
        .collect();
    let ns: Vec<usize> = args.n.iter().map(|&n| n as usize).collect();
    let threads: Vec<usize> = args.threads.iter().map(|&t| t as usize).collect();
    let table = pair_table(
        &ns,
        &threads,
        &subjects,
        args.rounds as usize,
        Duration::from_secs_f64(args.sample_ms * 1e-3),
    )?;
    if args.json {
        serde_json::to_writer_pretty(&mut *out, &table).map_err(std::io::Error::from)?;
        writeln!(out)?;
        return Ok(());
    }
    print(&table, out)
}

/// The FFTW row, if asked for and built in.
fn fftw_row(wanted: bool) -> Result<Option<Subject>, CliError> {
    if !wanted {
        return Ok(None);
    }
    #[cfg(feature = "fftw")]
    return Ok(Some(Subject::Fftw));
    #[cfg(not(feature = "fftw"))]
    Err(CliError::Usage(
        "--fftw needs a build with `--features fftw` (and libfftw3-dev)".to_string(),
    ))
}

/// The step rows of `names` (none for `none`).
fn step_rows(names: &[String]) -> Result<Vec<Subject>, CliError> {
    if names.iter().any(|n| n == "none") {
        return Ok(Vec::new());
    }
    names
        .iter()
        .map(|name| {
            lookup(name)
                .map(|info| Subject::Step(info.name))
                .map_err(|e| CliError::Usage(format!("--steps: {e} (or `none`)")))
        })
        .collect()
}

fn print(table: &Table, out: &mut dyn Write) -> Result<(), CliError> {
    writeln!(
        out,
        "# 2D real pair (r2c + c2r, f64), N x N; the least and the median of {} interleaved rounds \
         [quartiles]; GFLOP/s and the ratios at the least (noise on a shared machine only adds \
         time: the least round is the closest to the code's own cost, the median and quartiles \
         show the noise); GFLOP/s at 2 x 2.5 N^2 log2(N^2) per pair; a `SCHEME step` row is one \
         solver step (s/step), its / best and / fftw the step in pair-times",
        table.rounds
    )?;
    writeln!(
        out,
        "{:>5} {:>3} {:<22} {:>11} {:>11} {:>23} {:>7} {:>8} {:>8} {:>8}",
        "N", "thr", "strategy", "least s", "median s", "[q1, q3]", "GFLOP/s", "x 1 thr", "/ best", "/ fftw"
    )?;
    for r in &table.rows {
        let speedup = table
            .get(r.n, 1, r.subject)
            .filter(|_| r.threads != 1)
            .map(|one| format!("{:.2}", one.least / r.least))
            .unwrap_or_else(|| "-".to_string());
        let ratio = |to: Option<f64>| to.map_or_else(|| "-".to_string(), |t| format!("{:.2}", r.least / t));
        let here = || table.rows.iter().filter(|f| f.n == r.n && f.threads == r.threads);
        let best = here()
            .filter(|f| matches!(f.subject, Subject::Ours(_)))
            .map(|f| f.least)
            .min_by(f64::total_cmp);
        let fftw = here().find(|f| f.subject.is_fftw()).map(|f| f.least);
        let gflops = match r.subject {
            Subject::Step(_) => "-".to_string(),
            _ => format!("{:.2}", r.gflops()),
        };
        writeln!(
            out,
            "{:>5} {:>3} {:<22} {:>11.4e} {:>11.4e} [{:>9.3e}, {:>9.3e}] {:>7} {:>8} {:>8} {:>8}",
            r.n,
            r.threads,
            r.subject.label(),
            r.least,
            r.median,
            r.q1,
            r.q3,
            gflops,
            speedup,
            ratio(best),
            ratio(fftw)
        )?;
    }
    Ok(())
}
