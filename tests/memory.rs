//! Peak memory: the estimate a scene is checked against ([`thinning::engine::memory::estimate`],
//! its module doc lists the arrays) bounds the peak resident set (ru_maxrss from wait4) of the
//! release binary run for three steps, and is not far above it; and grids or frames whose
//! estimate exceeds the memory available are refused before anything is allocated (the child
//! runs under an address-space limit, so that a regression fails instead of exhausting the
//! machine). The binary is run without the caller's `THINNING_MEMORY_LIMIT`: the tests that
//! need one set it.

use std::os::unix::process::CommandExt;
use std::process::Command;
use std::time::{Duration, Instant};

use thinning::engine::lookup;
use thinning::engine::memory::estimate;

use crate::common::{scratch, thinning};

/// One field-sized f64 array at 1024^2, bytes.
const FIELD: f64 = 8.0 * 1024.0 * 1024.0;
/// The least share of the estimate a run's peak reaches: the estimate is not padding.
const TIGHT: f64 = 0.7;

/// Peak RSS in bytes of `thinning run` on `n` points for three steps of dt = 0.02 (an output,
/// with its energy, at every step), with `args` appended.
fn peak_rss(n: &str, args: &[&str]) -> f64 {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_thinning"));
    cmd.env_remove("THINNING_MEMORY_LIMIT")
        .args(["run", "--quiet", "--set", &format!("grid.n={n}")])
        .args(["--set", "time.t_end=0.06", "--set", "output.every=0.02"])
        .args(args);
    let (code, peak) = crate::common::peak_rss(&mut cmd);
    assert_eq!(code, Some(0), "thinning run {args:?} failed");
    peak
}

/// The peak RSS of a run of `scheme` on `n` points, with thermal noise (the default scene's) or
/// without, and `args`, lies between TIGHT x the estimate and the estimate.
fn check(n: [usize; 2], scheme: &str, recording: bool, noise: bool, args: &[&str]) {
    let bound = estimate(n, &lookup(scheme).unwrap().buffers, recording, noise).unwrap() as f64;
    let temperature = if noise {
        "fluctuations.temperature=1e-8"
    } else {
        "fluctuations.temperature=0"
    };
    let peak = peak_rss(
        &format!("[{},{}]", n[0], n[1]),
        &[
            &["--set", &format!("time.scheme={scheme}"), "--set", temperature][..],
            args,
        ]
        .concat(),
    );
    let label = format!(
        "{scheme} on {n:?}{}{}",
        if recording { " recorded" } else { "" },
        if noise { " with noise" } else { "" }
    );
    println!(
        "{label}: peak RSS {:.1} MB = {:.2} field arrays at 1024^2 (estimate {:.1} MB)",
        peak / 1e6,
        peak / FIELD,
        bound / 1e6
    );
    assert!(
        peak <= bound,
        "{label}: peak RSS {:.1} MB over the estimate {:.1} MB",
        peak / 1e6,
        bound / 1e6
    );
    assert!(
        peak >= TIGHT * bound,
        "{label}: peak RSS {:.1} MB under {TIGHT} x the estimate {:.1} MB",
        peak / 1e6,
        bound / 1e6
    );
}

#[test]
fn euler_at_1024_squared_stays_within_the_estimate() {
    check([1024, 1024], "euler", false, true, &[]);
}

#[test]
fn sbdf2_on_a_long_one_dimensional_grid_stays_within_the_estimate() {
    // the wavenumbers weigh as much as fields here, and sbdf2 keeps the previous state and the
    // previous noise
    check([1 << 21, 1], "sbdf2", false, true, &[]);
}

#[test]
fn etdrk4_recording_at_1024_squared_stays_within_the_estimate() {
    // the heaviest configuration: the scheme with the most arrays, thermal noise and a recording
    let dir = scratch("memory-etdrk4");
    let mcap = dir.join("run.mcap");
    let mcap = mcap.to_str().expect("a UTF-8 temporary path");
    check([1024, 1024], "etdrk4", true, true, &["--mcap", mcap, "--overwrite"]);
}

/// Address space a refused command may take: far less than any of the refused allocations.
const AS_LIMIT: libc::rlim_t = 1 << 30;

/// Run the binary with `args` (and the environment `env`, without the caller's
/// `THINNING_MEMORY_LIMIT`) under [`AS_LIMIT`]; its exit code, stderr and how long it took.
fn limited(args: &[&str], env: &[(&str, &str)]) -> (Option<i32>, String, Duration) {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_thinning"));
    cmd.env_remove("THINNING_MEMORY_LIMIT")
        .args(args)
        .envs(env.iter().copied());
    // SAFETY: setrlimit is async-signal-safe, and the closure touches nothing of the parent
    unsafe {
        cmd.pre_exec(|| {
            let limit = libc::rlimit {
                rlim_cur: AS_LIMIT,
                rlim_max: AS_LIMIT,
            };
            if libc::setrlimit(libc::RLIMIT_AS, &limit) == 0 {
                Ok(())
            } else {
                Err(std::io::Error::last_os_error())
            }
        });
    }
    let started = Instant::now();
    let out = cmd.output().expect("the binary starts");
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    (out.status.code(), err, started.elapsed())
}

/// Exit 2, one line naming each of `needles`, well before anything of the refused size could be
/// allocated and touched: within 10 s (a refusal takes milliseconds; the margin is for a loaded
/// machine, and [`AS_LIMIT`] fails an allocation that slips through).
fn refused(args: &[&str], env: &[(&str, &str)], needles: &[&str]) {
    let (code, err, took) = limited(args, env);
    assert_eq!(code, Some(2), "{args:?}: {err}");
    assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: '{n}' missing from: {err}");
    }
    assert!(took < Duration::from_secs(10), "{args:?} took {took:?}");
}

#[test]
fn grids_beyond_the_memory_are_refused_before_anything_is_allocated() {
    for (n, euler, etdrk4) in [
        (
            "[4294967296,4294967296]",
            "needs more bytes than 64 bits can count",
            "64 bits",
        ),
        (
            "[9223372036854775807,1]",
            "needs more bytes than 64 bits can count",
            "64 bits",
        ),
        (
            "[100000,100000]",
            "needs about 1.09 TiB (estimate)",
            "needs about 1.35 TiB (estimate)",
        ),
    ] {
        let set = format!("grid.n={n}");
        refused(
            &["run", "--set", &set],
            &[],
            &["grid.n", euler, "available (MemAvailable"],
        );
        refused(
            &["run", "--set", &set, "--set", "time.scheme=etdrk4"],
            &[("THINNING_MEMORY_LIMIT", "8GiB")],
            &[
                "grid.n",
                etdrk4,
                "more than the 8.00 GiB available (THINNING_MEMORY_LIMIT)",
            ],
        );
    }
}

#[test]
fn a_stress_sweep_beyond_the_memory_is_refused() {
    refused(
        &["stress", "--n", "1000000"],
        &[],
        &["--n 1000000", "needs about 87.3 TiB (estimate)", "lower --n"],
    );
    refused(
        &["stress", "--n", "4294967296"],
        &[],
        &["--n 4294967296", "needs more bytes than 64 bits can count", "lower --n"],
    );
}

#[test]
fn frames_beyond_the_memory_are_refused_before_the_first_is_drawn() {
    let dir = scratch("memory-render");
    let rec = dir.join("r.mcap");
    let rec = rec.to_str().unwrap();
    let run = [
        "run",
        "--quiet",
        "--set",
        "grid.n=[64,64]",
        "--set",
        "time.t_end=1.0",
        "--mcap",
        rec,
    ];
    assert!(thinning(&run).status.success());
    let frames = dir.join("f/%04d.png");
    let frames = frames.to_str().unwrap();
    // a frame at --scale 64 is 4202 x 4154 pixels, 7 bytes each
    refused(
        &["render", rec, "--out", frames, "--scale", "64"],
        &[("THINNING_MEMORY_LIMIT", "100MB")],
        &[
            "a frame of 4202x4154 pixels needs about 117 MiB (estimate)",
            "THINNING_MEMORY_LIMIT",
            "lower --scale",
        ],
    );
    assert!(!dir.join("f").exists(), "a frame was written");
    // within the limit it renders
    let (code, err, _) = limited(
        &["render", rec, "--out", frames, "--scale", "2", "--every", "100"],
        &[("THINNING_MEMORY_LIMIT", "100MB")],
    );
    assert_eq!(code, Some(0), "{err}");
}

#[test]
fn a_small_command_measures_small_while_this_process_is_large() {
    // 256 MiB touched here: a child forked from this process would carry it as its high-water mark
    let held = vec![1u8; 256 << 20];
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_thinning"));
    cmd.arg("--version");
    let (code, peak) = crate::common::peak_rss(&mut cmd);
    assert_eq!(code, Some(0));
    let mib = peak / f64::from(1 << 20);
    assert!(mib < 64.0, "peak RSS of `thinning --version`: {mib:.0} MiB");
    assert_eq!(held.iter().map(|&b| usize::from(b)).sum::<usize>(), 256 << 20);
}
