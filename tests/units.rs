//! Scenes in physical units: `[units]` and values with units, each conversion against a value
//! worked by hand, a scene and its dimensionless twin giving one run, the summary's `physical`
//! equal to the conversions of its dimensionless results, and every bad input refused naming
//! its key.

use thinning::engine::StepSize;
use thinning::model::{Closure, Film, Material};
use thinning::run::Summary;
use thinning::scene::Scene;

use crate::common::{fails, json, run_text, scratch, vhb_fit};

/// eps_0 (F/m, CODATA 2018) and k_B (J/K, exact), written out apart from the library's.
const EPS0: f64 = 8.8541878128e-12;
const K_B: f64 = 1.380649e-23;

/// The film of every scene here: mu = 40 kPa, h = 1 mm, eps_r = 4.7, eta/mu = 0.5 s.
const MU: f64 = 40e3;
const H: f64 = 1e-3;
const EPS_R: f64 = 4.7;
const TAU: f64 = 0.5;

/// The model's E of the nominal field `f` (V/m): E = f sqrt(eps_r eps_0 / mu).
fn e_of_field(f: f64) -> f64 {
    f * (EPS_R * EPS0 / MU).sqrt()
}

/// A constrained film in physical units, ramped from 20 kV at 0.2 kV/s: it runs away above
/// V_c = 24.86 kV within 30 s on a 32^2 grid (a fraction of a second).
const PHYSICAL: &str = r#"
name = "physical"
[units]
mu = "40 kPa"
thickness = "1 mm"
eps_r = 4.7
relaxation_time = "0.5 s"
[film]
kind = "constrained"
material = "neo-hookean"
stretch = [1.0, 1.0]
kappa = 2.0
beta = 5e-6
[grid]
n = [32, 32]
length = ["4 mm", "4 mm"]
[voltage]
points = [["0 s", "20 kV"], ["50 s", "30 kV"]]
[time]
scheme = "euler"
dt = "0.01 s"
t_end = "50 s"
[output]
every = "0.5 s"
[fluctuations]
temperature = "300 K"
"#;

/// The `[units]` section of [`PHYSICAL`].
const UNITS_BLOCK: &str = "[units]\nmu = \"40 kPa\"\nthickness = \"1 mm\"\neps_r = 4.7\nrelaxation_time = \"0.5 s\"\n";

/// [`PHYSICAL`] without its units, every value converted in the test: lengths over h, times over
/// tau, voltages V/h sqrt(eps_r eps_0/mu), the temperature k_B T/(mu h^3).
fn twin() -> String {
    let e = |v: f64| e_of_field(v / H);
    let replacements = [
        (UNITS_BLOCK.to_string(), String::new()),
        ("\"4 mm\"".to_string(), format!("{:?}", 4e-3 / H)),
        ("\"0 s\"".to_string(), "0.0".to_string()),
        ("\"50 s\"".to_string(), format!("{:?}", 50.0 / TAU)),
        ("\"20 kV\"".to_string(), format!("{:?}", e(20e3))),
        ("\"30 kV\"".to_string(), format!("{:?}", e(30e3))),
        ("\"0.01 s\"".to_string(), format!("{:?}", 0.01 / TAU)),
        ("\"0.5 s\"".to_string(), format!("{:?}", 0.5 / TAU)),
        ("\"300 K\"".to_string(), format!("{:?}", K_B * 300.0 / (MU * H.powi(3)))),
    ];
    let text = replacements.iter().fold(PHYSICAL.to_string(), |t, (from, to)| {
        assert!(t.contains(from.as_str()), "{from}");
        t.replace(from.as_str(), to)
    });
    assert!(!text.contains(" s\"") && !text.contains("kV"), "{text}");
    text
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs().max(1e-300)
}

/// The hand values (computed with eps_0 = 8.8541878128e-12, k_B = 1.380649e-23, mu = 40e3 Pa,
/// h = 1e-3 m, eps_r = 4.7): sqrt(eps_r eps_0/mu) = 3.2254722e-8 m/V, so 12 kV across 1 mm is
/// E = 1.2e7 x 3.2254722e-8 = 0.38705666, 30 MV/m is 0.96764165, 24 kV/mm is 0.77411332; 300 K
/// is 1.380649e-23 x 300 / (4e4 x 1e-9) = 1.03548675e-16.
#[test]
fn each_unit_converts_to_the_models_value_worked_by_hand() {
    let scene = |sets: &[&str]| {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        Scene::parse(PHYSICAL, &sets).unwrap().problem
    };
    let p = scene(&[r#"voltage.points=[["0 s", "12 kV"], ["50 s", "18 kV"]]"#]);
    assert!(close(p.voltage.at(0.0), 0.387_056_66, 1e-8), "{}", p.voltage.at(0.0));
    assert!(close(p.voltage.at(100.0), 1.5 * 0.387_056_66, 1e-8));
    assert_eq!(p.grid.length, [4.0, 4.0]);
    assert!(matches!(p.step, StepSize::Fixed(dt) if close(dt, 0.02, 1e-15)));
    assert!(close(p.t_end, 100.0, 1e-15) && close(p.every, 1.0, 1e-15));
    assert!(close(p.fluctuations.temperature, 1.035_486_75e-16, 1e-8));
    let kv = scene(&[r#"voltage.points=[["0 ms", "30 MV/m"], ["1 min", "24 kV/mm"]]"#]);
    assert!(close(kv.voltage.at(0.0), 0.967_641_65, 1e-8));
    // one minute is 120 units of 0.5 s
    assert!(close(kv.voltage.at(120.0), 0.774_113_32, 1e-8));
    assert!(close(kv.voltage.at(60.0), 0.5 * (0.967_641_65 + 0.774_113_32), 1e-8));
    let um = scene(&[r#"grid.length=["4000 um", "0.004 m"]"#, r#"units.thickness="1000 µm""#]);
    assert_eq!(um.grid.length, [4.0, 4.0]);
    let constrained = "kind = \"constrained\"\nmaterial = \"neo-hookean\"\nstretch = [1.0, 1.0]\nkappa = 2.0\n";
    assert!(PHYSICAL.contains(constrained));
    let free_text = PHYSICAL.replace(
        constrained,
        "kind = \"unconstrained\"\nmaterial = \"neo-hookean\"\ndead_load = \"5 kPa\"\nbreakdown_field = \"30 MV/m\"\n",
    );
    let free = Scene::parse(&free_text, &[r#"voltage.points=[["0 s", "12 kV"]]"#.to_string()])
        .unwrap()
        .problem;
    assert_eq!(
        free.film,
        Film::unconstrained(Material::NeoHookean, Closure::Equibiaxial { dead_load: 0.125 }).unwrap()
    );
    assert!(close(free.breakdown_field.unwrap(), 0.967_641_65, 1e-8));
}

/// The series of the run as a map of columns.
fn series(s: &Summary) -> serde_json::Value {
    serde_json::to_value(s).unwrap()["series"].clone()
}

#[test]
fn a_scene_in_physical_units_runs_as_its_dimensionless_twin() {
    let physical = run_text(PHYSICAL, &[]);
    let twin = run_text(&twin(), &[]);
    assert_eq!(physical.status.to_string(), "runaway");
    assert_eq!(physical.steps, twin.steps);
    let (a, b) = (series(&physical), series(&twin));
    for (key, column) in a.as_object().unwrap() {
        for (x, y) in column.as_array().unwrap().iter().zip(b[key].as_array().unwrap()) {
            if let (Some(x), Some(y)) = (x.as_f64(), y.as_f64()) {
                assert!(close(x, y, 1e-9), "series {key}: {x} against {y}");
            } else {
                assert_eq!(x, y, "series {key}");
            }
        }
    }
    let (ea, eb) = (physical.failure.e_failure.unwrap(), twin.failure.e_failure.unwrap());
    assert!(close(ea, eb, 1e-9), "{ea} against {eb}");
    assert!(twin.units.is_none() && twin.physical.is_none());
}

#[test]
fn physical_results_are_the_conversions_of_the_dimensionless_ones() {
    let s = run_text(PHYSICAL, &[]);
    let p = s.physical.unwrap();
    let kv = |e: f64| e / (EPS_R * EPS0 / MU).sqrt() * H / 1e3;
    let pairs = [
        (p.v_c_kv, s.e_c.map(kv)),
        (p.e_c_mv_per_m, s.e_c.map(|e| e / (EPS_R * EPS0 / MU).sqrt() / 1e6)),
        (p.v_onset_kv, s.e_onset.map(kv)),
        (p.t_onset_s, s.t_onset.map(|t| t * TAU)),
        (p.v_failure_kv, s.failure.e_failure.map(kv)),
        (p.t_failure_s, s.failure.t_failure.map(|t| t * TAU)),
        (p.v_final_kv, Some(kv(s.e_final))),
        (p.t_final_s, Some(s.t_final * TAU)),
    ];
    for (k, (got, want)) in pairs.into_iter().enumerate() {
        let (got, want) = (got.unwrap(), want.unwrap());
        assert!(close(got, want, 1e-12), "entry {k}: {got} against {want}");
    }
    // V_c of neo-Hookean at kappa = 2 across 1 mm: E_c sqrt(mu/(eps_r eps_0)) h = 24.86 kV
    assert!(close(p.v_c_kv.unwrap(), 24.86, 1e-3), "{:?}", p.v_c_kv);
    // the ramp is 0.2 kV/s from 20 kV: the voltage at the failure is 20 + 0.2 t
    let (v, t) = (p.v_failure_kv.unwrap(), p.t_failure_s.unwrap());
    assert!(close(v, 20.0 + 0.2 * t, 1e-9), "{v} kV at {t} s");
    let u = s.units.unwrap();
    assert_eq!(
        (u.mu_pa, u.thickness_m, u.eps_r, u.relaxation_time_s),
        (MU, H, EPS_R, Some(TAU))
    );
}

#[test]
fn without_a_relaxation_time_times_stay_dimensionless_and_seconds_are_null() {
    let text = PHYSICAL
        .replace("relaxation_time = \"0.5 s\"\n", "")
        .replace("\"0 s\"", "0.0")
        .replace("\"50 s\"", "100.0")
        .replace("dt = \"0.01 s\"", "dt = 0.02")
        .replace("t_end = \"50 s\"", "t_end = 100.0")
        .replace("every = \"0.5 s\"", "every = 1.0");
    let s = run_text(&text, &[]);
    let p = s.physical.unwrap();
    assert!(p.t_failure_s.is_none() && p.t_final_s.is_none() && p.t_onset_s.is_none());
    assert!(p.v_failure_kv.is_some());
    assert_eq!(s.units.unwrap().relaxation_time_s, None);
}

#[test]
fn the_summary_json_and_report_carry_kilovolts_and_seconds() {
    let dir = scratch("units-report");
    let path = dir.join("physical.toml");
    std::fs::write(&path, PHYSICAL).unwrap();
    let j = json(&["run", path.to_str().unwrap(), "--json", "--quiet"]);
    let kv = j["physical"]["v_failure_kv"].as_f64().unwrap();
    let s = j["physical"]["t_failure_s"].as_f64().unwrap();
    assert_eq!(j["units"]["mu_pa"].as_f64(), Some(MU));
    let report = crate::common::ok(&["run", path.to_str().unwrap(), "--quiet"]);
    let line = report.lines().find(|l| l.starts_with("failure")).unwrap();
    assert!(line.contains(&format!("({kv:.3} kV)")), "{line}");
    assert!(line.contains(&format!("({s:.3} s)")), "{line}");
    assert!(
        report.contains("units      mu = 40 kPa, h = 1 mm, eps_r = 4.7, eta/mu = 0.5 s"),
        "{report}"
    );
    let wavelength = j["pattern"]["wavelength"].as_f64().unwrap();
    let pattern = report.lines().find(|l| l.starts_with("pattern")).unwrap();
    // lengths are in thicknesses of 1 mm, given in mm from a millimetre up and in µm below
    let given = if wavelength >= 1.0 {
        format!("({wavelength:.3} mm)")
    } else {
        format!("({:.1} µm)", 1e3 * wavelength)
    };
    assert!(pattern.ends_with(&given), "{pattern}");
    let unitless = json(&["run", "creasing-below", "--json", "--quiet", "--set", "time.t_end=1.0"]);
    assert!(unitless.get("units").is_none() && unitless.get("physical").is_none());
}

#[test]
fn bad_units_are_refused_naming_the_key() {
    let dir = scratch("units-bad");
    let path = dir.join("physical.toml");
    std::fs::write(&path, PHYSICAL).unwrap();
    let path = path.to_str().unwrap();
    let bad = |set: &str, needles: &[&str]| fails(2, &["run", path, "--quiet", "--set", set], needles);
    bad(
        r#"time.dt="5 kPa""#,
        &["time.dt", "'5 kPa' is a stress; time.dt needs a time"],
    );
    bad(
        r#"time.dt="5 parsec""#,
        &["time.dt", "unknown unit 'parsec'", "s, ms, min"],
    );
    bad(r#"time.dt="0.01""#, &["time.dt", "has no unit"]);
    bad(
        r#"grid.length=["4 mm", "4 kV"]"#,
        &["grid.length", "is a voltage; grid.length needs a length"],
    );
    bad(
        r#"film.breakdown_field="3 kV""#,
        &["film.breakdown_field", "needs a field"],
    );
    bad(r#"units.mu="-40 kPa""#, &["units.mu", "must be finite and > 0"]);
    bad(
        r#"units.thickness="0 mm""#,
        &["units.thickness", "must be finite and > 0"],
    );
    bad(r#"units.mu="40 psi""#, &["units.mu", "unknown unit 'psi'"]);
    bad("units.eps_r=-4.7", &["units.eps_r", "must be finite and > 0"]);
    bad(
        r#"film.kappa="5 kPa""#,
        &["film.kappa", "is dimensionless and takes a plain number"],
    );
    bad("units.mu=40000", &["units.mu", "takes a number with a unit"]);
    bad(
        r#"units.relaxation_time="5 mm""#,
        &["units.relaxation_time", "is a length"],
    );
    let no_units = dir.join("no-units.toml");
    std::fs::write(&no_units, PHYSICAL.replace(UNITS_BLOCK, "")).unwrap();
    fails(
        2,
        &["run", no_units.to_str().unwrap(), "--quiet"],
        &[
            "time.t_end",
            "'50 s' has a unit",
            "[units] section with mu, thickness and eps_r",
        ],
    );
    let partial = PHYSICAL
        .replace("thickness = \"1 mm\"\n", "")
        .replace("eps_r = 4.7\n", "");
    let partial_path = dir.join("partial.toml");
    std::fs::write(&partial_path, partial).unwrap();
    fails(
        2,
        &["run", partial_path.to_str().unwrap(), "--quiet"],
        &["scene key units", "missing thickness, eps_r"],
    );
    let no_tau = PHYSICAL.replace("relaxation_time = \"0.5 s\"\n", "");
    let no_tau_path = dir.join("no-tau.toml");
    std::fs::write(&no_tau_path, no_tau).unwrap();
    fails(
        2,
        &["run", no_tau_path.to_str().unwrap(), "--quiet"],
        &["'50 s' is a time", "needs relaxation_time"],
    );
}

#[test]
fn a_recording_carries_the_units_and_inspect_reports_the_failure_in_kv_and_s() {
    let dir = scratch("units-recording");
    let scene = dir.join("physical.toml");
    std::fs::write(&scene, PHYSICAL).unwrap();
    let mcap = dir.join("physical.mcap");
    let (scene, mcap) = (scene.to_str().unwrap(), mcap.to_str().unwrap());
    let summary = json(&["run", scene, "--json", "--quiet", "--mcap", mcap]);
    let i = json(&["inspect", mcap, "--json"]);
    let number = |v: &serde_json::Value| v.as_str().unwrap().parse::<f64>().unwrap();
    assert_eq!(number(&i["run"]["mu_pa"]), MU);
    assert_eq!(number(&i["run"]["thickness_m"]), H);
    assert_eq!(number(&i["run"]["relaxation_time_s"]), TAU);
    for key in ["v_c_kv", "v_failure_kv", "t_failure_s", "v_final_kv", "t_final_s"] {
        let (recorded, summarised) = (number(&i["end"][key]), summary["physical"][key].as_f64().unwrap());
        assert!(
            close(recorded, summarised, 1e-12),
            "{key}: {recorded} against {summarised}"
        );
    }
    let text = crate::common::ok(&["inspect", mcap]);
    let kv = summary["physical"]["v_failure_kv"].as_f64().unwrap();
    let line = text.lines().find(|l| l.starts_with("failure")).unwrap();
    assert!(line.contains(&format!("({kv:.3} kV)")), "{line}");
    assert!(
        text.contains("units      mu = 40 kPa, h = 1 mm, eps_r = 4.7, eta/mu = 0.5 s"),
        "{text}"
    );
}

#[test]
fn an_error_about_a_converted_value_quotes_what_was_written() {
    let dir = scratch("units-written");
    let path = dir.join("physical.toml");
    std::fs::write(&path, PHYSICAL).unwrap();
    let path = path.to_str().unwrap();
    // -0.01 s over tau = 0.5 s is -0.02 of the flow's time
    fails(
        2,
        &["run", path, "--quiet", "--set", r#"time.dt="-0.01 s""#],
        &["time.dt", "(got -0.02)", "written '-0.01 s'"],
    );
    fails(
        2,
        &["run", path, "--quiet", "--set", r#"fluctuations.temperature="-3 K""#],
        &["fluctuations.temperature", "written '-3 K'"],
    );
}

#[test]
fn the_micro_sign_and_the_greek_mu_are_both_micrometres() {
    let parse = |set: &str| Scene::parse(PHYSICAL, &[set.to_string()]).unwrap().problem.grid.length;
    // 4000 um across a 1 mm film is 4 thicknesses, written with U+00B5 and with U+03BC
    assert_eq!(parse("grid.length=[\"4000 \u{b5}m\", \"4 mm\"]"), [4.0, 4.0]);
    assert_eq!(parse("grid.length=[\"4000 \u{3bc}m\", \"4 mm\"]"), [4.0, 4.0]);
}

/// `fit --json`'s `material` and `mu` go into a scene as they are: vhb-creasing holds them, and its
/// units read the fitted mu back.
#[test]
fn the_fits_material_and_mu_are_the_vhb_scenes_as_written() {
    let fit = vhb_fit();
    let (material, mu) = (fit["material"].as_str().unwrap(), fit["mu"].as_str().unwrap());
    for name in ["vhb-creasing", "vhb-deadload"] {
        let text = thinning::scene::built_in(name).unwrap();
        assert!(text.contains(&format!("material = \"{material}\"")), "{name}");
        assert!(text.contains(&format!("mu = \"{mu}\"")), "{name}");
        let units = Scene::parse(text, &[]).unwrap().problem.units.unwrap();
        let fitted_kpa = fit["parameters"]["mu"]["value"].as_f64().unwrap();
        assert!(
            close(units.mu_pa, 1e3 * fitted_kpa, 1e-12),
            "{name}: {} Pa",
            units.mu_pa
        );
    }
}
