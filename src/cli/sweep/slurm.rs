//! `thinning sweep slurm SWEEP.toml --out DIR --array N`: DIR/sweep.sbatch, an array job of N
//! tasks each running its shard (`#SBATCH --array=0-(N-1)`; the task's shard comes from the
//! array's variables) on DIR/sweep.toml, the copy of the sweep with its scene inline (so the
//! pending tasks need neither the user's sweep file nor its scene, as they were or at all), and
//! DIR/merge.sbatch, the merge to run after them; both written
//! atomically, with absolute paths, quoted for the shell and for sbatch's own reading of the
//! `#SBATCH` lines (double quotes, backslash escapes; `%` doubled in the output pattern).

use std::io::Write;
use std::path::{Path, PathBuf};

use clap::Args;
use thinning::io::atomic::{create_dirs, write_atomic};
use thinning::report::sweep_dir::SWEEP_FILE;

use super::super::CliError;
use super::{load, prepare};

/// Arguments of `thinning sweep slurm`.
#[derive(Debug, Args)]
pub(crate) struct SlurmArgs {
    /// The sweep file
    #[arg(value_name = "SWEEP.toml")]
    sweep: PathBuf,
    /// The sweep's directory (created; the scripts and logs/ go there too)
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Array tasks, one shard each
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    array: u32,
    /// Time limit of each task (sbatch --time, e.g. 02:00:00)
    #[arg(long, value_name = "HH:MM:SS", value_parser = time_limit)]
    time: Option<String>,
    /// Partition (sbatch --partition)
    #[arg(long, value_name = "P", value_parser = directive)]
    partition: Option<String>,
    /// CPUs of each task (sbatch --cpus-per-task); its runs share them
    #[arg(long = "cpus-per-task", value_name = "C", value_parser = clap::value_parser!(u32).range(1..))]
    cpus_per_task: Option<u32>,
}

/// A value for an `#SBATCH` line: one line, not empty.
fn directive(v: &str) -> Result<String, String> {
    if v.is_empty() || v.chars().any(char::is_control) {
        Err("expected a value on one line, not empty".to_string())
    } else {
        Ok(v.to_string())
    }
}

/// A time limit in one of Slurm's formats: MM, MM:SS, HH:MM:SS, D-HH, D-HH:MM, D-HH:MM:SS
/// (each field whole digits; at most three `:` fields, with the days or without).
fn time_limit(v: &str) -> Result<String, String> {
    let digits = |f: &str| !f.is_empty() && f.bytes().all(|b| b.is_ascii_digit());
    let (days, clock) = match v.split_once('-') {
        Some((d, rest)) => (Some(d), rest),
        None => (None, v),
    };
    let fields: Vec<&str> = clock.split(':').collect();
    let valid = days.is_none_or(digits) && fields.len() <= 3 && fields.iter().all(|f| digits(f));
    if valid {
        Ok(v.to_string())
    } else {
        Err(format!(
            "'{v}' is not a Slurm time limit: expected MM, MM:SS, HH:MM:SS, D-HH, D-HH:MM or D-HH:MM:SS"
        ))
    }
}

/// `text` as one shell word: as it is when it is made of safe characters, else in single quotes.
fn shell(text: &str) -> String {
    let safe = |c: char| c.is_ascii_alphanumeric() || "/._-+=:,@%".contains(c);
    if !text.is_empty() && text.chars().all(safe) {
        text.to_string()
    } else {
        format!("'{}'", text.replace('\'', r"'\''"))
    }
}

/// `text` as one argument of an `#SBATCH` line: as it is when it holds no blank, quote,
/// backslash or `#`, else in double quotes with `"` and `\` escaped by a backslash.
fn sbatch(text: &str) -> String {
    if text.chars().any(|c| c.is_whitespace() || "\"'\\#".contains(c)) {
        format!("\"{}\"", text.replace('\\', r"\\").replace('"', "\\\""))
    } else {
        text.to_string()
    }
}

/// A path as text (lossy where it is not UTF-8).
fn text(p: &Path) -> String {
    p.to_string_lossy().into_owned()
}

/// The `#SBATCH` lines and the command of a script.
fn script(options: &[String], command: &[String]) -> String {
    let mut s = String::from("#!/bin/sh\n");
    for o in options {
        s.push_str(&format!("#SBATCH {o}\n"));
    }
    let words: Vec<String> = command.iter().map(|w| shell(w)).collect();
    s.push_str(&format!("exec {}\n", words.join(" ")));
    s
}

/// The job name of a sweep file: `thinning-STEM`, the stem's unusual characters as `_`.
fn job_name(kind: &str, sweep: &Path) -> String {
    let stem = sweep
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let stem: String = stem
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "._-".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect();
    format!("thinning-{kind}-{stem}")
}

/// Run `thinning sweep slurm`.
pub(crate) fn run(args: &SlurmArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let sweep = load(&args.sweep)?;
    sweep.validate(super::super::memory::limit()?)?;
    if args.array as usize > sweep.len() {
        return Err(CliError::Usage(format!(
            "--array {}: more tasks than the sweep's {} runs; give --array {} or fewer",
            args.array,
            sweep.len(),
            sweep.len()
        )));
    }
    prepare(&args.out, &sweep, &args.sweep)?;
    let unresolved = |path: &Path| {
        let path = path.to_path_buf();
        move |source| CliError::OutputDir { path, source }
    };
    let logs = args.out.join("logs");
    create_dirs(&logs).map_err(unresolved(&logs))?;
    let dir = args.out.canonicalize().map_err(unresolved(&args.out))?;
    let exe = std::env::current_exe().map_err(|source| CliError::OutputDir {
        path: PathBuf::from("the thinning binary"),
        source,
    })?;
    let mut common = Vec::new();
    common.extend(args.time.as_deref().map(|t| format!("--time={}", sbatch(t))));
    common.extend(args.partition.as_deref().map(|p| format!("--partition={}", sbatch(p))));
    let mut array = vec![
        format!("--job-name={}", job_name("sweep", &args.sweep)),
        format!("--array=0-{}", args.array - 1),
        format!("--output={}", output_pattern(&dir, "%A_%a.out")),
    ];
    array.extend(common.iter().cloned());
    array.extend(args.cpus_per_task.map(|c| format!("--cpus-per-task={c}")));
    let mut merge = vec![
        format!("--job-name={}", job_name("merge", &args.sweep)),
        format!("--output={}", output_pattern(&dir, "merge_%j.out")),
    ];
    merge.extend(common);
    let exe = text(&exe);
    let sweep_script = script(
        &array,
        &[
            exe.clone(),
            "sweep".into(),
            text(&dir.join(SWEEP_FILE)),
            "--out".into(),
            text(&dir),
        ],
    );
    let merge_script = script(&merge, &[exe, "sweep".into(), "merge".into(), text(&dir)]);
    let sweep_path = dir.join("sweep.sbatch");
    let merge_path = dir.join("merge.sbatch");
    for (path, body) in [(&sweep_path, &sweep_script), (&merge_path, &merge_script)] {
        write_atomic(path, body.as_bytes()).map_err(|source| CliError::Write {
            path: path.clone(),
            source,
        })?;
    }
    // --parsable prints `JOBID` or `JOBID;CLUSTER`: the job id is what is before any `;`
    writeln!(
        out,
        "jobid=$(sbatch --parsable {}) && jobid=${{jobid%%;*}}",
        shell(&text(&sweep_path))
    )?;
    writeln!(out, "sbatch --dependency=afterok:$jobid {}", shell(&text(&merge_path)))?;
    Ok(())
}

/// The `--output` of a script: `DIR/logs/PATTERN`, a `%` of DIR doubled (Slurm's literal `%`),
/// quoted for the `#SBATCH` line.
fn output_pattern(dir: &Path, pattern: &str) -> String {
    let logs = text(&dir.join("logs")).replace('%', "%%");
    sbatch(&format!("{logs}/{pattern}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words_are_quoted_for_the_shell_and_for_sbatch() {
        assert_eq!(shell("/a/b-c_1.toml"), "/a/b-c_1.toml");
        assert_eq!(shell("/a b/it's"), r"'/a b/it'\''s'");
        assert_eq!(sbatch("/a/%A.out"), "/a/%A.out");
        assert_eq!(sbatch(r#"/a b/"x"\y"#), r#""/a b/\"x\"\\y""#);
        assert_eq!(
            output_pattern(Path::new("/d 50%"), "%A_%a.out"),
            "\"/d 50%%/logs/%A_%a.out\""
        );
        assert_eq!(
            job_name("sweep", Path::new("x/my sweep.toml")),
            "thinning-sweep-my_sweep"
        );
    }

    #[test]
    fn time_limits_are_slurms_formats() {
        for good in ["30", "30:00", "02:00:00", "1-12", "1-12:30", "1-12:30:00", "120"] {
            assert_eq!(time_limit(good).as_deref(), Ok(good));
        }
        for bad in [
            "",
            "2h",
            "1:2:3:4",
            "1-",
            "-12",
            "1-2-3",
            "1-12:30:00:00",
            "1:",
            ":30",
            "1.5",
            " 30",
        ] {
            let e = time_limit(bad).unwrap_err();
            assert!(e.contains(&format!("'{bad}'")), "{bad}: {e}");
        }
    }
}
