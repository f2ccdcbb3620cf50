//! `thinning export REC.mcap --format npz --out FILE.npz` and `--format vti --out DIR`: a
//! recording's outputs for numpy or ParaView ([`thinning::record::export`]), streaming.

use std::io::Write;
use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};
use thinning::io::atomic::{check_writable, create_dirs};
use thinning::number::Num;
use thinning::record::export::{self, vti_name};
use thinning::record::Ending;

use super::paths::{self, Named, Overwrite};
use super::CliError;

/// What to export to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum Format {
    /// one numpy archive: t, e, lambda3 [outputs, ny, nx] and the scene
    Npz,
    /// a directory of VTK ImageData files, one an output, and a .pvd series for ParaView
    Vti,
}

/// Arguments of `thinning export`.
#[derive(Debug, Args)]
pub(crate) struct ExportArgs {
    /// The recording
    recording: PathBuf,
    /// The format
    #[arg(long, value_enum)]
    format: Format,
    /// Output: a .npz file (npz), or a directory (vti) that gets NAME_00000.vti, ... and NAME.pvd,
    /// NAME the recording's file name without its extension
    #[arg(long, value_name = "PATH")]
    out: PathBuf,
    #[command(flatten)]
    overwrite: Overwrite,
}

/// The series name of a vti export: the recording's file name without its extension.
fn series_name(recording: &Path) -> Result<String, CliError> {
    recording
        .file_stem()
        .and_then(|s| s.to_str())
        .filter(|s| !s.is_empty())
        .map(str::to_string)
        .ok_or_else(|| {
            CliError::Usage(format!(
                "the recording '{}' has no file name (in UTF-8) to name the series",
                recording.display()
            ))
        })
}

/// Check the npz output before reading: a `.npz` file, not the recording, not there (or
/// `--overwrite`), writable.
fn check_npz(args: &ExportArgs) -> Result<(), CliError> {
    let is_npz = args.out.extension().is_some_and(|e| e.eq_ignore_ascii_case("npz"));
    if !is_npz {
        return Err(CliError::Usage(format!(
            "--out '{}': --format npz writes a .npz file: end it in .npz",
            args.out.display()
        )));
    }
    let out = [Named::new("--out", &args.out)];
    paths::check_outputs(&out, &[Named::new("the recording", &args.recording)], args.overwrite)
}

/// Check the vti outputs before reading: no file of the series (the .pvd, any file the .vti
/// pattern names) is the recording or exists without `--overwrite`, and the directory can be
/// made and written into.
fn check_vti(args: &ExportArgs, name: &str) -> Result<(), CliError> {
    let pvd = args.out.join(format!("{name}.pvd"));
    let pattern = args.out.join(format!("{name}_%05d.vti"));
    let mut files = paths::frame_files(&pattern.to_string_lossy());
    files.push(pvd.clone());
    let outputs: Vec<Named<'_>> = files.iter().map(|f| Named::new("--out", f)).collect();
    paths::not_an_input(&outputs, &[Named::new("the recording", &args.recording)])?;
    paths::not_existing(&outputs, args.overwrite)?;
    let unwritable = |source| CliError::Unwritable {
        by: "--out".to_string(),
        path: args.out.clone(),
        source,
    };
    create_dirs(&args.out).map_err(unwritable)?;
    check_writable(&pvd).map_err(unwritable)
}

/// Run `thinning export`.
pub(crate) fn run(args: &ExportArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let (done, what) = match args.format {
        Format::Npz => {
            check_npz(args)?;
            let done = export::npz(&args.recording, &args.out)?;
            (done, args.out.display().to_string())
        }
        Format::Vti => {
            let name = series_name(&args.recording)?;
            check_vti(args, &name)?;
            let done = export::vti(&args.recording, &args.out, &name)?;
            let series = done.files.last().expect("the .pvd is written last");
            let what = format!(
                "{} ({} files {} ...)",
                series.display(),
                done.files.len() - 1,
                vti_name(&name, 0)
            );
            (done, what)
        }
    };
    if let Ending::Unfinished { reason } = &done.ending {
        writeln!(
            out,
            "recording  {} is UNFINISHED ({reason}): exported its complete chunks",
            args.recording.display()
        )?;
    }
    let [nx, ny] = done.n;
    let [t0, t1] = done.t_range;
    writeln!(
        out,
        "exported   {} outputs of {nx} x {ny} points, t = {} .. {}, to {what}",
        done.outputs,
        Num(t0),
        Num(t1)
    )?;
    // what was read is exported; a corrupt file is then an error
    done.ending.check(&args.recording, done.outputs as u64)?;
    Ok(())
}
