//! How films fail: dielectric breakdown at the first output whose true field E / min lambda3
//! reaches `film.breakdown_field`, and the summary's mechanism of the first failure event.

use std::ops::ControlFlow;

use thinning::run::{run, Mechanism, Status, Summary};
use thinning::scene::Scene;

use crate::common::closed_form::{bisect, free_neo_hookean_e_h};
use crate::common::{fails, json, ok, run_text, scene_text, UNREGULARISED_PULLIN};

fn summary(name: &str, sets: &[&str]) -> Summary {
    run_text(&scene_text(name), sets)
}

/// E / min lambda3 of every output.
fn true_fields(s: &Summary) -> Vec<f64> {
    s.series
        .iter()
        .map(|o| o.diagnostics.e / o.diagnostics.min_lambda3)
        .collect()
}

/// pullin-snap at 64^2 without a breakdown field: the first output whose E / min lambda3 reaches
/// 1.2 is found in its series; with film.breakdown_field = 1.2 the run's last output is exactly
/// that one, the earlier outputs are the same, and the status is breakdown.
#[test]
fn breakdown_stops_at_the_first_output_whose_true_field_reaches_it() {
    let free = summary("pullin-snap", &["grid.n=[64,64]"]);
    let fields = true_fields(&free);
    let k = fields.iter().position(|&f| f >= 1.2).unwrap();
    assert!(k > 10 && k + 1 < fields.len(), "{k} of {}", fields.len());
    let broken = summary("pullin-snap", &["grid.n=[64,64]", "film.breakdown_field=1.2"]);
    assert_eq!(broken.status, Status::Breakdown);
    assert_eq!(broken.status.to_string(), "breakdown");
    assert_eq!(broken.series.len(), k + 1);
    assert_eq!(broken.series[..], free.series[..k + 1]);
    let last = &broken.series[k].diagnostics;
    assert_eq!((broken.t_final, broken.e_final), (last.t, last.e));
    let reason = broken.reason.unwrap();
    assert!(
        reason.starts_with(&format!("the true field E/lambda3 = {:.4}", fields[k]))
            && reason.contains(" at (X1, X2) = (")
            && reason.ends_with("reached film.breakdown_field = 1.2"),
        "{reason}"
    );
}

/// creasing-below's true field stays below 1.5: with a breakdown field of 1.5 it
/// completes with the same outputs as without.
#[test]
fn a_field_below_breakdown_completes_as_before() {
    let free = summary("creasing-below", &["grid.n=[48,48]"]);
    let high = summary("creasing-below", &["grid.n=[48,48]", "film.breakdown_field=1.5"]);
    assert!(true_fields(&free).iter().all(|&f| f < 1.5));
    assert_eq!(high.status, Status::Completed);
    assert_eq!(high.series, free.series);
    assert_eq!(high.reason, None);
}

/// `thinning run` of a breakdown: exit code 0, the status and reason in the summary; bad
/// breakdown fields are bad input naming the key.
#[test]
fn breakdown_exits_zero_and_bad_fields_are_bad_input() {
    let v = json(&[
        "run",
        "pullin-snap",
        "--set",
        "grid.n=[32,32]",
        "--set",
        "film.breakdown_field=1.0",
        "--json",
        "--quiet",
    ]);
    assert_eq!(v["status"], "breakdown");
    assert!(
        v["reason"]
            .as_str()
            .unwrap()
            .contains("reached film.breakdown_field = 1"),
        "{v}"
    );
    for bad in ["0", "-1", "nan", "inf"] {
        fails(
            2,
            &["run", "pullin-snap", "--set", &format!("film.breakdown_field={bad}")],
            &["film.breakdown_field", "must be finite and > 0"],
        );
    }
}

/// (t, mean, min, RMS about the mean) of a field, computed here from the grid values.
fn moments(t: f64, lambda3: ndarray::ArrayView2<'_, f64>) -> (f64, f64, f64, f64) {
    let n = lambda3.len() as f64;
    let mean = lambda3.sum() / n;
    let min = lambda3.fold(f64::INFINITY, |m, &v| m.min(v));
    let rms = (lambda3.fold(0.0, |s, &v| s + (v - mean) * (v - mean)) / n).sqrt();
    (t, mean, min, rms)
}

/// The summary of scene `name` with `sets`, and the moments of every output's field.
fn history(name: &str, sets: &[&str]) -> (Summary, Vec<(f64, f64, f64, f64)>) {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let s = Scene::parse(&scene_text(name), &sets).unwrap();
    let mut seen = Vec::new();
    let summary = run(&s.problem, &mut |f| {
        seen.push(moments(f.output.diagnostics.t, f.lambda3));
        ControlFlow::Continue(())
    })
    .unwrap();
    (summary, seen)
}

/// creasing-no-minimiser at 48^2, held at 1.05 E_c, localises by grid-scale thinning before
/// it runs away: the event is the first output whose field, measured here, has its thinnest
/// point at half the mean or its RMS at 5% of the mean, earlier than the runaway; its E is the
/// protocol's at that output's time, and the report says both.
#[test]
fn grid_scale_thinning_localises_before_the_runaway() {
    let (s, seen) = history("creasing-no-minimiser", &["grid.n=[48,48]"]);
    assert_eq!(s.status, Status::Runaway);
    assert_eq!(s.failure.mechanism, Mechanism::LocalisedThinning);
    let first = seen
        .iter()
        .find(|&&(_, mean, min, rms)| mean - min >= 0.5 * mean || rms >= 0.05 * mean)
        .unwrap();
    assert_eq!(s.failure.t_failure, Some(first.0));
    assert!(first.0 < s.t_final, "event {} at the runaway {}", first.0, s.t_final);
    let voltage = Scene::parse(&scene_text("creasing-no-minimiser"), &[])
        .unwrap()
        .problem
        .voltage;
    let e = voltage.at(first.0);
    assert_eq!(s.failure.e_failure, Some(e));
    let report = ok(&["run", "creasing-no-minimiser", "--set", "grid.n=[48,48]", "--quiet"]);
    let line = format!("\nfailure    localised-thinning at E = {e:.4}, t = {:.3}\n", first.0);
    assert!(report.contains(&line), "{line} not in {report}");
}

/// pullin-snap without regularisation ([`UNREGULARISED_PULLIN`]) at 64^2 passes the fold at
/// E_h (the closed form sqrt(3)/2 2^(-1/3)): the homogeneous state, there at one output, is
/// gone at the next (within the ramp's 0.12 / 40 x 0.25 = 7.5e-4 of E_h), while the film is
/// homogeneous to round-off: a snap-through there, the fold's E; the film then thins
/// homogeneously until it runs away later.
#[test]
fn pullin_snap_fails_by_snap_through_at_the_fold() {
    let (s, seen) = history(
        "pullin-snap",
        &[&UNREGULARISED_PULLIN[..], &["grid.n=[64,64]"]].concat(),
    );
    let eh = free_neo_hookean_e_h();
    let f = s.failure;
    assert_eq!(f.mechanism, Mechanism::SnapThrough);
    let e = f.e_failure.unwrap();
    assert_eq!(f.e_fold, Some(e));
    assert!(eh < e && e <= eh + 7.5e-4 + 1e-12, "fold at {e}, E_h {eh}");
    let k = s.series.iter().position(|o| o.diagnostics.e == e).unwrap();
    assert!(s.series[k].lambda3_homogeneous.is_none() && s.series[k - 1].lambda3_homogeneous.is_some());
    let (_, mean, min, rms) = seen[k];
    assert!(rms < 1e-9 * mean && mean - min < 1e-9 * mean, "{:?}", seen[k]);
    assert_eq!(s.status, Status::Runaway);
    assert!(s.e_final > e + 0.005, "{}", s.e_final);
}

/// creasing-below never fails: mechanism none, e_failure and t_failure null in the JSON, and
/// the report's failure line says none.
#[test]
fn a_film_that_does_not_fail_has_no_mechanism() {
    let v = json(&["run", "creasing-below", "--set", "grid.n=[48,48]", "--json", "--quiet"]);
    assert_eq!(v["status"], "completed");
    assert_eq!(v["mechanism"], "none");
    assert!(v["e_failure"].is_null() && v["t_failure"].is_null(), "{v}");
    let report = ok(&["run", "creasing-below", "--set", "grid.n=[48,48]", "--quiet"]);
    assert!(report.contains("\nfailure    none\n"), "{report}");
}

/// The Hessian peak of a free Gent film (`jm`) under an equibiaxial field without dead load, solved
/// here: the first maximum of E0^2 = (lambda^-2 - lambda^-8) / (1 - (I - 3)/Jm) as lambda grows
/// from 1 ((4.2) with Gent's W' = 1/(2 (1 - (I - 3)/Jm)), I = 2 lambda^2 + lambda^-4), where the
/// numerator of its derivative, (8 lambda^-9 - 2 lambda^-3) (Jm - I + 3) + (lambda^-2 - lambda^-8)
/// I'(lambda), turns negative.
fn free_gent_e_h(jm: f64) -> f64 {
    let i = |l: f64| 2.0 * l * l + l.powi(-4);
    let slope = |l: f64| {
        (8.0 * l.powi(-9) - 2.0 * l.powi(-3)) * (jm - i(l) + 3.0)
            + (l.powi(-2) - l.powi(-8)) * (4.0 * l - 4.0 * l.powi(-5))
    };
    let past = (1..).map(|k| 1.0 + 0.01 * k as f64).find(|&l| slope(l) < 0.0).unwrap();
    let l = bisect(slope, past - 0.01, past);
    ((l.powi(-2) - l.powi(-8)) / (1.0 - (i(l) - 3.0) / jm)).sqrt()
}

/// A Gent film (J_m = 10), unconstrained, ramped 0.5 -> 1.2 past its Hessian peak E_h
/// ([`free_gent_e_h`]: 0.7118 at lambda3^0 = 0.572): the homogeneous state jumps from
/// lambda3^0 ~ 0.57 to the stiffened branch at ~ 0.24, and the film follows it and stays there to
/// t_end. The run completes, and the snap is its failure event, at the output where lambda3^0
/// jumps (within the ramp's 0.7 / 40 x 0.25 = 4.4e-3 of E_h).
#[test]
fn a_snap_onto_a_stiffened_branch_is_a_failure_of_a_completed_run() {
    let s = summary(
        "pullin-snap",
        &[
            &UNREGULARISED_PULLIN[..],
            &[
                "grid.n=[32,32]",
                "film.material=\"gent:jm=10\"",
                "voltage.points=[[0.0,0.5],[40.0,1.2]]",
            ],
        ]
        .concat(),
    );
    assert_eq!(s.status, Status::Completed);
    let f = s.failure;
    assert_eq!(f.mechanism, Mechanism::SnapThrough);
    let e = f.e_failure.unwrap();
    assert_eq!(f.e_fold, Some(e));
    let eh = free_gent_e_h(10.0);
    assert!(e > eh && e <= eh + 4.4e-3, "{e}, E_h {eh}");
    let k = s.series.iter().position(|o| o.diagnostics.e == e).unwrap();
    let (l0, l1) = (
        s.series[k - 1].lambda3_homogeneous.unwrap(),
        s.series[k].lambda3_homogeneous.unwrap(),
    );
    assert!(l0 > 0.5 && l1 < 0.25, "lambda3^0 {l0} -> {l1}");
    assert_eq!(f.t_failure, Some(s.series[k].diagnostics.t));
    let last = s.series.last().unwrap();
    let stiff = last.lambda3_homogeneous.unwrap();
    assert!(
        stiff < 0.25 && (last.diagnostics.min_lambda3 - stiff).abs() < 1e-3,
        "{last:?}"
    );
}
