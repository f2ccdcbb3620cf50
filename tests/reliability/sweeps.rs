//! Sweeps used as a hostile user would: more runs than can be held (counted and refused before
//! any is made, none kept while they are checked), two sweeps into one directory at once (a
//! different one refused before it runs anything, the same one sharing the runs), values of a
//! Slurm script that would break it, runs that fail, and `--jobs` against the memory.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

use crate::common::{fails, ok, peak_rss, scratch, thinning};

/// The end time's line of [`crate::sweep::SWEEP`], which the sweeps here replace.
const T_END: &str = "\"time.t_end\" = 5.0";

/// [`crate::sweep::SWEEP`] (3 x 2 runs of the default scene on 16^2 points) with `t_end` for
/// its end time's value (and any lines after it).
fn sweep_text(t_end: &str) -> String {
    assert!(crate::sweep::SWEEP.contains(T_END));
    crate::sweep::SWEEP.replace(T_END, &format!("\"time.t_end\" = {t_end}"))
}

/// [`crate::sweep::SWEEP`] to t = `t_end`, written as `name` in `dir`; its path.
fn sweep_in(dir: &Path, name: &str, t_end: &str) -> PathBuf {
    let file = dir.join(name);
    std::fs::write(&file, sweep_text(t_end)).unwrap();
    file
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// `thinning sweep ...` started (not waited for), its output piped.
fn start(args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_thinning"))
        .env_remove("THINNING_MEMORY_LIMIT")
        .env_remove("SLURM_ARRAY_TASK_ID")
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// The output of `child`, which must end within `limit` (else it is killed and the test fails).
fn within(mut child: Child, limit: Duration) -> Output {
    let t0 = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if t0.elapsed() > limit {
            child.kill().unwrap();
            child.wait().unwrap();
            panic!("still running after {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// The names of the files in DIR/runs, sorted.
fn runs_dir(dir: &Path) -> Vec<String> {
    crate::common::names_in(&dir.join("runs"))
}

/// The number `N` of `... N now ...` in a sweep's report.
fn now(report: &str) -> usize {
    let (before, _) = report.split_once(" now ").unwrap_or_else(|| panic!("{report}"));
    before.rsplit(' ').next().unwrap().parse().unwrap()
}

/// The axis of `key` over `values`, as TOML.
fn axis(key: &str, values: impl Iterator<Item = String>) -> String {
    let list: Vec<String> = values.collect();
    format!("[[axis]]\nkey = \"{key}\"\nvalues = [{}]\n", list.join(", "))
}

/// 1, 2, ..., n as TOML values.
fn counting(n: usize) -> impl Iterator<Item = String> {
    (1..=n).map(|i| i.to_string())
}

#[test]
fn a_sweep_past_the_run_limit_is_refused_at_once_naming_the_axes_and_the_count() {
    let dir = scratch("reliability-sweep-count");
    let keys = ["film.beta", "film.kappa", "initial.seed"];
    let big = dir.join("big.toml");
    let axes: Vec<String> = keys.iter().map(|k| axis(k, counting(1000))).collect();
    std::fs::write(&big, format!("scene = \"creasing-spots\"\n{}", axes.concat())).unwrap();
    let out = dir.join("out");
    // 1e9 runs: refused at once (it once grew by gigabytes validating them one by one)
    let t0 = Instant::now();
    let refused = within(start(&["sweep", s(&big), "--out", s(&out)]), Duration::from_secs(20));
    let err = text(&refused.stderr);
    assert_eq!(refused.status.code(), Some(2), "{err}");
    for needle in [
        "film.beta 1000 x film.kappa 1000 x initial.seed 1000",
        "make 1000000000 runs",
        "more than the limit of 100000 (the default)",
        "max_runs = N",
        "--max-runs N",
    ] {
        assert!(err.contains(needle), "'{needle}' missing from: {err}");
    }
    assert!(t0.elapsed() < Duration::from_secs(5), "{:?}", t0.elapsed());
    assert!(!out.exists());
    fails(
        2,
        &["sweep", "slurm", s(&big), "--out", s(&out), "--array", "2"],
        &["make 1000000000 runs"],
    );
    // more than an index can count
    let axes: Vec<String> = (0..7).map(|k| axis(&format!("film.k{k}"), counting(1000))).collect();
    std::fs::write(&big, format!("scene = \"creasing-spots\"\n{}", axes.concat())).unwrap();
    fails(
        2,
        &["sweep", s(&big), "--out", s(&out)],
        &["make more than 18446744073709551615 runs"],
    );
    // the limit is the flag's, else the file's, else the default; the flag wins
    let six = sweep_in(&dir, "six.toml", "1.0");
    fails(
        2,
        &["sweep", s(&six), "--out", s(&out), "--max-runs", "5"],
        &["make 6 runs, more than the limit of 5 (--max-runs)"],
    );
    fails(
        2,
        &["sweep", s(&six), "--out", s(&out), "--max-runs", "0"],
        &["--max-runs", "'0'"],
    );
    let capped = dir.join("capped.toml");
    let text6 = std::fs::read_to_string(&six).unwrap();
    std::fs::write(&capped, format!("max_runs = 5\n{text6}")).unwrap();
    fails(
        2,
        &["sweep", s(&capped), "--out", s(&out)],
        &["more than the limit of 5 (max_runs in the sweep file)"],
    );
    assert!(!out.exists());
    ok(&["sweep", s(&capped), "--out", s(&out), "--max-runs", "6", "--quiet"]);
    // the directory's copy keeps the limit the sweep was run within: merge reads it back
    let copy = std::fs::read_to_string(out.join("sweep.toml")).unwrap();
    assert!(copy.contains("max_runs = 6"), "{copy}");
    assert!(ok(&["sweep", "merge", s(&out)]).starts_with("wrote 6 rows of 6 runs"));
}

#[test]
fn checking_a_sweep_keeps_none_of_its_runs_in_memory() {
    let dir = scratch("reliability-sweep-streaming");
    // 200 runs on 2 x 262144 points: each run's problem holds 4 MiB of wavenumbers, 800 MiB
    // for all of them; checked one at a time, the peak is the binary's and a few problems
    let file = dir.join("long.toml");
    let sweep = format!(
        "scene = \"creasing-spots\"\n[set]\n\"grid.n\" = [2, 262144]\n\"grid.length\" = [2.0, 262144.0]\n{}{}",
        axis("initial.seed", counting(20)),
        axis("film.beta", counting(10).map(|i| format!("{i}e-4"))),
    );
    std::fs::write(&file, sweep).unwrap();
    let out = dir.join("out");
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_thinning"));
    cmd.env_remove("THINNING_MEMORY_LIMIT")
        .env("RAYON_NUM_THREADS", "2")
        .args(["sweep", "slurm", s(&file), "--out", s(&out), "--array", "2"]);
    let (code, peak) = peak_rss(&mut cmd);
    assert_eq!(code, Some(0));
    let mib = peak / (1 << 20) as f64;
    assert!(mib < 100.0, "peak RSS {mib:.0} MiB checking 200 runs");
}

/// Two sweeps into `dir` started at once; their outputs in the order started.
fn at_once(first: &[&str], second: &[&str]) -> (Output, Output) {
    let (a, b) = (start(first), start(second));
    let limit = Duration::from_secs(120);
    (within(a, limit), within(b, limit))
}

#[test]
fn of_two_different_sweeps_started_into_one_directory_one_is_refused_before_it_runs_anything() {
    let dir = scratch("reliability-sweep-two");
    let ours = sweep_in(&dir, "ours.toml", "5.0");
    let theirs = dir.join("theirs.toml");
    std::fs::write(&theirs, sweep_text("5.0").replace("1e-3]", "6.0]")).unwrap();
    for attempt in 0..3 {
        let out = dir.join(format!("out{attempt}"));
        let (a, b) = at_once(
            &["sweep", s(&ours), "--out", s(&out)],
            &["sweep", s(&theirs), "--out", s(&out)],
        );
        // the second beta of the winner, in the runs' files and as the table writes it
        let (won, lost, (beta, cell)) = match (a.status.code(), b.status.code()) {
            (Some(0), Some(2)) => (a, b, (1e-3, "0.001")),
            (Some(2), Some(0)) => (b, a, (6.0, "6.0")),
            codes => panic!(
                "attempt {attempt}: exit codes {codes:?}: {}{}",
                text(&a.stderr),
                text(&b.stderr)
            ),
        };
        let err = text(&lost.stderr);
        assert!(
            err.contains("holds another sweep") && err.contains("its axes differ"),
            "{err}"
        );
        // refused before any run: no run line, no report
        assert!(lost.stdout.is_empty() && !err.contains("run 0000"), "{err}");
        assert!(text(&won.stdout).contains("6 now"));
        // every run's file and the table are the winner's
        let table = std::fs::read_to_string(out.join("results.csv")).unwrap();
        for run in [1, 3, 5] {
            let path = out.join(format!("runs/{run:05}.json"));
            let file: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
            assert_eq!(file["overrides"]["film.beta"], beta, "attempt {attempt}, run {run}");
            let row = table.lines().nth(run + 1).unwrap();
            assert!(row.contains(&format!(",{cell},")), "attempt {attempt}: {row}");
        }
    }
}

#[test]
fn two_processes_of_one_sweep_share_its_runs_and_shards_run_side_by_side() {
    let dir = scratch("reliability-sweep-share");
    let file = sweep_in(&dir, "s.toml", "20.0");
    for attempt in 0..2 {
        let out = dir.join(format!("out{attempt}"));
        let args = ["sweep", s(&file), "--out", s(&out)];
        let (a, b) = at_once(&args, &args);
        let (ra, rb) = (text(&a.stdout), text(&b.stdout));
        assert!(
            a.status.success() && b.status.success(),
            "{}{}",
            text(&a.stderr),
            text(&b.stderr)
        );
        // each run once between the two, each process ends with the whole table
        assert_eq!(now(&ra) + now(&rb), 6, "{ra}{rb}");
        for report in [&ra, &rb] {
            assert!(report.contains("results.csv (6 rows)"), "{report}");
        }
        let mut names = runs_dir(&out);
        names.retain(|n| !n.ends_with(".json"));
        assert!(names.is_empty(), "claims left behind: {names:?}");
    }
    // the shards of one sweep (a Slurm array's tasks) run at once into one directory
    let out = dir.join("shards");
    let (a, b) = at_once(
        &["sweep", s(&file), "--out", s(&out), "--shard", "0/2"],
        &["sweep", s(&file), "--out", s(&out), "--shard", "1/2"],
    );
    for o in [&a, &b] {
        assert!(o.status.success(), "{}", text(&o.stderr));
        assert!(
            text(&o.stdout).contains("3 runs, 0 done before, 3 now"),
            "{}",
            text(&o.stdout)
        );
    }
    assert_eq!(runs_dir(&out).len(), 6);
}

/// Wait until `path` exists, while `child` runs (at most 60 s).
fn until_there(path: &Path, child: &mut Child) {
    let t0 = Instant::now();
    while !path.exists() {
        assert!(child.try_wait().unwrap().is_none(), "ended before {path:?} was there");
        assert!(t0.elapsed() < Duration::from_secs(60), "{path:?} not there after 60 s");
        std::thread::sleep(Duration::from_millis(10));
    }
}

#[test]
fn a_run_another_process_left_unwritten_is_waited_for_then_run() {
    let dir = scratch("reliability-sweep-wait");
    // run 0 takes seconds (200,000 steps), runs 1-3 a moment
    let file = dir.join("w.toml");
    let sweep = "scene = \"creasing-spots\"\n[set]\n\"grid.n\" = [16, 16]\n\"film.beta\" = 1e-3\n\
                 \"voltage.points\" = [[0.0, 0.5], [1.0, 0.5]]\n[[axis]]\nkey = \"time.t_end\"\n\
                 values = [4000.0, 1.0, 1.0, 1.0]\n";
    std::fs::write(&file, sweep).unwrap();
    let out = dir.join("out");
    // one process runs run 0 (its shard 0/4); the whole sweep, started while it does, skips it
    let mut first = start(&["sweep", s(&file), "--out", s(&out), "--shard", "0/4", "--quiet"]);
    until_there(&out.join("runs/00000.lock"), &mut first);
    let mut whole = start(&["sweep", s(&file), "--out", s(&out), "--quiet"]);
    for run in 1..4 {
        until_there(&out.join(format!("runs/{run:05}.json")), &mut whole);
    }
    // ... and waits for it, while the first process runs it
    std::thread::sleep(Duration::from_millis(300));
    assert!(
        whole.try_wait().unwrap().is_none(),
        "the whole sweep did not wait for run 0"
    );
    assert!(!out.join("runs/00000.json").exists());
    // stopped, the first process writes nothing of run 0; the whole sweep then runs it itself
    let pid = libc::pid_t::try_from(first.id()).unwrap();
    // SAFETY: kill(2) with a process id we own and a valid signal number
    assert_eq!(unsafe { libc::kill(pid, libc::SIGTERM) }, 0);
    assert_eq!(within(first, Duration::from_secs(30)).status.code(), Some(143));
    let o = within(whole, Duration::from_secs(120));
    let report = text(&o.stdout);
    assert!(o.status.success(), "{report}{}", text(&o.stderr));
    assert!(report.contains("4 runs, 0 done before, 4 now"), "{report}");
    assert_eq!(runs_dir(&out), ["00000.json", "00001.json", "00002.json", "00003.json"]);
}

/// The output of `thinning sweep slurm SWEEP --out OUT --array 2` with `extra`.
fn slurm(sweep: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["sweep", "slurm", s(sweep), "--out", s(out), "--array", "2"];
    args.extend_from_slice(extra);
    thinning(&args)
}

/// `sh -n` of the script `path`: whether the shell reads it.
fn shell_reads(path: &Path) -> bool {
    let check = Command::new("sh").arg("-n").arg(path).output().unwrap();
    check.status.success()
}

#[test]
fn every_value_of_a_slurm_script_is_one_line_and_every_script_reads_in_the_shell() {
    let dir = scratch("reliability-sweep-slurm");
    let file = sweep_in(&dir, "s.toml", "1.0");
    // a newline or another control character in any value is refused naming its flag,
    // before anything is written
    for bad in ["a\nb", "a\rb", "a\tb", "a\u{1b}b", "a\u{7f}b"] {
        let out = dir.join(bad);
        for (flag, extra, out) in [
            ("--out", vec![], out.clone()),
            ("--partition", vec!["--partition", bad], dir.join("p")),
        ] {
            let o = slurm(&file, &out, &extra);
            let err = text(&o.stderr);
            assert_eq!(o.status.code(), Some(2), "{flag} {bad:?}: {err}");
            assert!(
                err.starts_with(&format!("error: {flag} ")) && err.contains("control character"),
                "{err}"
            );
            assert!(!out.exists(), "{flag} {bad:?}: {out:?} was made");
        }
    }
    let o = slurm(&file, &dir.join("p"), &["--partition", ""]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("--partition \"\": it is empty"));
    // every script made of odd but printable values reads in the shell
    for (k, odd) in [
        "with space",
        "it's",
        "a\"b",
        "$HOME",
        "`id`",
        "50%",
        "back\\slash",
        "é;&|<>(){}*?#!~",
    ]
    .iter()
    .enumerate()
    {
        let out = dir.join(format!("{k} {odd}"));
        let o = slurm(&file, &out, &["--partition", odd, "--time", "1-00:00:00"]);
        assert!(o.status.success(), "{odd}: {}", text(&o.stderr));
        for script in ["sweep.sbatch", "merge.sbatch"] {
            let path = out.join(script);
            assert!(
                shell_reads(&path),
                "{odd}: sh -n refuses {}",
                std::fs::read_to_string(&path).unwrap()
            );
        }
    }
}

#[test]
fn an_impossible_slurm_time_limit_is_refused_naming_time() {
    let dir = scratch("reliability-sweep-time");
    let file = sweep_in(&dir, "s.toml", "1.0");
    let out = dir.join("out");
    // Slurm reads a time limit as a C int of seconds: 2^31 - 1 = 35791394 min 7 s
    for bad in [
        "9999999999999999999999",
        "35791395",
        "24855-03:14:08",
        "596524:00:00",
        "99999999999-00",
    ] {
        let o = slurm(&file, &out, &["--time", bad]);
        let err = text(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{bad}: {err}");
        assert!(
            err.contains("--time") && err.contains("longer than the longest time limit Slurm takes"),
            "{err}"
        );
    }
    assert!(!out.exists());
    for good in ["35791394", "24855-03:14:07", "0"] {
        let o = slurm(&file, &out, &["--time", good]);
        assert!(o.status.success(), "{good}: {}", text(&o.stderr));
    }
}

#[test]
fn an_array_task_submitted_alone_runs_its_own_shard() {
    let dir = scratch("reliability-sweep-resubmit");
    let file = sweep_in(&dir, "s.toml", "1.0");
    let out = dir.join("out");
    assert!(slurm(&file, &out, &[]).status.success());
    // `sbatch --array=1 sweep.sbatch`: task 1, the array's only one (MIN 1, COUNT 1)
    let task = Command::new("sh")
        .arg(out.join("sweep.sbatch"))
        .env_remove("THINNING_MEMORY_LIMIT")
        .env("SLURM_ARRAY_TASK_ID", "1")
        .env("SLURM_ARRAY_TASK_MIN", "1")
        .env("SLURM_ARRAY_TASK_COUNT", "1")
        .output()
        .unwrap();
    assert!(task.status.success(), "{}", text(&task.stderr));
    assert!(
        text(&task.stdout).contains("shard 1/2: 3 runs"),
        "{}",
        text(&task.stdout)
    );
    assert_eq!(runs_dir(&out), ["00001.json", "00003.json", "00005.json"]);
}

#[test]
fn a_sweep_with_runs_that_failed_exits_1_naming_them_after_writing_everything() {
    let dir = scratch("reliability-sweep-failed");
    // adaptive steps to a tolerance that 20 attempts cannot reach: every run fails
    let scene = crate::common::adaptive_scene().replace("[time]\n", "[time]\ntolerance = 1e-8\n");
    std::fs::write(dir.join("adaptive.toml"), scene).unwrap();
    let file = dir.join("s.toml");
    let sweep =
        sweep_text("5.0\n\"time.max_steps\" = 20\n\"output.every\" = 5.0").replace("creasing-spots", "adaptive.toml");
    std::fs::write(&file, sweep).unwrap();
    let out = dir.join("out");
    let o = thinning(&["sweep", s(&file), "--out", s(&out), "--quiet"]);
    let (report, err) = (text(&o.stdout), text(&o.stderr));
    assert_eq!(o.status.code(), Some(1), "{report}{err}");
    assert!(
        report.contains("6 now (6 failed)") && report.contains("results.csv (6 rows)"),
        "{report}"
    );
    assert_eq!(
        err.trim_end(),
        format!(
            "failed: 6 of 6 runs ended failed: 0-5 (each file says why, e.g. '{}')",
            out.join("runs/00000.json").display()
        )
    );
    let table = std::fs::read_to_string(out.join("results.csv")).unwrap();
    assert_eq!(table.matches(",failed,").count(), 6, "{table}");
    // run again: nothing to run, the same word; a shard names its own; the merge too
    let again = thinning(&["sweep", s(&file), "--out", s(&out), "--quiet"]);
    assert_eq!(again.status.code(), Some(1));
    assert!(text(&again.stderr).contains("6 of 6 runs ended failed: 0-5"));
    let shard = thinning(&["sweep", s(&file), "--out", s(&out), "--shard", "1/2"]);
    assert_eq!(shard.status.code(), Some(1));
    assert!(text(&shard.stderr).contains("3 of 3 runs ended failed: 1, 3, 5"));
    let merge = thinning(&["sweep", "merge", s(&out)]);
    assert_eq!(merge.status.code(), Some(1));
    assert!(text(&merge.stderr).contains("6 of 6 runs ended failed: 0-5"));
}

#[test]
fn each_of_j_runs_at_once_must_fit_a_jth_of_the_memory() {
    let dir = scratch("reliability-sweep-jobs");
    let file = sweep_in(&dir, "s.toml", "1.0");
    let out = dir.join("out");
    // a 16^2 run needs about 24 MiB (the binary's overhead): it fits 40 MiB, not 20
    let with_limit = |jobs: &str| {
        assert_cmd::cargo::cargo_bin_cmd!("thinning")
            .env("THINNING_MEMORY_LIMIT", "40MiB")
            .args(["sweep", s(&file), "--out", s(&out), "--quiet", "--jobs", jobs])
            .output()
            .unwrap()
    };
    let o = with_limit("2");
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    for needle in [
        "--jobs 2: each of the 2 runs at once may use 20.0 MiB, 1/2 of the 40.0 MiB available (THINNING_MEMORY_LIMIT)",
        "more than the 20.0 MiB available",
        "give fewer --jobs",
    ] {
        assert!(err.contains(needle), "'{needle}' missing from: {err}");
    }
    assert!(!out.exists());
    let o = with_limit("1");
    assert!(o.status.success(), "{}", text(&o.stderr));
}

/// A results table with a quoted field left open is named with its file and line, the line once.
#[test]
fn an_unclosed_quote_in_a_results_table_names_its_line_once() {
    let dir = crate::sweep_plot::sweep_dir("reliability-results-quote");
    let table = dir.join("results.csv");
    let text = std::fs::read_to_string(&table).unwrap();
    let broken: String = text
        .lines()
        .take(2)
        .chain(["2,\"[2.0, 1.0],5e-06"])
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::write(&table, broken).unwrap();
    let plot = dir.join("map.svg");
    let out = thinning(&[
        "sweep",
        "plot",
        dir.to_str().unwrap(),
        "--x",
        "film.stretch[0]",
        "--y",
        "film.stretch[1]",
        "--color",
        "status",
        "--out",
        plot.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("results.csv' line 3: a quoted field is not closed"),
        "{err}"
    );
    assert_eq!(err.matches("line 3").count(), 1, "{err}");
}
