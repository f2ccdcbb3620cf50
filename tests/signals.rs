//! Nothing lost: real signals sent to a real `thinning run` process that is recording.
//!
//! SIGINT (Ctrl-C), SIGTERM and SIGHUP end the run within one step, with a final output there, with a finished recording
//! that holds every output, a summary whose status is `interrupted`, and exit code 130, 143 or 129. Two
//! signals at once leave at the target either the previous files or whole new ones. SIGKILL
//! leaves the previous recording as it was and the run's partial file, without its footer, whose
//! complete chunks `thinning inspect` and `thinning render` still read, saying so.

#![cfg(unix)]

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

use crate::common::scratch;
use serde_json::Value;
use thinning::record::{read, Item, TOPIC_GRID, TOPIC_IMAGE};

/// A recording run that would go on for many minutes (5e6 steps): held below E_c, outputs every
/// 5 steps; it replaces existing files.
fn spawn(rec: &Path, summary: &Path) -> Child {
    Command::new(env!("CARGO_BIN_EXE_thinning"))
        .args([
            "run",
            "scenarios/creasing-below.toml",
            "--set",
            "grid.n=[64,64]",
            "--set",
            "time.t_end=1e5",
            "--set",
            "output.every=0.1",
            "--quiet",
            "--overwrite",
            "--mcap",
        ])
        .arg(rec)
        .arg("--summary")
        .arg(summary)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Outputs on /lambda3 readable in the file so far (0 while it does not exist yet).
fn outputs(rec: &Path) -> usize {
    let mut n = 0;
    if rec.exists() {
        // a file being written reads as unfinished: that is the point
        let _ = read(rec, |item| {
            if matches!(item, Item::Message { topic, .. } if topic == TOPIC_GRID) {
                n += 1;
            }
            ControlFlow::Continue(())
        });
    }
    n
}

/// The partial file that `child` records into for `rec`.
fn partial(child: &Child, rec: &Path) -> PathBuf {
    rec.with_file_name(format!("run.partial-{}.mcap", child.id()))
}

/// Wait until the running recording (its partial file) holds at least `k` outputs.
fn wait_for_outputs(child: &mut Child, rec: &Path, k: usize) -> usize {
    let rec = partial(child, rec);
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the run ended early: {status}");
        }
        let n = outputs(&rec);
        if n >= k {
            return n;
        }
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "only {n} outputs after 120 s"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// Wait for `child` to exit, at most 60 s.
fn wait(mut child: Child) -> Output {
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > Duration::from_secs(60) {
            child.kill().unwrap();
            panic!("the run did not stop within 60 s of the signal");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

fn thinning_json(args: &[&str]) -> Value {
    let out = Command::new(env!("CARGO_BIN_EXE_thinning"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// Send signal `sig` (a libc constant) to `child`.
fn send(child: &Child, sig: i32) {
    let pid = libc::pid_t::try_from(child.id()).unwrap();
    // SAFETY: kill(2) with a process id we own and a valid signal number
    assert_eq!(unsafe { libc::kill(pid, sig) }, 0, "kill {sig}");
}

/// `rec` is a finished recording of a run stopped by a signal, every topic with every output;
/// its inspection.
fn assert_whole_interrupted(rec: &Path) -> Value {
    let i = thinning_json(&["inspect", rec.to_str().unwrap(), "--json"]);
    assert_eq!(i["finished"], true);
    assert_eq!(i["status"], "interrupted");
    for topic in i["topics"].as_array().unwrap() {
        assert_eq!(topic["messages"], i["outputs"], "{topic}");
    }
    i
}

/// `rec` is a finished recording of the run stopped by a signal whose summary is `summary`, and
/// holds every output of it.
fn assert_interrupted_recording(rec: &Path, summary: &Value) {
    assert_eq!(summary["status"], "interrupted");
    let t = summary["series"]["t"].as_array().unwrap();
    let i = assert_whole_interrupted(rec);
    assert_eq!(i["outputs"].as_u64().unwrap() as usize, t.len());
    // the recording's times are whole nanoseconds; an interrupt stops between two outputs
    let last = t.last().unwrap().as_f64().unwrap();
    assert!(
        (i["t_range"][1].as_f64().unwrap() - last).abs() < 1e-9,
        "{} vs {last}",
        i["t_range"][1]
    );
    assert_eq!(
        i["end"]["t_final"].as_str().unwrap().parse::<f64>().unwrap(),
        summary["t_final"].as_f64().unwrap()
    );
}

/// Signal `sig` ends the run with exit code `code`, a finished recording that holds every output
/// (at least those seen in the partial file before the signal), the report on stdout, and no
/// partial file left.
fn stops_with_every_output(name: &str, sig: i32, code: i32) {
    let dir = scratch(name);
    let (rec, summary) = (dir.join("run.mcap"), dir.join("summary.json"));
    let mut child = spawn(&rec, &summary);
    let seen = wait_for_outputs(&mut child, &rec, 5);
    send(&child, sig);
    let out = wait(child);
    assert_eq!(
        out.status.code(),
        Some(code),
        "{:?}: {}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.stderr.is_empty(), "{}", String::from_utf8_lossy(&out.stderr));
    let report = String::from_utf8_lossy(&out.stdout);
    assert!(report.contains("status     interrupted"), "{report}");

    let s: Value = serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    let t = s["series"]["t"].as_array().unwrap();
    assert!(
        t.len() >= seen,
        "{} outputs in the summary, {seen} seen in the file",
        t.len()
    );
    assert!(report.contains(&format!("({} outputs)", t.len())), "{report}");
    assert_interrupted_recording(&rec, &s);
    let mut names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert_eq!(names, ["run.mcap", "summary.json"]);
}

#[test]
fn sigint_finishes_the_recording_with_every_output_and_exits_130() {
    stops_with_every_output("signals-sigint", libc::SIGINT, 130);
}

#[test]
fn sigterm_is_handled_like_sigint_and_exits_143() {
    stops_with_every_output("signals-sigterm", libc::SIGTERM, 143);
}

#[test]
fn sighup_is_handled_like_sigint_and_exits_129() {
    stops_with_every_output("signals-sighup", libc::SIGHUP, 129);
}

/// A second signal right after the first exits at once: at the target there is then the previous
/// recording and summary, byte for byte, or whole new ones, never a part or an empty file.
#[test]
fn two_signals_at_once_leave_whole_files_at_the_target() {
    let dir = scratch("signals-twice");
    let (rec, summary) = (dir.join("run.mcap"), dir.join("summary.json"));
    // the previous run's files
    let mut first = spawn(&rec, &summary);
    wait_for_outputs(&mut first, &rec, 3);
    send(&first, libc::SIGINT);
    assert_eq!(wait(first).status.code(), Some(130));
    // the second signal at once, or a little later (while the files are being finished)
    for (k, gap) in [0, 2, 10].into_iter().enumerate() {
        // the files before this run: the last run's that got into place
        let (old_rec, old_summary) = (std::fs::read(&rec).unwrap(), std::fs::read(&summary).unwrap());
        let mut child = spawn(&rec, &summary);
        wait_for_outputs(&mut child, &rec, 5);
        let second = if k % 2 == 0 { libc::SIGTERM } else { libc::SIGINT };
        send(&child, libc::SIGINT);
        std::thread::sleep(Duration::from_millis(gap));
        send(&child, second);
        let code = wait(child).status.code();
        assert!(
            [Some(130), Some(128 + second)].contains(&code),
            "gap {gap} ms: {code:?}"
        );
        // the recording is placed before the summary is written: a new summary has its recording
        let new_summary = std::fs::read(&summary).unwrap();
        let new_rec = std::fs::read(&rec).unwrap() != old_rec;
        if new_summary != old_summary {
            assert!(new_rec, "gap {gap} ms: a new summary without its recording");
            let s: Value = serde_json::from_slice(&new_summary).unwrap();
            assert_interrupted_recording(&rec, &s);
        } else if new_rec {
            assert_whole_interrupted(&rec);
        }
    }
}

/// SIGKILL of a run replacing a finished recording: the recording is left as it was, byte for
/// byte, and the run's partial file reads up to its last complete chunk.
#[test]
fn sigkill_keeps_the_previous_recording_and_leaves_a_readable_partial_file() {
    let dir = scratch("signals-sigkill");
    let (rec, summary) = (dir.join("run.mcap"), dir.join("summary.json"));
    let mut first = spawn(&rec, &summary);
    wait_for_outputs(&mut first, &rec, 3);
    send(&first, libc::SIGINT);
    assert_eq!(wait(first).status.code(), Some(130));
    let previous = std::fs::read(&rec).unwrap();

    let mut child = spawn(&rec, &summary);
    let seen = wait_for_outputs(&mut child, &rec, 5);
    let killed = partial(&child, &rec);
    child.kill().unwrap(); // SIGKILL
    let out = wait(child);
    assert!(!out.status.success());
    assert!(
        std::fs::read(&rec).unwrap() == previous,
        "the previous recording changed"
    );
    let rec = killed;

    let i = thinning_json(&["inspect", rec.to_str().unwrap(), "--json"]);
    assert_eq!(i["finished"], false);
    assert_eq!(i["status"], "unfinished");
    let n = i["outputs"].as_u64().unwrap() as usize;
    assert!(n >= seen, "{n} outputs after the kill, {seen} before");
    for topic in i["topics"].as_array().unwrap() {
        let messages = topic["messages"].as_u64().unwrap() as usize;
        // an output is two chunks, its image the second: a kill between them leaves the last
        // output without its image
        let whole = if topic["topic"] == TOPIC_IMAGE {
            [n, n - 1]
        } else {
            [n, n]
        };
        assert!(whole.contains(&messages), "{topic}: {messages} messages, {n} outputs");
    }
    let text = Command::new(env!("CARGO_BIN_EXE_thinning"))
        .args(["inspect", rec.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&text.stdout).contains("UNFINISHED"));

    let gif = dir.join("killed.gif");
    let out = Command::new(env!("CARGO_BIN_EXE_thinning"))
        .args(["render", rec.to_str().unwrap(), "--out", gif.to_str().unwrap()])
        .output()
        .unwrap();
    let report = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(report.contains("UNFINISHED"), "{report}");
    assert!(report.contains(&format!("{n} frames")), "{report}");
    let mut d = gif::DecodeOptions::new()
        .read_info(std::fs::File::open(&gif).unwrap())
        .unwrap();
    let mut frames = 0;
    while d.read_next_frame().unwrap().is_some() {
        frames += 1;
    }
    assert_eq!(frames, n);
}
