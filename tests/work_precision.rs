//! `thinning bench work-precision` from outside: the CSV it writes (columns, rows, the measured
//! orders of euler and sbdf2), the plot (a valid PNG), the onset column, and exit code 2 naming
//! the bad value for bad input.

use crate::common::closed_form::ConstrainedNeoHookean;
use crate::common::{scratch, thinning, DETERMINISTIC};
use std::path::Path;

/// The CSV as (header, rows of cells), comment lines dropped.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let split = |l: &str| l.split(',').map(str::to_string).collect::<Vec<_>>();
    let header = split(lines.next().unwrap());
    (header, lines.map(split).collect())
}

fn column(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"))
}

/// Least-squares slope of ln(error) against ln(dt) over the rows of `scheme`.
fn order(header: &[String], rows: &[Vec<String>], scheme: &str) -> f64 {
    let (s, d, e) = (
        column(header, "scheme"),
        column(header, "dt"),
        column(header, "error_l2"),
    );
    let xy: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r[s] == scheme)
        .map(|r| (r[d].parse::<f64>().unwrap().ln(), r[e].parse::<f64>().unwrap().ln()))
        .collect();
    assert_eq!(xy.len(), 3, "{scheme}: {xy:?}");
    let n = xy.len() as f64;
    let (mx, my) = (
        xy.iter().map(|p| p.0).sum::<f64>() / n,
        xy.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxy: f64 = xy.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = xy.iter().map(|p| (p.0 - mx) * (p.0 - mx)).sum();
    sxy / sxx
}

/// Small scene: creasing-spots on 32 x 32 up to t = 10, where the field is still homogeneous
/// up to round-off, so the error is the time discretisation's alone.
const SMALL: [&str; 5] = ["creasing-spots", "--set", "grid.n=[32,32]", "--set", "time.t_end=10"];

#[test]
fn csv_has_every_rung_and_the_measured_orders_of_euler_and_sbdf2() {
    let dir = scratch("work-precision-orders");
    let mut args: Vec<&str> = vec!["bench", "work-precision"];
    args.extend(SMALL);
    let d = dir.to_str().unwrap();
    args.extend([
        "--schemes",
        "euler,sbdf2",
        "--dt",
        "0.25,0.125,0.0625",
        "--reference-dt",
        "0.03125",
        "--repeat",
        "2",
        "--out",
        d,
    ]);
    let out = thinning(&args);
    assert!(
        out.status.success(),
        "exit {:?}: {}",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8(out.stdout).unwrap();
    // the reference is stated, with its own estimated error, and so are the ladder and its repeats
    assert!(stdout.contains("reference etdrk4 dt 0.03125"), "{stdout}");
    assert!(stdout.contains("reference error about"), "{stdout}");
    assert!(stdout.contains("least of 2 run(s)"), "{stdout}");

    let (header, rows) = read_csv(&dir.join("work-precision.csv"));
    for c in [
        "scheme",
        "dt",
        "tolerance",
        "steps",
        "rejected_steps",
        "wall_seconds",
        "error_l2",
        "e_onset",
        "error_onset",
        "completed",
    ] {
        column(&header, c);
    }
    assert_eq!(rows.len(), 6, "{rows:?}");
    let steps = column(&header, "steps");
    let completed = column(&header, "completed");
    for r in &rows {
        assert_eq!(r[completed], "true", "{r:?}");
        assert_eq!(r.len(), header.len(), "{r:?}");
    }
    // t_end / dt steps, none shortened: the rungs divide output.every
    let counts: Vec<u64> = rows.iter().map(|r| r[steps].parse().unwrap()).collect();
    assert_eq!(counts, [40, 80, 160, 40, 80, 160]);

    // measured: euler 1.000, sbdf2 1.999
    let p1 = order(&header, &rows, "euler");
    let p2 = order(&header, &rows, "sbdf2");
    assert!((0.95..1.05).contains(&p1), "euler order {p1}");
    assert!((1.9..2.1).contains(&p2), "sbdf2 order {p2}");

    for ext in ["png", "svg"] {
        assert!(dir.join(format!("work-precision.{ext}")).is_file());
    }
    let decoder = png::Decoder::new(std::fs::File::open(dir.join("work-precision.png")).unwrap());
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height), (1600, 700));
    // not a blank canvas
    assert!(buf.iter().any(|&b| b < 128));
}

#[test]
fn onset_error_is_measured_when_the_film_creases_before_t_end() {
    // creasing-spots (deterministic) on 64 x 64 grows from round-off once E passes 0.88 (t = 36) and crosses the
    // amplitude threshold near E = 0.92 (t = 44.5); the onset is interpolated between outputs.
    // Measured: reference 0.92193, sbdf2 0.93563 at dt 0.125 and 0.92638 at dt 0.0625 (with the
    // closed forms instead of their tables, whose round-off seeds the growth differently: 0.92179,
    // 0.93457 and 0.92616). t_end = 47.5 leaves the coarse run's onset (t = 47.1) room before it,
    // and ends before the reference runs away (t = 47.8). What the test holds to: each onset lies
    // past the continuum linear onset of this film (kappa 2, beta 2e-4, where a = -sqrt(2 beta
    // phi''), solved in the test) and no later than the ramp's E at t_end, 0.70 + 0.005 t
    // (DETERMINISTIC's voltage points).
    let linear = ConstrainedNeoHookean { kappa: 2.0 }.linear_onset(2e-4);
    let e_end = 0.70 + (1.0 - 0.70) / 60.0 * 47.5;
    let dir = scratch("work-precision-onset");
    let d = dir.to_str().unwrap();
    let mut args = vec!["bench", "work-precision", "creasing-spots"];
    args.extend(DETERMINISTIC.iter().flat_map(|s| ["--set", s]));
    args.extend([
        "--set",
        "grid.n=[64,64]",
        "--set",
        "time.t_end=47.5",
        "--schemes",
        "sbdf2",
        "--dt",
        "0.125,0.0625",
        "--reference-dt",
        "0.0625",
        "--no-check",
        "--out",
        d,
        "--quiet",
    ]);
    let out = thinning(&args);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let (header, rows) = read_csv(&dir.join("work-precision.csv"));
    let (e, err) = (column(&header, "e_onset"), column(&header, "error_onset"));
    assert_eq!(rows.len(), 2);
    let mut errors = Vec::new();
    for r in &rows {
        let onset: f64 = r[e].parse().unwrap();
        let error: f64 = r[err].parse().unwrap();
        assert!(
            linear < onset && onset <= e_end,
            "{r:?}: linear onset {linear}, E at t_end {e_end}"
        );
        assert!((0.0..0.02).contains(&error), "{r:?}");
        errors.push(error);
    }
    // halving dt brings the onset closer to the reference's
    assert!(errors[1] < 0.6 * errors[0], "{errors:?}");
}

/// Run, expect exit code 2 and a message on stderr containing every one of `needles`.
fn bad(args: &[&str], needles: &[&str]) {
    let out = thinning(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
    for n in needles {
        assert!(stderr.contains(n), "{args:?}: '{n}' not in {stderr}");
    }
}

#[test]
fn bad_input_is_exit_code_2_naming_the_value() {
    let dir = scratch("work-precision-bad");
    let d = dir.to_str().unwrap();
    let wp = |extra: &[&'static str]| -> Vec<&str> {
        let mut a = vec!["bench", "work-precision"];
        a.extend(SMALL);
        a.extend(["--out", d]);
        a.extend(extra);
        a
    };
    bad(
        &wp(&["--schemes", "euler,rk45"]),
        &["unknown scheme 'rk45'", "--schemes"],
    );
    bad(&wp(&["--reference-scheme", "exact"]), &["unknown scheme 'exact'"]);
    bad(&wp(&["--dt", "0.1,-0.05"]), &["--dt", "-0.05"]);
    bad(&wp(&["--dt", "0"]), &["--dt", "got 0"]);
    bad(&wp(&["--repeat", "0"]), &["--repeat", "0"]);
    bad(&wp(&["--stop-below=-1"]), &["--stop-below", "-1"]);
    bad(&wp(&["--reference-dt", "nan"]), &["--reference-dt", "NaN"]);
    // more steps than the scene's time.max_steps (default 1e7): refused before anything runs
    bad(
        &wp(&["--reference-dt", "1e-12"]),
        &["--reference-dt", "1e-12", "steps, more than time.max_steps = 10000000"],
    );
    bad(&wp(&["--dt", "0.1,1e-12"]), &["--dt", "1e-12", "time.max_steps"]);
    bad(
        &wp(&["--schemes", "euler", "--tolerances", "1e-6"]),
        &["--tolerances", "adaptive"],
    );
    bad(
        &["bench", "work-precision", "no-such-scene", "--out", d],
        &["no-such-scene", "creasing-spots"],
    );
    bad(
        &[
            "bench",
            "work-precision",
            "creasing-spots",
            "--set",
            "grid.n=[0,4]",
            "--out",
            d,
        ],
        &["grid.n"],
    );
    // an output directory under a regular file cannot be created
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("a-file");
    std::fs::write(&file, "x").unwrap();
    let under = file.join("out");
    let mut a = vec!["bench", "work-precision"];
    a.extend(SMALL);
    a.extend(["--out", under.to_str().unwrap()]);
    bad(&a, &["a-file", "cannot be written"]);
    // a reference that runs away has no field at t_end to compare with
    bad(
        &[
            "bench",
            "work-precision",
            "creasing-no-minimiser",
            "--set",
            "grid.n=[64,64]",
            "--schemes",
            "euler",
            "--dt",
            "0.05",
            "--out",
            d,
            "--quiet",
        ],
        &["reference", "Runaway", "time.t_end"],
    );
}
