//! Recordings are placed whole: a run records into its own partial file
//! (`run.partial-PID.mcap`) and moves it to the target once finished, so two runs writing one
//! target at once leave one whole recording, a target that appears during a run without
//! `--overwrite` is kept, and a full disk stops the run with the report of what was computed,
//! every write error (naming the file and "No space left on device"), exit code 1 and nothing
//! under the target's name, only a partial file that reads as unfinished.

use std::path::Path;
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

use crate::common::{names_in, scene_text, scratch, skip_or_fail};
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

/// Poll the names in `dir` every millisecond until `done` says yes (true) or no (false) of them;
/// false after a minute.
fn watch(dir: &Path, mut done: impl FnMut(&[String]) -> Option<bool>) -> bool {
    let deadline = Instant::now() + Duration::from_secs(60);
    while Instant::now() < deadline {
        if let Some(answer) = done(&names_in(dir)) {
            return answer;
        }
        std::thread::sleep(Duration::from_millis(1));
    }
    false
}

/// The second run starts once the first's partial file is there, and both partial files are seen
/// at once (in one listing of the directory) before either run ends.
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
    let partial = |c: &Child| format!("run.partial-{}.mcap", c.id());
    let a = spawn();
    let first = partial(&a);
    let started = watch(&dir, |names| names.contains(&first).then_some(true));
    assert!(started, "no partial file {first} appeared");
    let b = spawn();
    let second = partial(&b);
    // a listing without the first partial file: the first run has ended
    let overlapped = watch(&dir, |names| match (names.contains(&first), names.contains(&second)) {
        (true, true) => Some(true),
        (false, _) => Some(false),
        (true, false) => None,
    });
    let outs: Vec<Output> = [a, b].into_iter().map(|c| c.wait_with_output().unwrap()).collect();
    assert!(
        overlapped,
        "the first run ended before the second's partial file appeared"
    );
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
    assert_eq!(names_in(&dir), ["run.mcap"]);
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

/// The namespaces `unshare` may make for a tmpfs of our own: a user and a mount namespace
/// (unprivileged, where user namespaces are allowed), else a mount namespace alone (root with
/// CAP_SYS_ADMIN, as in a container that refuses user namespaces).
const NAMESPACES: [&[&str]; 2] = [&["--user", "--map-root-user", "--mount"], &["--mount"]];

/// `unshare` with the namespaces `namespaces`, running the shell `script` with the arguments
/// `args` (`$0`, `$1`, ...).
fn unshared(namespaces: &[&str], script: &str) -> Command {
    let mut cmd = Command::new("unshare");
    cmd.args(namespaces).args(["sh", "-c", script]);
    cmd
}

/// The first of [`NAMESPACES`] in which a tmpfs can be mounted, tried on the fresh directory
/// `dir`; if none, why each failed.
fn tmpfs_mounts(dir: &Path) -> Result<&'static [&'static str], String> {
    let mut why = Vec::new();
    for namespaces in NAMESPACES {
        match unshared(namespaces, r#"mount -t tmpfs -o size=64k tmpfs "$0""#)
            .arg(dir)
            .output()
        {
            Ok(out) if out.status.success() => return Ok(namespaces),
            Ok(out) => why.push(format!(
                "unshare {} failed to mount a tmpfs ({}): {}",
                namespaces.join(" "),
                out.status,
                String::from_utf8_lossy(&out.stderr).trim()
            )),
            Err(e) => return Err(format!("unshare cannot be run: {e}")),
        }
    }
    Err(why.join("; "))
}

/// `thinning run ARGS` with `dir` a fresh 256 KiB tmpfs (in the namespaces `namespaces` of its
/// own), followed on stdout by the names in it after the run; its partial recordings are copied
/// to the directory above it before the tmpfs goes.
fn run_on_a_tiny_disk(namespaces: &[&str], dir: &Path, args: &[&str]) -> Output {
    let script = r#"mount -t tmpfs -o size=256k tmpfs "$1" || exit 99
shift
"$@"
code=$?
echo "files:" $(ls -A "$0")
cp "$0"/*.partial-* "$0/.."
exit $code"#;
    unshared(namespaces, script)
        .arg(dir)
        .arg(dir)
        .arg(env!("CARGO_BIN_EXE_thinning"))
        .arg("run")
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap()
}

/// The disk fills up during the run: the run stops there (t_end = 10^4 is far off), prints its
/// report and exits 1; the error says which file and that the disk is full; the target is not
/// there: the partial file holds what was written, ends with its last whole chunk and reads as
/// unfinished (not corrupt). With the summary on the same disk, its error is reported too;
/// elsewhere it is written. Skipped, with a note, where no tmpfs can be mounted (failed under
/// CI=true).
#[test]
fn a_full_disk_stops_the_run_and_says_so_after_the_report() {
    let dir = scratch("placement-full");
    let disk = dir.join("disk");
    std::fs::create_dir(&disk).unwrap();
    let namespaces = match tmpfs_mounts(&disk) {
        Ok(namespaces) => namespaces,
        Err(why) => {
            skip_or_fail(&format!("the full-disk test needs a tmpfs: {why}"));
            return;
        }
    };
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
        let out = run_on_a_tiny_disk(namespaces, &disk, &args);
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
        let kept = names_in(&dir).into_iter().find(|n| n.starts_with(partial)).unwrap();
        let i = inspect(&dir.join(&kept)).unwrap();
        assert!(!i.finished && i.corrupt.is_none(), "{i:?}");
        assert!(i.outputs > 0, "{i:?}");
        std::fs::remove_file(dir.join(kept)).unwrap();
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
