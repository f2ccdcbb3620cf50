//! The files one command reads and writes, checked before it starts: no two outputs are the same
//! file, no output is one of the command's inputs, no output exists unless `--overwrite` says to
//! replace it ([`not_existing`], the one rule for outputs that exist), and every output can be
//! written.
//!
//! Two paths are the same file when they lead to the same place once symlinks, `.` and `..` are
//! resolved and relative paths are taken from the working directory ([`place`]); for files that
//! exist, also when they share device and inode (hard links).

use std::io::Write;
use std::path::{Path, PathBuf};

use clap::Args;
use thinning::io::atomic::{check_writable, create_parent, write_atomic};

use thinning::io::plot::PlotError;

use super::parse::{CsvTarget, PlotTarget};
use super::CliError;

/// A file of a command, with what named it: a flag (`--mcap`), a scene key (`output.summary`),
/// or for an input what it is (`the recording`).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Named<'a> {
    /// the flag, the scene key, or (inputs) what the command reads it as
    pub(crate) by: &'a str,
    /// the path as given
    pub(crate) path: &'a Path,
}

impl<'a> Named<'a> {
    /// `path`, named by `by`.
    pub(crate) fn new(by: &'a str, path: &'a Path) -> Self {
        Self { by, path }
    }
}

/// `--overwrite`, flattened into every command that writes files ([`not_existing`]).
#[derive(Args, Clone, Copy, Debug, Default)]
pub(crate) struct Overwrite {
    /// Replace outputs that exist, each written whole (see Outputs in `thinning --help`)
    #[arg(long)]
    pub(crate) overwrite: bool,
}

/// Symlinks followed at most (as Linux's `ELOOP` limit).
const MAX_LINKS: u32 = 40;

/// The absolute path `path` leads to: canonicalised where it exists; otherwise a dangling symlink
/// is followed to its target, and a missing file or directory is its (resolved) parent joined
/// with its name. A path that cannot even be made absolute is returned as given.
fn place(path: &Path) -> PathBuf {
    resolve(path, 0)
}

fn resolve(path: &Path, links: u32) -> PathBuf {
    if let Ok(p) = path.canonicalize() {
        return p;
    }
    let absolute = if path.is_absolute() {
        path.to_path_buf()
    } else {
        match std::env::current_dir() {
            Ok(cwd) => cwd.join(path),
            Err(_) => return path.to_path_buf(),
        }
    };
    if links < MAX_LINKS {
        if let (Ok(target), Some(dir)) = (std::fs::read_link(&absolute), absolute.parent()) {
            return resolve(&dir.join(target), links + 1);
        }
    }
    match (absolute.parent(), absolute.file_name()) {
        (Some(parent), Some(name)) => resolve(parent, links).join(name),
        // the path ends in `..`: its parent's parent
        (Some(parent), None) => {
            let mut p = resolve(parent, links);
            p.pop();
            p
        }
        (None, _) => absolute,
    }
}

/// Device and inode of an existing file (symlinks followed).
#[cfg(unix)]
fn inode(path: &Path) -> Option<(u64, u64)> {
    use std::os::unix::fs::MetadataExt;
    std::fs::metadata(path).ok().map(|m| (m.dev(), m.ino()))
}

#[cfg(not(unix))]
fn inode(_: &Path) -> Option<(u64, u64)> {
    None
}

/// Do `a` and `b` name the same file (existing or not)?
pub(crate) fn same_file(a: &Path, b: &Path) -> bool {
    match (inode(a), inode(b)) {
        (Some(x), Some(y)) => x == y,
        _ => place(a) == place(b),
    }
}

/// Refuse two outputs that are the same file, naming both and the path.
fn distinct_outputs(outputs: &[Named<'_>]) -> Result<(), CliError> {
    for (k, a) in outputs.iter().enumerate() {
        if let Some(b) = outputs[k + 1..].iter().find(|b| same_file(a.path, b.path)) {
            return Err(CliError::SameOutput {
                first: a.by.to_string(),
                second: b.by.to_string(),
                path: a.path.to_path_buf(),
                other: b.path.to_path_buf(),
            });
        }
    }
    Ok(())
}

/// Refuse an output that is one of the inputs, naming both.
pub(crate) fn not_an_input(outputs: &[Named<'_>], inputs: &[Named<'_>]) -> Result<(), CliError> {
    for out in outputs {
        if let Some(input) = inputs.iter().find(|i| same_file(out.path, i.path)) {
            return Err(CliError::OverwritesInput {
                output: out.by.to_string(),
                path: out.path.to_path_buf(),
                input: input.by.to_string(),
                input_path: input.path.to_path_buf(),
            });
        }
    }
    Ok(())
}

/// The one rule for outputs that exist: an output that exists (a dangling symlink too) is
/// refused, naming what gave it, unless `overwrite` (the command then replaces it whole); a
/// directory where a file is to be written is refused either way. `-` (standard output) is
/// never given here.
pub(crate) fn not_existing(outputs: &[Named<'_>], overwrite: Overwrite) -> Result<(), CliError> {
    for out in outputs {
        if out.path.is_dir() {
            return Err(CliError::Usage(format!(
                "{} '{}' is a directory: name the file to write",
                out.by,
                out.path.display()
            )));
        }
        if !overwrite.overwrite && out.path.symlink_metadata().is_ok() {
            return Err(CliError::Exists {
                by: out.by.to_string(),
                path: out.path.to_path_buf(),
            });
        }
    }
    Ok(())
}

/// Create the directory of `out` and check that a file can be written there (a temporary is
/// created and removed beside it: `out` itself is not touched, nor created).
pub(crate) fn writable(out: Named<'_>) -> Result<(), CliError> {
    let unwritable = |source| CliError::Unwritable {
        by: out.by.to_string(),
        path: out.path.to_path_buf(),
        source,
    };
    create_parent(out.path).map_err(unwritable)?;
    check_writable(out.path).map_err(unwritable)
}

/// Check the outputs of a command before its work: no two are one file, none is one of its
/// `inputs`, none exists unless `overwrite` ([`not_existing`]), each can be written.
pub(crate) fn check_outputs(outputs: &[Named<'_>], inputs: &[Named<'_>], overwrite: Overwrite) -> Result<(), CliError> {
    distinct_outputs(outputs)?;
    not_an_input(outputs, inputs)?;
    not_existing(outputs, overwrite)?;
    outputs.iter().copied().try_for_each(writable)
}

/// Write a CSV made by `fill` (which returns its number of rows) whole to `path`, through the
/// atomic writer; the number of rows.
pub(crate) fn write_csv(
    path: &Path,
    fill: impl FnOnce(&mut Vec<u8>) -> std::io::Result<usize>,
) -> Result<usize, CliError> {
    let write_error = |source| CliError::Write {
        path: path.to_path_buf(),
        source,
    };
    let mut csv = Vec::new();
    let rows = fill(&mut csv).map_err(write_error)?;
    write_atomic(path, &csv).map_err(write_error)?;
    Ok(rows)
}

/// Check a CSV `out` and a `plot` (the flags `--out`, `--plot`; replaced if they exist only with
/// `overwrite`), then make the figure (`compute`), write its CSV (`fill`, which returns its rows;
/// to `stdout` for `--out -`) and its plot (`draw`): the figure, and one line per file written
/// for the summary.
pub(crate) fn csv_and_plot<T>(
    out: &CsvTarget,
    stdout: &mut dyn Write,
    plot: Option<&PlotTarget>,
    overwrite: Overwrite,
    compute: impl FnOnce() -> Result<T, CliError>,
    fill: impl FnOnce(&T, &mut Vec<u8>) -> std::io::Result<usize>,
    draw: impl FnOnce(&T, &PlotTarget) -> Result<(), PlotError>,
) -> Result<(T, Vec<String>), CliError> {
    let mut files: Vec<Named<'_>> = match out {
        CsvTarget::File(path) => vec![Named::new("--out", path)],
        CsvTarget::Stdout => Vec::new(),
    };
    files.extend(plot.map(|p| Named::new("--plot", &p.path)));
    check_outputs(&files, &[], overwrite)?;
    let figure = compute()?;
    let mut notes = vec![match out {
        CsvTarget::File(path) => {
            let rows = write_csv(path, |csv| fill(&figure, csv))?;
            format!("wrote {rows} rows to {}", path.display())
        }
        CsvTarget::Stdout => {
            let mut csv = Vec::new();
            let rows = fill(&figure, &mut csv)?;
            stdout.write_all(&csv)?;
            format!("wrote {rows} rows to stdout")
        }
    }];
    if let Some(target) = plot {
        draw(&figure, target)?;
        notes.push(format!("wrote plot {}", target.path.display()));
    }
    Ok((figure, notes))
}

/// Where a command's summary goes: `stdout`, or stderr when stdout carries the CSV (`--out -`),
/// so that stdout holds the data and nothing else.
pub(crate) fn summary_to<'a>(csv: &CsvTarget, stdout: &'a mut dyn Write) -> Box<dyn Write + 'a> {
    match csv {
        CsvTarget::Stdout => Box::new(std::io::stderr()),
        CsvTarget::File(_) => Box::new(stdout),
    }
}

/// The existing files in the directory of a frame `pattern` (one `%d` or `%0Nd` in its file
/// name, e.g. `frames/%04d.png`) whose names a frame could take: the prefix, digits (or the
/// spaces of `%Nd`), the suffix. A pattern with its `%` in a directory yields none.
pub(crate) fn frame_files(pattern: &str) -> Vec<PathBuf> {
    let path = Path::new(pattern);
    let Some(name) = path.file_name().and_then(|n| n.to_str()) else {
        return Vec::new();
    };
    let Some((prefix, rest)) = name.split_once('%') else {
        return Vec::new();
    };
    let Some((_, suffix)) = rest.split_once('d') else {
        return Vec::new();
    };
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    entries
        .filter_map(Result::ok)
        .filter(|e| {
            let n = e.file_name();
            let number = n
                .to_str()
                .and_then(|n| n.strip_prefix(prefix))
                .and_then(|n| n.strip_suffix(suffix))
                .map(str::trim_start);
            number.is_some_and(|d| !d.is_empty() && d.bytes().all(|b| b.is_ascii_digit()))
        })
        .map(|e| e.path())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("thinning-paths-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir.canonicalize().unwrap()
    }

    #[test]
    fn spellings_symlinks_and_hard_links_of_one_file_are_the_same() {
        let dir = scratch("same");
        let x = dir.join("x");
        // not existing yet: by place
        assert!(same_file(&x, &dir.join(".").join("x")));
        assert!(same_file(&x, &dir.join("new/../x")));
        assert!(same_file(&dir.join("a/b/c"), &dir.join("a/./b/c")));
        assert!(!same_file(&x, &dir.join("y")));
        // a dangling symlink leads to its target
        std::os::unix::fs::symlink(&x, dir.join("link")).unwrap();
        assert!(same_file(&dir.join("link"), &x));
        std::os::unix::fs::symlink("x", dir.join("relative-link")).unwrap();
        assert!(same_file(&dir.join("relative-link"), &x));
        // existing: by inode, a hard link too
        std::fs::write(&x, b"x").unwrap();
        assert!(same_file(&dir.join("link"), &x));
        std::fs::hard_link(&x, dir.join("hard")).unwrap();
        assert!(same_file(&dir.join("hard"), &x));
        assert!(!same_file(&dir.join("hard"), &dir.join("y")));
        // a symlinked directory
        std::os::unix::fs::symlink(&dir, dir.join("here")).unwrap();
        assert!(same_file(&dir.join("here/new"), &dir.join("new")));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn an_output_that_exists_is_refused_unless_overwritten_and_a_directory_always() {
        let dir = scratch("existing");
        let (keep, replace) = (Overwrite { overwrite: false }, Overwrite { overwrite: true });
        let new = dir.join("new.csv");
        assert!(not_existing(&[Named::new("--out", &new)], keep).is_ok());
        // a dangling symlink exists too
        std::os::unix::fs::symlink(dir.join("nowhere"), &new).unwrap();
        let e = not_existing(&[Named::new("--out", &new)], keep).unwrap_err();
        assert!(
            matches!(&e, CliError::Exists { by, path } if by == "--out" && *path == new),
            "{e}"
        );
        assert!(not_existing(&[Named::new("--out", &new)], replace).is_ok());
        let e = not_existing(&[Named::new("--plot", &dir)], replace)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("--plot '") && e.ends_with("is a directory: name the file to write"),
            "{e}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn frame_files_are_the_names_a_pattern_can_take() {
        let dir = scratch("frames");
        for n in ["0001.png", "12.png", "  3.png", "x.png", "0001.gif", "a0001.png"] {
            std::fs::write(dir.join(n), b"").unwrap();
        }
        let pattern = format!("{}/%04d.png", dir.display());
        let mut found: Vec<String> = frame_files(&pattern)
            .iter()
            .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
            .collect();
        found.sort();
        assert_eq!(found, ["  3.png", "0001.png", "12.png"]);
        assert!(frame_files(&format!("{}/none/%d.png", dir.display())).is_empty());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
