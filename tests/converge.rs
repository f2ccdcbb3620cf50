//! `thinning converge`: a resolved scene converges and each row is its grid's own run; a film
//! without regularisation above E_c, whose grid decides, does not; the JSON's keys and types;
//! bad grids and bad overrides refused naming the value; a signal stops the study with the rows
//! that ended; the completions and the manual page hold the command.

use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

use crate::common::{fails, json, ok, scratch, thinning};

/// The default scene with beta = 2e-5 on 2 x 2 thicknesses: a fastest wavelength of 0.31 at the
/// failure, 7.4 and 15 points of it on 48 and 96 points (resolved: at least 4 sqrt 2); 2 s of runs.
const RESOLVED: [&str; 4] = ["--set", "film.beta=2e-5", "--set", "grid.length=[2,2]"];

/// The `converge` JSON of `args`, with its exit code.
fn study(args: &[&str]) -> (Option<i32>, Value, String) {
    let out = thinning(&[&["converge"], args].concat());
    let stdout = String::from_utf8(out.stdout).unwrap();
    let stderr = String::from_utf8(out.stderr).unwrap();
    let value = serde_json::from_str(&stdout).unwrap_or_else(|e| panic!("{args:?}: {e}: {stdout} {stderr}"));
    (out.status.code(), value, stderr)
}

fn number(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("{v} is not a number"))
}

#[test]
fn a_resolved_scene_converges_and_each_row_is_its_grids_own_run() {
    let (code, s, _) = study(&[&["creasing-spots", "--grids", "96,48", "--json"][..], &RESOLVED].concat());
    assert_eq!(code, Some(0), "{s}");
    assert_eq!(s["scene"], "creasing-spots");
    assert_eq!(s["converged"], true);
    let rows = s["rows"].as_array().unwrap();
    // coarsest first, whatever the order given
    let grids: Vec<&Value> = rows.iter().map(|r| &r["grid"]).collect();
    assert_eq!(grids, [&serde_json::json!([48, 48]), &serde_json::json!([96, 96])]);
    for row in rows {
        let n = row["n"].as_u64().unwrap();
        let grid = format!("grid.n=[{n},{n}]");
        let alone = json(
            &[
                &["run", "creasing-spots", "--quiet", "--json", "--set", &grid][..],
                &RESOLVED,
            ]
            .concat(),
        );
        for (key, value) in [
            ("status", &alone["status"]),
            ("mechanism", &alone["mechanism"]),
            ("e_onset", &alone["e_onset"]),
            ("e_failure", &alone["e_failure"]),
            ("wavelength", &alone["pattern"]["wavelength"]),
            ("resolved", &alone["resolved"]),
            ("steps", &alone["steps"]),
        ] {
            assert_eq!(&row[key], value, "grid {n}, {key}");
        }
    }
    // measured: both run away by localised thinning, e_failure 0.8362 and 0.8359 (0.04%
    // apart), wavelength 0.3430 and 0.3536 (3%), both grids resolved
    assert_eq!(rows[0]["status"], "runaway");
    assert_eq!(
        (&rows[0]["resolved"], &rows[1]["resolved"]),
        (&Value::Bool(true), &Value::Bool(true))
    );
    assert_eq!(rows[1]["mechanism"], "localised-thinning");
    let (coarse, fine) = (number(&rows[0]["e_failure"]), number(&rows[1]["e_failure"]));
    assert!((coarse - fine).abs() / fine < 0.01, "{coarse} vs {fine}");
    let (coarse, fine) = (number(&rows[0]["wavelength"]), number(&rows[1]["wavelength"]));
    assert!((coarse - fine).abs() / fine < 0.10, "{coarse} vs {fine}");
}

#[test]
fn a_film_without_regularisation_above_e_c_does_not_converge_its_grid_decides() {
    // beta = 0 at 1.05 E_c: on 32 points over 16 thicknesses no unstable mode fits the grid and
    // the run completes; on 64 one does and the film runs away at once
    let out = thinning(&["converge", "creasing-no-minimiser", "--grids", "32,64"]);
    assert_eq!(out.status.code(), Some(1));
    let table = String::from_utf8(out.stdout).unwrap();
    let stderr = String::from_utf8(out.stderr).unwrap();
    let lines: Vec<&str> = table.lines().collect();
    assert!(lines[2].starts_with("32 x 32     completed   none "), "{table}");
    assert!(lines[2].contains(" 0.7542      no (cut-off)  "), "{table}");
    assert!(
        lines[3].starts_with("64 x 64     runaway     localised-thinning "),
        "{table}"
    );
    let why = "status completed on grid 32 but runaway on grid 64";
    assert_eq!(lines[4], format!("converged  no: {why}"));
    assert_eq!(
        lines[5],
        "           mechanism none on grid 32 but localised-thinning on grid 64"
    );
    let last = stderr.lines().last().unwrap();
    assert!(last.starts_with(&format!("not converged: {why}; ")), "{stderr}");
    assert!(last.contains("e_failure null on grid 32, "), "{stderr}");
    // the JSON says the same
    let (code, s, _) = study(&["creasing-no-minimiser", "--grids", "32,64", "--json"]);
    assert_eq!((code, &s["converged"]), (Some(1), &Value::Bool(false)));
    assert_eq!(s["rows"][0]["e_failure"], Value::Null);
    // beta = 0: the fastest mode is the grid's cut-off, resolved on no grid
    assert_eq!(
        (&s["rows"][0]["resolved"], &s["rows"][1]["resolved"]),
        (&Value::Bool(false), &Value::Bool(false))
    );
    assert!(s["rows"][1]["e_failure"].is_f64());
}

#[test]
fn the_json_holds_the_pinned_keys_and_types_on_the_default_grids() {
    // no --grids: the scene's N (here 16) and twice it; 16 x 8 keeps its aspect
    let (code, s, stderr) = study(&[
        "creasing-spots",
        "--set",
        "grid.n=[16,8]",
        "--set",
        "time.t_end=1",
        "--json",
    ]);
    // the noise decays below E_c: each grid's strongest mode is a leftover of its own noise
    // (measured: wavelengths 2.8284 and 4), no verdict to converge to
    assert_eq!((code, &s["converged"]), (Some(1), &Value::Bool(false)), "{stderr}");
    assert!(
        stderr.ends_with(
            "not converged: wavelength 2.8284 on grid 16, 4.0000 on grid 32 (29.29% apart): more than 10%\n"
        ),
        "{stderr}"
    );
    let keys = |v: &Value| v.as_object().unwrap().keys().cloned().collect::<Vec<_>>();
    assert_eq!(keys(&s), ["converged", "rows", "scene"]);
    let rows = s["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    for (row, n) in rows.iter().zip([16u64, 32]) {
        let mut want = [
            "n",
            "grid",
            "status",
            "mechanism",
            "e_onset",
            "e_failure",
            "wavelength",
            "resolved",
            "points_per_wavelength",
            "steps",
            "wall_seconds",
        ]
        .map(String::from)
        .to_vec();
        want.sort();
        assert_eq!(keys(row), want);
        assert_eq!(row["n"].as_u64(), Some(n));
        assert_eq!(row["grid"], serde_json::json!([n, n / 2]));
        assert_eq!(row["status"], "completed");
        assert_eq!(row["mechanism"], "none");
        assert!(row["e_onset"].is_null() && row["e_failure"].is_null());
        assert!(row["wavelength"].is_f64());
        // below E_c nothing is unstable: resolved
        assert_eq!(row["resolved"], true);
        // t = 1 at dt = 0.02: at least 50 steps
        assert!(row["steps"].as_u64().unwrap() >= 50, "{row}");
        assert!(row["wall_seconds"].as_f64().unwrap() > 0.0);
    }
    // progress on stderr: each grid started and ended
    assert!(stderr.contains("running    grid 16 x 8 (1 of 2)\n"), "{stderr}");
    assert!(stderr.contains("ended      grid 32 x 16: completed in "), "{stderr}");
}

#[test]
fn bad_grids_and_bad_overrides_are_refused_naming_the_value() {
    fn converge<'a>(extra: &[&'a str]) -> Vec<&'a str> {
        [&["converge", "creasing-spots"][..], extra].concat()
    }
    fails(
        2,
        &converge(&["--grids", "2,64"]),
        &["--grids 2,64: grid 2: fewer than 4 points"],
    );
    // 33 x 32 / 64 = 16.5
    fails(
        2,
        &converge(&["--set", "grid.n=[64,32]", "--grids", "33,64"]),
        &["--grids 33,64: grid 33: 33 x 32 / 64 = 16.5 points along X2 is not a whole number; give N a multiple of 2"],
    );
    fails(
        2,
        &converge(&["--grids", "64,x"]),
        &["'64,x'", "'x' is not a number of points"],
    );
    fails(2, &converge(&["--grids", "-4,8"]), &["'-4' is not a number of points"]);
    fails(2, &converge(&["--grids", "64,64"]), &["grid 64 is given twice"]);
    fails(2, &converge(&["--grids", "64"]), &["only 1 grid given"]);
    fails(2, &converge(&["--set", "film.beta=-1"]), &["film.beta", "-1"]);
    fails(
        2,
        &converge(&["--set", "grid.n=[3,3]"]),
        &["the default grids 3,6: grid 3: fewer than 4 points"],
    );
    fails(
        2,
        &["converge", "no-such-scene"],
        &["'no-such-scene'", "not a built-in scene"],
    );
}

#[test]
fn a_signal_stops_the_study_with_the_rows_that_ended() {
    // 10^4 steps: a moment on 8 x 8 points, minutes on 512 x 512
    let mut child = Command::new(env!("CARGO_BIN_EXE_thinning"))
        .args([
            "converge",
            "creasing-below",
            "--grids",
            "8,512",
            "--set",
            "time.t_end=200",
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stderr = BufReader::new(child.stderr.take().unwrap());
    let mut seen = String::new();
    while !seen.contains("running    grid 512 x 512") {
        assert!(stderr.read_line(&mut seen).unwrap() > 0, "ended early: {seen}");
    }
    // SAFETY: kill(2) with a process id we own and a valid signal number
    assert_eq!(unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGINT) }, 0);
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        assert!(start.elapsed() < Duration::from_secs(60), "not stopped within 60 s");
        std::thread::sleep(Duration::from_millis(20));
    }
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(130));
    let table = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = table.lines().collect();
    assert_eq!(lines.len(), 4, "{table}");
    assert!(lines[2].starts_with("8 x 8       completed   none "), "{table}");
    assert_eq!(lines[3], "stopped    by a signal: 1 of 2 grids ended");
}

#[test]
fn the_completions_and_the_manual_hold_the_command() {
    let bash = ok(&["completions", "bash"]);
    assert!(
        bash.contains("thinning__subcmd__converge)"),
        "no converge in the bash completions"
    );
    assert!(bash.contains("--grids"), "no --grids in the bash completions");
    let dir = scratch("converge-manpage");
    ok(&["manpage", "--out", dir.to_str().unwrap()]);
    let page = std::fs::read_to_string(dir.join("thinning-converge.1")).unwrap();
    assert!(page.contains("grids"), "{page}");
}

/// Every built-in scene but creasing-no-minimiser (beta = 0: its grid's cut-off grows fastest)
/// is resolved on its own grid and on twice it and converges there, and so does pullin-thermal
/// without fluctuations (a snap-through on both grids); creasing-no-minimiser does not (its
/// wavelength follows the grid).
#[test]
fn every_built_in_scene_but_the_unregularised_one_converges_on_its_grid_and_twice_it() {
    let cold = thinning(&[
        "converge",
        "pullin-thermal",
        "--set",
        "fluctuations.temperature=0",
        "--json",
    ]);
    let v: Value = serde_json::from_slice(&cold.stdout).unwrap();
    assert_eq!(v["converged"], true, "{v}");
    for row in v["rows"].as_array().unwrap() {
        assert_eq!(
            (&row["mechanism"], &row["resolved"]),
            (&"snap-through".into(), &true.into())
        );
    }
    for scene in thinning::scene::BUILT_IN.iter().map(|b| b.name) {
        let out = thinning(&["converge", scene, "--json"]);
        let v: Value = serde_json::from_slice(&out.stdout).unwrap();
        let rows = v["rows"].as_array().unwrap();
        assert_eq!(rows.len(), 2, "{scene}: {v}");
        assert_eq!(rows[1]["n"].as_u64(), rows[0]["n"].as_u64().map(|n| 2 * n), "{scene}");
        let unregularised = scene == "creasing-no-minimiser";
        assert_eq!(v["converged"], !unregularised, "{scene}: {v}");
        assert_eq!(out.status.code(), Some(if unregularised { 1 } else { 0 }), "{scene}");
        for row in rows {
            assert_eq!(row["resolved"], !unregularised, "{scene}: {row}");
        }
    }
}
