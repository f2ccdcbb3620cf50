//! `thinning sweep slurm SWEEP.toml --out DIR --array N`: DIR/sweep.sbatch, an array job of N
//! tasks, task I running shard I/N (`#SBATCH --array=0-(N-1)`, `--shard
//! "$SLURM_ARRAY_TASK_ID/N"`: a task resubmitted alone runs its own shard) on DIR/sweep.toml,
//! the copy of the sweep with its scene inline (so the pending tasks need neither the user's
//! sweep file nor its scene, as they were or at all), and DIR/merge.sbatch, the merge to run
//! after them; both written atomically, with absolute paths, quoted for the shell and for
//! sbatch's own reading of the `#SBATCH` lines (double quotes, backslash escapes; `%` doubled in
//! the output pattern). Every value that goes into a script is checked by [`script_value`]
//! first: one line of text, no control character.

use std::ffi::OsStr;
use std::io::Write;
use std::path::{Path, PathBuf};

use clap::Args;
use thinning::io::atomic::{create_dirs, write_atomic};
use thinning::report::sweep_dir::SWEEP_FILE;

use super::super::{memory, CliError};
use super::run::{cores, env, max_runs};
use super::{load, prepare, validate};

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
    #[arg(long, value_name = "P")]
    partition: Option<String>,
    /// CPUs of each task (sbatch --cpus-per-task); its runs share them
    #[arg(long = "cpus-per-task", value_name = "C", value_parser = clap::value_parser!(u32).range(1..))]
    cpus_per_task: Option<u32>,
    /// The most runs the sweep may have (default: the sweep file's max_runs, else 100000)
    #[arg(long = "max-runs", value_name = "N", value_parser = max_runs)]
    max_runs: Option<usize>,
}

/// The value `value` of `flag` as it goes into a script: one line of text (UTF-8), not empty,
/// without a control character (a newline would end an `#SBATCH` line or the command). Every
/// value written into a script passes here; each is then quoted for where it goes.
fn script_value(flag: &str, value: &OsStr) -> Result<String, CliError> {
    let refuse = |what: String| {
        CliError::Usage(format!(
            "{flag} {value:?}: {what}; a batch script takes one line of text without control characters"
        ))
    };
    let text = value
        .to_str()
        .ok_or_else(|| refuse("it is not UTF-8 text".to_string()))?;
    if text.is_empty() {
        return Err(refuse("it is empty".to_string()));
    }
    match text.chars().find(|c| c.is_control()) {
        Some(c) => Err(refuse(format!("it holds the control character {c:?}"))),
        None => Ok(text.to_string()),
    }
}

/// The longest time limit Slurm reads, seconds (a C `int`): 24855-03:14:07.
const MAX_SECONDS: u64 = i32::MAX as u64;

/// A time limit in one of Slurm's formats: MM, MM:SS, HH:MM:SS, D-HH, D-HH:MM, D-HH:MM:SS
/// (each field whole digits; at most three `:` fields, with the days or without), at most
/// [`MAX_SECONDS`] in all.
fn time_limit(v: &str) -> Result<String, String> {
    let digits = |f: &str| !f.is_empty() && f.bytes().all(|b| b.is_ascii_digit());
    let (days, clock) = match v.split_once('-') {
        Some((d, rest)) => (Some(d), rest),
        None => (None, v),
    };
    let fields: Vec<&str> = clock.split(':').collect();
    let valid = days.is_none_or(digits) && fields.len() <= 3 && fields.iter().all(|f| digits(f));
    if !valid {
        return Err(format!(
            "'{v}' is not a Slurm time limit: expected MM, MM:SS, HH:MM:SS, D-HH, D-HH:MM or D-HH:MM:SS"
        ));
    }
    // the seconds of each clock field: with days D-HH[:MM[:SS]], else MM, MM:SS or HH:MM:SS
    let scales: &[u64] = match (days.is_some(), fields.len()) {
        (true, _) => &[3600, 60, 1],
        (false, 3) => &[3600, 60, 1],
        (false, _) => &[60, 1],
    };
    let field = |f: &str, scale: u64| f.parse::<u64>().ok().and_then(|n| n.checked_mul(scale));
    let seconds = fields
        .iter()
        .zip(scales)
        .map(|(f, &scale)| field(f, scale))
        .chain(days.map(|d| field(d, 86400)))
        .try_fold(0u64, |sum, s| sum.checked_add(s?));
    match seconds {
        Some(s) if s <= MAX_SECONDS => Ok(v.to_string()),
        _ => Err(format!(
            "'{v}' is longer than the longest time limit Slurm takes, 24855-03:14:07 ({MAX_SECONDS} seconds)"
        )),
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

/// A path as text (checked by [`script_value`] before it is written into a script).
fn text(p: &Path) -> String {
    p.to_string_lossy().into_owned()
}

/// The `#SBATCH` lines and the command of a script, its words as the shell is to read them.
fn script(options: &[String], words: &[String]) -> String {
    let mut s = String::from("#!/bin/sh\n");
    for o in options {
        s.push_str(&format!("#SBATCH {o}\n"));
    }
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
    let sweep = load(&args.sweep, args.max_runs)?;
    validate(&sweep, memory::limit()?, 1, cores(&env)?)?;
    if args.array as usize > sweep.len() {
        return Err(CliError::Usage(format!(
            "--array {}: more tasks than the sweep's {} runs; give --array {} or fewer",
            args.array,
            sweep.len(),
            sweep.len()
        )));
    }
    let unresolved = |path: &Path| {
        let path = path.to_path_buf();
        move |source| CliError::OutputDir { path, source }
    };
    // every value of the scripts checked before anything is written
    let time = args
        .time
        .as_deref()
        .map(|t| script_value("--time", t.as_ref()))
        .transpose()?;
    let partition = args
        .partition
        .as_deref()
        .map(|p| script_value("--partition", p.as_ref()))
        .transpose()?;
    script_value("--out", args.out.as_os_str())?;
    script_value(
        "--out",
        std::path::absolute(&args.out)
            .map_err(unresolved(&args.out))?
            .as_os_str(),
    )?;
    let exe = std::env::current_exe().map_err(unresolved(Path::new("the thinning binary")))?;
    let exe = shell(&script_value("the thinning binary", exe.as_os_str())?);
    let _lock = prepare(&args.out, &sweep, &args.sweep)?;
    let logs = args.out.join("logs");
    create_dirs(&logs).map_err(unresolved(&logs))?;
    // the directory as the tasks see it: its links resolved, checked again
    let dir = PathBuf::from(script_value(
        "--out",
        args.out.canonicalize().map_err(unresolved(&args.out))?.as_os_str(),
    )?);
    let [sweep_script, merge_script] = scripts(args, &dir, &exe, time, partition);
    let sweep_path = dir.join("sweep.sbatch");
    let merge_path = dir.join("merge.sbatch");
    for (path, body) in [(&sweep_path, &sweep_script), (&merge_path, &merge_script)] {
        write_atomic(path, body.as_bytes()).map_err(|source| CliError::Write {
            path: path.clone(),
            source,
        })?;
    }
    // --parsable prints `JOBID` or `JOBID;CLUSTER`: the job id is what is before any `;`; the
    // merge runs once every task has ended, however (it names the runs missing or failed)
    writeln!(
        out,
        "jobid=$(sbatch --parsable {}) && jobid=${{jobid%%;*}}",
        shell(&text(&sweep_path))
    )?;
    writeln!(out, "sbatch --dependency=afterany:$jobid {}", shell(&text(&merge_path)))?;
    Ok(())
}

/// The two scripts, the array's and the merge's, of the sweep directory `dir` with the binary
/// `exe` (a shell word) and the checked `time` and `partition`.
fn scripts(args: &SlurmArgs, dir: &Path, exe: &str, time: Option<String>, partition: Option<String>) -> [String; 2] {
    let mut common = Vec::new();
    common.extend(time.map(|t| format!("--time={}", sbatch(&t))));
    common.extend(partition.map(|p| format!("--partition={}", sbatch(&p))));
    let mut array = vec![
        format!("--job-name={}", job_name("sweep", &args.sweep)),
        format!("--array=0-{}", args.array - 1),
        format!("--output={}", output_pattern(dir, "%A_%a.out")),
    ];
    array.extend(common.iter().cloned());
    array.extend(args.cpus_per_task.map(|c| format!("--cpus-per-task={c}")));
    let mut merge = vec![
        format!("--job-name={}", job_name("merge", &args.sweep)),
        format!("--output={}", output_pattern(dir, "merge_%j.out")),
    ];
    merge.extend(common);
    let mut task = vec![
        exe.to_string(),
        "sweep".into(),
        shell(&text(&dir.join(SWEEP_FILE))),
        "--out".into(),
        shell(&text(dir)),
        "--shard".into(),
        // task I of the array runs shard I/N, however it is submitted
        format!("\"$SLURM_ARRAY_TASK_ID/{}\"", args.array),
    ];
    task.extend(args.max_runs.map(|n| format!("--max-runs {n}")));
    let merge_command = [exe.to_string(), "sweep".into(), "merge".into(), shell(&text(dir))];
    [script(&array, &task), script(&merge, &merge_command)]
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

    #[test]
    fn time_limits_are_at_most_what_slurm_reads_in_seconds() {
        // 2^31 - 1 s = 24855 days 3:14:07 = 35791394 min 7 s = 596523 h 14 min 7 s
        for good in ["24855-03:14:07", "35791394", "35791394:07", "596523:14:07", "0"] {
            assert_eq!(time_limit(good).as_deref(), Ok(good));
        }
        for bad in [
            "24855-03:14:08",
            "35791395",
            "35791394:08",
            "596523:14:08",
            "24856-00",
            "99999999999999999999",
        ] {
            let e = time_limit(bad).unwrap_err();
            assert!(e.contains(&format!("'{bad}' is longer than")), "{bad}: {e}");
        }
    }

    #[test]
    fn a_script_value_is_one_line_of_text() {
        assert_eq!(script_value("--partition", OsStr::new("a b\"c$")).unwrap(), "a b\"c$");
        for (bad, what) in [
            ("a\nb", "the control character '\\n'"),
            ("a\rb", "the control character '\\r'"),
            ("\u{1b}", "the control character '\\u{1b}'"),
            ("", "it is empty"),
        ] {
            let e = script_value("--out", OsStr::new(bad)).unwrap_err().to_string();
            assert!(e.starts_with(&format!("--out {bad:?}: ")) && e.contains(what), "{e}");
        }
        #[cfg(unix)]
        {
            use std::os::unix::ffi::OsStrExt;
            let e = script_value("--out", OsStr::from_bytes(b"a\xffb"))
                .unwrap_err()
                .to_string();
            assert!(e.contains("it is not UTF-8 text"), "{e}");
        }
    }
}
