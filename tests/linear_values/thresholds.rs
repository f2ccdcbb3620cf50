//! `thinning map` (constrained and free films) and `thinning threshold --json` against (4.1) and
//! the roots and branches solved here.

use crate::common::{equibiaxial, json};
use crate::typed::material::Mat;

use super::model::{ec_41, Constrained, Free};
use super::{close, csv, f, num};

/// `thinning map --film constrained --out`: the grid evenly spaced, each E_c (4.1) evaluated here
/// (to rounding, incompressible), or the compressible root solved here (with --kappa), and the
/// direction the larger stretch picks.
#[test]
fn constrained_map_is_the_threshold_at_every_point() {
    for (material, m, kappa, points) in [
        ("neo-hookean", Mat::NeoHookean, None, 5),
        ("gent:jm=20", Mat::Gent { jm: 20.0 }, None, 4),
        ("neo-hookean", Mat::NeoHookean, Some(1000.0), 3),
        ("arruda-boyce:n=3", Mat::ArrudaBoyce { n: 3.0 }, Some(30.0), 3),
    ] {
        let p = points.to_string();
        let mut args = vec!["map", "--film", "constrained", "--material", material];
        args.extend(["--lambda1", "1..3", "--lambda2", "1..2", "--points", &p]);
        let k = kappa.map(|k: f64| k.to_string());
        if let Some(k) = &k {
            args.extend(["--kappa", k]);
        }
        let (header, rows) = csv("linear-values-map", &args);
        assert_eq!(header, "lambda1,lambda2,e_c,direction");
        assert_eq!(rows.len(), points * points);
        for (idx, r) in rows.iter().enumerate() {
            let t = |i: usize| i as f64 / (points - 1) as f64;
            let (l1, l2) = (1.0 + 2.0 * t(idx % points), 1.0 + t(idx / points));
            close(f(&r[0]), l1, 1e-15, "lambda1");
            close(f(&r[1]), l2, 1e-15, "lambda2");
            let (want, tol) = match kappa {
                None => (ec_41(m, l1, l2), 1e-14),
                Some(kappa) => (Constrained { m, l1, l2, kappa }.e_c(), 1e-10),
            };
            close(
                f(&r[2]),
                want,
                tol,
                &format!("{material} kappa {kappa:?}: E_c at ({l1}, {l2})"),
            );
            let direction = if l1 > l2 {
                "x2"
            } else if l2 > l1 {
                "x1"
            } else {
                "both"
            };
            assert_eq!(r[3], direction, "({l1}, {l2})");
        }
    }
}

/// The failure of a free equibiaxial film as the test solves its branch (4.2): (E_c, E_h or none,
/// mechanism, E of the first failure). Snap-through where the peak comes first on the loading path.
fn failure(fr: Free) -> (f64, Option<f64>, &'static str, f64) {
    let (l_c, e_c) = fr.crossing();
    match fr.peak() {
        Some((l_h, e_h)) if l_h < l_c => (e_c, Some(e_h), "snap-through", e_h),
        peak => (e_c, peak.map(|p| p.1), "catastrophic-thinning", e_c),
    }
}

/// `thinning map --film unconstrained --out`: at every (dead load, jm) the crossing, the Hessian
/// peak (empty without one), the mechanism and the failure field of the branch solved here.
#[test]
fn failure_map_is_each_branch_solved_here() {
    for (spec, family, jm) in [
        ("gent:jm=20..40", "jm", (20.0, 40.0)),
        ("wlc-gent:b=-5,jm=40..80", "jm", (40.0, 80.0)),
    ] {
        let args = ["--material", spec, "--dead-load", "0..1", "--points", "3"];
        let (header, rows) = csv("linear-values-failure", &equibiaxial("map", &args));
        assert_eq!(header, format!("dead_load,{family},e_failure,mechanism,e_c,e_hessian"));
        assert_eq!(rows.len(), 9);
        let mut mechanisms = Vec::new();
        for (idx, r) in rows.iter().enumerate() {
            let s = 0.5 * (idx % 3) as f64;
            let p = jm.0 + 0.5 * (jm.1 - jm.0) * (idx / 3) as f64;
            assert_eq!((f(&r[0]), f(&r[1])), (s, p), "row {idx}");
            let m = if spec.starts_with("gent") {
                Mat::Gent { jm: p }
            } else {
                Mat::WlcGent { b: -5.0, jm: p }
            };
            let (e_c, e_h, mechanism, e_failure) = failure(Free { m, s });
            let at = format!("{spec} at s = {s}, jm = {p}");
            close(f(&r[4]), e_c, 1e-10, &format!("E_c, {at}"));
            match e_h {
                Some(e_h) => close(f(&r[5]), e_h, 1e-10, &format!("E_h, {at}")),
                None => assert_eq!(r[5], "", "{at}: no peak"),
            }
            assert_eq!(r[3], mechanism, "{at}");
            close(f(&r[2]), e_failure, 1e-10, &format!("failure field, {at}"));
            mechanisms.push(mechanism);
        }
        // the maps hold both mechanisms, and a branch without a peak
        assert!(
            mechanisms.contains(&"snap-through") && mechanisms.contains(&"catastrophic-thinning"),
            "{spec}"
        );
    }
}

/// `thinning threshold --json`: a compressible constrained film's E_c and lambda3 (the root solved
/// here), and each number of a free film (the paper's WLC-Gent fit under dead load 0.5, a Gent film
/// without) from its branch solved here.
#[test]
fn threshold_json_is_the_root_solved_here() {
    for (m, spec, l1, l2, kappa) in [
        (Mat::NeoHookean, "neo-hookean", 1.5, 1.0, 1000.0),
        (Mat::Gent { jm: 20.0 }, "gent:jm=20", 1.0, 1.5, 50.0),
    ] {
        let (st, k) = (format!("{l1},{l2}"), kappa.to_string());
        let v = json(&[
            "threshold",
            "--film",
            "constrained",
            "--material",
            spec,
            "--stretch",
            &st,
            "--kappa",
            &k,
            "--json",
        ]);
        let c = Constrained { m, l1, l2, kappa };
        let e_c = c.e_c();
        close(num(&v, "e_c"), e_c, 1e-10, &format!("{spec}: E_c"));
        close(num(&v, "lambda3"), c.state(e_c), 1e-10, &format!("{spec}: lambda3"));
        assert_eq!(
            (num(&v, "lambda1"), num(&v, "lambda2"), num(&v, "kappa")),
            (l1, l2, kappa)
        );
    }
    for (m, spec, s) in [
        (Mat::WlcGent { b: -5.0, jm: 65.0 }, "wlc-gent:b=-5,jm=65", 0.5),
        (Mat::Gent { jm: 97.0 }, "gent:jm=97", 0.0),
    ] {
        let load = s.to_string();
        let v = json(&equibiaxial(
            "threshold",
            &["--material", spec, "--dead-load", &load, "--json"],
        ));
        let fr = Free { m, s };
        let ((l_c, e_c), (l_h, e_h)) = (fr.crossing(), fr.peak().unwrap());
        close(num(&v, "e_c"), e_c, 1e-10, "E_c");
        for key in ["lambda_at_onset", "lambda1", "lambda2"] {
            close(num(&v, key), l_c, 1e-10, key);
        }
        close(num(&v, "lambda3"), l_c.powi(-2), 1e-10, "lambda3");
        close(num(&v, "e_hessian"), e_h, 1e-10, "E_h");
        close(num(&v, "lambda_hessian"), l_h, 1e-10, "lambda_h");
        close(num(&v, "lambda_unloaded"), fr.unloaded(), 1e-12, "the unloaded stretch");
        assert_eq!(v["mechanism"], failure(fr).2, "{spec}");
        assert_eq!(v["unstable_direction"], "both");
    }
}
