//! `thinning render REC.mcap --out onset.gif [--every K] [--scale S] [--fps F]`: a recording as an
//! animated GIF (or PNG frames with `--out frames/%04d.png`), streaming one output at a time.

use std::io::Write;
use std::path::{Path, PathBuf};

use clap::Args;
use thinning::io::atomic::check_writable;
use thinning::number::Num;
use thinning::record::{render, Ending, RenderOptions, RenderTarget};

use super::paths::{self, Named, Overwrite};
use super::CliError;

/// Arguments of `thinning render`.
#[derive(Debug, Args)]
pub(crate) struct RenderArgs {
    /// The recording
    recording: PathBuf,
    /// Output: a .gif file, or a PNG frame pattern such as frames/%04d.png
    #[arg(long, value_name = "PATH")]
    out: String,
    /// Render every K-th output (and the last)
    #[arg(long, value_name = "K", default_value_t = 1,
          value_parser = clap::value_parser!(u32).range(1..))]
    every: u32,
    /// Pixels per grid point (default: the field about 384 pixels across)
    #[arg(long, value_name = "S", value_parser = clap::value_parser!(u32).range(1..=64))]
    scale: Option<u32>,
    /// GIF frames per second, (0, 100]
    #[arg(long, value_name = "F", default_value_t = 10.0, value_parser = fps)]
    fps: f64,
    #[command(flatten)]
    overwrite: Overwrite,
}

fn fps(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|_| format!("'{s}' is not a number"))?;
    if v.is_finite() && v > 0.0 && v <= 100.0 {
        Ok(v)
    } else {
        Err(format!("{} is not in (0, 100]", Num(v)))
    }
}

/// Refuse an output that is the recording (by its name or through a symlink), that exists
/// without `--overwrite` (the GIF, or any existing file the PNG frame pattern names), or that
/// cannot be written ([`can_write`]).
fn check_output(args: &RenderArgs, target: &RenderTarget) -> Result<(), CliError> {
    let input = [Named::new("the recording", &args.recording)];
    let files = match target {
        RenderTarget::Gif(path) => vec![path.clone()],
        RenderTarget::Png(pattern) => paths::frame_files(pattern),
    };
    let outputs: Vec<Named<'_>> = files.iter().map(|f| Named::new("--out", f)).collect();
    paths::not_an_input(&outputs, &input)?;
    paths::not_existing(&outputs, args.overwrite)?;
    can_write(Path::new(&args.out))
}

/// Check, creating nothing (frames too large are refused later, with no directory left behind),
/// that the file `--out` names can be written: its directory, where it exists, takes a temporary
/// file; where it does not, its nearest existing ancestor is a directory (render makes the rest).
fn can_write(out: &Path) -> Result<(), CliError> {
    let unwritable = |source| CliError::Unwritable {
        by: "--out".to_string(),
        path: out.to_path_buf(),
        source,
    };
    let dir = out
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    if dir.is_dir() {
        return check_writable(out).map_err(unwritable);
    }
    match dir.ancestors().find(|a| a.exists()) {
        Some(file) if !file.is_dir() => Err(unwritable(std::io::Error::new(
            std::io::ErrorKind::NotADirectory,
            format!("'{}' is not a directory", file.display()),
        ))),
        _ => Ok(()),
    }
}

/// Run `thinning render`.
pub(crate) fn run(args: &RenderArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let target = RenderTarget::parse(&args.out).map_err(CliError::Usage)?;
    check_output(args, &target)?;
    let options = RenderOptions {
        every: args.every as usize,
        scale: args.scale.map(|s| s as usize),
        fps: args.fps,
        memory: super::memory::limit()?,
    };
    let r = render(&args.recording, &target, &options)?;
    if let Ending::Unfinished { reason } = &r.ending {
        writeln!(
            out,
            "recording  {} is UNFINISHED ({reason}): rendered its complete chunks",
            args.recording.display()
        )?;
    }
    let [w, h] = r.size;
    let what = match &target {
        RenderTarget::Gif(p) => p.display().to_string(),
        RenderTarget::Png(pattern) => format!("{pattern} ({} files)", r.files.len()),
    };
    writeln!(
        out,
        "rendered   {} frames of {w}x{h} from {} outputs to {what}",
        r.frames, r.outputs
    )?;
    // what was read is rendered; a corrupt file is then an error
    r.ending.check(&args.recording, r.outputs as u64)?;
    Ok(())
}
