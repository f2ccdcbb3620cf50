//! `thinning sweep`: the runs of a sweep and their numbering, the same results whole, sharded
//! and merged, resumed, with `--jobs 2` and under a Slurm array's variables; bad sweeps refused
//! naming the key; a signal stops the runs in progress, which write nothing; the Slurm scripts.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

use crate::common::{fails, ok, scratch, thinning};

/// 3 x 2 runs of the default scene on 16^2 points to t = 5 (260 steps each): stretches along
/// X1 that make the film run away or not, two betas.
pub(crate) const SWEEP: &str = r#"
scene = "creasing-spots"
[set]
"grid.n" = [16, 16]
"time.t_end" = 5.0
[[axis]]
key = "film.stretch"
values = [[1.0, 1.0], [1.25, 1.0], [1.5, 1.0]]
[[axis]]
key = "film.beta"
values = [2e-4, 1e-3]
"#;

const STRETCHES: [[f64; 2]; 3] = [[1.0, 1.0], [1.25, 1.0], [1.5, 1.0]];
const BETAS: [f64; 2] = [2e-4, 1e-3];

/// The sweep file `text` written as s.toml in a fresh scratch directory `name`; its path.
fn sweep_file(name: &str, text: &str) -> PathBuf {
    let dir = scratch(name);
    let file = dir.join("s.toml");
    std::fs::write(&file, text).unwrap();
    file
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The rows of DIR/results.csv, each without its last cell (wall_seconds: the header says so).
fn results_without_wall_time(dir: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(dir.join("results.csv")).unwrap();
    let header = text.lines().next().unwrap();
    assert!(header.ends_with(",wall_seconds"), "{header}");
    text.lines()
        .map(|l| l.rsplit_once(',').unwrap().0.to_string())
        .collect()
}

fn run_file(dir: &Path, run: usize) -> Value {
    let path = dir.join("runs").join(format!("{run:05}.json"));
    serde_json::from_str(&std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path:?}: {e}"))).unwrap()
}

/// The runs present in DIR/runs, by index.
fn runs_present(dir: &Path) -> Vec<usize> {
    let mut v: Vec<usize> = std::fs::read_dir(dir.join("runs"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter_map(|n| n.strip_suffix(".json").map(|i| i.parse().unwrap()))
        .collect();
    v.sort();
    v
}

/// `thinning` with `args` and the environment `vars` (and no Slurm variables of the caller's).
fn thinning_env(args: &[&str], vars: &[(&str, &str)]) -> Output {
    let mut cmd = assert_cmd::cargo::cargo_bin_cmd!("thinning");
    cmd.env_remove("THINNING_MEMORY_LIMIT");
    for v in [
        "SLURM_ARRAY_TASK_ID",
        "SLURM_ARRAY_TASK_MIN",
        "SLURM_ARRAY_TASK_COUNT",
        "SLURM_CPUS_PER_TASK",
    ] {
        cmd.env_remove(v);
    }
    cmd.envs(vars.iter().copied()).args(args).output().unwrap()
}

#[test]
fn the_runs_are_the_product_of_the_axes_the_last_fastest_each_the_run_of_its_overrides() {
    let file = sweep_file("sweep-order", SWEEP);
    let dir = file.with_file_name("out");
    let report = ok(&["sweep", s(&file), "--out", s(&dir)]);
    assert!(
        report.contains("6 runs, shard 0/1: 6 runs, 0 done before, 6 now"),
        "{report}"
    );
    assert_eq!(runs_present(&dir), [0, 1, 2, 3, 4, 5]);
    for run in 0..6 {
        let f = run_file(&dir, run);
        assert_eq!(f["index"], run);
        let o = f["overrides"].as_object().unwrap();
        assert_eq!(o.len(), 2);
        assert_eq!(o["film.stretch"], serde_json::json!(STRETCHES[run / 2]), "run {run}");
        assert_eq!(o["film.beta"], serde_json::json!(BETAS[run % 2]), "run {run}");
    }
    // the overrides in axis order
    let text = std::fs::read_to_string(dir.join("runs/00004.json")).unwrap();
    assert!(
        text.find("\"film.stretch\"").unwrap() < text.find("\"film.beta\"").unwrap(),
        "{text}"
    );
    // index 4: the third stretch, the first beta; index 2: the second stretch, the first beta
    assert_eq!(
        run_file(&dir, 4)["overrides"]["film.stretch"],
        serde_json::json!([1.5, 1.0])
    );
    assert_eq!(
        run_file(&dir, 2)["overrides"]["film.stretch"],
        serde_json::json!([1.25, 1.0])
    );
    // a run's file holds the summary of `thinning run` with the same overrides, timings aside
    let alone: Value = serde_json::from_str(&ok(&[
        "run",
        "creasing-spots",
        "--set",
        "grid.n=[16,16]",
        "--set",
        "time.t_end=5.0",
        "--set",
        "film.stretch=[1.5,1.0]",
        "--set",
        "film.beta=2e-4",
        "--json",
        "--quiet",
    ]))
    .unwrap();
    let mut swept = run_file(&dir, 4)["summary"].clone();
    let mut alone = alone;
    for v in [&mut swept, &mut alone] {
        for k in ["wall_seconds", "setup_seconds", "step_seconds"] {
            v.as_object_mut().unwrap().remove(k).unwrap();
        }
    }
    assert_eq!(swept, alone);
    assert_eq!(swept["status"], "runaway");
    // the table: a row per run, the axes' values as TOML, the summary's columns
    let text = std::fs::read_to_string(dir.join("results.csv")).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(
        lines[0],
        "index,film.stretch,film.beta,status,mechanism,e_c,e_onset,e_linear_onset,e_failure,\
         e_fold,pattern_kind,anisotropy,wavelength,resolved,steps,wall_seconds"
    );
    assert_eq!(lines.len(), 7);
    let cells = |run: usize| -> Vec<String> {
        let mut c: Vec<String> = Vec::new();
        let line = lines[run + 1];
        // the stretch is quoted (it has a comma)
        let (index, rest) = line.split_once(",\"").unwrap();
        let (stretch, rest) = rest.split_once("\",").unwrap();
        c.push(index.to_string());
        c.push(stretch.to_string());
        c.extend(rest.split(',').map(String::from));
        c
    };
    let r4 = cells(4);
    let summary = &run_file(&dir, 4)["summary"];
    assert_eq!(&r4[..5], ["4", "[1.5, 1.0]", "0.0002", "runaway", "localised-thinning"]);
    assert_eq!(r4[5].parse::<f64>().unwrap(), summary["e_c"].as_f64().unwrap());
    assert_eq!(r4[6].parse::<f64>().unwrap(), summary["e_onset"].as_f64().unwrap());
    assert_eq!(r4[8].parse::<f64>().unwrap(), summary["e_failure"].as_f64().unwrap());
    assert_eq!(r4[9], "");
    assert_eq!(r4[10], summary["pattern"]["kind"].as_str().unwrap());
    assert_eq!(
        r4[11].parse::<f64>().unwrap(),
        summary["pattern"]["anisotropy"].as_f64().unwrap()
    );
    assert_eq!(r4[13], summary["resolved"].to_string());
    assert_eq!(r4[14], summary["steps"].to_string());
    // null is an empty cell: the unpatterned run 0 has no onset and no failure
    let r0 = cells(0);
    assert_eq!((r0[3].as_str(), r0[6].as_str(), r0[8].as_str()), ("completed", "", ""));
    // E_c of a constrained film depends on the stretch, not on beta (4.1)
    for k in [0, 2, 4] {
        assert_eq!(cells(k)[5], cells(k + 1)[5]);
    }
    assert!(cells(0)[5].parse::<f64>().unwrap() > cells(4)[5].parse::<f64>().unwrap());
    // the directory's copy of the sweep holds the scene inline and is itself a sweep file
    let copy = std::fs::read_to_string(dir.join("sweep.toml")).unwrap();
    assert!(
        copy.contains("scene_text") && copy.contains("name = \"creasing-spots\""),
        "{copy}"
    );
    let again = dir.with_file_name("again");
    ok(&["sweep", s(&dir.join("sweep.toml")), "--out", s(&again)]);
    assert_eq!(results_without_wall_time(&again), results_without_wall_time(&dir));
}

#[test]
fn whole_sharded_merged_resumed_and_two_jobs_give_the_same_results() {
    let file = sweep_file("sweep-same", SWEEP);
    let whole = file.with_file_name("whole");
    ok(&["sweep", s(&file), "--out", s(&whole)]);
    let expected = results_without_wall_time(&whole);
    assert_eq!(expected.len(), 7);

    // two shards, then the merge
    let sharded = file.with_file_name("sharded");
    let report = ok(&["sweep", s(&file), "--out", s(&sharded), "--shard", "0/2"]);
    assert!(report.contains("shard 0/2: 3 runs"), "{report}");
    assert!(!sharded.join("results.csv").exists(), "a shard writes no table");
    assert_eq!(runs_present(&sharded), [0, 2, 4]);
    // the merge of one shard names the runs missing, writes what it has and exits 1
    let out = thinning(&["sweep", "merge", s(&sharded)]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("missing: 3 of 6 runs: 1, 3, 5"), "{err}");
    assert_eq!(results_without_wall_time(&sharded).len(), 4);
    ok(&["sweep", s(&file), "--out", s(&sharded), "--shard", "1/2"]);
    let out = thinning(&["sweep", "merge", s(&sharded)]);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(out.stderr.is_empty());
    assert_eq!(results_without_wall_time(&sharded), expected);

    // resumed: runs deleted are run again, the others skipped (their files untouched)
    let kept = std::fs::read_to_string(whole.join("runs/00002.json")).unwrap();
    for run in [1, 4] {
        std::fs::remove_file(whole.join(format!("runs/{run:05}.json"))).unwrap();
    }
    std::fs::remove_file(whole.join("results.csv")).unwrap();
    let report = ok(&["sweep", s(&file), "--out", s(&whole)]);
    assert!(report.contains("4 done before, 2 now"), "{report}");
    assert_eq!(std::fs::read_to_string(whole.join("runs/00002.json")).unwrap(), kept);
    assert_eq!(results_without_wall_time(&whole), expected);
    // nothing left to do
    let report = ok(&["sweep", s(&file), "--out", s(&whole)]);
    assert!(report.contains("6 done before, 0 now"), "{report}");

    // two runs at once, one thread each (on two cores), against one run with all the cores
    let jobs = file.with_file_name("jobs");
    ok(&["sweep", s(&file), "--out", s(&jobs), "--jobs", "2", "--quiet"]);
    assert_eq!(results_without_wall_time(&jobs), expected);
    // the whole summaries agree too, timings aside, but for the energy: its chunk sums are
    // added in an order that depends on the threads (src/engine/pass.rs), so it may differ in
    // its last bits; no column of the table reads it
    for run in 0..6 {
        let [mut a, mut b] = [run_file(&jobs, run), run_file(&whole, run)];
        let [ea, eb] = [&mut a, &mut b].map(|v| {
            let summary = v["summary"].as_object_mut().unwrap();
            for k in ["wall_seconds", "setup_seconds", "step_seconds"] {
                summary.remove(k);
            }
            summary["series"].as_object_mut().unwrap().remove("energy").unwrap()
        });
        assert_eq!(a, b, "run {run}");
        for (x, y) in ea.as_array().unwrap().iter().zip(eb.as_array().unwrap()) {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            assert!((x - y).abs() <= 1e-14 * x.abs(), "run {run}: energy {x} vs {y}");
        }
    }
}

#[test]
fn a_slurm_array_task_runs_its_shard() {
    let file = sweep_file("sweep-slurm-env", SWEEP);
    let dir = file.with_file_name("out");
    // task 3 of an array 2-3: shard 1/2
    let task = [
        ("SLURM_ARRAY_TASK_ID", "3"),
        ("SLURM_ARRAY_TASK_MIN", "2"),
        ("SLURM_ARRAY_TASK_COUNT", "2"),
    ];
    let out = thinning_env(&["sweep", s(&file), "--out", s(&dir)], &task);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stdout).contains("shard 1/2: 3 runs"));
    assert_eq!(runs_present(&dir), [1, 3, 5]);
    assert!(!dir.join("results.csv").exists());
    // --shard wins over the array's variables
    let out = thinning_env(&["sweep", s(&file), "--out", s(&dir), "--shard", "0/3"], &task);
    assert!(out.status.success());
    assert_eq!(runs_present(&dir), [0, 1, 3, 5]);
    // malformed variables are named
    for (bad, named) in [
        (
            [
                ("SLURM_ARRAY_TASK_ID", "3"),
                ("SLURM_ARRAY_TASK_MIN", "2"),
                ("SLURM_ARRAY_TASK_COUNT", "x"),
            ],
            "SLURM_ARRAY_TASK_COUNT='x'",
        ),
        (
            [
                ("SLURM_ARRAY_TASK_ID", "1"),
                ("SLURM_ARRAY_TASK_MIN", "2"),
                ("SLURM_ARRAY_TASK_COUNT", "2"),
            ],
            "SLURM_ARRAY_TASK_MIN=2",
        ),
        (
            [
                ("SLURM_ARRAY_TASK_ID", "5"),
                ("SLURM_ARRAY_TASK_MIN", "0"),
                ("SLURM_ARRAY_TASK_COUNT", "2"),
            ],
            "5/2",
        ),
    ] {
        let out = thinning_env(&["sweep", s(&file), "--out", s(&dir)], &bad);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(err.contains(named), "{named}: {err}");
    }
    let out = thinning_env(&["sweep", s(&file), "--out", s(&dir)], &[("SLURM_CPUS_PER_TASK", "0")]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("SLURM_CPUS_PER_TASK='0'"));
}

#[test]
fn bad_sweeps_exit_2_naming_the_key_and_write_nothing() {
    let bad = |name: &str, from: &str, to: &str, needles: &[&str]| {
        let file = sweep_file(name, &SWEEP.replace(from, to));
        let dir = file.with_file_name("out");
        fails(2, &["sweep", s(&file), "--out", s(&dir)], needles);
        assert!(!dir.exists(), "{name}: nothing is written before every run is valid");
    };
    // a bad value: the axis's key and the value's index (in the run where it first appears)
    bad(
        "sweep-bad-value",
        "[2e-4, 1e-3]",
        "[2e-4, -1.0]",
        &["axis film.beta, value 1 (-1.0) in run 1", "must be finite and >= 0"],
    );
    bad(
        "sweep-bad-stretch",
        "[1.25, 1.0], [1.5, 1.0]",
        "[1.25, 1.0, 2.0], [1.5, 1.0]",
        &[
            "axis film.stretch, value 1 ([1.25, 1.0, 2.0]) in run 2",
            "exactly 2 entries",
        ],
    );
    bad(
        "sweep-unknown-key",
        "film.beta",
        "film.betta",
        &["axis film.betta, value 0", "unknown field `betta`"],
    );
    bad(
        "sweep-bad-set",
        "[16, 16]",
        "[0, 16]",
        &["[set] grid.n = [0, 16]", "grid.n"],
    );
    bad(
        "sweep-empty-axis",
        "[2e-4, 1e-3]",
        "[]",
        &["axis film.beta: values is empty"],
    );
    bad(
        "sweep-twice",
        "film.beta",
        "film.stretch",
        &["film.stretch is given twice (axis 0 and axis 1)"],
    );
    bad(
        "sweep-set-twice",
        "\"time.t_end\"",
        "\"film.beta\"",
        &["film.beta is given twice ([set] and axis 1)"],
    );
    // a TOML error: the key, then where the file has it (its line with a caret beneath)
    let file = sweep_file("sweep-unknown-field", &SWEEP.replace("[set]", "sets = 1\n[set]"));
    let out = thinning(&["sweep", s(&file), "--out", s(&file.with_file_name("out"))]);
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.starts_with("error: sweep: sets: unknown field `sets`"), "{err}");
    assert!(
        err.contains(&format!(" --> {}:", s(&file))) && err.contains("| sets = 1\n"),
        "{err}"
    );
    bad(
        "sweep-no-scene",
        "creasing-spots",
        "no-such-scene",
        &["no-such-scene", "not a built-in scene"],
    );
    // shards that cannot be
    let file = sweep_file("sweep-bad-shard", SWEEP);
    let dir = file.with_file_name("out");
    fails(
        2,
        &["sweep", s(&file), "--out", s(&dir), "--shard", "2/2"],
        &["2/2", "must be < N = 2"],
    );
    fails(
        2,
        &["sweep", s(&file), "--out", s(&dir), "--shard", "0/0"],
        &["0/0", "N must be >= 1"],
    );
    fails(
        2,
        &["sweep", s(&file), "--out", s(&dir), "--shard", "1"],
        &["'1' is not I/N"],
    );
    fails(2, &["sweep", s(&file), "--out", s(&dir), "--jobs", "0"], &["--jobs"]);
    fails(2, &["sweep", s(&file)], &["--out"]);
    fails(
        2,
        &["sweep", "merge", s(&dir)],
        &["is not a sweep's directory", "sweep.toml"],
    );
    // a directory of another sweep
    ok(&["sweep", s(&file), "--out", s(&dir), "--shard", "0/6"]);
    let other = file.with_file_name("other.toml");
    std::fs::write(&other, SWEEP.replace("[2e-4, 1e-3]", "[2e-4, 2e-3]")).unwrap();
    fails(
        2,
        &["sweep", s(&other), "--out", s(&dir)],
        &["holds another sweep", "its axes differ"],
    );
    fails(
        2,
        &["sweep", "slurm", s(&other), "--out", s(&dir), "--array", "2"],
        &["holds another sweep", "its axes differ"],
    );
    assert_eq!(runs_present(&dir), [0]);
}

#[test]
fn the_scene_may_be_a_file_beside_the_sweep_file() {
    let file = sweep_file(
        "sweep-scene-file",
        &SWEEP.replace("\"creasing-spots\"", "\"scenes/mine.toml\""),
    );
    let scenes = file.with_file_name("scenes");
    std::fs::create_dir(&scenes).unwrap();
    let text = crate::common::scene_text("creasing-spots").replace("seed = 2", "seed = 7");
    std::fs::write(scenes.join("mine.toml"), &text).unwrap();
    let dir = file.with_file_name("out");
    // from another working directory: the path is the sweep file's
    ok(&["sweep", s(&file), "--out", s(&dir), "--shard", "0/6"]);
    let copy = std::fs::read_to_string(dir.join("sweep.toml")).unwrap();
    assert!(
        copy.contains("seed = 7") && copy.contains("scene = \"scenes/mine.toml\""),
        "{copy}"
    );
    // a comment and a blank line in the scene file leave the runs as they are: the sweep resumes
    std::fs::write(scenes.join("mine.toml"), format!("# a note\n\n{text}")).unwrap();
    ok(&["sweep", s(&file), "--out", s(&dir), "--shard", "1/6"]);
    assert_eq!(runs_present(&dir), [0, 1]);
    // a value does not
    std::fs::write(scenes.join("mine.toml"), text.replace("seed = 7", "seed = 8")).unwrap();
    fails(
        2,
        &["sweep", s(&file), "--out", s(&dir)],
        &["holds another sweep", "its scene differs"],
    );
    assert_eq!(runs_present(&dir), [0, 1]);
}

#[test]
fn the_slurm_scripts_run_the_shards_then_the_merge() {
    let file = sweep_file("sweep-sbatch", SWEEP);
    let dir = file.with_file_name("with space");
    let report = ok(&[
        "sweep",
        "slurm",
        s(&file),
        "--out",
        s(&dir),
        "--array",
        "2",
        "--time",
        "00:05:00",
        "--partition",
        "debug",
        "--cpus-per-task",
        "1",
    ]);
    let dir = dir.canonicalize().unwrap();
    let quoted = |name: &str| format!("'{}'", dir.join(name).display());
    assert_eq!(
        report,
        format!(
            "jobid=$(sbatch --parsable {}) && jobid=${{jobid%%;*}}\nsbatch --dependency=afterany:$jobid {}\n",
            quoted("sweep.sbatch"),
            quoted("merge.sbatch")
        )
    );
    let script = std::fs::read_to_string(dir.join("sweep.sbatch")).unwrap();
    let lines: Vec<&str> = script.lines().collect();
    let exe = Path::new(env!("CARGO_BIN_EXE_thinning")).canonicalize().unwrap();
    for line in [
        "#!/bin/sh".to_string(),
        "#SBATCH --array=0-1".to_string(),
        format!("#SBATCH --output=\"{}/logs/%A_%a.out\"", dir.display()),
        "#SBATCH --time=00:05:00".to_string(),
        "#SBATCH --partition=debug".to_string(),
        "#SBATCH --cpus-per-task=1".to_string(),
        // the directory's copy of the sweep, its scene inline, not the user's file; task I's shard
        format!(
            "exec {} sweep '{}' --out '{}' --shard \"$SLURM_ARRAY_TASK_ID/2\"",
            exe.display(),
            dir.join("sweep.toml").display(),
            dir.display()
        ),
    ] {
        assert!(lines.contains(&line.as_str()), "{line} missing from:\n{script}");
    }
    assert!(lines.iter().any(|l| l.starts_with("#SBATCH --job-name=")));
    let merge = std::fs::read_to_string(dir.join("merge.sbatch")).unwrap();
    assert!(
        merge
            .lines()
            .any(|l| l == format!("exec {} sweep merge '{}'", exe.display(), dir.display())),
        "{merge}"
    );
    assert!(!merge.contains("--array"), "{merge}");
    // DIR is ready: its sweep, the runs' and the logs' directories
    assert!(dir.join("sweep.toml").is_file() && dir.join("runs").is_dir() && dir.join("logs").is_dir());
    // the scripts, run as Slurm would (the array's two tasks, then the merge), give the table,
    // with the user's sweep file gone from where the tasks run
    let expected = {
        let whole = file.with_file_name("whole");
        ok(&["sweep", s(&file), "--out", s(&whole)]);
        results_without_wall_time(&whole)
    };
    std::fs::remove_file(&file).unwrap();
    for task in ["0", "1"] {
        let out = Command::new("sh")
            .arg(dir.join("sweep.sbatch"))
            .env("SLURM_ARRAY_TASK_ID", task)
            .env("SLURM_ARRAY_TASK_MIN", "0")
            .env("SLURM_ARRAY_TASK_COUNT", "2")
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    }
    let out = Command::new("sh").arg(dir.join("merge.sbatch")).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(results_without_wall_time(&dir), expected);
}

#[test]
fn the_slurm_time_limit_and_array_are_checked_before_anything_is_written() {
    let file = sweep_file("sweep-sbatch-bad", SWEEP);
    let dir = file.with_file_name("out");
    let slurm = |extra: &[&str]| {
        let mut args = vec!["sweep", "slurm", s(&file), "--out", s(&dir)];
        args.extend_from_slice(extra);
        args.iter().map(|a| a.to_string()).collect::<Vec<String>>()
    };
    for bad in ["2h", "1:2:3:4", "1-", "01:00:00:00", "1.5"] {
        fails(
            2,
            &slurm(&["--array", "2", "--time", bad]),
            &[&format!("'{bad}' is not a Slurm time limit"), "D-HH:MM:SS"],
        );
    }
    // 6 runs: an array of 7 would leave a task without a run
    fails(2, &slurm(&["--array", "7"]), &["--array 7", "the sweep's 6 runs"]);
    assert!(!dir.exists());
    // each of Slurm's formats is taken as it is
    for good in ["30", "30:00", "02:00:00", "1-12", "1-12:30", "1-12:30:00"] {
        ok(&slurm(&["--array", "6", "--time", good]));
        let script = std::fs::read_to_string(dir.join("sweep.sbatch")).unwrap();
        assert!(script.contains(&format!("\n#SBATCH --time={good}\n")), "{script}");
    }
}

#[test]
fn a_run_file_that_does_not_parse_is_missing_from_the_merge_and_run_again() {
    let file = sweep_file("sweep-broken", SWEEP);
    let dir = file.with_file_name("out");
    ok(&["sweep", s(&file), "--out", s(&dir), "--quiet"]);
    let expected = results_without_wall_time(&dir);
    // run 1's file empty, run 3's cut short (as by a full disk or a copy broken off)
    let three = dir.join("runs/00003.json");
    let text = std::fs::read_to_string(&three).unwrap();
    std::fs::write(&three, &text[..text.len() / 2]).unwrap();
    std::fs::write(dir.join("runs/00001.json"), "").unwrap();
    let out = thinning(&["sweep", "merge", s(&dir)]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("missing: 2 of 6 runs: 1, 3 "), "{err}");
    for run in ["00001", "00003"] {
        assert!(err.contains(&format!("{run}.json' does not parse: EOF")), "{err}");
    }
    let rows = results_without_wall_time(&dir);
    assert_eq!(rows.len(), 5);
    assert!(
        rows.iter().all(|r| !r.starts_with("1,") && !r.starts_with("3,")),
        "{rows:?}"
    );
    // the sweep again: those two run again (said once), their files replaced, the table whole
    let out = thinning(&["sweep", s(&file), "--out", s(&dir), "--quiet"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(String::from_utf8_lossy(&out.stdout).contains("4 done before, 2 now"));
    assert_eq!(err.matches("do not parse").count(), 1, "{err}");
    assert!(err.contains("rerun      runs 1, 3: their files do not parse"), "{err}");
    assert_eq!(run_file(&dir, 3)["index"], 3);
    assert_eq!(results_without_wall_time(&dir), expected);
    // a file that is JSON but no run's file is not overwritten: it is an error naming it
    std::fs::write(dir.join("runs/00002.json"), "{}").unwrap();
    let out = thinning(&["sweep", s(&file), "--out", s(&dir), "--quiet"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("00002.json' is not a run's file"));
    assert_eq!(std::fs::read_to_string(dir.join("runs/00002.json")).unwrap(), "{}");
}

#[test]
fn without_a_terminal_each_ended_run_is_a_line_on_stderr() {
    let file = sweep_file("sweep-log", SWEEP);
    let dir = file.with_file_name("out");
    let out = thinning(&["sweep", s(&file), "--out", s(&dir), "--shard", "1/2"]);
    assert!(out.status.success());
    let err = String::from_utf8(out.stderr).unwrap();
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 3, "{err}");
    for (k, (line, run)) in lines.iter().zip([1, 3, 5]).enumerate() {
        let status = run_file(&dir, run)["summary"]["status"].as_str().unwrap().to_string();
        let head = format!("run {run:05} {status} in ");
        let rest = line
            .strip_prefix(&head)
            .unwrap_or_else(|| panic!("{line}: not {head}..."));
        let (seconds, count) = rest.split_once(" s (").unwrap();
        assert!(seconds.parse::<f64>().unwrap() >= 0.0, "{line}");
        assert_eq!(count, format!("{} of 3)", k + 1), "{line}");
    }
    // --quiet: none
    let again = file.with_file_name("quiet");
    let out = thinning(&["sweep", s(&file), "--out", s(&again), "--shard", "1/2", "--quiet"]);
    assert!(out.status.success() && out.stderr.is_empty());
}

/// A sweep whose first two runs end at once and whose third would run for many minutes.
const LONG: &str = r#"
scene = "creasing-below"
[set]
"grid.n" = [64, 64]
"output.every" = 0.1
[[axis]]
key = "time.t_end"
values = [0.2, 0.3, 1e5, 0.4]
"#;

#[cfg(unix)]
#[test]
fn sigterm_stops_the_run_in_progress_which_writes_nothing() {
    let file = sweep_file("sweep-sigterm", LONG);
    let dir = file.with_file_name("out");
    let mut child = Command::new(env!("CARGO_BIN_EXE_thinning"))
        .args(["sweep", s(&file), "--out", s(&dir), "--quiet"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while !dir.join("runs/00001.json").exists() {
        assert!(child.try_wait().unwrap().is_none(), "the sweep ended early");
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "run 1 not written after 120 s"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    // run 2 is under way: let it take some steps
    std::thread::sleep(Duration::from_millis(300));
    let pid = libc::pid_t::try_from(child.id()).unwrap();
    // SAFETY: kill(2) with a process id we own and a valid signal number
    assert_eq!(unsafe { libc::kill(pid, libc::SIGTERM) }, 0);
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > Duration::from_secs(60) {
            child.kill().unwrap();
            panic!("the sweep did not stop within 60 s of the signal");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(143), "{}", String::from_utf8_lossy(&out.stderr));
    let report = String::from_utf8_lossy(&out.stdout);
    assert!(report.contains("stopped    by a signal"), "{report}");
    // runs 0 and 1 kept, run 2 wrote nothing (no temporary either), run 3 never started
    assert_eq!(crate::common::names_in(&dir.join("runs")), ["00000.json", "00001.json"]);
    assert!(!dir.join("results.csv").exists());
}
