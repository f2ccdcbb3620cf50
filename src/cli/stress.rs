//! `thinning stress`: the stability sweep of [`thinning::study::stress`], printed as a table.

use std::io::Write;

use clap::Args;
use thinning::study::stress::{run as sweep, Case, Sweep};

use super::CliError;

/// Arguments of `thinning stress`.
#[derive(Debug, Args)]
pub(crate) struct StressArgs {
    /// Grid points per side of each case
    #[arg(long, default_value_t = 16)]
    n: usize,
    /// Steps per case
    #[arg(long, default_value_t = 12)]
    steps: usize,
    /// Every case as JSON instead of the table
    #[arg(long)]
    json: bool,
}

/// One row of the table: the cases whose film description starts with `prefix`.
fn row(out: &mut dyn Write, label: &str, cases: &[&Case]) -> std::io::Result<()> {
    let completed = cases.iter().filter(|c| c.status == "completed").count();
    let rejected: u64 = cases.iter().map(|c| c.rejected).sum();
    let worst = cases
        .iter()
        .map(|c| c.worst_energy_rise)
        .fold(f64::NEG_INFINITY, f64::max);
    let nan = cases.iter().filter(|c| c.non_finite).count();
    writeln!(
        out,
        "{label:<28} {:>6} {:>10} {:>8} {:>9} {:>12.2e} {:>5}",
        cases.len(),
        completed,
        cases.len() - completed,
        rejected,
        worst,
        nan
    )
}

/// Run `thinning stress`.
pub(crate) fn run(args: &StressArgs, out: &mut dyn Write) -> Result<(), CliError> {
    if args.n < 2 || args.steps < 1 {
        return Err(CliError::Usage(format!(
            "--n {} --steps {}: need n >= 2 and steps >= 1",
            args.n, args.steps
        )));
    }
    let mut s = Sweep::full(args.n);
    s.steps = args.steps;
    let too_large = |why: String| CliError::Usage(format!("--n {}: {why}: lower --n", args.n));
    super::memory::limit()?
        .check(s.memory_estimate())
        .map_err(|e| too_large(format!("a case on {0} x {0} points {e}", args.n)))?;
    let cases = sweep(&s).map_err(|e| too_large(e.to_string()))?;
    if args.json {
        writeln!(out, "{}", serde_json::to_string_pretty(&cases)?)?;
        return Ok(());
    }
    writeln!(
        out,
        "stability sweep, first-order scheme at fixed E, {}x{} grid, {} steps per case",
        args.n, args.n, args.steps
    )?;
    writeln!(
        out,
        "dt {:?}, kappa {:?}, stretch {:?}, E/E_c {:?}, beta {:?}\n",
        s.dt, s.kappa, s.stretch, s.e_over_ec, s.beta
    )?;
    writeln!(
        out,
        "{:<28} {:>6} {:>10} {:>8} {:>9} {:>12} {:>5}",
        "film", "cases", "completed", "runaway", "rejected", "worst rise", "NaN"
    )?;
    for label in [
        "constrained",
        "unconstrained equibiaxial",
        "unconstrained fixed-lambda1",
    ] {
        let group: Vec<&Case> = cases.iter().filter(|c| c.film.starts_with(label)).collect();
        row(out, label, &group)?;
    }
    let all: Vec<&Case> = cases.iter().collect();
    row(out, "all", &all)?;
    writeln!(
        out,
        "\nworst rise: largest energy increase between accepted steps over the case's energy scale"
    )?;
    Ok(())
}
