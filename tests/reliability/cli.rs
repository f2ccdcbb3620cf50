//! The command line against hostile values: negative numbers after a flag, numbers far from 1 in
//! messages, inputs that are not regular files, thread counts far above the cores, full disks.

use crate::common::{equibiaxial, ok, scratch, thinning};

/// A negative number after a flag that takes a value is that flag's value, refused naming the
/// flag (exit code 2) where it is not allowed, never an "unexpected argument".
#[test]
fn negative_values_are_refused_naming_their_flag() {
    let map = ["map", "--film", "constrained", "--out", "never.csv"];
    let constrained = ["--film", "constrained", "--stretch", "1,1"];
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            [&map[..], &["--lambda1", "1..2", "--lambda2", "1..2", "--points", "-3"]].concat(),
            "'--points <N>'",
        ),
        (
            [&map[..], &["--lambda1", "-1..2", "--lambda2", "1..2"]].concat(),
            "--lambda1 -1..2",
        ),
        (
            [&map[..], &["--lambda1", "1..2", "--lambda2", "-1..2"]].concat(),
            "lambda2 = -1",
        ),
        (
            [&["precursor"], &constrained[..], &["--e", "0.5", "--points", "-1"]].concat(),
            "'--points <N>'",
        ),
        (
            [
                &["landscape"],
                &constrained[..],
                &["--e", "0.5", "--out", "x.csv", "--points", "-1"],
            ]
            .concat(),
            "'--points <N>'",
        ),
        (
            vec!["curve", "pullin-deadload", "--out", "-", "--points", "-1"],
            "'--points <N>'",
        ),
        (
            vec!["sweep", "slurm", "s.toml", "--out", "d", "--array", "2", "--time", "-1"],
            "'--time <HH:MM:SS>'",
        ),
        (
            vec!["sweep", "slurm", "s.toml", "--out", "d", "--array", "-2"],
            "'--array <N>'",
        ),
        (
            vec![
                "sweep",
                "slurm",
                "s.toml",
                "--out",
                "d",
                "--array",
                "2",
                "--cpus-per-task",
                "-1",
            ],
            "'--cpus-per-task <C>'",
        ),
        (vec!["sweep", "s.toml", "--out", "d", "--jobs", "-2"], "'--jobs <J>'"),
        (
            vec!["sweep", "s.toml", "--out", "d", "--shard", "-1/2"],
            "'--shard <I/N>'",
        ),
        (vec!["stress", "--n", "-16"], "'--n <N>'"),
        (vec!["stress", "--steps", "-1"], "'--steps <STEPS>'"),
        (
            vec!["render", "x.mcap", "--out", "x.gif", "--every", "-1"],
            "'--every <K>'",
        ),
        (
            vec!["render", "x.mcap", "--out", "x.gif", "--scale", "-1"],
            "'--scale <S>'",
        ),
        (vec!["render", "x.mcap", "--out", "x.gif", "--fps", "-1"], "'--fps <F>'"),
        (vec!["bench", "fft", "--n", "-64"], "'--n <N>'"),
        (vec!["bench", "fft", "--n", "-64,128"], "'--n <N>'"),
        (vec!["bench", "fft", "--threads", "-1"], "'--threads <THREADS>'"),
        (vec!["bench", "fft", "--rounds", "-1"], "'--rounds <ROUNDS>'"),
        (vec!["bench", "fft", "--sample-ms", "-1"], "--sample-ms"),
        (
            vec!["bench", "work-precision", "creasing-spots", "--repeat", "-1"],
            "'--repeat <REPEAT>'",
        ),
        (
            vec!["bench", "work-precision", "creasing-spots", "--dt", "-0.1,0.2"],
            "--dt",
        ),
        (
            vec!["bench", "work-precision", "creasing-spots", "--target", "-1"],
            "--target",
        ),
        (
            vec!["bench", "work-precision", "creasing-spots", "--reference-dt", "-1"],
            "--reference-dt",
        ),
        (
            [&["threshold"], &constrained[..], &["--kappa", "-1"]].concat(),
            "--kappa -1",
        ),
        (
            [&["precursor"], &constrained[..], &["--e", "0.5", "--beta", "-1"]].concat(),
            "--beta -1",
        ),
        (
            [
                &["threshold"],
                &constrained[..],
                &["--mu", "1kPa", "--eps-r", "-1", "--thickness", "1mm"],
            ]
            .concat(),
            "--eps-r",
        ),
    ];
    for (args, flag) in &cases {
        let out = thinning(args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        let last = err.lines().last().unwrap_or_default();
        assert!(
            last.starts_with("error: ") && last.contains(flag),
            "{args:?}: '{flag}' missing from: {err}"
        );
        assert!(!err.contains("unexpected argument"), "{args:?}: {err}");
    }
}

/// Negative dead loads are compressive edge loads: taken, in a map's range too.
#[test]
fn negative_dead_loads_are_compression() {
    let dir = scratch("reliability-negative-loads");
    let csv = dir.join("map.csv");
    let out = csv.to_str().unwrap();
    let args = ["--material", "gent:jm=20..40", "--dead-load", "-5..1", "--points", "2"];
    ok(&equibiaxial("map", &[&args[..], &["--out", out]].concat()));
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.lines().nth(1).unwrap().starts_with("-5,20,"), "{text}");
}

/// The longest run of digits in `text`: a number printed in full would be hundreds long.
fn longest_digits(text: &str) -> usize {
    text.split(|c: char| !c.is_ascii_digit())
        .map(str::len)
        .max()
        .unwrap_or(0)
}

/// Numbers far from 1 in messages and reports are in exponent form (`1e300`), never hundreds of
/// digits: a flag echoed in an error, a scene value in its check, a report's header.
#[test]
fn numbers_far_from_one_are_printed_in_exponent_form() {
    let out = thinning(&[
        "threshold",
        "--film",
        "unconstrained",
        "--closure",
        "equibiaxial",
        "--dead-load",
        "1e300",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("--dead-load 1e300:") && longest_digits(&err) < 20, "{err}");

    let report = ok(&[
        "precursor",
        "--film",
        "constrained",
        "--stretch",
        "1,1",
        "--kappa",
        "1e-300",
        "--e",
        "0.5",
    ]);
    assert!(
        report.contains("--kappa 1e-300,") && longest_digits(&report) < 20,
        "{report}"
    );

    let out = thinning(&["run", "--quiet", "--set", "initial.noise=1e300"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("noise + sum of |amplitudes| = 1e300 must be") && longest_digits(&err) < 20,
        "{err}"
    );

    let out = thinning(&["render", "x.mcap", "--out", "x.gif", "--fps", "1e300"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("1e300 is not in (0, 100]") && longest_digits(&err) < 20,
        "{err}"
    );
}

/// A recording of a film 1e300 thicknesses wide: its metadata, `inspect`, `layout` and `export`
/// say 1e300.
#[test]
fn a_huge_film_is_shown_in_exponent_form() {
    let dir = scratch("reliability-huge-film");
    let rec = dir.join("huge.mcap");
    let rec_s = rec.to_str().unwrap();
    ok(&[
        "run",
        "--quiet",
        "--set",
        "grid.n=[16,16]",
        "--set",
        "time.t_end=1.0",
        "--set",
        "grid.length=[1e300,1e300]",
        "--mcap",
        rec_s,
    ]);
    let report = ok(&["inspect", rec_s]);
    assert!(
        report.contains("length 1e300x1e300,") && longest_digits(&report) < 20,
        "{report}"
    );
    let layout = ok(&["layout", rec_s, "--out", dir.join("l.json").to_str().unwrap()]);
    assert!(
        layout.contains("domain 1e300 x 1e300 centred at (5e299, 5e299)"),
        "{layout}"
    );
}

/// A directory, a named pipe or a foreign MCAP given as a recording is bad input (exit code 2,
/// naming the path and what it is), for every command that reads one; a pipe is not opened (its
/// open would wait for a writer).
#[test]
fn a_recording_that_is_no_regular_file_is_bad_input() {
    let dir = scratch("reliability-not-a-recording");
    let d = dir.to_str().unwrap();
    let fifo = dir.join("pipe.mcap");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status().unwrap();
    assert!(made.success());
    let p = fifo.to_str().unwrap();
    let (gif, npz, json) = (dir.join("x.gif"), dir.join("x.npz"), dir.join("x.json"));
    let (gif, npz, json) = (gif.to_str().unwrap(), npz.to_str().unwrap(), json.to_str().unwrap());
    for (input, what) in [
        (d, "is a directory, not a recording"),
        (p, "is a named pipe, not a recording"),
    ] {
        for args in [
            vec!["inspect", input],
            vec!["export", input, "--format", "npz", "--out", npz],
            vec!["render", input, "--out", gif],
            vec!["layout", input, "--out", json],
            vec!["run", "--quiet", "--from-mcap", input],
        ] {
            let out = assert_cmd::cargo::cargo_bin_cmd!("thinning")
                .args(&args)
                .timeout(std::time::Duration::from_secs(20))
                .output()
                .unwrap();
            let err = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
            assert!(err.contains(&format!("'{input}' {what}")), "{args:?}: {err}");
        }
    }
}

/// `render` of an MCAP file with no thinning grid in it is bad input (exit code 2) as for
/// `export` and `layout`; so is a frame pattern whose directory is a file.
#[test]
fn render_refuses_a_foreign_recording_and_an_unwritable_pattern() {
    let dir = scratch("reliability-render-foreign");
    let foreign = dir.join("foreign.mcap");
    let mut w = mcap::Writer::new(std::io::BufWriter::new(std::fs::File::create(&foreign).unwrap())).unwrap();
    w.finish().unwrap();
    drop(w);
    let f = foreign.to_str().unwrap();
    let gif = dir.join("x.gif");
    crate::common::fails(
        2,
        &["render", f, "--out", gif.to_str().unwrap()],
        &[&format!("'{f}' has no messages on /lambda3")],
    );
    let good = crate::common::small_recording(&dir, 1.0);
    let pattern = format!("{}/%04d.png", good.display());
    crate::common::fails(
        2,
        &["render", good.to_str().unwrap(), "--out", &pattern],
        &["--out", "cannot be written", "is not a directory"],
    );
}

/// The warning of a thread count capped on this machine.
fn capped_warning(asked: usize) -> String {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    format!(
        "warning: RAYON_NUM_THREADS={asked} is more than 4 x the {cores} cores: using {} threads",
        4 * cores
    )
}

/// A thread count far above the cores is capped, with a warning naming it: a tiny run finishes.
#[test]
fn a_thread_count_far_above_the_cores_is_capped() {
    let out = assert_cmd::cargo::cargo_bin_cmd!("thinning")
        .env("RAYON_NUM_THREADS", "10000")
        .args(["run", "--quiet", "--set", "grid.n=[16,16]", "--set", "time.t_end=1.0"])
        .timeout(std::time::Duration::from_secs(60))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{err}");
    assert_eq!(err.trim(), capped_warning(10000));
    assert!(String::from_utf8_lossy(&out.stdout).contains("status     completed at t = 1.000"));
}

/// SIGTERM early in a run with a huge thread count asked for stops it (exit code 143, status
/// interrupted) within seconds: the handlers are in place before the scene is read and the pool
/// is capped.
#[cfg(unix)]
#[test]
fn sigterm_early_in_a_run_with_many_threads_stops_it() {
    use std::time::Duration;
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_thinning"))
        .env("RAYON_NUM_THREADS", "10000")
        .args([
            "run",
            "scenarios/creasing-below.toml",
            "--set",
            "grid.n=[16,16]",
            "--set",
            "time.t_end=1e5",
            "--quiet",
            "--json",
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(300));
    let pid = libc::pid_t::try_from(child.id()).unwrap();
    // SAFETY: kill(2) with a process id we own and a valid signal number
    assert_eq!(unsafe { libc::kill(pid, libc::SIGTERM) }, 0);
    // the summary is more than a pipe holds: read it while waiting
    let (sender, receiver) = std::sync::mpsc::channel();
    std::thread::spawn(move || sender.send(child.wait_with_output().unwrap()));
    let Ok(out) = receiver.recv_timeout(Duration::from_secs(30)) else {
        // SAFETY: as above
        unsafe { libc::kill(pid, libc::SIGKILL) };
        panic!("the run did not stop within 30 s of SIGTERM");
    };
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(143), "{err}");
    assert!(err.starts_with(&capped_warning(10000)), "{err}");
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(summary["status"], "interrupted");
}

/// The linear-theory commands' own messages (the flags they echo, their bad fields) write far
/// numbers in exponent form too.
#[test]
fn linear_theory_messages_write_far_numbers_in_exponent_form() {
    let dir = scratch("reliability-far-numbers");
    let csv = dir.join("land.csv");
    let cases: [(&[&str], &str); 3] = [
        (
            &[
                "precursor",
                "--film",
                "constrained",
                "--stretch",
                "1,1",
                "--beta",
                "-1e300",
                "--e",
                "0.5",
            ],
            "--beta -1e300 is not allowed",
        ),
        (
            &["threshold", "--film", "constrained", "--stretch", "1e300,1"],
            "--stretch 1e300,1:",
        ),
        (
            &[
                "landscape",
                "--film",
                "constrained",
                "--stretch",
                "1,1",
                "--e=-1e300",
                "--out",
                csv.to_str().unwrap(),
            ],
            "--e -1e300 is not allowed",
        ),
    ];
    for (args, said) in cases {
        let out = thinning(args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(said) && longest_digits(&err) < 20, "{args:?}: {err}");
    }
}
