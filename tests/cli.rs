//! The `thinning` binary from outside: exit codes and one-line messages for bad input, JSON
//! values against the closed forms of MODEL 4, Table 1, and the files `curve` writes.

use std::collections::HashSet;
use std::path::Path;
use std::process::Output;

use crate::common::{equibiaxial, fails, json, names_in, ok, scene_text, scratch, thinning};
use serde_json::Value;

fn num(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} is not a number in {v}"))
}

/// `thinning threshold --film constrained` followed by `extra`.
fn constrained(extra: &[&str]) -> Vec<String> {
    ["threshold", "--film", "constrained"]
        .iter()
        .chain(extra)
        .map(|s| s.to_string())
        .collect()
}

#[test]
fn non_positive_stretches_are_bad_input() {
    fails(
        2,
        &constrained(&["--stretch", "0,1"]),
        &["--stretch 0,1", "lambda1 = 0", "> 0"],
    );
    fails(
        2,
        &constrained(&["--stretch", "-1,1"]),
        &["--stretch -1,1", "lambda1 = -1"],
    );
    fails(2, &constrained(&["--stretch", "1,-0.5"]), &["lambda2 = -0.5", "> 0"]);
    fails(
        2,
        &[
            "threshold",
            "--film",
            "unconstrained",
            "--closure",
            "fixed-lambda1",
            "--lambda1",
            "0",
        ],
        &["lambda1 = 0", "> 0"],
    );
    fails(
        2,
        &[
            "curve",
            "pullin-fixed-lambda1",
            "--lambda1",
            "2,-1",
            "--out",
            "unused.csv",
        ],
        &["lambda1 = -1"],
    );
}

#[test]
fn unknown_materials_are_bad_input() {
    fails(
        2,
        &constrained(&["--stretch", "1,1", "--material", "rubber"]),
        &[
            "'rubber'",
            "neo-hookean",
            "arruda-boyce:n=N",
            "gent:jm=JM",
            "wlc-gent:b=B,jm=JM",
        ],
    );
    fails(
        2,
        &constrained(&["--stretch", "1,1", "--material", "gent:n=3"]),
        &["gent:n=3", "unknown parameter"],
    );
}

#[test]
fn non_positive_n_and_jm_are_bad_input() {
    fails(
        2,
        &constrained(&["--stretch", "1,1", "--material", "arruda-boyce:n=0"]),
        &["arruda-boyce:n=0", "n = 0", "> 0"],
    );
    fails(
        2,
        &constrained(&["--stretch", "1,1", "--material", "arruda-boyce:n=-3"]),
        &["n = -3"],
    );
    fails(
        2,
        &constrained(&["--stretch", "1,1", "--material", "gent:jm=0"]),
        &["gent:jm=0", "jm = 0", "> 0"],
    );
    fails(
        2,
        &constrained(&["--stretch", "1,1", "--material", "wlc-gent:b=-5,jm=-1"]),
        &["jm = -1"],
    );
    fails(
        2,
        &[
            "curve",
            "creasing-uniaxial",
            "--material",
            "arruda-boyce:n=0..3",
            "--out",
            "unused.csv",
        ],
        &["arruda-boyce:n=0..3", "n = 0"],
    );
}

#[test]
fn a_stretch_past_the_lock_is_bad_input() {
    fails(
        2,
        &constrained(&["--stretch", "3,3", "--material", "gent:jm=0.1"]),
        &[
            "--stretch 3,3",
            "gent:jm=0.1",
            "outside the material's domain",
            "I - 3 < 0.1",
        ],
    );
}

#[test]
fn malformed_lists_are_bad_input() {
    fails(
        2,
        &constrained(&["--stretch", "1,x"]),
        &["'1,x'", "'x' is not a number", "L1,L2"],
    );
    fails(2, &constrained(&["--stretch", "1"]), &["'1'", "1 value(s)", "L1,L2"]);
    fails(2, &constrained(&["--stretch", "1,2,3"]), &["3 value(s)"]);
    fails(
        2,
        &["curve", "pullin-deadload", "--dead-load", "1,,2", "--out", "unused.csv"],
        &["'1,,2'", "'' is not a number"],
    );
    fails(
        2,
        &[
            "curve",
            "creasing-uniaxial",
            "--material",
            "arruda-boyce:n=7..2",
            "--out",
            "unused.csv",
        ],
        &["'7..2'", "A <= B"],
    );
}

#[test]
fn bad_units_and_incomplete_dimensions_are_bad_input() {
    let dims =
        |mu: &str, eps: &str, h: &str| constrained(&["--stretch", "1,1", "--mu", mu, "--eps-r", eps, "--thickness", h]);
    fails(2, &dims("20psi", "4.7", "0.5mm"), &["'20psi'", "psi", "Pa, kPa, MPa"]);
    fails(2, &dims("20.5", "4.7", "0.5mm"), &["'20.5'", "Pa, kPa, MPa"]);
    fails(2, &dims("20.5kPa", "4.7", "1km"), &["'1km'", "m, mm, um, µm"]);
    fails(2, &dims("20.5kPa", "-4.7", "0.5mm"), &["-4.7", "> 0"]);
    fails(2, &dims("-1kPa", "4.7", "0.5mm"), &["-1kPa", "> 0"]);
    fails(
        2,
        &constrained(&["--stretch", "1,1", "--mu", "20.5kPa"]),
        &["missing --eps-r, --thickness"],
    );
    fails(
        2,
        &constrained(&["--stretch", "1,1", "--eps-r", "4.7", "--thickness", "0.5mm"]),
        &["missing --mu"],
    );
}

#[test]
fn misused_flags_are_bad_input() {
    fails(2, &["threshold", "--film", "constrained"], &["--stretch"]);
    fails(2, &["threshold", "--film", "unconstrained"], &["--closure"]);
    fails(
        2,
        &["threshold", "--film", "sideways"],
        &["'sideways'", "constrained, unconstrained"],
    );
    fails(
        2,
        &[
            "threshold",
            "--film",
            "unconstrained",
            "--closure",
            "equibiaxial",
            "--stretch",
            "1,1",
        ],
        &["--stretch does not apply"],
    );
    fails(2, &constrained(&["--stretch", "1,1", "--kappa", "0"]), &["kappa = 0"]);
    fails(
        2,
        &["curve", "pullin-deadload", "--out", "unused.csv", "--plot", "fig.jpg"],
        &["'fig.jpg'", ".png, .svg"],
    );
    fails(2, &["curve", "pullin-deadload"], &["--out"]);
}

/// `curve`'s outputs are checked like `run`'s before anything is written: a missing directory is
/// created, a directory or an unwritable place is bad input naming the flag.
#[test]
fn curve_outputs_are_checked_before_anything_is_written() {
    let dir = scratch("cli-curve-outputs");
    let curve = |extra: &[&str]| -> Vec<String> {
        ["curve", "pullin-deadload", "--points", "20"]
            .iter()
            .chain(extra)
            .map(|a| a.to_string())
            .collect()
    };
    let arg = |p: &std::path::Path| p.to_str().unwrap().to_string();
    let created = dir.join("no/such/dir/x.csv");
    ok(&curve(&["--out", &arg(&created)]));
    assert!(created.is_file());
    fails(2, &curve(&["--out", &arg(&dir)]), &["--out", "directory"]);
    fails(2, &curve(&["--out", "/proc/x.csv"]), &["--out", "/proc/x.csv"]);
    let csv = dir.join("y.csv");
    fails(
        2,
        &curve(&["--out", &arg(&csv), "--plot", "/proc/x.png"]),
        &["--plot", "/proc/x.png"],
    );
    // refused before the CSV was written
    assert!(!csv.exists());
}

/// MODEL 4.1, neo-Hookean: E_c = sqrt(2/3) / max(lambda1, lambda2).
#[test]
fn constrained_json_matches_the_closed_form() {
    let v = json(&constrained(&["--stretch", "1,1", "--json"]));
    assert!((num(&v, "e_c") - (2.0f64 / 3.0).sqrt()).abs() < 1e-12, "{v}");
    assert_eq!(num(&v, "lambda1"), 1.0);
    assert_eq!(num(&v, "lambda2"), 1.0);
    assert!((num(&v, "lambda3") - 1.0).abs() < 1e-15);
    assert_eq!(v["unstable_direction"], "both");
    assert!(v.get("v_c_kv").is_none(), "{v}");

    let v = json(&constrained(&["--stretch", "1.5,1.2", "--json"]));
    assert!((num(&v, "e_c") - (2.0f64 / 3.0).sqrt() / 1.5).abs() < 1e-12, "{v}");
    assert!((num(&v, "lambda3") - 1.0 / 1.8).abs() < 1e-12);
    assert_eq!(v["unstable_direction"], "x2");
    let v = json(&constrained(&["--stretch", "1,2", "--json"]));
    assert_eq!(v["unstable_direction"], "x1");
}

/// With --kappa: the compressible root, within O(1/kappa) of the incompressible value but not equal.
#[test]
fn constrained_with_kappa_is_the_compressible_root() {
    let v = json(&constrained(&["--stretch", "1,1", "--kappa", "1000", "--json"]));
    let gap = (num(&v, "e_c") - (2.0f64 / 3.0).sqrt()).abs();
    assert!(gap > 1e-6 && gap < 2e-3, "gap {gap}: {v}");
    assert_eq!(num(&v, "kappa"), 1000.0);
    assert!((num(&v, "lambda3") - 1.0).abs() < 1e-2);
}

/// Table 1: E_c = sqrt(2)/3^(2/3) at lambda = 3^(1/6); Hessian sqrt(3)/2 2^(-1/3) at 2^(1/3).
#[test]
fn equibiaxial_json_matches_table_one() {
    let v = json(&equibiaxial("threshold", &["--json"]));
    assert!(
        (num(&v, "e_c") - 2f64.sqrt() / 3f64.powf(2.0 / 3.0)).abs() < 1e-9,
        "{v}"
    );
    assert!((num(&v, "e_c") - 0.679_883).abs() < 1e-6);
    assert!((num(&v, "lambda_at_onset") - 3f64.powf(1.0 / 6.0)).abs() < 1e-9);
    assert!((num(&v, "lambda1") - 3f64.powf(1.0 / 6.0)).abs() < 1e-9);
    assert!((num(&v, "lambda3") - 3f64.powf(-1.0 / 3.0)).abs() < 1e-9);
    assert!((num(&v, "e_hessian") - 0.75f64.sqrt() * 2f64.powf(-1.0 / 3.0)).abs() < 1e-9);
    assert!((num(&v, "lambda_hessian") - 2f64.cbrt()).abs() < 1e-9);
    assert_eq!(v["mechanism"], "catastrophic-thinning");
    assert_eq!(v["unstable_direction"], "both");
}

/// SM, neo-Hookean, fixed lambda1 = 2: no Hessian peak; the crossing lies where
/// E0(l2) = (l1 l2)^-2 sqrt(l1^2 l2^4 - 1) equals sqrt(2/3)/l1 (l2 < l1 there).
#[test]
fn fixed_lambda1_json_matches_the_supplementary_closed_form() {
    let v = json(&[
        "threshold",
        "--film",
        "unconstrained",
        "--closure",
        "fixed-lambda1",
        "--lambda1",
        "2",
        "--json",
    ]);
    assert!(v["e_hessian"].is_null() && v["lambda_hessian"].is_null(), "{v}");
    let (l1, l2) = (num(&v, "lambda1"), num(&v, "lambda2"));
    assert_eq!(l1, 2.0);
    assert_eq!(num(&v, "lambda_at_onset"), l2);
    let e0 = (l1 * l1 * l2.powi(4) - 1.0).sqrt() / (l1 * l2).powi(2);
    let ec = (2.0f64 / 3.0).sqrt() / l1;
    assert!((num(&v, "e_c") - ec).abs() < 1e-12, "{v}");
    assert!((e0 - ec).abs() < 1e-9, "E0 = {e0} at the crossing, E_c = {ec}");
    assert_eq!(v["mechanism"], "catastrophic-thinning");
    assert_eq!(v["unstable_direction"], "x2");
}

/// V = E h sqrt(mu / (eps_r eps_0)), by hand, in two spellings of the same units.
#[test]
fn dimensional_output_by_hand() {
    let by_hand = (2.0f64 / 3.0).sqrt() * 0.5e-3 * (20.5e3f64 / (4.7 * 8.854_187_812_8e-12)).sqrt() / 1e3;
    assert!((by_hand - 9.061).abs() < 1e-3, "hand calculation itself: {by_hand}");
    for (mu, h) in [("20.5kPa", "0.5mm"), ("0.0205MPa", "500um"), ("20500Pa", "500µm")] {
        let args = constrained(&[
            "--stretch",
            "1,1",
            "--json",
            "--mu",
            mu,
            "--eps-r",
            "4.7",
            "--thickness",
            h,
        ]);
        let v = json(&args);
        assert!((num(&v, "v_c_kv") - by_hand).abs() < 1e-9 * by_hand, "{mu} {h}: {v}");
    }
    let text = ok(&constrained(&[
        "--stretch",
        "1,1",
        "--mu",
        "20.5kPa",
        "--eps-r",
        "4.7",
        "--thickness",
        "0.5mm",
    ]));
    assert!(text.contains("V_c = 9.0610 kV"), "{text}");
    let v = json(&[
        "threshold",
        "--film",
        "unconstrained",
        "--closure",
        "equibiaxial",
        "--json",
        "--mu",
        "20.5kPa",
        "--eps-r",
        "4.7",
        "--thickness",
        "0.5mm",
    ]);
    let scale = by_hand / (2.0f64 / 3.0).sqrt();
    assert!((num(&v, "v_c_kv") - num(&v, "e_c") * scale).abs() < 1e-9, "{v}");
}

#[test]
fn human_output_names_the_threshold() {
    let text = ok(&constrained(&["--stretch", "1,1"]));
    assert!(text.contains("E_c = 0.816497"), "{text}");
    assert!(text.contains("both"), "{text}");
    let text = ok(&["threshold", "--film", "unconstrained", "--closure", "equibiaxial"]);
    assert!(text.contains("E_c = 0.679883 at lambda = 1.200937"), "{text}");
    assert!(text.contains("E = 0.687365 at lambda = 1.259921"), "{text}");
    assert!(text.contains("first failure: catastrophic-thinning"), "{text}");
}

#[test]
fn table_holds_the_published_and_computed_numbers() {
    let text = ok(&["table"]);
    for n in [
        "0.85",
        "1.03",
        "0.816497",
        "sqrt(2/3)",
        "0.678-0.686",
        "0.687365",
        "1.259921",
        "2^(1/3)",
        "0.679883",
        "1.200937",
        "3^(1/6)",
        "sqrt(2)/3^(2/3)",
    ] {
        assert!(text.contains(n), "'{n}' missing from:\n{text}");
    }
    let v = json(&["table", "--json"]);
    let cases = v["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 2);
    let creasing = &cases[0]["this_theory"];
    assert!((num(creasing, "e_c") - (2.0f64 / 3.0).sqrt()).abs() < 1e-12);
    let pullin = &cases[1]["this_theory"];
    assert!((num(pullin, "e_c") - 2f64.sqrt() / 3f64.powf(2.0 / 3.0)).abs() < 1e-9);
    assert!((num(pullin, "lambda") - 3f64.powf(1.0 / 6.0)).abs() < 1e-9);
    let hessian = &cases[1]["other_theory"];
    assert!((num(hessian, "e_c") - 0.75f64.sqrt() * 2f64.powf(-1.0 / 3.0)).abs() < 1e-9);
    assert!((num(hessian, "lambda") - 2f64.cbrt()).abs() < 1e-9);
    assert_eq!(cases[1]["experiment"]["published"]["text"], "0.678-0.686");
}

/// One parsed CSV row: curve, param, lambda, e.
struct Row {
    curve: String,
    param: String,
    lambda: f64,
    e: f64,
}

/// Read a CSV written by `curve`; params never contain quotes in these tests, but may be quoted.
fn read_csv(path: &std::path::Path) -> Vec<Row> {
    parse_csv(&std::fs::read_to_string(path).unwrap())
}

/// Parse the text of a CSV written by `curve` (see [`read_csv`]).
fn parse_csv(text: &str) -> Vec<Row> {
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("curve,param,lambda,e"));
    lines
        .map(|l| {
            let (curve, rest) = l.split_once(',').unwrap();
            let (param, rest) = if let Some(q) = rest.strip_prefix('"') {
                let end = q.find('"').unwrap();
                (&q[..end], &q[end + 2..])
            } else {
                rest.split_once(',').unwrap()
            };
            let (lambda, e) = rest.split_once(',').unwrap();
            Row {
                curve: curve.to_string(),
                param: param.to_string(),
                lambda: lambda.parse().unwrap(),
                e: e.parse().unwrap(),
            }
        })
        .collect()
}

fn assert_png(path: &std::path::Path) {
    let bytes = std::fs::read(path).unwrap();
    assert!(bytes.starts_with(b"\x89PNG\r\n\x1a\n"), "not a PNG: {}", path.display());
    assert!(bytes.len() > 20_000, "suspiciously small PNG: {} bytes", bytes.len());
    // IHDR: width and height
    let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    assert_eq!((w, h), (1200, 800));
}

/// Fig. 4 through the CLI: six curves of --points samples, all starting at 1; n = 2 dips below 1
/// and is back above 1 before lambda = 4.
#[test]
fn creasing_curve_writes_fig4() {
    let dir = scratch("cli-fig4");
    let (csv, png) = (dir.join("fig4.csv"), dir.join("fig4.png"));
    let text = ok(&[
        "curve",
        "creasing-uniaxial",
        "--material",
        "arruda-boyce:n=2..7",
        "--points",
        "200",
        "--out",
        csv.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
    ]);
    assert!(text.contains("wrote 1200 rows"), "{text}");
    let rows = read_csv(&csv);
    assert_eq!(rows.len(), 6 * 200);
    for n in 2..=7 {
        let param = format!("arruda-boyce:n={n}");
        let curve: Vec<&Row> = rows.iter().filter(|r| r.param == param).collect();
        assert_eq!(curve.len(), 200, "{param}");
        assert!(curve.iter().all(|r| r.curve == "ec-normalised"));
        assert_eq!(curve[0].lambda, 1.0);
        assert!((curve[0].e - 1.0).abs() < 1e-12);
        assert_eq!(curve[199].lambda, 6.0);
    }
    let n2: Vec<&Row> = rows.iter().filter(|r| r.param == "arruda-boyce:n=2").collect();
    let below = n2.iter().position(|r| r.e < 1.0).unwrap();
    let back = n2[below..].iter().find(|r| r.e > 1.0).unwrap();
    assert!(back.lambda < 4.0, "n=2 back above 1 at {}", back.lambda);
    assert_png(&png);
}

/// Fig. 5 through the CLI, with the neo-Hookean film without dead load, whose crossing and
/// Hessian peak are Table 1's closed forms; the default WLC-Gent branches give one crossing each.
#[test]
fn pullin_deadload_curve_marks_crossings_and_peaks() {
    let dir = scratch("cli-fig5");
    let (csv, svg) = (dir.join("nh.csv"), dir.join("nh.svg"));
    ok(&[
        "curve",
        "pullin-deadload",
        "--material",
        "neo-hookean",
        "--dead-load",
        "0",
        "--points",
        "100",
        "--out",
        csv.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
    ]);
    let rows = read_csv(&csv);
    let crossing: Vec<&Row> = rows.iter().filter(|r| r.curve == "crossing").collect();
    assert_eq!(crossing.len(), 1);
    assert_eq!(crossing[0].param, "s=0");
    assert!((crossing[0].e - 2f64.sqrt() / 3f64.powf(2.0 / 3.0)).abs() < 1e-9);
    assert!((crossing[0].lambda - 3f64.powf(1.0 / 6.0)).abs() < 1e-9);
    let hessian: Vec<&Row> = rows.iter().filter(|r| r.curve == "hessian").collect();
    assert_eq!(hessian.len(), 1);
    assert!((hessian[0].lambda - 2f64.cbrt()).abs() < 1e-9);
    assert_eq!(rows.iter().filter(|r| r.curve == "e0").count(), 100);
    assert_eq!(rows.iter().filter(|r| r.curve == "ec").count(), 100);
    // E0 = sqrt(lambda^-2 - lambda^-8) on every sample (4.2 with W' = 1/2, s = 0)
    for r in rows.iter().filter(|r| r.curve == "e0") {
        let exact = (r.lambda.powi(-2) - r.lambda.powi(-8)).sqrt();
        assert!((r.e - exact).abs() < 1e-12, "lambda {}: {} vs {exact}", r.lambda, r.e);
    }
    let svg_text = std::fs::read_to_string(&svg).unwrap();
    assert!(svg_text.starts_with("<svg") && svg_text.trim_end().ends_with("</svg>"));
    assert!(svg_text.contains("crossing E0 = E_c"), "legend missing from the SVG");

    let (csv, png) = (dir.join("fig5.csv"), dir.join("fig5.png"));
    let text = ok(&[
        "curve",
        "pullin-deadload",
        "--points",
        "300",
        "--out",
        csv.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
    ]);
    assert!(text.contains("wlc-gent:b=-5,jm=65"), "{text}");
    let rows = read_csv(&csv);
    for s in ["s=0.5", "s=1", "s=2", "s=3"] {
        let c: Vec<&Row> = rows.iter().filter(|r| r.curve == "crossing" && r.param == s).collect();
        assert_eq!(c.len(), 1, "{s}");
        // the crossing lies on its E0 curve: between the neighbouring samples
        let e0: Vec<&Row> = rows.iter().filter(|r| r.curve == "e0" && r.param == s).collect();
        let k = e0.iter().position(|r| r.lambda > c[0].lambda).unwrap();
        let (a, b) = (e0[k - 1], e0[k]);
        let t = (c[0].lambda - a.lambda) / (b.lambda - a.lambda);
        let interpolated = a.e + t * (b.e - a.e);
        assert!(
            (interpolated - c[0].e).abs() < 1e-2,
            "{s}: {interpolated} vs {}",
            c[0].e
        );
    }
    assert_png(&png);
}

/// SM figure through the CLI: each crossing is at E_c = sqrt(2/3)/lambda1 (lambda2 < lambda1).
#[test]
fn fixed_lambda1_curve_crosses_at_the_closed_form() {
    let dir = scratch("cli-sm");
    let (csv, png) = (dir.join("sm.csv"), dir.join("sm.png"));
    ok(&[
        "curve",
        "pullin-fixed-lambda1",
        "--lambda1",
        "1.5,2,3",
        "--points",
        "150",
        "--out",
        csv.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
    ]);
    let rows = read_csv(&csv);
    assert_eq!(rows.iter().filter(|r| r.curve == "hessian").count(), 0);
    for l1 in [1.5f64, 2.0, 3.0] {
        let param = format!("lambda1={l1}");
        let c: Vec<&Row> = rows
            .iter()
            .filter(|r| r.curve == "crossing" && r.param == param)
            .collect();
        assert_eq!(c.len(), 1, "{param}");
        assert!(c[0].lambda < l1);
        assert!(
            (c[0].e - (2.0f64 / 3.0).sqrt() / l1).abs() < 1e-12,
            "{param}: {}",
            c[0].e
        );
        assert_eq!(rows.iter().filter(|r| r.curve == "ec" && r.param == param).count(), 150);
    }
    assert_png(&png);
}

/// `thinning run NAME` runs a built-in scene from any directory; an unknown name is bad input
/// that lists the built-in scenes.
#[test]
fn run_takes_a_built_in_scene_by_name() {
    let v = json(&[
        "run",
        "creasing-stripes",
        "--set",
        "grid.n=[16,16]",
        "--set",
        "time.t_end=1.0",
        "--json",
        "--quiet",
    ]);
    assert_eq!(v["name"], "creasing-stripes");
    assert_eq!(v["status"], "completed");
    fails(
        2,
        &["run", "no-such-scene"],
        &["no-such-scene", "creasing-spots", "pullin-deadload"],
    );
}

/// `thinning scenes` lists exactly the built-in scenes, in the table's order, each with a
/// description.
#[test]
fn scenes_lists_the_built_in_scenes() {
    let text = ok(&["scenes"]);
    let listed: Vec<(&str, &str)> = text
        .lines()
        .map(|l| l.split_once(' ').unwrap_or((l, "")))
        .map(|(name, description)| (name, description.trim()))
        .collect();
    let names: Vec<&str> = listed.iter().map(|(n, _)| *n).collect();
    let built_in: Vec<&str> = thinning::scene::BUILT_IN.iter().map(|s| s.name).collect();
    assert_eq!(names, built_in, "{text}");
    for (name, description) in &listed {
        assert!(!description.is_empty(), "{name} has no description:\n{text}");
    }
}

/// `thinning scenes show NAME` prints scenarios/NAME.toml exactly, for every built-in scene; an
/// unknown name is bad input naming it and the known scenes.
#[test]
fn scenes_show_prints_the_scene_files() {
    for s in &thinning::scene::BUILT_IN {
        assert_eq!(ok(&["scenes", "show", s.name]), scene_text(s.name), "{}", s.name);
    }
    fails(
        2,
        &["scenes", "show", "no-such-scene"],
        &["no-such-scene", "creasing-spots", "pullin-deadload"],
    );
}

/// The words of a text: runs of letters, digits and hyphens.
fn words(text: &str) -> HashSet<&str> {
    text.split(|c: char| !(c.is_ascii_alphanumeric() || c == '-'))
        .filter(|w| !w.is_empty())
        .collect()
}

/// Every shell gets a script that knows the subcommands, the nested ones too; an unknown shell is
/// bad input.
#[test]
fn completions_know_the_subcommands() {
    for shell in ["bash", "zsh", "fish", "powershell", "elvish"] {
        let script = ok(&["completions", shell]);
        let w = words(&script);
        for sub in ["threshold", "run", "scenes", "curve", "creasing-uniaxial", "manpage"] {
            assert!(w.contains(sub), "{shell}: '{sub}' missing from the script");
        }
    }
    fails(2, &["completions", "ksh"], &["ksh", "bash", "zsh"]);
}

/// `thinning manpage` is a roff page whose first line is the `.TH` line of thinning.
#[test]
fn manpage_is_roff_for_thinning() {
    let page = ok(&["manpage"]);
    let first = page.lines().next().unwrap();
    assert!(first.starts_with(".TH thinning 1"), "first line: {first}");
    assert!(page.contains("\n.SH SYNOPSIS"), "no SYNOPSIS section");
    assert!(page.contains("RAYON_NUM_THREADS"), "the environment is not in the page");
}

/// `thinning manpage --out DIR` writes thinning.1 and a page per subcommand, each titled by its
/// command, and leaves no temporary file behind.
#[test]
fn manpage_out_writes_a_page_per_command() {
    let dir = scratch("cli-manpage").join("man1");
    ok(&["manpage", "--out", dir.to_str().unwrap()]);
    for (file, title) in [
        ("thinning.1", ".TH thinning 1"),
        ("thinning-run.1", ".TH thinning-run 1"),
        (
            "thinning-curve-pullin-deadload.1",
            ".TH thinning-curve-pullin-deadload 1",
        ),
    ] {
        let page = std::fs::read_to_string(dir.join(file)).unwrap();
        assert!(page.starts_with(title), "{file}: {}", page.lines().next().unwrap());
    }
    for entry in std::fs::read_dir(&dir).unwrap() {
        let name = entry.unwrap().file_name().into_string().unwrap();
        assert!(
            name.starts_with("thinning") && name.ends_with(".1"),
            "stray file {name}"
        );
    }
}

/// Run the binary in `dir` (not the repository), capturing its output.
fn thinning_in(dir: &Path, args: &[&str]) -> Output {
    assert_cmd::cargo::cargo_bin_cmd!("thinning")
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

/// `curve ... --out -` writes the CSV, and nothing else, to stdout (the summary to stderr) and
/// creates no file named `-`.
#[test]
fn curve_out_dash_writes_the_csv_to_stdout() {
    let dir = scratch("cli-out-dash");
    let args = [
        "curve",
        "pullin-deadload",
        "--material",
        "neo-hookean",
        "--dead-load",
        "0",
        "--points",
        "50",
    ];
    let out = thinning_in(&dir, &[&args[..], &["--out", "-"]].concat());
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8(out.stdout).unwrap();
    let rows = parse_csv(&stdout);
    // 50 E0 samples, 50 E_c samples, a crossing and a Hessian peak
    assert_eq!(rows.len(), 102, "{stdout}");
    assert_eq!(rows.iter().filter(|r| r.curve == "e0").count(), 50);
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert!(stderr.contains("crossing E0 = E_c"), "no summary on stderr: {stderr}");
    assert!(stderr.contains("wrote 102 rows to stdout"), "{stderr}");
    assert!(!dir.join("-").exists(), "a file named '-' was created");
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
    // the same rows as a file
    let csv = dir.join("nh.csv");
    ok(&[&args[..], &["--out", csv.to_str().unwrap()]].concat());
    assert_eq!(std::fs::read_to_string(&csv).unwrap(), stdout);
}

/// `map` (both films) and `landscape` with `--out -` write the CSV, and nothing else, to stdout
/// (the summary to stderr), the same bytes as `--out FILE`, and create no file named `-`.
#[test]
fn map_and_landscape_out_dash_write_the_csv_to_stdout() {
    for (k, args) in crate::common::CSV_COMMANDS.iter().enumerate() {
        let dir = scratch(&format!("cli-out-dash-{k}"));
        let out = thinning_in(&dir, &[args, &["--out", "-"][..]].concat());
        assert!(
            out.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let stdout = String::from_utf8(out.stdout).unwrap();
        let rows = stdout.lines().count() - 1;
        let stderr = String::from_utf8(out.stderr).unwrap();
        assert!(
            stderr.contains(&format!("wrote {rows} rows to stdout")),
            "{args:?}: {stderr}"
        );
        assert!(
            rows > 0 && stderr.lines().count() > 1,
            "{args:?}: no summary on stderr: {stderr}"
        );
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0, "{args:?} wrote a file");
        let csv = dir.join("out.csv");
        let report = ok(&[args, &["--out", csv.to_str().unwrap()][..]].concat());
        assert_eq!(std::fs::read_to_string(&csv).unwrap(), stdout, "{args:?}");
        // the summary is the same, but for where the rows went
        let to_file = format!("wrote {rows} rows to {}", csv.display());
        assert_eq!(
            report.replace(&to_file, &format!("wrote {rows} rows to stdout")),
            stderr,
            "{args:?}"
        );
    }
}

/// `curve ... --json` holds the figure's curves and markers with the CSV's values, bit for bit;
/// `--json` with `--out -` is bad input (both would go to stdout).
#[test]
fn curve_json_matches_the_csv() {
    let dir = scratch("cli-curve-json");
    let csv = dir.join("sm.csv");
    let out = thinning_in(
        &dir,
        &[
            "curve",
            "pullin-fixed-lambda1",
            "--lambda1",
            "1.5,2",
            "--points",
            "40",
            "--out",
            csv.to_str().unwrap(),
            "--json",
        ],
    );
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["x_name"], "lambda2");
    let mut from_json = Vec::new();
    for c in v["curves"].as_array().unwrap() {
        for p in c["points"].as_array().unwrap() {
            from_json.push((
                c["kind"].as_str().unwrap().to_string(),
                c["param"].as_str().unwrap().to_string(),
                p[0].as_f64().unwrap(),
                p[1].as_f64().unwrap(),
            ));
        }
    }
    for m in v["markers"].as_array().unwrap() {
        from_json.push((
            m["kind"].as_str().unwrap().to_string(),
            m["param"].as_str().unwrap().to_string(),
            num(m, "lambda"),
            num(m, "e"),
        ));
    }
    let from_csv: Vec<(String, String, f64, f64)> = read_csv(&csv)
        .into_iter()
        .map(|r| (r.curve, r.param, r.lambda, r.e))
        .collect();
    // 2 branches x (E0 + E_c) x 40 samples, and one crossing each
    assert_eq!(from_csv.len(), 2 * 2 * 40 + 2);
    assert_eq!(from_json, from_csv);
    fails(
        2,
        &["curve", "pullin-deadload", "--out", "-", "--json"],
        &["--out -", "--json"],
    );
}

/// The top-level `--help` documents the rule for outputs that exist, the exit codes and
/// RAYON_NUM_THREADS.
#[test]
fn help_documents_exit_codes_and_threads() {
    let help = ok(&["--help"]);
    for needle in [
        "RAYON_NUM_THREADS",
        "Outputs:",
        "with --overwrite it is replaced whole",
        "Exit codes",
        "0  success",
        "1  runtime failure",
        "2  bad input",
        "E = sqrt(eps/mu) V/h",
    ] {
        assert!(help.contains(needle), "'{needle}' missing from --help:\n{help}");
    }
}

/// A reader that stops early (`thinning ... --out - | head`) is not a failure: exit 0, nothing
/// on stderr about it. The CSV (6 x 20000 rows) is far larger than a pipe's buffer.
#[test]
fn a_closed_stdout_is_not_an_error() {
    use std::process::{Command, Stdio};
    let mut child = Command::new(env!("CARGO_BIN_EXE_thinning"))
        .args(["curve", "creasing-uniaxial", "--points", "20000", "--out", "-"])
        .current_dir(scratch("cli-closed-stdout"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert_eq!(out.status.code(), Some(0), "stderr: {stderr}");
    assert!(!stderr.contains("error"), "{stderr}");
}

/// Run in `dir`; expect exit 2 and one line on stderr containing every one of `needles`.
fn refused_in<S: AsRef<str> + std::fmt::Debug>(dir: &Path, args: &[S], needles: &[&str]) {
    let args: Vec<&str> = args.iter().map(AsRef::as_ref).collect();
    let out = thinning_in(dir, &args);
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(out.status.code(), Some(2), "{args:?}: stderr {err}");
    assert_eq!(err.lines().count(), 1, "{args:?}: not one line: {err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: '{n}' missing from: {err}");
    }
}

/// A short run (a minute of simulated time if a refusal failed to happen).
const QUICK: [&str; 5] = ["--quiet", "--set", "grid.n=[16,16]", "--set", "time.t_end=60.0"];

/// Two outputs of one command that are one file are exit 2 before the run,
/// whatever the spelling (relative, absolute, `./x`, `a/../x`, a symlink, a scene key), naming
/// both flags or keys and the path; nothing is created.
#[test]
fn two_outputs_that_are_one_file_are_refused() {
    let dir = scratch("cli-same-output");
    let abs = dir.join("x");
    let abs_s = abs.to_str().unwrap();
    let run = |extra: &[&str]| -> Vec<String> {
        ["run"]
            .iter()
            .chain(&QUICK)
            .chain(extra)
            .map(|a| a.to_string())
            .collect()
    };
    refused_in(
        &dir,
        &run(&["--mcap", "x", "--summary", "x"]),
        &["--mcap", "--summary", "'x'"],
    );
    refused_in(
        &dir,
        &run(&["--mcap", "x", "--summary", abs_s]),
        &["--mcap", "--summary", abs_s],
    );
    refused_in(
        &dir,
        &run(&["--mcap", "./x", "--summary", "x"]),
        &["--mcap", "--summary"],
    );
    refused_in(
        &dir,
        &run(&["--mcap", "sub/../x", "--summary", "x"]),
        &["--mcap", "--summary"],
    );
    // through scene keys, alone or beside a flag
    refused_in(
        &dir,
        &run(&["--set", "output.mcap=\"x\"", "--set", "output.summary=\"./x\""]),
        &["output.mcap", "output.summary", "'x'"],
    );
    refused_in(
        &dir,
        &run(&["--set", "output.mcap=\"x\"", "--summary", abs_s]),
        &["output.mcap", "--summary"],
    );
    assert!(names_in(&dir).is_empty(), "created {:?}", names_in(&dir));
    // a symlink to a file not there yet, and to one that is (kept, even with --overwrite)
    std::os::unix::fs::symlink("x", dir.join("link")).unwrap();
    refused_in(
        &dir,
        &run(&["--mcap", "link", "--summary", "x"]),
        &["--mcap", "--summary", "link"],
    );
    std::fs::write(&abs, "keep").unwrap();
    refused_in(
        &dir,
        &run(&["--mcap", abs_s, "--summary", "link", "--overwrite"]),
        &["--mcap", "--summary", "link"],
    );
    assert_eq!(std::fs::read_to_string(&abs).unwrap(), "keep");
    assert_eq!(names_in(&dir), ["link", "x"]);
    // curve's CSV and plot
    refused_in(
        &dir,
        &["curve", "pullin-deadload", "--out", "f.png", "--plot", "./f.png"],
        &["--out", "--plot", "f.png"],
    );
    assert_eq!(names_in(&dir), ["link", "x"]);
}

/// An output of `run` that cannot be written is exit 2 before the run, naming
/// the flag and the path; the check creates no file and truncates none, and a run refused later
/// (an existing recording) leaves no empty summary behind.
#[test]
fn unwritable_outputs_are_refused_before_the_run_and_no_empty_summary_is_left() {
    let dir = scratch("cli-unwritable");
    let long = ["run", "--quiet", "--set", "grid.n=[16,16]", "--set", "time.t_end=1e4"];
    let run = |extra: &[&str]| -> Vec<String> { long.iter().chain(extra).map(|a| a.to_string()).collect() };
    let started = std::time::Instant::now();
    refused_in(
        &dir,
        &run(&["--summary", "/proc/version"]),
        &["--summary", "/proc/version"],
    );
    std::fs::write(dir.join("file"), "not a directory").unwrap();
    refused_in(&dir, &run(&["--summary", "file/s.json"]), &["--summary", "file/s.json"]);
    refused_in(&dir, &run(&["--mcap", "file/r.mcap"]), &["--mcap", "file/r.mcap"]);
    refused_in(&dir, &run(&["--summary", "."]), &["--summary", "directory"]);
    assert!(started.elapsed().as_secs_f64() < 20.0, "a run started before the error");
    assert_eq!(names_in(&dir), ["file"]);
    // the recording exists, or the summary: refused, and neither summary is touched or created
    std::fs::write(dir.join("r.mcap"), "keep").unwrap();
    std::fs::write(dir.join("old.json"), "keep").unwrap();
    refused_in(
        &dir,
        &run(&["--mcap", "r.mcap", "--summary", "s.json"]),
        &["--mcap", "r.mcap", "exists"],
    );
    refused_in(
        &dir,
        &run(&["--mcap", "r.mcap", "--summary", "old.json"]),
        &["--summary", "old.json", "exists", "--overwrite"],
    );
    assert_eq!(std::fs::read_to_string(dir.join("old.json")).unwrap(), "keep");
    assert_eq!(names_in(&dir), ["file", "old.json", "r.mcap"]);
    // a run that may write it writes the whole summary
    let out = thinning_in(
        &dir,
        &[
            "run",
            "--quiet",
            "--set",
            "grid.n=[16,16]",
            "--set",
            "time.t_end=1.0",
            "--summary",
            "new/s.json",
        ],
    );
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("new/s.json")).unwrap()).unwrap();
    assert_eq!(v["status"], "completed");
    assert_eq!(names_in(&dir.join("new")), ["s.json"]);
}

#[test]
fn a_scene_path_that_is_no_regular_file_is_named_for_what_it_is() {
    fails(2, &["run", "/tmp"], &["scene '/tmp' is a directory, not a scene file"]);
    fails(
        2,
        &["run", "/dev/zero"],
        &["scene '/dev/zero' is not a regular file (a character device)"],
    );
    fails(2, &["run", "no/such.toml"], &["scene 'no/such.toml': no such file"]);
}

#[test]
fn an_output_under_a_regular_file_names_that_file_as_no_directory() {
    let dir = scratch("cli-not-a-directory");
    let file = dir.join("somefile");
    std::fs::write(&file, "a file").unwrap();
    let under = |name: &str| file.join(name).to_str().unwrap().to_string();
    let not_a_dir = format!("'{}' is not a directory", file.display());
    let run = ["run", "--quiet", "--set", "grid.n=[8,8]", "--set", "time.t_end=0.5"];
    for (flag, name) in [
        ("--summary", "x.json"),
        ("--mcap", "x.mcap"),
        ("--summary", "deeper/x.json"),
    ] {
        let args: Vec<String> = run
            .iter()
            .map(|a| a.to_string())
            .chain([flag.to_string(), under(name)])
            .collect();
        fails(2, &args, &[flag, &not_a_dir]);
    }
    let rec = dir.join("r.mcap");
    let rec = rec.to_str().unwrap();
    ok(&[&run[..], &["--mcap", rec]].concat());
    // refused before or while writing: the message is what this checks
    let refused = |args: &[&str]| {
        let out = thinning(args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success() && err.contains(&not_a_dir), "{args:?}: {err}");
    };
    refused(&["render", rec, "--out", &under("x.gif")]);
    refused(&["render", rec, "--out", &under("f/%04d.png")]);
    refused(&["layout", rec, "--out", &under("l.json")]);
    refused(&["export", rec, "--format", "npz", "--out", &under("x.npz")]);
    refused(&["export", rec, "--format", "vti", "--out", &under("vti")]);
    refused(&["manpage", "--out", &under("man")]);
}

#[test]
fn a_voltage_that_overflows_is_an_error_naming_the_flags() {
    let args = |h: &str| {
        let base = [
            "threshold",
            "--film",
            "constrained",
            "--stretch",
            "1,1",
            "--mu",
            "1e300MPa",
            "--eps-r",
            "3",
        ];
        let mut v: Vec<String> = base.iter().map(|a| a.to_string()).collect();
        v.extend(["--thickness".to_string(), h.to_string()]);
        v
    };
    for json in [false, true] {
        let mut a = args("1e300m");
        if json {
            a.push("--json".to_string());
        }
        fails(
            2,
            &a,
            &[
                "V_c = inf V is not a finite, non-zero voltage",
                "--mu 1e306 Pa, --eps-r 3 and --thickness 1e300 m",
            ],
        );
    }
    // mu and h that cancel give a voltage: no intermediate overflow, and no 300-digit numbers
    let out = ok(&args("1e-300m"));
    assert!(
        out.contains("V_c = 1.5842e-145 kV (mu = 1e303 kPa, eps_r = 3, h = 1e-297 mm)"),
        "{out}"
    );
}

#[test]
fn a_material_that_locks_before_the_first_step_says_so() {
    fails(
        2,
        &["threshold", "--film", "unconstrained", "--material", "gent:jm=1e-9", "--closure", "equibiaxial"],
        &[
            "--material gent:jm=1e-9 --closure equibiaxial",
            "no crossing of E0 with the E_c curve can be found: the material's domain ends between lambda = 1 and 1.001",
            "(needs I - 3 < 1e-9)",
        ],
    );
}
