//! The paper's figures and maps in kV and kPa (`curve ... --mu --eps-r --thickness`, `map ...`):
//! each voltage is `threshold`'s for the same film and load, each number the dimensionless run's
//! times the scale computed here by hand, and the CSV columns say their units.

use serde_json::Value;

use crate::common::{equibiaxial, fails, json, ok, scratch};

/// The film of every test: mu = 20.5 kPa, eps_r = 4.7, h = 0.5 mm.
const SCALE: [&str; 6] = ["--mu", "20.5kPa", "--eps-r", "4.7", "--thickness", "0.5mm"];
/// mu in kPa: a dimensionless load s is the nominal stress 20.5 s kPa.
const MU_KPA: f64 = 20.5;

/// kV per unit field, by hand: h sqrt(mu / (eps_r eps0)) / 1000, eps0 = 8.8541878128e-12 F/m.
fn kv_per_e() -> f64 {
    0.5e-3 * (20.5e3_f64 / (4.7 * 8.8541878128e-12)).sqrt() / 1e3
}

/// `a` equals `b` to `rel` relative (exactly where `b` is 0).
fn assert_close(a: f64, b: f64, rel: f64, what: &str) {
    assert!(
        (a - b).abs() <= rel * b.abs(),
        "{what}: {a} against {b} (relative {:e})",
        (a - b).abs() / b.abs()
    );
}

/// `args` with the film's scale appended.
fn scaled(args: &[&str]) -> Vec<String> {
    args.iter().chain(SCALE.iter()).map(|a| a.to_string()).collect()
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// The scaled figure is the dimensionless one, fields times [`kv_per_e`] and each branch's
/// parameter mapped by `param`; its `units` name the columns `param_column` and `voltage_kv`.
fn assert_scaled_figure(plain: &Value, kv: &Value, param: impl Fn(&str) -> String, param_column: &str) {
    let k = kv_per_e();
    assert_eq!(kv["units"]["value"], "voltage_kv");
    assert_eq!(kv["units"]["param"], param_column);
    assert_eq!(plain.get("units"), None, "a dimensionless figure has no units");
    assert_eq!(kv["y_label"], "voltage V (kV)");
    assert_eq!(kv["x_range"], plain["x_range"]);
    assert_close(num(&kv["y_range"][1]), num(&plain["y_range"][1]) * k, 1e-9, "y range");
    let (pc, kc) = (plain["curves"].as_array().unwrap(), kv["curves"].as_array().unwrap());
    assert_eq!(pc.len(), kc.len());
    for (p, c) in pc.iter().zip(kc) {
        assert_eq!(c["kind"], p["kind"]);
        assert_eq!(c["param"], param(p["param"].as_str().unwrap()).as_str());
        let (pp, cp) = (p["points"].as_array().unwrap(), c["points"].as_array().unwrap());
        assert_eq!(pp.len(), cp.len());
        for (a, b) in pp.iter().zip(cp) {
            assert_eq!(b[0], a[0], "the stretches are the same");
            assert_close(num(&b[1]), num(&a[1]) * k, 1e-9, "curve point");
        }
    }
    let (pm, km) = (plain["markers"].as_array().unwrap(), kv["markers"].as_array().unwrap());
    assert_eq!(pm.len(), km.len());
    assert!(!km.is_empty());
    for (a, b) in pm.iter().zip(km) {
        assert_eq!(b["kind"], a["kind"]);
        assert_eq!(b["lambda"], a["lambda"]);
        assert_eq!(b["param"], param(a["param"].as_str().unwrap()).as_str());
        assert_close(num(&b["e"]), num(&a["e"]) * k, 1e-9, "marker");
    }
}

/// A dead load's parameter `s=X` in kPa: 20.5 X, as a number.
fn load_in_kpa(param: &str) -> String {
    match param.strip_prefix("s=") {
        Some(s) => (s.parse::<f64>().unwrap() * MU_KPA).to_string(),
        None => param.to_string(),
    }
}

/// A marker's voltage against `threshold --json` of its branch: V_c for a crossing, V_hessian
/// for a Hessian peak.
fn assert_threshold_voltage(marker: &Value, threshold: &Value) {
    let key = match marker["kind"].as_str().unwrap() {
        "crossing" => "v_c_kv",
        "hessian" => "v_hessian_kv",
        other => panic!("marker kind {other}"),
    };
    assert_close(num(&marker["e"]), num(&threshold[key]), 1e-9, key);
}

const DEAD_LOADS: [f64; 4] = [0.5, 1.0, 2.0, 3.0];
const FIG5: [&str; 6] = [
    "curve",
    "pullin-deadload",
    "--material",
    "wlc-gent:b=-5,jm=65",
    "--dead-load",
    "0.5,1,2,3",
];

#[test]
fn dead_load_figure_markers_are_the_threshold_voltages_of_their_loads() {
    let fig = json(&scaled(&[&FIG5[..], &["--json", "--points", "40"]].concat()));
    let markers = fig["markers"].as_array().unwrap();
    assert_eq!(markers.len(), 6, "four crossings and two Hessian peaks");
    for m in markers {
        let kpa: f64 = m["param"].as_str().unwrap().parse().unwrap();
        let s = *DEAD_LOADS
            .iter()
            .find(|&&s| (s * MU_KPA - kpa).abs() < 1e-12 * kpa)
            .unwrap_or_else(|| panic!("{kpa} kPa is none of the loads"));
        let load = s.to_string();
        let args = ["--material", "wlc-gent:b=-5,jm=65", "--dead-load", &load, "--json"];
        let threshold = json(&scaled(&equibiaxial("threshold", &args)));
        assert_threshold_voltage(m, &threshold);
    }
}

#[test]
fn dead_load_figure_in_kilovolts_is_the_dimensionless_one_scaled() {
    let args = [&FIG5[..], &["--json", "--points", "60"]].concat();
    let plain = json(&args);
    let kv = json(&scaled(&args));
    assert_scaled_figure(&plain, &kv, load_in_kpa, "dead_load_kpa");
    assert_close(num(&kv["units"]["kpa_per_s"]), MU_KPA, 1e-15, "kPa per unit load");
    assert_close(num(&kv["units"]["kv_per_e"]), kv_per_e(), 1e-12, "kV per unit field");
    let legend = kv["curves"][0]["legend"].as_str().unwrap();
    assert_eq!(legend, "E0, S = 10.25 kPa");
}

#[test]
fn fixed_lambda1_figure_in_kilovolts_is_the_threshold_and_the_dimensionless_one_scaled() {
    let args = [
        "curve",
        "pullin-fixed-lambda1",
        "--material",
        "gent:jm=97.2",
        "--lambda1",
        "1.5,2,3",
        "--traction",
        "0.5",
        "--json",
        "--points",
        "60",
    ];
    let plain = json(&args);
    let kv = json(&scaled(&args));
    assert_scaled_figure(&plain, &kv, str::to_string, "param");
    let title = kv["title"].as_str().unwrap();
    assert!(title.contains("traction S2 = 10.25 kPa"), "{title}");
    for m in kv["markers"].as_array().unwrap() {
        let lambda1 = m["param"].as_str().unwrap().strip_prefix("lambda1=").unwrap();
        let threshold = json(&scaled(&[
            "threshold",
            "--film",
            "unconstrained",
            "--closure",
            "fixed-lambda1",
            "--material",
            "gent:jm=97.2",
            "--lambda1",
            lambda1,
            "--traction",
            "0.5",
            "--json",
        ]));
        assert_threshold_voltage(m, &threshold);
    }
}

#[test]
fn figure_csv_headers_name_their_units() {
    let first = |args: Vec<String>| ok(&args).lines().next().unwrap().to_string();
    let to_stdout = [&FIG5[..], &["--out", "-", "--points", "5"]].concat();
    assert_eq!(first(scaled(&to_stdout)), "curve,dead_load_kpa,lambda,voltage_kv");
    let plain: Vec<String> = to_stdout.iter().map(|a| a.to_string()).collect();
    assert_eq!(first(plain), "curve,param,lambda,e");
    let fixed = ["curve", "pullin-fixed-lambda1", "--out", "-", "--points", "5"];
    assert_eq!(first(scaled(&fixed)), "curve,param,lambda,voltage_kv");
    // the first dead load's first row: s = 0.5 is 10.25 kPa, at its unloaded stretch V = 0
    let csv = ok(&scaled(&to_stdout));
    let row: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
    assert_eq!((row[0], row[1], row[3]), ("e0", "10.25", "0"));
}

/// The rows of the CSV file `path` after its header, and the header.
fn csv_rows(path: &std::path::Path) -> (String, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().to_string();
    let rows = lines.map(|l| l.split(',').map(str::to_string).collect()).collect();
    (header, rows)
}

/// A CSV cell as a number; `None` for an empty cell.
fn cell(c: &str) -> Option<f64> {
    (!c.is_empty()).then(|| c.parse().unwrap())
}

#[test]
fn constrained_map_in_kilovolts_is_the_threshold_and_the_dimensionless_map_scaled() {
    let dir = scratch("figures-kv-constrained-map");
    let (plain_csv, kv_csv, svg) = (dir.join("e.csv"), dir.join("kv.csv"), dir.join("kv.svg"));
    let args = |out: &std::path::Path| {
        let mut a: Vec<String> = ["map", "--film", "constrained", "--lambda1", "1..2", "--lambda2", "1..2"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        a.extend(["--points", "5", "--out"].map(String::from));
        a.push(out.display().to_string());
        a
    };
    ok(&args(&plain_csv));
    let mut with_plot = args(&kv_csv);
    with_plot.extend(["--plot".to_string(), svg.display().to_string()]);
    let summary = ok(&scaled(&with_plot.iter().map(String::as_str).collect::<Vec<_>>()));
    assert!(
        summary.contains("lowest V_c = ") && summary.contains(" kV at lambda1"),
        "{summary}"
    );
    let (plain_header, plain) = csv_rows(&plain_csv);
    let (header, kv) = csv_rows(&kv_csv);
    assert_eq!(plain_header, "lambda1,lambda2,e_c,direction");
    assert_eq!(header, "lambda1,lambda2,v_c_kv,direction");
    assert_eq!(kv.len(), 25);
    for (a, b) in plain.iter().zip(&kv) {
        assert_eq!((&b[0], &b[1], &b[3]), (&a[0], &a[1], &a[3]));
        let (e, v) = (cell(&a[2]).unwrap(), cell(&b[2]).unwrap());
        assert_close(v, e * kv_per_e(), 1e-9, "V_c");
    }
    // lambda1 = 1.5, lambda2 = 1.25: index j * 5 + i = 1 * 5 + 2
    let row = &kv[7];
    assert_eq!((row[0].as_str(), row[1].as_str()), ("1.5", "1.25"));
    let threshold = json(&scaled(&[
        "threshold",
        "--film",
        "constrained",
        "--stretch",
        "1.5,1.25",
        "--json",
    ]));
    assert_close(cell(&row[2]).unwrap(), num(&threshold["v_c_kv"]), 1e-9, "V_c");
    let plot = std::fs::read_to_string(&svg).unwrap();
    assert!(plot.contains("V_c (kV)"), "the colour bar names kV");
}

#[test]
fn failure_map_in_kilopascals_and_kilovolts_is_the_threshold_and_the_dimensionless_map_scaled() {
    let dir = scratch("figures-kv-failure-map");
    let (plain_csv, kv_csv, svg) = (dir.join("e.csv"), dir.join("kv.csv"), dir.join("kv.svg"));
    let args = |out: &std::path::Path| -> Vec<String> {
        let base = "map --film unconstrained --closure equibiaxial --dead-load 0..2 --material gent:jm=20..200";
        let mut a: Vec<String> = base.split(' ').map(String::from).collect();
        a.extend(["--points", "5", "--out"].map(String::from));
        a.push(out.display().to_string());
        a
    };
    ok(&args(&plain_csv));
    let mut with_plot = args(&kv_csv);
    with_plot.extend(["--plot".to_string(), svg.display().to_string()]);
    ok(&scaled(&with_plot.iter().map(String::as_str).collect::<Vec<_>>()));
    let (plain_header, plain) = csv_rows(&plain_csv);
    let (header, kv) = csv_rows(&kv_csv);
    assert_eq!(plain_header, "dead_load,jm,e_failure,mechanism,e_c,e_hessian");
    assert_eq!(header, "dead_load_kpa,jm,v_failure_kv,mechanism,v_c_kv,v_hessian_kv");
    assert_eq!(kv.len(), 25);
    let mut compared = 0;
    for (a, b) in plain.iter().zip(&kv) {
        assert_eq!((&b[1], &b[3]), (&a[1], &a[3]), "parameter and mechanism");
        assert_close(cell(&b[0]).unwrap(), cell(&a[0]).unwrap() * MU_KPA, 1e-12, "dead load");
        for k in [2, 4, 5] {
            match (cell(&a[k]), cell(&b[k])) {
                (Some(e), Some(v)) => {
                    assert_close(v, e * kv_per_e(), 1e-9, &header);
                    compared += 1;
                }
                (None, None) => {}
                other => panic!("column {k}: {other:?}"),
            }
        }
    }
    assert!(compared > 40, "{compared} fields compared");
    // dead load s = 1 (20.5 kPa), jm = 110: row 2 * 5 + 2
    let row = &kv[12];
    assert_eq!((row[0].as_str(), row[1].as_str()), ("20.5", "110"));
    let threshold = json(&scaled(&[
        "threshold",
        "--film",
        "unconstrained",
        "--closure",
        "equibiaxial",
        "--material",
        "gent:jm=110",
        "--dead-load",
        "1",
        "--json",
    ]));
    assert_close(cell(&row[4]).unwrap(), num(&threshold["v_c_kv"]), 1e-9, "V_c");
    let plot = std::fs::read_to_string(&svg).unwrap();
    assert!(plot.contains("dead load S (kPa)") && plot.contains("V at failure (kV)"));
}

#[test]
fn some_of_the_three_scale_flags_are_refused_naming_the_missing_ones() {
    let missing = "go together for dimensional output: missing";
    fails(
        2,
        &["curve", "pullin-deadload", "--json", "--mu", "20.5kPa"],
        &[missing, "--eps-r, --thickness"],
    );
    fails(
        2,
        &["curve", "pullin-fixed-lambda1", "--json", "--thickness", "0.5mm"],
        &[missing, "--mu, --eps-r"],
    );
    let dir = scratch("figures-kv-partial");
    let out = dir.join("map.csv").display().to_string();
    fails(
        2,
        &[
            "map",
            "--film",
            "constrained",
            "--lambda1",
            "1..2",
            "--lambda2",
            "1..2",
            "--out",
            &out,
            "--eps-r",
            "4.7",
        ],
        &[missing, "--mu, --thickness"],
    );
    assert!(!dir.join("map.csv").exists(), "nothing written");
    fails(
        2,
        &["curve", "creasing-uniaxial", "--json", "--mu", "20.5kPa"],
        &["unexpected argument '--mu'"],
    );
}
