//! `thinning layout REC.mcap --out layout.json [--overwrite]`: a Foxglove layout fitted to one
//! recording ([`thinning::record::layout`]), written whole (a temporary file renamed into place)
//! or, with `--out -`, to standard output.

use std::io::Write;
use std::path::PathBuf;

use clap::Args;
use thinning::io::atomic::{create_parent, write_atomic};
use thinning::number::Num;
use thinning::record::{fit, layout, Ending};

use super::paths::{self, Named, Overwrite};
use super::CliError;

/// Arguments of `thinning layout`.
#[derive(Debug, Args)]
#[command(
    after_help = "The 3D panel's camera looks down on the centre of the recording's /lambda3 grid \
(its size and cell size, from the first /lambda3 message) from a distance that frames it. /lambda3 is \
coloured (turbo) from the least min_lambda3 to the largest max_lambda3 of the /stats messages: every \
value the run's field took. Import the file in Foxglove: Layouts, Import from file."
)]
pub(crate) struct LayoutArgs {
    /// The recording
    recording: PathBuf,
    /// Write the layout JSON here; `-` for standard output
    #[arg(long, value_name = "PATH")]
    out: PathBuf,
    #[command(flatten)]
    overwrite: Overwrite,
}

/// Run `thinning layout`.
pub(crate) fn run(args: &LayoutArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let to_stdout = args.out.as_os_str() == "-";
    if !to_stdout {
        // not the recording itself, a directory, or (without --overwrite) a file that exists
        paths::check_outputs(
            &[Named::new("--out", &args.out)],
            &[Named::new("the recording", &args.recording)],
            args.overwrite,
        )?;
    }
    let fitted = fit(&args.recording)?;
    let mut json = serde_json::to_string_pretty(&layout(&fitted))?;
    json.push('\n');
    if to_stdout {
        out.write_all(json.as_bytes())?;
        if let Ending::Unfinished { reason } = &fitted.ending {
            // stdout carries the layout: the warning goes to stderr
            eprintln!(
                "warning: recording {} is UNFINISHED ({reason}): fitted to its complete chunks",
                args.recording.display()
            );
        }
        return fitted
            .ending
            .check(&args.recording, fitted.outputs as u64)
            .map_err(Into::into);
    }
    let write_err = |source| CliError::Write {
        path: args.out.clone(),
        source,
    };
    create_parent(&args.out).map_err(write_err)?;
    write_atomic(&args.out, json.as_bytes()).map_err(write_err)?;
    if let Ending::Unfinished { reason } = &fitted.ending {
        writeln!(
            out,
            "recording  {} is UNFINISHED ({reason}): fitted to its complete chunks",
            args.recording.display()
        )?;
    }
    let ([cx, cy], [lx, ly], [lo, hi]) = (fitted.centre, fitted.size, fitted.lambda3);
    writeln!(
        out,
        "layout     {} (domain {} x {} centred at ({}, {}); lambda3 {:.4} .. {:.4} over {} outputs)",
        args.out.display(),
        Num(lx),
        Num(ly),
        Num(cx),
        Num(cy),
        Num(lo),
        Num(hi),
        fitted.outputs
    )?;
    // fitted to what was read; a corrupt file is then an error
    fitted.ending.check(&args.recording, fitted.outputs as u64)?;
    Ok(())
}
