//! Nothing lost: real signals sent to a real `thinning run` process that is recording.
//!
//! SIGINT (Ctrl-C) ends the run within one step, with a final output there, a finished recording
//! that holds every output, and a summary whose status is `interrupted`. SIGKILL leaves a file without its footer
//! whose complete chunks `thinning inspect` and `thinning render` still read, saying so.

#![cfg(unix)]

use std::ops::ControlFlow;
use std::path::Path;
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

use crate::common::scratch;
use serde_json::Value;
use thinning::record::{read, Item, TOPIC_GRID};

/// A recording run that would go on for many minutes (5e6 steps): held below E_c, outputs
/// every 5 steps.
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

/// Wait until the running recording holds at least `k` outputs.
fn wait_for_outputs(child: &mut Child, rec: &Path, k: usize) -> usize {
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the run ended early: {status}");
        }
        let n = outputs(rec);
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

#[test]
fn sigint_finishes_the_recording_with_every_output() {
    let dir = scratch("signals-sigint");
    let (rec, summary) = (dir.join("run.mcap"), dir.join("summary.json"));
    let mut child = spawn(&rec, &summary);
    let seen = wait_for_outputs(&mut child, &rec, 5);
    let sent = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    let out = wait(child);
    assert!(
        out.status.success(),
        "{:?}: {}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );

    let s: Value = serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    assert_eq!(s["status"], "interrupted");
    let t = s["series"]["t"].as_array().unwrap();
    assert!(
        t.len() >= seen,
        "{} outputs in the summary, {seen} seen in the file",
        t.len()
    );

    let i = thinning_json(&["inspect", rec.to_str().unwrap(), "--json"]);
    assert_eq!(i["finished"], true);
    assert_eq!(i["status"], "interrupted");
    assert_eq!(i["outputs"].as_u64().unwrap() as usize, t.len());
    for topic in i["topics"].as_array().unwrap() {
        assert_eq!(topic["messages"].as_u64().unwrap() as usize, t.len(), "{topic}");
    }
    // the recording's times are whole nanoseconds; an interrupt stops between two outputs
    let last = t.last().unwrap().as_f64().unwrap();
    assert!(
        (i["t_range"][1].as_f64().unwrap() - last).abs() < 1e-9,
        "{} vs {last}",
        i["t_range"][1]
    );
    assert_eq!(
        i["end"]["t_final"].as_str().unwrap().parse::<f64>().unwrap(),
        s["t_final"].as_f64().unwrap()
    );
}

#[test]
fn sigkill_leaves_complete_chunks_that_inspect_and_render_read() {
    let dir = scratch("signals-sigkill");
    let (rec, summary) = (dir.join("run.mcap"), dir.join("summary.json"));
    let mut child = spawn(&rec, &summary);
    let seen = wait_for_outputs(&mut child, &rec, 5);
    child.kill().unwrap(); // SIGKILL
    let out = wait(child);
    assert!(!out.status.success());

    let i = thinning_json(&["inspect", rec.to_str().unwrap(), "--json"]);
    assert_eq!(i["finished"], false);
    assert_eq!(i["status"], "unfinished");
    let n = i["outputs"].as_u64().unwrap() as usize;
    assert!(n >= seen, "{n} outputs after the kill, {seen} before");
    for topic in i["topics"].as_array().unwrap() {
        assert_eq!(topic["messages"].as_u64().unwrap() as usize, n, "{topic}");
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
