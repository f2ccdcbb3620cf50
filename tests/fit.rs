//! `thinning fit` and the calibration behind it: synthetic data from known parameters (their
//! fields the roots of the film's equilibrium, solved here apart from the library) are recovered
//! (exactly without noise, within their standard errors with seeded noise, whose spread over many
//! draws the standard errors predict), data that cannot determine a parameter are refused naming
//! it, bad CSV is refused naming file, line, row and column, and the JSON's `material` reads back
//! as `--material`.

use std::path::Path;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use thinning::io::units::VoltageScale;
use thinning::model::{Branch, Material};
use thinning::study::fit::{fit, Data, Family, Fit, FitError, Loading, Point, Units};

use crate::common::{bisect, fails, json, ok, scratch, vhb_fit};
use crate::typed::material::Mat;

/// d phi/d lambda of the homogeneous film of docs/model.md (3.4) at loading stretch `lambda`,
/// field `e` and load `s`, with W' of the typed forms ([`crate::typed::material`]), derived here
/// apart from the library's kinematics:
/// - equibiaxial, lambda1 = lambda2 = lambda, lambda3 = lambda^-2: I = 2 lambda^2 + lambda^-4,
///   j = lambda^2, phi = W(I) - e^2 lambda^4/2 - 2 s lambda, so
///   d phi/d lambda = 4 W'(I) (lambda - lambda^-5) - 2 e^2 lambda^3 - 2 s;
/// - fixed lambda1 = l1, loading stretch lambda2 = lambda: I = l1^2 + lambda^2 + (l1 lambda)^-2,
///   j = l1 lambda, phi = W(I) - e^2 l1^2 lambda^2/2 - s1 l1 - s lambda, so
///   d phi/d lambda = 2 W'(I) (lambda - l1^-2 lambda^-3) - e^2 l1^2 lambda - s.
fn equilibrium(material: &Material, loading: Loading, s: f64, lambda: f64, e: f64) -> f64 {
    match loading {
        Loading::Equibiaxial => {
            let i = 2.0 * lambda * lambda + lambda.powi(-4);
            4.0 * Mat::from(material).w1(i) * (lambda - lambda.powi(-5)) - 2.0 * e * e * lambda.powi(3) - 2.0 * s
        }
        Loading::FixedLambda1 { lambda1: l1 } => {
            let i = l1 * l1 + lambda * lambda + (l1 * lambda).powi(-2);
            2.0 * Mat::from(material).w1(i) * (lambda - (l1 * l1 * lambda.powi(3)).recip())
                - e * e * l1 * l1 * lambda
                - s
        }
    }
}

/// The field that holds the film at loading stretch `lambda` under load `s` (its E0): the root in
/// e of [`equilibrium`], by bisection to the last bit. d phi/d lambda falls as e grows, from a
/// positive value at e = 0 above the unloaded stretch.
fn field_at(material: &Material, loading: Loading, s: f64, lambda: f64) -> f64 {
    let f = |e: f64| equilibrium(material, loading, s, lambda, e);
    assert!(
        f(0.0) > 0.0,
        "{material}: lambda = {lambda} lies below its unloaded stretch at load {s}"
    );
    let (mut lo, mut hi) = (0.0, 1.0);
    while f(hi) > 0.0 {
        (lo, hi) = (hi, 2.0 * hi);
    }
    bisect(f, lo, hi)
}

/// `count` points per load on the branch of `material`, from 2% above the unloaded stretch up to
/// the branch's predicted failure (the window of Fig. 5's measurements; where the points lie comes
/// from the library's branch, the field at each from [`field_at`]), each with Gaussian noise of
/// `noise = (standard deviation, seed)`, if given.
fn synthetic(
    material: Material,
    loading: Loading,
    loads: &[f64],
    count: usize,
    noise: Option<(f64, u64)>,
) -> Vec<Point> {
    let mut rng = ChaCha8Rng::seed_from_u64(noise.map_or(0, |n| n.1));
    let normal = Normal::new(0.0, noise.map_or(0.0, |n| n.0)).unwrap();
    let mut points = Vec::new();
    for &s in loads {
        let branch = Branch::new(material, loading.closure(s)).unwrap();
        let onset = branch.onset().unwrap();
        let end = onset.lambda_at_onset.min(onset.lambda_hessian.unwrap_or(f64::INFINITY));
        let start = 1.02 * onset.lambda_unloaded;
        for k in 0..count {
            let lambda = start + (end - start) * (k + 1) as f64 / count as f64;
            points.push(Point {
                load: s,
                stretch: lambda,
                value: field_at(&material, loading, s, lambda) + normal.sample(&mut rng),
            });
        }
    }
    points
}

/// The fitted family of the model's table named `name`.
fn family(name: &str) -> Family {
    Family::named(name).unwrap()
}

fn fitted(family: Family, loading: Loading, points: Vec<Point>) -> Result<Fit, FitError> {
    fit(family, &Data::new(loading, Units::Dimensionless, points).unwrap())
}

const EQUIBIAXIAL: Loading = Loading::Equibiaxial;
const FIXED: Loading = Loading::FixedLambda1 { lambda1: 1.8 };

/// The truths, off the starting grids, and the loads of their data sets.
fn cases() -> Vec<(Family, Material, Loading, Vec<f64>)> {
    let wlc = Material::wlc_gent(-3.7, 58.0).unwrap();
    let gent = Material::gent(37.3).unwrap();
    let ab = Material::arruda_boyce(4.6).unwrap();
    vec![
        (family("gent"), gent, EQUIBIAXIAL, vec![0.5, 1.0, 2.0]),
        (family("gent"), gent, FIXED, vec![0.0, 0.4]),
        (family("arruda-boyce"), ab, EQUIBIAXIAL, vec![0.5, 1.5, 3.0]),
        (family("arruda-boyce"), ab, FIXED, vec![0.0, 0.4]),
        (family("wlc-gent"), wlc, EQUIBIAXIAL, vec![0.5, 1.0, 2.0, 3.0]),
        (family("wlc-gent"), wlc, FIXED, vec![0.0, 0.4, 0.8]),
        (
            family("wlc-gent"),
            Material::wlc_gent(2.5, 40.0).unwrap(),
            EQUIBIAXIAL,
            vec![0.5, 2.0],
        ),
    ]
}

fn truth(material: &Material) -> Vec<f64> {
    material.parameters().iter().map(|p| p.1).collect()
}

#[test]
fn noise_free_data_are_recovered_to_1e_6() {
    for (family, material, loading, loads) in cases() {
        let f = fitted(family, loading, synthetic(material, loading, &loads, 12, None))
            .unwrap_or_else(|e| panic!("{material} {loading:?}: {e}"));
        for (p, t) in f.parameters.iter().zip(truth(&material)) {
            assert!(
                (p.value - t).abs() < 1e-6 * t.abs(),
                "{material} {loading:?}: {} = {} (truth {t})",
                p.name,
                p.value
            );
        }
        assert!(f.rms_residual < 1e-10, "{material}: rms {}", f.rms_residual);
    }
}

/// The library's branch field E0 (4.2), and its fixed-lambda1 counterpart, is the root of the
/// equilibrium solved apart ([`field_at`]) at every stretch of every case's data, to 1e-13
/// relative: the fit inverts the same E0, so this is what its recovery of the truths rests on.
#[test]
fn the_branch_field_is_the_root_of_the_equilibrium() {
    for (_, material, loading, loads) in cases() {
        for p in synthetic(material, loading, &loads, 12, None) {
            let branch = Branch::new(material, loading.closure(p.load)).unwrap();
            let e0 = branch.e0(p.stretch).unwrap().unwrap();
            assert!(
                (e0 - p.value).abs() <= 1e-13 * p.value,
                "{material} {loading:?} load {} at lambda = {}: E0 = {e0}, root {}",
                p.load,
                p.stretch,
                p.value
            );
        }
    }
}

/// Physical data (kV, loads in kPa) recover mu with the material: V = h sqrt(mu/eps) E0 at
/// s = load/mu.
#[test]
fn physical_data_recover_mu_too() {
    let material = Material::wlc_gent(-5.0, 65.0).unwrap();
    let (mu, eps_r, h) = (20.5e3, 4.7, 0.5e-3);
    let scale = VoltageScale::new(mu, eps_r, h).unwrap();
    let points: Vec<Point> = synthetic(material, EQUIBIAXIAL, &[0.5, 1.0, 2.0, 3.0], 10, None)
        .into_iter()
        .map(|p| Point {
            load: p.load * mu,
            stretch: p.stretch,
            value: scale.kilovolts("V", p.value).unwrap(),
        })
        .collect();
    let kv_scale = VoltageScale::new(1.0, eps_r, h).unwrap().kilovolts("V", 1.0).unwrap();
    let data = Data::new(EQUIBIAXIAL, Units::Physical { kv_scale }, points).unwrap();
    let f = fit(family("wlc-gent"), &data).unwrap();
    let names: Vec<&str> = f.parameters.iter().map(|p| p.name).collect();
    assert_eq!(names, ["b", "jm", "mu"]);
    for (p, t) in f.parameters.iter().zip([-5.0, 65.0, mu]) {
        assert!(
            (p.value - t).abs() < 1e-6 * t.abs(),
            "{} = {} (truth {t})",
            p.name,
            p.value
        );
    }
    assert!((f.mu_pa.unwrap() - mu).abs() < 1e-6 * mu);
}

/// How many of `z` exceed `bound` in magnitude.
fn beyond(z: &[f64], bound: f64) -> usize {
    z.iter().filter(|z| z.abs() > bound).count()
}

/// With noise of standard deviation 0.003, over 60 seeds: the spread of the fitted values is the
/// linearised standard error (within 25%), and z = (fitted - truth) / stderr is distributed as
/// the standard errors claim. z is close to Student's t with 38 degrees of freedom (40 points, 2
/// parameters, the noise estimated from the residual), which exceeds 3 in 0.47% of draws: among
/// the 120 estimates of 60 draws some |z| > 3 in 43% of seed sets, so "every truth within 3
/// standard errors" would be a statement about the seeds, not the fit (these seeds' largest |z|
/// is 2.86). Asserted per parameter instead: at most 9 of 60 |z| > 2 (expected 3.2; 10 or more
/// in 0.11% of seed sets), at most 2 |z| > 3 (expected 0.28; 3 or more in 0.30%), and no |z| > 5
/// (0.16% over 120 estimates: a fit gone to another minimum, not noise).
#[test]
fn standard_errors_predict_the_spread_over_noisy_draws() {
    let material = Material::wlc_gent(-3.7, 58.0).unwrap();
    let t = truth(&material);
    let draws = 60;
    let mut values = vec![Vec::new(); 2];
    let mut z = vec![Vec::new(); 2];
    let mut stderr_sum = [0.0; 2];
    for seed in 0..draws {
        let points = synthetic(material, EQUIBIAXIAL, &[0.5, 1.0, 2.0, 3.0], 10, Some((0.003, seed)));
        let f = fitted(family("wlc-gent"), EQUIBIAXIAL, points).unwrap();
        for (k, p) in f.parameters.iter().enumerate() {
            z[k].push((p.value - t[k]) / p.stderr);
            values[k].push(p.value);
            stderr_sum[k] += p.stderr;
        }
        // the rms residual estimates the noise
        assert!((f.rms_residual / 0.003 - 1.0).abs() < 0.35, "rms {}", f.rms_residual);
    }
    for k in 0..2 {
        let counts = [beyond(&z[k], 2.0), beyond(&z[k], 3.0), beyond(&z[k], 5.0)];
        assert!(
            counts[0] <= 9 && counts[1] <= 2 && counts[2] == 0,
            "parameter {k}: |z| beyond 2, 3, 5 standard errors in {counts:?} of {draws} draws: {:?}",
            z[k]
        );
        let mean = values[k].iter().sum::<f64>() / draws as f64;
        let spread = (values[k].iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (draws - 1) as f64).sqrt();
        let stderr = stderr_sum[k] / draws as f64;
        assert!(
            (spread / stderr - 1.0).abs() < 0.25,
            "parameter {k}: Monte-Carlo spread {spread} against mean stderr {stderr}"
        );
        assert!((mean - t[k]).abs() < 3.0 * stderr / (draws as f64).sqrt() + 0.02 * stderr);
    }
}

/// Twelve points per load from lambda = 1.05 (or 2% above the unloaded stretch) to `top` on the
/// branches of `material` (the field at each from [`field_at`]), with noise of standard deviation 1e-3 (seed `seed`).
fn near_the_reference(material: Material, loads: &[f64], top: f64, seed: u64) -> Vec<Point> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let normal = Normal::new(0.0, 1e-3).unwrap();
    let mut points = Vec::new();
    for &s in loads {
        let branch = Branch::new(material, EQUIBIAXIAL.closure(s)).unwrap();
        let start = (1.02 * branch.unloaded_stretch().unwrap()).max(1.05);
        for k in 0..12 {
            let lambda = start + (top - start) * k as f64 / 11.0;
            points.push(Point {
                load: s,
                stretch: lambda,
                value: field_at(&material, EQUIBIAXIAL, s, lambda) + normal.sample(&mut rng),
            });
        }
    }
    points
}

fn undetermined(result: Result<Fit, FitError>) -> (&'static str, String) {
    match result {
        Err(FitError::Undetermined { parameter, detail }) => (parameter, detail),
        other => panic!("expected an undetermined parameter, got {other:?}"),
    }
}

/// Points far from the lock (I - 3 < 3.7 against jm = 65) fix only (1 + b) jm of WLC-Gent:
/// W' = 1/2 + (I - 3)/(2 (1 + b) jm) + O(((I - 3)/jm)^2). The same points fix Gent's jm, so b is
/// the parameter named.
#[test]
fn data_far_from_the_lock_cannot_determine_b() {
    let wlc = Material::wlc_gent(-5.0, 65.0).unwrap();
    let (parameter, detail) = undetermined(fitted(
        family("wlc-gent"),
        EQUIBIAXIAL,
        near_the_reference(wlc, &[0.0, 0.2], 1.27, 7),
    ));
    assert_eq!(parameter, "b", "{detail}");
    assert!(
        detail.contains("with b beside jm") && detail.contains("(1 + b) jm"),
        "{detail}"
    );
    // Gent data at the same distance from the lock: Gent's jm is fixed to a few percent, b is not
    let gent = Material::gent(65.0).unwrap();
    let points = near_the_reference(gent, &[0.0, 0.5], 1.8, 8);
    let f = fitted(family("gent"), EQUIBIAXIAL, points.clone()).unwrap();
    let jm = f.parameters[0];
    assert!(
        jm.stderr < 0.05 * jm.value && (jm.value - 65.0).abs() < 3.0 * jm.stderr,
        "{jm:?}"
    );
    assert_eq!(undetermined(fitted(family("wlc-gent"), EQUIBIAXIAL, points)).0, "b");
}

#[test]
fn too_few_points_are_refused() {
    let material = Material::gent(30.0).unwrap();
    let points = synthetic(material, EQUIBIAXIAL, &[1.0], 2, None);
    assert!(matches!(
        fitted(family("wlc-gent"), EQUIBIAXIAL, points),
        Err(FitError::TooFewPoints {
            points: 2,
            parameters: 2
        })
    ));
}

fn write_csv(dir: &Path, name: &str, text: &str) -> String {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path.to_string_lossy().into_owned()
}

fn csv_of(points: &[Point], header: &str) -> String {
    let mut text = format!("# synthetic\n{header}\n");
    for p in points {
        text.push_str(&format!("{},{},{}\n", p.load, p.stretch, p.value));
    }
    text
}

#[test]
fn bad_csv_is_refused_naming_file_line_row_and_column() {
    let dir = scratch("fit-bad-csv");
    let cases = [
        (
            "nan.csv",
            "dead_load,lambda,e\n1,2,0.3\n1,2.1,abc\n",
            vec!["nan.csv", "line 3 (row 2)", "column 'e'", "'abc' is not a number"],
        ),
        (
            "neg.csv",
            "dead_load,lambda,e\n1,-2,0.3\n",
            vec!["neg.csv", "line 2 (row 1)", "column 'lambda'", "> 0"],
        ),
        (
            "zero.csv",
            "# c\nlambda,dead_load,e\n2,1,0.3\n2.1,1,0\n",
            vec!["zero.csv", "line 4 (row 2)", "column 'e'", "0 is not allowed"],
        ),
        (
            "col.csv",
            "dead_load,stretch,e\n1,2,0.3\n",
            vec!["col.csv", "line 1", "unknown column 'stretch'", "dead_load,lambda,e"],
        ),
        (
            "short.csv",
            "dead_load,lambda,e\n1,2\n",
            vec!["short.csv", "line 2 (row 1)", "2 field(s)"],
        ),
    ];
    for (name, text, needles) in cases {
        let path = write_csv(&dir, name, text);
        fails(
            2,
            &["fit", "gent", "--data", &path, "--closure", "equibiaxial"],
            &needles,
        );
    }
    fails(
        2,
        &[
            "fit",
            "gent",
            "--data",
            "/nonexistent/points.csv",
            "--closure",
            "equibiaxial",
        ],
        &["cannot read data '/nonexistent/points.csv'"],
    );
    let fixed = write_csv(&dir, "fixed.csv", "dead_load,lambda,e\n1,2,0.3\n");
    fails(
        2,
        &[
            "fit",
            "gent",
            "--data",
            &fixed,
            "--closure",
            "fixed-lambda1",
            "--lambda1",
            "2",
        ],
        &["unknown column 'dead_load'", "traction,lambda2,e"],
    );
}

#[test]
fn undetermined_b_is_exit_2_naming_b() {
    let dir = scratch("fit-undetermined");
    let points = near_the_reference(Material::wlc_gent(-5.0, 65.0).unwrap(), &[0.0, 0.2], 1.27, 7);
    let path = write_csv(&dir, "near.csv", &csv_of(&points, "dead_load,lambda,e"));
    fails(
        2,
        &["fit", "wlc-gent", "--data", &path, "--closure", "equibiaxial"],
        &["the data cannot determine b", "(1 + b) jm"],
    );
}

/// The JSON's fields, and its `material` as `--material` of `threshold`: the fitted branch's
/// crossing is the one `threshold` computes.
#[test]
fn json_fields_and_material_read_back_as_material() {
    let dir = scratch("fit-json");
    let material = Material::gent(37.3).unwrap();
    let points = synthetic(material, FIXED, &[0.0, 0.4], 12, Some((0.002, 5)));
    let path = write_csv(&dir, "fixed.csv", &csv_of(&points, "traction,lambda2,e"));
    let plot = dir.join("fit.svg");
    let v = json(&[
        "fit",
        "gent",
        "--data",
        &path,
        "--closure",
        "fixed-lambda1",
        "--lambda1",
        "1.8",
        "--json",
        "--plot",
        plot.to_str().unwrap(),
    ]);
    let spec = v["material"].as_str().unwrap();
    let parsed: Material = spec.parse().unwrap();
    let jm = &v["parameters"]["jm"];
    assert_eq!(parsed, Material::gent(jm["value"].as_f64().unwrap()).unwrap());
    let stderr = jm["stderr"].as_f64().unwrap();
    assert!(
        stderr > 0.0 && (jm["value"].as_f64().unwrap() - 37.3).abs() < 3.0 * stderr,
        "{v}"
    );
    assert_eq!(v["points"], 24);
    assert!(v["rms_residual"].as_f64().unwrap() > 0.0);
    let t = json(&[
        "threshold",
        "--film",
        "unconstrained",
        "--closure",
        "fixed-lambda1",
        "--lambda1",
        "1.8",
        "--traction",
        "0.4",
        "--material",
        spec,
        "--json",
    ]);
    let failure = &v["failures"][1];
    assert_eq!(failure["load"], 0.4);
    assert_eq!(failure["mechanism"], t["mechanism"]);
    assert_eq!(failure["e"], t["e_c"]);
    let svg = std::fs::read_to_string(&plot).unwrap();
    assert!(
        svg.starts_with("<svg") && svg.contains("data, s2 = 0.4"),
        "{}",
        &svg[..200]
    );
}

#[test]
fn flags_that_do_not_go_together_are_refused() {
    let dir = scratch("fit-flags");
    let path = write_csv(&dir, "d.png", "dead_load,lambda,e\n1,2,0.3\n");
    let physical = write_csv(&dir, "p.csv", "lambda,voltage_kv\n2,3\n");
    fails(
        2,
        &[
            "fit",
            "gent",
            "--data",
            &path,
            "--closure",
            "equibiaxial",
            "--lambda1",
            "2",
        ],
        &["--lambda1 does not apply"],
    );
    fails(
        2,
        &[
            "fit",
            "gent",
            "--data",
            &physical,
            "--closure",
            "equibiaxial",
            "--eps-r",
            "4.7",
        ],
        &["missing --thickness"],
    );
    fails(
        2,
        &[
            "fit",
            "gent",
            "--data",
            &path,
            "--closure",
            "equibiaxial",
            "--eps-r",
            "4.7",
            "--thickness",
            "1mm",
        ],
        &["voltage_kv"],
    );
    fails(
        2,
        &[
            "fit",
            "gent",
            "--data",
            &path,
            "--closure",
            "equibiaxial",
            "--plot",
            &path,
        ],
        &["--plot", "the data"],
    );
}

/// `thinning fit wlc-gent --data docs/fit-wlc-gent.csv --closure equibiaxial` and `extra`.
fn sample_fit(extra: &[&str]) -> Vec<String> {
    let args = [
        "fit",
        "wlc-gent",
        "--data",
        "docs/fit-wlc-gent.csv",
        "--closure",
        "equibiaxial",
    ];
    args.iter().chain(extra).map(|s| s.to_string()).collect()
}

/// The sample data set of docs/ gives back the paper's fit, b = -5, jm = 65, within its errors.
#[test]
fn the_sample_data_set_gives_back_the_papers_fit() {
    let out = ok(&sample_fit(&[]));
    assert!(out.contains("wlc-gent fitted to 40 points (4 load(s)"), "{out}");
    let v = json(&sample_fit(&["--json"]));
    for (name, t) in [("b", -5.0), ("jm", 65.0)] {
        let p = &v["parameters"][name];
        let (value, stderr) = (p["value"].as_f64().unwrap(), p["stderr"].as_f64().unwrap());
        assert!((value - t).abs() < 3.0 * stderr, "{name} = {value} ± {stderr}");
    }
}

/// The rows of a sample CSV of docs/ past its header comments and column line, split at commas.
fn sample_rows(name: &str) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(format!("docs/{name}")).unwrap();
    text.lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect()
}

/// docs/fit-vhb.csv is docs/fit-wlc-gent.csv in kPa and kV for mu = 40 kPa, eps_r = 4.7,
/// h = 1 mm (dead_load_kpa = 40 s, voltage_kv = e h sqrt(mu / (eps_r eps0)) / 1e3, 31.0032 kV per
/// unit of e), and the fit gives back mu = 40 kPa with b = -5, jm = 65 within its errors; the
/// JSON's `mu` is the fitted mu as a unit string, absent for dimensionless data.
#[test]
fn the_physical_sample_gives_back_mu_and_the_papers_fit() {
    let kv_per_e = 1e-3 * (40e3_f64 / (4.7 * 8.8541878128e-12)).sqrt() / 1e3;
    assert!((kv_per_e - 31.0032).abs() < 1e-4, "{kv_per_e}");
    let (physical, dimensionless) = (sample_rows("fit-vhb.csv"), sample_rows("fit-wlc-gent.csv"));
    assert_eq!(physical.len(), 40);
    for (p, d) in physical.iter().zip(&dimensionless) {
        let [lambda, kpa, kv] = p[..] else { panic!("{p:?}") };
        let [s, l, e] = d[..] else { panic!("{d:?}") };
        assert_eq!((lambda, kpa), (l, 40.0 * s));
        assert!((kv - kv_per_e * e).abs() <= 5e-7, "{kv} kV for e = {e}");
    }
    let v = vhb_fit();
    for (name, t) in [("b", -5.0), ("jm", 65.0), ("mu", 40.0)] {
        let p = &v["parameters"][name];
        let (value, stderr) = (p["value"].as_f64().unwrap(), p["stderr"].as_f64().unwrap());
        assert!((value - t).abs() < 3.0 * stderr, "{name} = {value} ± {stderr}");
    }
    let mu = v["parameters"]["mu"]["value"].as_f64().unwrap();
    assert_eq!(v["mu"], format!("{mu} kPa"));
    assert!((mu - 40.0).abs() < 0.1, "mu = {mu} kPa");
    assert!(json(&sample_fit(&["--json"])).get("mu").is_none());
}
