//! Homogeneous states and thresholds at the edges of their search: a field at or beyond an
//! unconstrained film's branch (where round-off alone flips the sign of d phi / d lambda3), a state
//! pressed against a material's lock, a landscape whose fields' ranges differ, and the
//! Arruda-Boyce series past its 8-chain lock.

use serde_json::Value;

use crate::common::{fails, json, ok, thinning};

/// `thinning precursor` of the neo-Hookean film at fixed `lambda1` and field `e`.
fn fixed_lambda1(lambda1: &str, e: &str) -> Vec<String> {
    [
        "precursor",
        "--film",
        "unconstrained",
        "--closure",
        "fixed-lambda1",
        "--lambda1",
        lambda1,
        "--e",
        e,
    ]
    .map(String::from)
    .to_vec()
}

/// E0^2 = (1 - 1/(lambda1^2 lambda2^4)) / lambda1^2 only approaches 1/lambda1^2: at E = 1/lambda1
/// and above there is no homogeneous state, and the error (bad input) names the flag, the value
/// and the branch's largest field. Today's code took a round-off sign change at lambda3 ~ 1e-4
/// for a root at E = 1/lambda1 (exit 0) and called E a hair above it a failed computation (exit 1).
#[test]
fn a_field_at_or_beyond_the_fixed_lambda1_branch_is_bad_input_naming_its_largest_field() {
    for (lambda1, e, largest) in [
        ("2", "0.5", "reaches 0.5 at most"),
        ("2", "0.5000001", "reaches 0.5 at most"),
        ("3", "0.3333333333333333", "reaches 0.333"),
    ] {
        let args = fixed_lambda1(lambda1, e);
        fails(
            2,
            &args,
            &[&format!("--e {e}"), "beyond the film's homogeneous branch", largest],
        );
    }
    // below the bound the state is the closed form lambda3^4 = 1/lambda1^2 - E^2
    let report = json(&[fixed_lambda1("2", "0.4999"), vec!["--json".into()]].concat());
    let want = (0.25f64 - 0.4999 * 0.4999).powf(0.25);
    let got = report["lambda3"].as_f64().unwrap();
    assert!((got - want).abs() < 1e-12 * want, "lambda3 = {got}, closed form {want}");
}

/// The equibiaxial neo-Hookean branch peaks at sqrt(3)/2 2^(-1/3) = 0.687365: a field above it
/// is beyond the branch too, for `precursor` and for `landscape`.
#[test]
fn a_field_past_the_snap_through_is_bad_input_for_precursor_and_landscape() {
    let film = ["--film", "unconstrained", "--closure", "equibiaxial"];
    let precursor = [&["precursor"][..], &film, &["--e", "0.7"]].concat();
    fails(
        2,
        &precursor,
        &["--e 0.7", "E = 0.7 is beyond", "reaches 0.68736481849930"],
    );
    let dir = crate::common::scratch("roots-landscape-beyond");
    let out = dir.join("l.csv");
    let landscape = [
        &["landscape"][..],
        &[
            "--film",
            "unconstrained",
            "--closure",
            "fixed-lambda1",
            "--lambda1",
            "2",
        ],
        &["--e", "0.3,0.5", "--out", out.to_str().unwrap()],
    ]
    .concat();
    fails(
        2,
        &landscape,
        &["--e 0.3,0.5", "E = 0.5 is beyond", "reaches 0.5 at most"],
    );
    assert!(!out.exists(), "no landscape written");
}

/// A scene whose E(0) is the fixed-lambda1 bound has no initial state: bad input naming the
/// voltage key, where today's run started from lambda3 = 1e-4 and reported a runaway.
#[test]
fn a_run_starting_beyond_the_branch_is_refused_naming_the_voltage() {
    let args = [
        "run",
        "pullin-snap",
        "--quiet",
        "--set",
        "film.closure=\"fixed-lambda1\"",
        "--set",
        "film.lambda1=2.0",
        "--set",
        "voltage.points=[[0.0,0.5],[1.0,0.5]]",
        "--set",
        "grid.n=[16,16]",
    ];
    fails(
        2,
        &args,
        &["voltage.points", "E = 0.5 is beyond", "reaches 0.5 at most"],
    );
}

/// The constrained Gent film of jm = 0.05, kappa = 2: its homogeneous state presses against the
/// lock as E grows, between the scan's last grid point and the lock (the scan now bisects
/// towards the lock). Its linear theory exists at every field; a creasing threshold does not
/// (E_c = (2/sqrt 3) sqrt(W') J^(1/6) grows with E as the film locks), which `threshold` says
/// (exit 1, no root in range) and `precursor` reports as none.
#[test]
fn a_state_against_a_gent_lock_is_found_and_the_missing_threshold_named() {
    let film = [
        "--film",
        "constrained",
        "--material",
        "gent:jm=0.05",
        "--stretch",
        "1,1",
        "--kappa",
        "2",
    ];
    for (e, want) in [("0.1", 0.998_498_609_547_568_9), ("4.46", 0.822_4)] {
        let report = json(&[&["precursor"][..], &film, &["--e", e, "--json"]].concat());
        let got = report["lambda3"].as_f64().unwrap();
        assert!((got - want).abs() < 1e-4, "E = {e}: lambda3 = {got}, want {want}");
        assert_eq!(report["e_c"], Value::Null, "E = {e}");
    }
    fails(
        1,
        &[&["threshold"][..], &film].concat(),
        &["no compressible creasing threshold found for E"],
    );
}

/// The run's homogeneous series at constant E stays one state: continued from 1.2 times the
/// previous one, it alternated with null where that start lay past Gent's lock (jm = 0.04, E = 0.1:
/// above the upper lock) or the scan's grid stopped short of the root by the lower one (jm = 0.05,
/// E = 4.3).
#[test]
fn the_runs_homogeneous_series_holds_one_state_against_a_lock() {
    for (jm, e, want) in [
        ("0.04", "0.1", 0.998_498_618_589_452),
        ("0.05", "4.3", 0.822_568_461_480_715),
    ] {
        let material = format!("film.material=\"gent:jm={jm}\"");
        let voltage = format!("voltage.points=[[0.0,{e}]]");
        let summary = json(&[
            "run",
            "creasing-below",
            "--quiet",
            "--json",
            "--set",
            &material,
            "--set",
            &voltage,
            "--set",
            "grid.n=[16,16]",
            "--set",
            "time.t_end=2.0",
            "--set",
            "initial.noise=1e-5",
        ]);
        let series = summary["series"]["lambda3_homogeneous"].as_array().unwrap();
        assert!(series.len() > 5, "jm = {jm}");
        for (k, v) in series.iter().enumerate() {
            let v = v.as_f64().unwrap_or_else(|| panic!("jm = {jm}: output {k} is {v}"));
            assert!((v - want).abs() < 1e-12, "jm = {jm}: output {k} is {v}, want {want}");
        }
    }
}

/// Each field's lambda3 range lies inside the material's domain, and so does their hull: a
/// landscape of two fields that each work alone works together (the joint range once took the
/// wider field's width about the thinner state, past the WLC-Gent lock).
#[test]
fn a_landscape_of_fields_that_work_alone_works_together() {
    let dir = crate::common::scratch("roots-landscape-fields");
    let out = dir.join("l.csv");
    let text = ok(&[
        "landscape",
        "--film",
        "unconstrained",
        "--closure",
        "equibiaxial",
        "--material",
        "wlc-gent:b=-5,jm=65",
        "--dead-load",
        "3",
        "--e",
        "0.1,0.2",
        "--points",
        "11",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(text.contains("E = 0.1: lambda3^0 = 0.094444"), "{text}");
    assert!(text.contains("E = 0.2: lambda3^0 = 0.045296"), "{text}");
    let csv = std::fs::read_to_string(&out).unwrap();
    assert_eq!(csv.lines().count(), 1 + 2 * 11 * 11);
}

/// Fig. 4 evaluates the Arruda-Boyce series up to I = 36 + 1/3 (lambda = 6), past the 8-chain lock
/// I = 3n of every n = 2..7: a warning on stderr per curve, with where it passes the lock, the
/// root of lambda^2 + 2/lambda = 3n; the CSV on stdout is unchanged by it.
#[test]
fn fig4_warns_where_the_arruda_boyce_series_passes_the_chain_lock() {
    let out = thinning(&[
        "curve",
        "creasing-uniaxial",
        "--material",
        "arruda-boyce:n=2..3",
        "--points",
        "11",
        "--out",
        "-",
    ]);
    assert_eq!(out.status.code(), Some(0));
    let err = String::from_utf8(out.stderr).unwrap();
    let warnings: Vec<&str> = err.lines().filter(|l| l.starts_with("warning: ")).collect();
    assert_eq!(warnings.len(), 2, "{err}");
    for (line, n) in warnings.iter().zip([2.0f64, 3.0]) {
        // the lock's stretch, by bisection of lambda^2 + 2/lambda - 3n on [1.5, 6]
        let (mut a, mut b) = (1.5f64, 6.0f64);
        for _ in 0..60 {
            let m = 0.5 * (a + b);
            if m * m + 2.0 / m < 3.0 * n {
                a = m
            } else {
                b = m
            }
        }
        let from = format!("from lambda = {a:.4}, up to");
        assert!(line.contains(&format!("arruda-boyce:n={n}")), "{line}");
        assert!(line.contains(&format!("I = 3n = {}", 3.0 * n)), "{line}");
        assert!(line.contains(&from), "{line} lacks {from}");
        assert!(line.contains("up to I = 36.3"), "{line}");
    }
    let csv = String::from_utf8(out.stdout).unwrap();
    assert!(csv.starts_with("curve,param,lambda,e\n"), "{csv}");
}
