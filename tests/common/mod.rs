//! Helpers shared by the integration tests: the built binary, scratch directories, the scene
//! files and a stepper built from a flow and a scheme name.

use std::ffi::OsStr;
use std::fmt::Debug;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

use serde_json::Value;
use thinning::engine::{lookup, Flow, StepSize, Stepper};
use thinning::model::threshold::Branch;
use thinning::model::Film;
use thinning::protocol::Voltage;
use thinning::run::{run, Summary};
use thinning::scene::{Scene, DEFAULT_SCENE};

pub mod closed_form;
pub use closed_form::bisect;

/// The arguments of `thinning VERB` on the free film with the equibiaxial closure, then `extra`.
pub fn equibiaxial<'a>(verb: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let free = [verb, "--film", "unconstrained", "--closure", "equibiaxial"];
    [&free[..], extra].concat()
}

/// Run the built `thinning` binary with `args`, capturing its output, without the caller's
/// `THINNING_MEMORY_LIMIT` (the memory estimates are checked against the machine's).
pub fn thinning<S: AsRef<OsStr>>(args: &[S]) -> Output {
    assert_cmd::cargo::cargo_bin_cmd!("thinning")
        .env_remove("THINNING_MEMORY_LIMIT")
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap()
}

/// GNU time, which measures a command's peak RSS from a process of its own (see [`peak_rss`]).
const GNU_TIME: &str = "/usr/bin/time";

/// Run `cmd` (its output discarded) to its end: its exit code (`None`: ended by a signal) and
/// its peak RSS in bytes.
///
/// Measured by GNU time, which forks the command from its own small process: a child forked
/// from this test process would inherit the process's high-water mark (Linux carries the
/// parent's peak RSS across fork and exec into the child's `ru_maxrss`), and this process holds
/// whatever the tests running beside it allocated. Without GNU time (a failure under `CI=true`,
/// where `.ci/run` installs it) the child's own wait4 rusage stands in, an upper bound.
pub fn peak_rss(cmd: &mut Command) -> (Option<i32>, f64) {
    if !Path::new(GNU_TIME).exists() {
        skip_or_fail("GNU time (/usr/bin/time) is not installed: peak RSS falls back to wait4's, an upper bound");
        return peak_rss_by_wait4(cmd);
    }
    static REPORTS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let k = REPORTS.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
    let report = std::env::temp_dir().join(format!("thinning-peak-rss-{}-{k}", std::process::id()));
    let mut timed = Command::new(GNU_TIME);
    timed
        .args(["-f", "%M", "-q", "-o"])
        .arg(&report)
        .arg(cmd.get_program())
        .args(cmd.get_args());
    for (key, value) in cmd.get_envs() {
        match value {
            Some(value) => timed.env(key, value),
            None => timed.env_remove(key),
        };
    }
    if let Some(dir) = cmd.get_current_dir() {
        timed.current_dir(dir);
    }
    let status = timed
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .expect("GNU time starts");
    let text = std::fs::read_to_string(&report).expect("GNU time's report");
    std::fs::remove_file(&report).ok();
    let kib: f64 = text
        .trim()
        .lines()
        .last()
        .and_then(|l| l.trim().parse().ok())
        .unwrap_or_else(|| panic!("GNU time wrote {text:?}"));
    // GNU time exits with the command's code, or 128 + the signal that ended it
    let code = status.code().filter(|&c| c < 128);
    (code, kib * 1024.0)
}

/// [`peak_rss`] by wait4 on the child: its own rusage, which carries this process's high-water
/// mark at the fork (an upper bound of the child's peak).
#[allow(clippy::zombie_processes)]
fn peak_rss_by_wait4(cmd: &mut Command) -> (Option<i32>, f64) {
    let child = cmd
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("the binary starts");
    let pid = child.id() as libc::pid_t;
    let mut status = 0;
    // SAFETY: an all-zero rusage is a valid value of the plain C struct
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: pid is our own child, not waited for by anyone else (`child` is never waited on);
    // status and usage are valid for writes
    let waited = unsafe { libc::wait4(pid, &mut status, 0, &mut usage) };
    assert_eq!(waited, pid, "wait4: {}", std::io::Error::last_os_error());
    let code = libc::WIFEXITED(status).then(|| libc::WEXITSTATUS(status));
    // ru_maxrss is in KiB on Linux
    (code, usage.ru_maxrss as f64 * 1024.0)
}

/// `thinning fit wlc-gent` of the shipped loading data in physical units (docs/fit-vhb.csv, the
/// equibiaxial closure, eps_r 4.7, a 1 mm film), its JSON: the fit the vhb scenes take their
/// material and mu from.
pub fn vhb_fit() -> serde_json::Value {
    json(&[
        "fit",
        "wlc-gent",
        "--data",
        "docs/fit-vhb.csv",
        "--closure",
        "equibiaxial",
        "--eps-r",
        "4.7",
        "--thickness",
        "1mm",
        "--json",
    ])
}

/// Run, expect success, return stdout.
pub fn ok<S: AsRef<OsStr> + Debug>(args: &[S]) -> String {
    let out = thinning(args);
    assert!(
        out.status.success(),
        "{args:?} failed ({:?}): {}",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// Run, expect success, parse stdout as JSON.
pub fn json<S: AsRef<OsStr> + Debug>(args: &[S]) -> Value {
    serde_json::from_str(&ok(args)).unwrap()
}

/// Run, expect exit code `code` and exactly one line on stderr containing every one of `needles`.
pub fn fails<S: AsRef<OsStr> + Debug>(code: i32, args: &[S], needles: &[&str]) {
    let out = thinning(args);
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(out.status.code(), Some(code), "{args:?}: stderr {err}");
    assert_eq!(err.lines().count(), 1, "{args:?}: not one line: {err}");
    assert!(err.starts_with("error: "), "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: '{n}' missing from: {err}");
    }
}

/// A fresh, empty directory `name` under cargo's scratch directory for integration tests.
pub fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The names in `dir`, sorted.
pub fn names_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// Small runs of the commands that write a CSV to `--out`: `map` of either film and
/// `landscape`.
pub const CSV_COMMANDS: [&[&str]; 3] = [
    &[
        "map",
        "--film",
        "constrained",
        "--lambda1",
        "1..2",
        "--lambda2",
        "1..2",
        "--points",
        "4",
    ],
    &[
        "map",
        "--film",
        "unconstrained",
        "--material",
        "gent:jm=20..40",
        "--dead-load",
        "0..2",
        "--points",
        "3",
    ],
    &[
        "landscape",
        "--film",
        "constrained",
        "--stretch",
        "1,1",
        "--e",
        "0.6,1",
        "--points",
        "9",
    ],
];

/// Overrides that give the default scene the deterministic run the tests' numbers were measured
/// on: no fluctuations, beta = 2e-4 on 16 x 16 thicknesses, ramp 0.70 -> 1.0 over t = 60,
/// outputs every 0.5 (its onset near E = 0.92 at 64^2).
pub const DETERMINISTIC: [&str; 6] = [
    "fluctuations.temperature=0",
    "film.beta=2e-4",
    "grid.length=[16.0,16.0]",
    "voltage.points=[[0.0,0.70],[60.0,1.0]]",
    "time.t_end=60.0",
    "output.every=0.5",
];

/// The default scene with adaptive steps (etdrk2, no time.dt) and no fluctuations (adaptive steps take none).
pub fn adaptive_scene() -> String {
    DEFAULT_SCENE
        .replace("dt = 2e-2\n", "")
        .replace("temperature = 1e-8", "temperature = 0.0")
        .replace("scheme = \"euler\"", "scheme = \"etdrk2\"")
}

/// `--set`s that make pullin-snap a free neo-Hookean film without regularisation (beta = 0) on a
/// 16 x 16 domain, ramped 0.60 -> 0.72 over t = 40, outputs every 0.25: the grid's cut-off is its
/// fastest mode, and the homogeneous film passes the fold and runs away (at 64^2, E = 0.69873).
pub const UNREGULARISED_PULLIN: [&str; 5] = [
    "film.beta=0",
    "grid.length=[16.0,16.0]",
    "voltage.points=[[0.0,0.60],[40.0,0.72]]",
    "time.t_end=40.0",
    "output.every=0.25",
];

/// The summary of the scene `text` with the overrides `sets` (as `--set` takes them), run to its end.
pub fn run_text(text: &str, sets: &[&str]) -> Summary {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let s = Scene::parse(text, &sets).unwrap();
    run(&s.problem, &mut |_| std::ops::ControlFlow::Continue(())).unwrap()
}

/// E_c and the Hessian peak E_h (none without one) of `film`, from the model (`thinning threshold`).
pub fn onset_fields(film: &Film) -> (f64, Option<f64>) {
    let onset = Branch::of(film).unwrap().onset().unwrap();
    (onset.e_c, onset.e_hessian)
}

/// The text of `scenarios/NAME.toml`.
pub fn scene_text(name: &str) -> String {
    std::fs::read_to_string(format!("{}/scenarios/{name}.toml", env!("CARGO_MANIFEST_DIR"))).unwrap()
}

/// A stepper for `flow` with the registered scheme `scheme`, from the field `u0`.
pub fn stepper(flow: Flow, scheme: &str, voltage: Voltage, u0: &[f64], step: StepSize) -> Stepper {
    Stepper::new(flow, lookup(scheme).unwrap(), voltage, u0, step).unwrap()
}

/// `dir`/good.mcap: the default scene on a 16 x 16 grid to `t_end`.
pub fn small_recording(dir: &Path, t_end: f64) -> PathBuf {
    let good = dir.join("good.mcap");
    let t_end = format!("time.t_end={t_end:?}");
    ok(&[
        "run",
        "--quiet",
        "--set",
        "grid.n=[16,16]",
        "--set",
        &t_end,
        "--mcap",
        good.to_str().unwrap(),
    ]);
    good
}

/// A test that cannot make its environment (`why` says what is missing): under `CI=true` it
/// fails with the reason, since a skip would read there as a pass; elsewhere it notes the skip
/// on stderr and the caller returns.
pub fn skip_or_fail(why: &str) {
    assert!(
        std::env::var("CI").as_deref() != Ok("true"),
        "CI=true and the test cannot run: {why}"
    );
    eprintln!("note: skipped: {why}");
}
