//! Recordings are placed whole: a run records into its own partial file
//! (`run.partial-PID.mcap`) and moves it to the target once finished, so two runs writing one
//! target at once leave one whole recording, a target that appears during a run without
//! `--overwrite` is kept, and a full disk stops the run with the report of what was computed,
//! every write error (naming the file and "No space left on device"), exit code 1 and nothing
//! under the target's name.

use std::path::Path;
use std::process::{Command, Output, Stdio};

use crate::common::{scene_text, scratch};
use serde_json::Value;
use thinning::record::{inspect, RecordError, Recorder};
use thinning::run::run;
use thinning::scene::Scene;

/// A run of about a second, held below E_c: 501 outputs.
const LONG: [&str; 7] = [
    "scenarios/creasing-below.toml",
    "--set",
    "grid.n=[64,64]",
    "--set",
    "time.t_end=50",
    "--set",
    "output.every=0.1",
];

/// The names in `dir`, sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    v.sort();
    v
}

#[test]
fn two_runs_replacing_one_recording_at_once_leave_one_whole_recording() {
    let dir = scratch("placement-concurrent");
    let rec = dir.join("run.mcap");
    let spawn = || {
        Command::new(env!("CARGO_BIN_EXE_thinning"))
            .arg("run")
            .args(LONG)
            .args(["--quiet", "--json", "--overwrite", "--mcap"])
            .arg(&rec)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap()
    };
    let (a, b) = (spawn(), spawn());
    let outs: Vec<Output> = [a, b].into_iter().map(|c| c.wait_with_output().unwrap()).collect();
    for out in &outs {
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    }
    let summary: Value = serde_json::from_slice(&outs[0].stdout).unwrap();
    let n = summary["series"]["t"].as_array().unwrap().len();
    assert_eq!(n, 501);
    let i = inspect(&rec).unwrap();
    assert!(i.finished);
    assert_eq!(i.status, "completed");
    assert_eq!(i.outputs as usize, n);
    assert_eq!(names(&dir), ["run.mcap"]);
}

/// Without `overwrite`, a file that appears at the target while the recording is written is
/// kept; the error names both files and the finished recording stays in its partial file.
#[test]
fn a_target_that_appears_during_the_run_is_kept_without_overwrite() {
    let dir = scratch("placement-appeared");
    let rec = dir.join("run.mcap");
    let sets = ["grid.n=[16,16]".to_string(), "time.t_end=2".to_string()];
    let scene = Scene::parse(&scene_text("creasing-spots"), &sets).unwrap();
    let mut recorder = Recorder::create(&rec, &scene, false).unwrap();
    std::fs::write(&rec, b"appeared").unwrap();
    let summary = run(&scene.problem, &mut |f| recorder.observe(f)).unwrap();
    let e = recorder.finish(Ok(&summary)).unwrap_err();
    assert!(matches!(e, RecordError::Place { .. }), "{e:?}");
    let partial = dir.join(format!("run.partial-{}.mcap", std::process::id()));
    let message = e.to_string();
    for needle in [
        partial.to_str().unwrap(),
        rec.to_str().unwrap(),
        "appeared during the run",
        "--overwrite",
    ] {
        assert!(message.contains(needle), "'{needle}' not in: {message}");
    }
    assert_eq!(std::fs::read(&rec).unwrap(), b"appeared");
    let i = inspect(&partial).unwrap();
    assert!(i.finished);
    assert_eq!(i.outputs as usize, summary.series.len());
}

/// `thinning run ARGS` with `dir` a fresh 256 KiB tmpfs (in a user and mount namespace of its
/// own), followed on stdout by the names in it after the run; None if `unshare` is missing.
fn run_on_a_tiny_disk(dir: &Path, args: &[&str]) -> Option<Output> {
    let script = r#"mount -t tmpfs -o size=256k tmpfs "$1" || exit 99
shift
"$@"
code=$?
echo "files:" $(ls -A "$0")
exit $code"#;
    let spawned = Command::new("unshare")
        .args(["--user", "--map-root-user", "--mount", "sh", "-c", script])
        .arg(dir)
        .arg(dir)
        .arg(env!("CARGO_BIN_EXE_thinning"))
        .arg("run")
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output();
    match spawned {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            eprintln!("note: unshare is not installed: the full-disk test is skipped");
            None
        }
        spawned => Some(spawned.unwrap()),
    }
}

/// The disk fills up during the run: the run stops there (t_end = 10^4 is far off), prints its
/// report and exits 1; the error says which file and that the disk is full; the target is not
/// there (the partial file holds what was written). With the summary on the same disk, its error
/// is reported too; elsewhere it is written.
#[test]
fn a_full_disk_stops_the_run_and_says_so_after_the_report() {
    let dir = scratch("placement-full");
    let disk = dir.join("disk");
    std::fs::create_dir(&disk).unwrap();
    let rec = disk.join("run.mcap");
    let (on_disk, elsewhere) = (disk.join("summary.json"), dir.join("summary.json"));
    for summary in [&elsewhere, &on_disk] {
        let mut args = LONG.to_vec();
        args[4] = "time.t_end=1e4";
        args.extend([
            "--quiet",
            "--mcap",
            rec.to_str().unwrap(),
            "--summary",
            summary.to_str().unwrap(),
        ]);
        let Some(out) = run_on_a_tiny_disk(&disk, &args) else {
            return;
        };
        let (stdout, stderr) = (
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr),
        );
        assert_eq!(out.status.code(), Some(1), "{stdout}\n{stderr}");
        assert!(stdout.starts_with("scene      creasing-below"), "{stdout}");
        assert!(stdout.contains("status     failed"), "{stdout}");
        assert!(!stdout.contains("recording  "), "{stdout}");
        let files = stdout.lines().last().unwrap();
        let partial = "run.partial-";
        assert!(files.contains(partial) && !files.contains("run.mcap"), "{files}");
        let lines: Vec<&str> = stderr.lines().collect();
        let first = lines[0];
        assert!(first.starts_with("error: "), "{stderr}");
        for needle in [disk.join(partial).to_str().unwrap(), "No space left on device"] {
            assert!(first.contains(needle), "'{needle}' not in: {stderr}");
        }
        if summary == &on_disk {
            assert_eq!(lines.len(), 2, "{stderr}");
            let second = format!("error: cannot write '{}': No space left on device", on_disk.display());
            assert!(lines[1].starts_with(&second), "{stderr}");
        } else {
            assert_eq!(lines.len(), 1, "{stderr}");
            let s: Value = serde_json::from_str(&std::fs::read_to_string(summary).unwrap()).unwrap();
            assert_eq!(s["status"], "failed");
            let t_final = s["t_final"].as_f64().unwrap();
            assert!(t_final < 1e3, "the run went on to t = {t_final}");
            assert!(
                stdout.contains(&format!("summary    {}", summary.display())),
                "{stdout}"
            );
        }
    }
}
