//! Results in physical units past a single run: a sweep's axis of unit strings and the physical
//! columns of its results.csv (each the conversion, computed here, of the run's dimensionless
//! values), its phase map over axes in kPa and s, `thinning converge`'s rows in kV, and the npz
//! and vti exports' arrays in kV and s; without units every one of them as before.

use std::path::{Path, PathBuf};

use serde_json::Value;

use crate::common::{fails, json, ok, scratch, thinning};
use crate::export::{array, f64s, npz_entries};

/// Vacuum permittivity, F/m (CODATA 2018).
const EPS0: f64 = 8.8541878128e-12;
/// The scene's units: mu (Pa), h (m), eps_r, eta/mu (s).
const MU: f64 = 40e3;
const H: f64 = 1e-3;
const EPS_R: f64 = 4.7;
const TAU: f64 = 0.5;

/// A free neo-Hookean film in physical units under a dead load of 40 kPa (s = 1), ramped from
/// 3 kV to 12 kV in 10 s on a 16 x 16 grid over 2 x 2 mm: it snaps through near 11 kV.
const SCENE: &str = r#"name = "free-units"

[units]
mu = "40 kPa"
thickness = "1 mm"
eps_r = 4.7
relaxation_time = "0.5 s"

[film]
kind = "unconstrained"
material = "neo-hookean"
closure = "equibiaxial"
dead_load = "40 kPa"
beta = 1e-3

[grid]
n = [16, 16]
length = ["2 mm", "2 mm"]

[initial]
noise = 1e-4
seed = 4

[voltage]
points = [["0 s", "3 kV"], ["10 s", "12 kV"]]

[time]
scheme = "euler"
dt = "0.01 s"
t_end = "10 s"

[output]
every = "0.1 s"
"#;

/// The field of E = 1 in V/m: sqrt(mu / (eps_r eps0)).
fn field_scale() -> f64 {
    (MU / (EPS_R * EPS0)).sqrt()
}

/// The voltage of the field `e` in kV: E h sqrt(mu / (eps_r eps0)) / 1e3.
fn kv(e: f64) -> f64 {
    e * H * field_scale() / 1e3
}

/// [`SCENE`] in the model's numbers, converted here: no `[units]`, plain numbers only.
fn twin() -> String {
    let e = |volts: f64| volts / (H * field_scale());
    SCENE
        .replace(
            "[units]\nmu = \"40 kPa\"\nthickness = \"1 mm\"\neps_r = 4.7\nrelaxation_time = \"0.5 s\"\n\n",
            "",
        )
        .replace("\"40 kPa\"", "1.0")
        .replace("[\"2 mm\", \"2 mm\"]", "[2.0, 2.0]")
        .replace(
            "[[\"0 s\", \"3 kV\"], [\"10 s\", \"12 kV\"]]",
            &format!("[[0.0, {:?}], [20.0, {:?}]]", e(3e3), e(12e3)),
        )
        .replace("\"0.01 s\"", "0.02")
        .replace("\"10 s\"", "20.0")
        .replace("\"0.1 s\"", "0.2")
}

/// `a` and `b` within `tol` of `b`, relative.
fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * b.abs()
}

/// `dir`/scene.toml of `scene` and `dir`/sweep.toml over it with `axes` (TOML `[[axis]]` tables).
fn sweep_files(dir: &Path, scene: &str, axes: &str) -> PathBuf {
    std::fs::write(dir.join("scene.toml"), scene).unwrap();
    let sweep = dir.join("sweep.toml");
    std::fs::write(&sweep, format!("scene = \"scene.toml\"\n{axes}")).unwrap();
    sweep
}

/// Run the sweep `sweep` into `dir`/out; the table: its header and rows, each a map of column to cell.
fn run_sweep(dir: &Path, sweep: &Path) -> (String, Vec<std::collections::HashMap<String, String>>) {
    let out = dir.join("out");
    ok(&["sweep", sweep.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let text = std::fs::read_to_string(out.join("results.csv")).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().to_string();
    let names: Vec<&str> = header.split(',').collect();
    let rows = lines
        .map(|l| {
            names
                .iter()
                .map(|n| n.to_string())
                .zip(l.split(',').map(str::to_string))
                .collect()
        })
        .collect();
    (header, rows)
}

/// A cell as a number, `None` when empty.
fn cell(row: &std::collections::HashMap<String, String>, column: &str) -> Option<f64> {
    let text = &row[column];
    (!text.is_empty()).then(|| text.parse().unwrap())
}

/// The summary in run `index`'s file of the sweep in `dir`/out.
fn run_summary(dir: &Path, index: usize) -> Value {
    let text = std::fs::read_to_string(dir.join(format!("out/runs/{index:05}.json"))).unwrap();
    serde_json::from_str::<Value>(&text).unwrap()["summary"].clone()
}

/// Each physical column of `row` is the conversion of its run's dimensionless value (from the
/// table, or the run's summary for the times and the final field), with the relaxation time `tau`.
fn assert_physical_columns(row: &std::collections::HashMap<String, String>, summary: &Value, tau: f64) {
    let e_final = summary["e_final"].as_f64();
    let (t_failure, t_final, t_onset) = (
        summary["t_failure"].as_f64(),
        summary["t_final"].as_f64(),
        summary["t_onset"].as_f64(),
    );
    let expected = [
        ("v_c_kv", cell(row, "e_c").map(kv)),
        ("e_c_mv_per_m", cell(row, "e_c").map(|e| e * field_scale() / 1e6)),
        ("v_onset_kv", cell(row, "e_onset").map(kv)),
        ("t_onset_s", t_onset.map(|t| t * tau)),
        ("v_failure_kv", cell(row, "e_failure").map(kv)),
        ("t_failure_s", t_failure.map(|t| t * tau)),
        ("v_final_kv", e_final.map(kv)),
        ("t_final_s", t_final.map(|t| t * tau)),
    ];
    for (column, want) in expected {
        match (cell(row, column), want) {
            (Some(got), Some(want)) => assert!(close(got, want, 1e-12), "{column}: {got} vs {want}"),
            (got, want) => assert_eq!(got, want, "{column}"),
        }
    }
}

#[test]
fn a_sweep_over_a_dead_load_in_kpa_writes_physical_columns_that_convert_its_own() {
    let dir = scratch("units-sweep-kpa");
    let sweep = sweep_files(
        &dir,
        SCENE,
        "[[axis]]\nkey = \"film.dead_load\"\nvalues = [\"40 kPa\", \"60 kPa\"]\n",
    );
    let (header, rows) = run_sweep(&dir, &sweep);
    assert!(
        header.ends_with(
            ",wall_seconds,v_c_kv,e_c_mv_per_m,v_onset_kv,t_onset_s,v_failure_kv,t_failure_s,v_final_kv,t_final_s"
        ),
        "{header}"
    );
    assert_eq!(rows.len(), 2);
    for (index, row) in rows.iter().enumerate() {
        assert_eq!(row["mechanism"], "snap-through", "run {index}");
        assert_physical_columns(row, &run_summary(&dir, index), TAU);
    }
    // 40 kPa and 60 kPa are dead loads s = 1 and 1.5 (of mu = 40 kPa): the runs of those numbers
    let scene = dir.join("scene.toml");
    for (row, s) in rows.iter().zip(["1.0", "1.5"]) {
        let alone = json(&[
            "run",
            scene.to_str().unwrap(),
            "--set",
            &format!("film.dead_load={s}"),
            "--json",
        ]);
        let want = alone["e_failure"].as_f64().unwrap();
        let got = cell(row, "e_failure").unwrap();
        assert!(close(got, want, 1e-12), "s = {s}: {got} vs {want}");
    }
    // the dimensionless twin fails at the same field
    let twin_dir = scratch("units-sweep-twin");
    let twin_sweep = sweep_files(
        &twin_dir,
        &twin(),
        "[[axis]]\nkey = \"film.dead_load\"\nvalues = [1.0, 1.5]\n",
    );
    let (_, twin_rows) = run_sweep(&twin_dir, &twin_sweep);
    for (a, b) in rows.iter().zip(&twin_rows) {
        let (a, b) = (cell(a, "e_failure").unwrap(), cell(b, "e_failure").unwrap());
        assert!(close(a, b, 1e-9), "{a} vs {b}");
    }
}

#[test]
fn a_sweep_without_units_has_todays_header_and_no_physical_colour() {
    let dir = scratch("units-sweep-none");
    let sweep = sweep_files(
        &dir,
        &twin(),
        "[[axis]]\nkey = \"film.dead_load\"\nvalues = [1.0, 1.5]\n",
    );
    let (header, rows) = run_sweep(&dir, &sweep);
    assert_eq!(
        header,
        "index,film.dead_load,status,mechanism,e_c,e_onset,e_linear_onset,e_failure,e_fold,pattern_kind,\
         anisotropy,wavelength,resolved,steps,wall_seconds"
    );
    assert_eq!(rows[1]["film.dead_load"], "1.5");
    let out = dir.join("out");
    let svg = dir.join("map.svg");
    fails(
        2,
        &[
            "sweep",
            "plot",
            out.to_str().unwrap(),
            "--x",
            "film.dead_load",
            "--y",
            "film.dead_load",
            "--color",
            "v_failure_kv",
            "--out",
            svg.to_str().unwrap(),
        ],
        &["colour column 'v_failure_kv' is not a column of this results table"],
    );
}

#[test]
fn a_bad_unit_string_of_an_axis_is_refused_naming_the_axis_the_run_and_the_value() {
    let dir = scratch("units-sweep-bad");
    let sweep = sweep_files(
        &dir,
        SCENE,
        "[[axis]]\nkey = \"film.dead_load\"\nvalues = [\"40 kPa\", \"60 kV\"]\n",
    );
    let out = dir.join("out");
    fails(
        2,
        &["sweep", sweep.to_str().unwrap(), "--out", out.to_str().unwrap()],
        &[
            "sweep axis film.dead_load, value 1 (\"60 kV\") in run 1",
            "'60 kV' is a voltage; film.dead_load needs a stress (Pa, kPa, MPa)",
        ],
    );
}

/// `thinning sweep plot DIR/out --x X --y Y --color COLOUR --out DIR/map.svg`.
fn plot_args(dir: &Path, x: &str, y: &str, colour: &str) -> Vec<String> {
    let (out, svg) = (dir.join("out"), dir.join("map.svg"));
    [
        "sweep",
        "plot",
        out.to_str().unwrap(),
        "--x",
        x,
        "--y",
        y,
        "--color",
        colour,
        "--out",
    ]
    .iter()
    .map(|s| s.to_string())
    .chain([svg.to_str().unwrap().to_string(), "--overwrite".to_string()])
    .collect()
}

#[test]
fn a_phase_map_over_axes_in_kpa_and_s_is_labelled_with_their_units_and_coloured_in_kv() {
    let dir = scratch("units-sweep-plot");
    let axes = "[[axis]]\nkey = \"film.dead_load\"\nvalues = [\"40 kPa\", \"60 kPa\"]\n\
                [[axis]]\nkey = \"units.relaxation_time\"\nvalues = [\"0.5 s\", \"1 s\"]\n";
    let sweep = sweep_files(&dir, SCENE, axes);
    let (_, rows) = run_sweep(&dir, &sweep);
    // run k: dead load k / 2, relaxation time k % 2 (the last axis fastest)
    for (index, row) in rows.iter().enumerate() {
        assert_physical_columns(row, &run_summary(&dir, index), [0.5, 1.0][index % 2]);
    }
    let said = ok(&plot_args(
        &dir,
        "film.dead_load",
        "units.relaxation_time",
        "v_failure_kv",
    ));
    assert!(
        said.contains("(4 runs, v_failure_kv over film.dead_load x units.relaxation_time)"),
        "{said}"
    );
    let svg = std::fs::read_to_string(dir.join("map.svg")).unwrap();
    for label in ["film.dead_load (kPa)", "units.relaxation_time (s)", "v_failure_kv"] {
        assert!(svg.contains(label), "{label} missing from the SVG");
    }
}

#[test]
fn a_phase_map_axis_in_two_units_is_refused_naming_them() {
    let dir = scratch("units-sweep-mixed");
    let sweep = sweep_files(
        &dir,
        SCENE,
        "[[axis]]\nkey = \"film.dead_load\"\nvalues = [\"40 kPa\", \"60000 Pa\"]\n",
    );
    let (_, rows) = run_sweep(&dir, &sweep);
    // the same dead loads, whatever the unit written
    assert!(close(
        cell(&rows[1], "v_failure_kv").unwrap(),
        kv(cell(&rows[1], "e_failure").unwrap()),
        1e-12
    ));
    fails(
        2,
        &plot_args(&dir, "film.dead_load", "film.dead_load", "v_failure_kv"),
        &["x key 'film.dead_load' is in kPa in run 0 but in Pa in run 1: write the axis's values in one unit"],
    );
}

#[test]
fn converge_rows_keep_the_failure_voltage_in_kv() {
    let dir = scratch("units-converge");
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, SCENE).unwrap();
    let study = json(&["converge", scene.to_str().unwrap(), "--grids", "8,16", "--json"]);
    let rows = study["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    for row in rows {
        let e_failure = row["e_failure"].as_f64().expect("a failure");
        let v = row["physical"]["v_failure_kv"].as_f64().unwrap();
        assert!(close(v, kv(e_failure), 1e-12), "{v} vs {}", kv(e_failure));
        assert_eq!(row["physical"]["v_onset_kv"].as_f64(), row["e_onset"].as_f64().map(kv));
    }
    let table = ok(&["converge", scene.to_str().unwrap(), "--grids", "8,16"]);
    let lines: Vec<&str> = table.lines().collect();
    assert!(lines[1].contains("e_failure   V_failure kV  wavelength"), "{table}");
    let v = rows[1]["physical"]["v_failure_kv"].as_f64().unwrap();
    assert!(
        lines[3].starts_with("16 x 16") && lines[3].contains(&format!("{v:.4}")),
        "{table}"
    );
    // without units: no physical values, no kV column
    let plain = dir.join("twin.toml");
    std::fs::write(&plain, twin()).unwrap();
    let study = json(&["converge", plain.to_str().unwrap(), "--grids", "8,16", "--json"]);
    assert!(study["rows"]
        .as_array()
        .unwrap()
        .iter()
        .all(|r| r.get("physical").is_none()));
    let out = thinning(&["converge", plain.to_str().unwrap(), "--grids", "8,16"]);
    assert!(!String::from_utf8(out.stdout).unwrap().contains("kV"));
}

#[test]
fn exports_of_a_scene_in_units_hold_each_output_in_kv_and_s() {
    let dir = scratch("units-export");
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, SCENE).unwrap();
    let rec = dir.join("run.mcap");
    ok(&[
        "run",
        scene.to_str().unwrap(),
        "--quiet",
        "--mcap",
        rec.to_str().unwrap(),
    ]);
    let (npz, vti) = (dir.join("run.npz"), dir.join("vti"));
    ok(&[
        "export",
        rec.to_str().unwrap(),
        "--format",
        "npz",
        "--out",
        npz.to_str().unwrap(),
    ]);
    ok(&[
        "export",
        rec.to_str().unwrap(),
        "--format",
        "vti",
        "--out",
        vti.to_str().unwrap(),
    ]);
    let entries = npz_entries(&npz);
    let names: Vec<&str> = entries.keys().map(String::as_str).collect();
    assert_eq!(
        names,
        [
            "e.npy",
            "eps_r.npy",
            "lambda3.npy",
            "mu_pa.npy",
            "relaxation_time_s.npy",
            "scene.npy",
            "t.npy",
            "t_s.npy",
            "thickness_m.npy",
            "v_kv.npy"
        ]
    );
    for (name, want) in [
        ("mu_pa", MU),
        ("thickness_m", H),
        ("eps_r", EPS_R),
        ("relaxation_time_s", TAU),
    ] {
        let a = &entries[&format!("{name}.npy")];
        assert_eq!((a.descr.as_str(), a.shape.len()), ("<f8", 0), "{name}");
        assert_eq!(f64s(&a.data), [want], "{name}");
    }
    let (t, e) = (f64s(&entries["t.npy"].data), f64s(&entries["e.npy"].data));
    let (t_s, v_kv) = (f64s(&entries["t_s.npy"].data), f64s(&entries["v_kv.npy"].data));
    // outputs every 0.1 s until the film snaps through, past 9 s
    let last = t.len() - 1;
    assert!(last > 90, "{last} outputs");
    assert_eq!((t_s.len(), v_kv.len()), (t.len(), t.len()));
    for k in 0..t.len() {
        assert_eq!(t_s[k], t[k] * TAU, "output {k}");
        assert!(
            close(v_kv[k], kv(e[k]), 1e-12),
            "output {k}: {} vs {}",
            v_kv[k],
            kv(e[k])
        );
    }
    // the ramp: 3 kV at 0 s, 0.9 kV/s
    assert!(close(v_kv[0], 3.0, 1e-12) && close(v_kv[50], 7.5, 1e-12), "{v_kv:?}");
    assert!(close(t_s[50], 5.0, 1e-12), "{t_s:?}");
    for k in [0, 37, last] {
        let text = std::fs::read_to_string(vti.join(format!("run_{k:05}.vti"))).unwrap();
        let doc = roxmltree::Document::parse(&text).unwrap();
        let number = |name: &str| array(&doc, name).1.trim().parse::<f64>().unwrap();
        assert_eq!((number("V_kV"), number("t_s")), (v_kv[k], t_s[k]), "output {k}");
        assert_eq!(number("E"), e[k], "output {k}");
    }
}
