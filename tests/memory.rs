//! Peak memory of a 1024^2 run: at most 12 field-sized f64 arrays
//! (12 x 8 MiB) plus 50 MB, measured as the peak resident set (ru_maxrss from wait4) of the
//! release binary run for three steps.
//!
//! What a run holds, in field-sized arrays (a spectrum of 1024 x 513 complex values is 1.002):
//! the evaluator 7 (5 real fields, 2 spectra), the current state and the candidate 4, the
//! operator Lambda_s 0.5, then per scheme: euler 0.5, sbdf2 3 (two factor arrays and the
//! previous state), etdrk2 1.5, etdrk4 3.5; a recording adds three f32 copies of the field and one
//! encoded message at most (about 1.5). The binary, its libraries and thread stacks are about
//! 6 MB (a 16^2 run).

use std::process::{Command, Stdio};

/// One field-sized f64 array at 1024^2, bytes.
const FIELD: f64 = 8.0 * 1024.0 * 1024.0;
/// The bound, bytes: 12 arrays plus 50 MB.
const BOUND: f64 = 12.0 * FIELD + 50e6;

/// Peak RSS in bytes of `thinning run` at 1024^2 for three steps of dt = 0.02 (an output, with
/// its energy, at every step), with `args` appended. The child is reaped by wait4, which
/// returns its own rusage (RUSAGE_CHILDREN would mix in the other tests' children).
#[allow(clippy::zombie_processes)]
fn peak_rss(args: &[&str]) -> f64 {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_thinning"));
    cmd.args(["run", "--quiet", "--set", "grid.n=[1024,1024]"])
        .args(["--set", "time.t_end=0.06", "--set", "output.every=0.02"])
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::null());
    let child = cmd.spawn().expect("the binary starts");
    let pid = child.id() as libc::pid_t;
    let mut status = 0;
    // SAFETY: an all-zero rusage is a valid value of the plain C struct
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: pid is our own child, not waited for by anyone else (`child` is never waited on);
    // status and usage are valid for writes
    let waited = unsafe { libc::wait4(pid, &mut status, 0, &mut usage) };
    assert_eq!(waited, pid, "wait4: {}", std::io::Error::last_os_error());
    assert!(
        libc::WIFEXITED(status) && libc::WEXITSTATUS(status) == 0,
        "thinning run {args:?} failed: {status}"
    );
    // ru_maxrss is in KiB on Linux
    usage.ru_maxrss as f64 * 1024.0
}

fn check(label: &str, args: &[&str]) {
    let peak = peak_rss(args);
    println!(
        "{label}: peak RSS {:.1} MB = {:.2} field arrays (bound {:.1} MB)",
        peak / 1e6,
        peak / FIELD,
        BOUND / 1e6
    );
    assert!(
        peak <= BOUND,
        "{label}: peak RSS {:.1} MB over the bound {:.1} MB",
        peak / 1e6,
        BOUND / 1e6
    );
}

#[test]
fn euler_at_1024_squared_stays_within_12_fields_plus_50_mb() {
    check("euler", &["--set", "time.scheme=euler"]);
}

#[test]
fn etdrk4_recording_at_1024_squared_stays_within_12_fields_plus_50_mb() {
    // the heaviest configuration: the scheme with the most arrays, and a recording
    let dir = std::env::temp_dir().join(format!("thinning-memory-{}", std::process::id()));
    let mcap = dir.join("run.mcap");
    let mcap = mcap.to_str().expect("a UTF-8 temporary path");
    check(
        "etdrk4 --mcap",
        &["--set", "time.scheme=etdrk4", "--mcap", mcap, "--overwrite"],
    );
    std::fs::remove_dir_all(&dir).expect("the recording's directory is removed");
}
