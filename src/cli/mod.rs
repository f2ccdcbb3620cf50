//! The `thinning` command line (binary side): clap definitions and one module per subcommand.
//! Each subcommand parses into typed values, calls the library, and writes text or JSON to the
//! given output; errors come back as [`CliError`] with their exit code.

mod bench;
mod curve;
mod error;
mod inspect;
mod parse;
mod render;
mod run;
mod scenes;
mod stress;
mod table;
mod threshold;

use std::io::Write;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

pub use error::CliError;

/// Catastrophic thinning of dielectric elastomer films: thresholds, Table 1 and the paper's figures.
///
/// Fields are dimensionless, E = sqrt(eps/mu) V/h; stresses in units of the shear modulus mu.
#[derive(Debug, Parser)]
#[command(name = "thinning", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Onset of catastrophic thinning of one film (constrained: creasing; unconstrained: pull-in).
    Threshold(threshold::ThresholdArgs),
    /// The paper's Table 1: experiments and other theories beside our computed values.
    Table(table::TableArgs),
    /// The data (CSV) and plots (PNG/SVG) behind the paper's Fig. 4, Fig. 5 and the SM figure.
    Curve {
        #[command(subcommand)]
        which: curve::CurveCommand,
    },
    /// Simulate a scene: the gradient flow of lambda3 under a voltage protocol (default: creasing-spots).
    Run(run::RunArgs),
    /// The built-in scenes, one a line with what each shows; `scenes show NAME` prints one's TOML.
    Scenes(scenes::ScenesArgs),
    /// Stability stress: dt 1e-6..1e2, kappa 1..1e6, stretches 0.5..6, E up to 10 E_c, beta 0..1.
    Stress(stress::StressArgs),
    /// What a recording (MCAP) holds: topics, message counts, time and E ranges, how the run ended.
    Inspect(inspect::InspectArgs),
    /// A recording as an animated GIF, or PNG frames: lambda3 with a colour bar, t and E/E_c.
    Render(render::RenderArgs),
    /// Benchmarks on this machine: `bench fft` (transform pairs), `bench work-precision` (wall time against error).
    Bench {
        #[command(subcommand)]
        which: bench::BenchCommand,
    },
}

/// Run the parsed command line, writing results to `out`.
pub fn run(cli: Cli, out: &mut dyn Write) -> Result<(), CliError> {
    match cli.command {
        Command::Threshold(args) => threshold::run(&args, out),
        Command::Table(args) => table::run(&args, out),
        Command::Curve { which } => curve::run(&which, out),
        Command::Run(args) => run::run(&args, out),
        Command::Stress(args) => stress::run(&args, out),
        Command::Inspect(args) => inspect::run(&args, out),
        Command::Render(args) => render::run(&args, out),
        Command::Bench { which } => bench::run(&which, out),
        Command::Scenes(args) => scenes::run(&args, out),
    }
}

/// Report a command-line parse error: help and version go out in full; a usage error becomes one
/// line on stderr (clap's message without its usage block) with clap's exit code, 2.
pub fn report_parse_error(err: clap::Error) -> ExitCode {
    use clap::error::ErrorKind;
    let code = u8::try_from(err.exit_code()).unwrap_or(2);
    if matches!(
        err.kind(),
        ErrorKind::DisplayHelp | ErrorKind::DisplayVersion | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
    ) {
        // nothing sensible is left to do if even this cannot be printed
        let _ = err.print();
        return ExitCode::from(code);
    }
    let rendered = err.render().to_string();
    let line = rendered
        .lines()
        .map(str::trim)
        .take_while(|l| !l.starts_with("Usage:") && !l.starts_with("For more information"))
        .filter(|l| !l.is_empty() && !l.starts_with("tip:"))
        .collect::<Vec<_>>()
        .join(" ");
    let _ = writeln!(std::io::stderr(), "{line} (see --help)");
    ExitCode::from(code)
}
