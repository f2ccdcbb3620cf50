//! `thinning table`: the paper's Table 1 with our computed values.

use std::io::Write;

use clap::Args;
use thinning::paper::table::table_one;

use super::error::CliError;

/// Arguments of `thinning table`.
#[derive(Debug, Args)]
pub(crate) struct TableArgs {
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

/// Run `thinning table`.
pub(crate) fn run(args: &TableArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let table = table_one()?;
    if args.json {
        writeln!(out, "{}", serde_json::to_string_pretty(&table)?)?;
    } else {
        write!(out, "{table}")?;
    }
    Ok(())
}
