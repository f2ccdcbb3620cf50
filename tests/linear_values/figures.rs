//! `thinning curve` (the rows of Figs. 4, 5 and the SM figure) and `thinning table --json` against
//! their formulas and the branches solved here.

use crate::common::{json, ok};
use crate::typed::material::Mat;

use super::model::{ec_41, Free};
use super::{close, f, num};

/// `thinning curve ... --out -`: the rows as (curve, param, lambda, e).
fn curve_rows(args: &[&str]) -> Vec<(String, String, f64, f64)> {
    let mut all = vec!["curve"];
    all.extend(args);
    all.extend(["--out", "-"]);
    let text = ok(&all);
    let mut lines = text.lines().skip_while(|l| *l != "curve,param,lambda,e");
    assert!(lines.next().is_some(), "no CSV header in {text}");
    lines
        .map_while(|l| {
            let r: Vec<&str> = l.split(',').collect();
            (r.len() == 4).then(|| (r[0].to_string(), r[1].to_string(), f(r[2]), f(r[3])))
        })
        .collect()
}

/// Fig. 4's rows: E_c/sqrt(2/3) of (4.1) at lambda1 = lambda, lambda2 = lambda^(-1/2), for
/// Arruda-Boyce n = 2, 3 evaluated here.
#[test]
fn creasing_curve_rows_are_the_threshold_formula() {
    let rows = curve_rows(&[
        "creasing-uniaxial",
        "--material",
        "arruda-boyce:n=2..3",
        "--points",
        "50",
    ]);
    assert_eq!(rows.len(), 100);
    for (curve, param, l, e) in &rows {
        assert_eq!(curve, "ec-normalised");
        let n: f64 = f(param.strip_prefix("arruda-boyce:n=").unwrap());
        let want = ec_41(Mat::ArrudaBoyce { n }, *l, l.powf(-0.5)) / (2.0f64 / 3.0).sqrt();
        close(*e, want, 1e-12, &format!("{param} at lambda = {l}"));
    }
}

/// Fig. 5's rows for the paper's WLC-Gent fit: E0 of (4.2) on each branch, E_c (4.1) along it,
/// and the crossing and Hessian markers of the branch solved here.
#[test]
fn dead_load_curve_rows_are_the_branch_solved_here() {
    let m = Mat::WlcGent { b: -5.0, jm: 65.0 };
    let rows = curve_rows(&["pullin-deadload", "--dead-load", "0.5,1,2", "--points", "60"]);
    let load = |param: &str| f(param.strip_prefix("s=").unwrap());
    let mut markers = 0;
    for (curve, param, l, e) in &rows {
        let at = format!("{curve} {param} at lambda = {l}");
        match curve.as_str() {
            "e0" => {
                // compared squared: at the unloaded stretch E0^2 is 0 to rounding, which a square
                // root would amplify; rounding is eps times the larger term of (4.2)
                let fr = Free { m, s: load(param) };
                let scale = 2.0 * m.w1(2.0 * l * l + l.powi(-4)) / (l * l) + fr.s / l.powi(3);
                let want = fr.e0_sq(*l).max(0.0);
                assert!(
                    (e * e - want).abs() <= 1e-12 * scale,
                    "{at}: E0^2 = {}, want {want}",
                    e * e
                );
            }
            "ec" => close(*e, Free { m, s: 0.0 }.ec_sq(*l).sqrt(), 1e-12, &at),
            "crossing" => {
                let (l_c, e_c) = Free { m, s: load(param) }.crossing();
                close(*l, l_c, 1e-10, &at);
                close(*e, e_c, 1e-10, &at);
                markers += 1;
            }
            "hessian" => {
                let (l_h, e_h) = Free { m, s: load(param) }.peak().unwrap();
                close(*l, l_h, 1e-10, &at);
                close(*e, e_h, 1e-10, &at);
                markers += 1;
            }
            other => panic!("curve {other}"),
        }
    }
    // three crossings, and peaks at s = 0.5 and 1 (none at 2: Fig. 5)
    assert_eq!(markers, 5);
    assert_eq!(rows.iter().filter(|r| r.0 == "e0").count(), 3 * 60);
}

/// The SM figure's rows: E0(l2) = (l1 l2)^-2 sqrt(l1^2 l2^3 (l2 - s2) - 1) (neo-Hookean, fixed
/// lambda1) on each branch and E_c = sqrt(2/3) / max(l1, l2) along it, with a traction.
#[test]
fn fixed_lambda1_curve_rows_are_the_supplementary_closed_form() {
    let rows = curve_rows(&[
        "pullin-fixed-lambda1",
        "--lambda1",
        "1.5,3",
        "--traction",
        "0.2",
        "--points",
        "40",
    ]);
    assert_eq!(rows.iter().filter(|r| r.0 == "e0" || r.0 == "ec").count(), 4 * 40);
    for (curve, param, l2, e) in rows.iter().filter(|r| r.0 == "e0" || r.0 == "ec") {
        let l1 = f(param.strip_prefix("lambda1=").unwrap());
        let at = format!("{curve} {param} at lambda2 = {l2}");
        if curve == "ec" {
            close(*e, ec_41(Mat::NeoHookean, l1, *l2), 1e-12, &at);
            continue;
        }
        // squared, as E0 is 0 at the unloaded stretch to rounding (eps times l1^2 l2^4)
        let want = (l1 * l1 * l2.powi(3) * (l2 - 0.2) - 1.0).max(0.0) / (l1 * l2).powi(4);
        let scale = l1 * l1 * l2.powi(4) / (l1 * l2).powi(4);
        assert!(
            (e * e - want).abs() <= 1e-12 * scale,
            "{at}: E0^2 = {}, want {want}",
            e * e
        );
    }
}

/// `thinning table --json`: the published numbers as Table 1 of the paper prints them
/// (docs/model.md section 4) and each closed form's value evaluated here.
#[test]
fn table_json_numbers_are_the_paper_and_the_closed_forms() {
    let v = json(&["table", "--json"]);
    let cases = v["cases"].as_array().unwrap();
    let published = |c: usize, who: &str| {
        let p = &cases[c][who]["published"];
        (num(p, "low"), num(p, "high"))
    };
    assert_eq!(published(0, "experiment"), (0.85, 0.85));
    assert_eq!(published(0, "other_theory"), (1.03, 1.03));
    assert_eq!(published(0, "this_theory"), (0.816, 0.816));
    assert_eq!(published(1, "experiment"), (0.678, 0.686));
    assert_eq!(published(1, "other_theory"), (0.687, 0.687));
    assert_eq!(published(1, "this_theory"), (0.680, 0.680));
    let closed = |c: usize, who: &str| cases[c][who]["closed_form"].clone();
    close(
        num(&closed(0, "this_theory"), "e_c_value"),
        (2.0f64 / 3.0).sqrt(),
        1e-15,
        "sqrt(2/3)",
    );
    let pullin = closed(1, "this_theory");
    close(
        num(&pullin, "e_c_value"),
        2f64.sqrt() / 3f64.powf(2.0 / 3.0),
        1e-15,
        "sqrt(2)/3^(2/3)",
    );
    close(num(&pullin, "lambda_value"), 3f64.powf(1.0 / 6.0), 1e-15, "3^(1/6)");
    let hessian = closed(1, "other_theory");
    close(
        num(&hessian, "e_c_value"),
        0.75f64.sqrt() * 2f64.powf(-1.0 / 3.0),
        1e-15,
        "sqrt(3)/2 2^(-1/3)",
    );
    close(num(&hessian, "lambda_value"), 2f64.cbrt(), 1e-15, "2^(1/3)");
    // the computed values: (4.1) at the unit stretch, and the free neo-Hookean branch solved here
    close(
        num(&cases[0]["this_theory"], "e_c"),
        ec_41(Mat::NeoHookean, 1.0, 1.0),
        1e-15,
        "creasing",
    );
    assert_eq!(num(&cases[0]["this_theory"], "lambda"), 1.0);
    let free = Free {
        m: Mat::NeoHookean,
        s: 0.0,
    };
    let ((l_c, e_c), (l_h, e_h)) = (free.crossing(), free.peak().unwrap());
    close(num(&cases[1]["this_theory"], "e_c"), e_c, 1e-12, "pull-in");
    close(num(&cases[1]["this_theory"], "lambda"), l_c, 1e-12, "pull-in stretch");
    close(num(&cases[1]["other_theory"], "e_c"), e_h, 1e-12, "Hessian");
    close(num(&cases[1]["other_theory"], "lambda"), l_h, 1e-12, "Hessian stretch");
}
