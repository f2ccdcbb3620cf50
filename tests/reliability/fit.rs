//! Hostile data for `thinning fit` and hostile TOML for scenes and sweeps: a fit pinned to its
//! domain bound, points on no loading branch, files too short to fit, and TOML syntax errors, each
//! refused naming the file and the line (and for TOML the column, with the line and a caret).

use std::path::Path;

use crate::common::{fails, scratch, thinning};

fn write(dir: &Path, name: &str, text: &str) -> String {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path.to_string_lossy().into_owned()
}

fn fit_args<'a>(family: &'a str, path: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec!["fit", family, "--data", path, "--closure", "equibiaxial"];
    args.extend_from_slice(extra);
    args
}

/// `0.5,L,0.1` for L = 1000..20000: the best Gent puts jm a few hundred above the largest I - 3
/// of the points (8e8), the last point fitted exactly at the lock; the bound is within its
/// standard error, so the fit is refused naming jm, its bound and the line that sets it.
#[test]
fn a_fit_pinned_to_the_lock_is_refused_naming_the_parameter_and_the_bound() {
    let dir = scratch("reliability-fit-lock");
    let mut text = "dead_load,lambda,e\n".to_string();
    for k in 1..=20 {
        text.push_str(&format!("0.5,{},0.1\n", 1000 * k));
    }
    let path = write(&dir, "lock.csv", &text);
    fails(
        2,
        &fit_args("gent", &path, &[]),
        &[
            "lock.csv",
            "jm = ",
            "lower bound 799999997",
            "line 21 (dead_load 0.5, lambda 20000, e 0.1)",
        ],
    );
}

/// The sample data plus a point at lambda 0.9 under dead load 0.5 (below every branch of that
/// load): the line, its values and what is wrong with it are named.
#[test]
fn a_point_off_every_branch_is_named_by_its_line() {
    let dir = scratch("reliability-fit-off");
    let sample = std::fs::read_to_string("docs/fit-wlc-gent.csv").unwrap();
    let path = write(&dir, "off.csv", &format!("{sample}0.5,0.9,0.3\n"));
    fails(
        2,
        &fit_args("wlc-gent", &path, &[]),
        &[
            "off.csv",
            "line 48 (dead_load 0.5, lambda 0.9, e 0.3)",
            "wlc-gent materials tried",
            "below the unloaded stretch",
        ],
    );
}

/// Physical data of eps_r = 4.7 read with `--eps-r 3`: no mu puts every point on its branch; the
/// closest material and the lines it leaves off are named.
#[test]
fn physical_points_off_their_branches_are_named_by_their_lines() {
    let dir = scratch("reliability-fit-physical");
    let sample = std::fs::read_to_string("docs/fit-wlc-gent.csv").unwrap();
    let (mu, eps, h): (f64, f64, f64) = (20.5e3, 4.7 * 8.8541878128e-12, 0.5e-3);
    let mut text = "dead_load_kpa,lambda,voltage_kv\n".to_string();
    for line in sample.lines().filter(|l| !l.starts_with('#')).skip(1) {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        let kv = v[2] * h * (mu / eps).sqrt() / 1e3;
        text.push_str(&format!("{},{},{kv}\n", v[0] * mu / 1e3, v[1]));
    }
    let path = write(&dir, "vhb.csv", &text);
    fails(
        2,
        &fit_args("wlc-gent", &path, &["--eps-r", "3", "--thickness", "0.5mm"]),
        &[
            "vhb.csv",
            "no single wlc-gent material puts every point on a loading branch",
            "kPa, leaves 1 off",
            "line 12 (dead_load_kpa 20.5, lambda 1.355207, voltage_kv 2.4651",
            "below the unloaded stretch",
            "permittivity and the thickness",
        ],
    );
}

#[test]
fn files_too_short_to_fit_are_refused_naming_the_file() {
    let dir = scratch("reliability-fit-short");
    let header = write(&dir, "header.csv", "# nothing measured\ndead_load,lambda,e\n");
    fails(
        2,
        &fit_args("gent", &header, &[]),
        &["header.csv", "0 point(s) cannot fit 1 parameter(s)"],
    );
    let one = write(&dir, "one.csv", "dead_load,lambda,e\n0.5,1.3,0.3\n");
    fails(
        2,
        &fit_args("gent", &one, &[]),
        &["one.csv", "1 point(s) cannot fit 1 parameter(s)"],
    );
    let empty = write(&dir, "empty.csv", "");
    fails(2, &fit_args("gent", &empty, &[]), &["empty.csv", "no header"]);
}

/// Exact Gent data of jm = 0.05 at no load, which lock at lambda 1.067 before their branch meets
/// the E_c curve: the fit is made, its predicted failure is not, and that failure of the
/// computation (exit 1) names the file and the load.
#[test]
fn a_failure_after_the_fit_names_the_file_and_the_load() {
    let dir = scratch("reliability-fit-no-failure");
    let jm = 0.05f64;
    let mut text = "dead_load,lambda,e\n".to_string();
    for k in 1..=8 {
        let l = 1.0 + 0.004 * k as f64;
        let i = 2.0 * l * l + l.powi(-4);
        let e2 = 2.0 * (l.powi(-2) - l.powi(-8)) * jm / (2.0 * (jm - (i - 3.0)));
        text.push_str(&format!("0,{l},{}\n", e2.sqrt()));
    }
    let path = write(&dir, "locked.csv", &text);
    let out = thinning(&fit_args("gent", &path, &[]));
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.starts_with(&format!(
            "error: data '{path}': the fitted branch under load 0: no crossing of E0 with the E_c curve"
        )),
        "{err}"
    );
}

/// Run `args`, expect exit code 2 and stderr of exactly `expected`.
fn refused_with(args: &[&str], expected: &str) {
    let out = thinning(args);
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert_eq!(err, expected, "{args:?}");
}

/// A scene's TOML syntax error gives file:line:column, the line and a caret under the column; an
/// unknown key in the file too.
#[test]
fn a_scene_toml_error_gives_file_line_column_and_a_caret() {
    let dir = scratch("reliability-toml-scene");
    let path = write(&dir, "bad.toml", "# a scene\n[grid]\nn = [64 64]\n");
    refused_with(
        &["run", &path],
        &format!("error: scene: invalid array; expected `]`\n --> {path}:3:9\n  |\n3 | n = [64 64]\n  |         ^\n"),
    );
    let path = write(&dir, "key.toml", "[film]\nbetta = 3\n");
    let out = thinning(&["run", &path]);
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.starts_with("error: scene: film.betta: unknown field `betta`"),
        "{err}"
    );
    assert!(
        err.ends_with(&format!(" --> {path}:2:1\n  |\n2 | betta = 3\n  | ^^^^^\n")),
        "{err}"
    );
}

/// A `--set` value that opens an array and is not TOML names the key, the value and where it fails.
#[test]
fn a_set_value_that_is_not_toml_is_named() {
    fails(
        2,
        &["run", "--set", "grid.n=[64 64]"],
        &[
            "scene key grid.n",
            "--set value '[64 64]' is not TOML at its character 5",
            "expected `]`",
        ],
    );
}

/// A sweep's TOML error gives file:line:column and the line, for `sweep` and for `sweep merge`
/// of a directory whose sweep.toml is damaged.
#[test]
fn a_sweep_toml_error_gives_file_line_column_and_a_caret() {
    let dir = scratch("reliability-toml-sweep");
    let text = "scene = \"creasing-spots\"\n[[axis]]\nkey = \"film.beta\"\nvalues = \"x\"\n";
    let path = write(&dir, "sweep.toml", text);
    let out_dir = dir.join("out");
    let expected = format!(
        "error: sweep: axis[0].values: invalid type: string \"x\", expected a sequence\n --> {path}:4:10\n  |\n4 | values = \"x\"\n  |          ^^^\n"
    );
    refused_with(&["sweep", &path, "--out", out_dir.to_str().unwrap()], &expected);
    refused_with(&["sweep", "merge", dir.to_str().unwrap()], &expected);
}
