//! `thinning bench fft` ([`fft`]): the transform-pair table of [`thinning::study::fft_timing`].
//!
//! `thinning bench work-precision SCENE` ([`work_precision`]): the ladder of
//! [`thinning::study::precision`].

mod fft;
mod work_precision;

use std::io::Write;

use clap::Subcommand;

use super::CliError;
pub(crate) use fft::FftArgs;
pub(crate) use work_precision::WorkPrecisionArgs;

/// What to benchmark.
#[derive(Debug, Subcommand)]
pub(crate) enum BenchCommand {
    /// The 2D real transform pair (r2c + c2r, f64) of every strategy, N x N grids.
    Fft(FftArgs),
    /// Wall time against error: each scheme over a ladder of dt (and tolerances) against a reference.
    WorkPrecision(WorkPrecisionArgs),
}

/// Run `thinning bench ...`.
pub(crate) fn run(cmd: &BenchCommand, out: &mut dyn Write) -> Result<(), CliError> {
    match cmd {
        BenchCommand::Fft(args) => fft::run(args, out),
        BenchCommand::WorkPrecision(args) => work_precision::run(args, out),
    }
}
