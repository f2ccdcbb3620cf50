//! Verdicts read from the history of a run: three films whose failure a one-output test
//! misreads, and the grid-resolution keys and warning of the summary.
//!
//! The scenes are written out here (the built-in scenes are tuned to resolve what grows;
//! these are not, on purpose): a free neo-Hookean film with beta = 0 and thermal fluctuations
//! on a coarse grid, a free Gent film (J_m = 97.2) ramped through its snap, and a free WLC-Gent
//! film under dead load with beta = 0.

use thinning::run::{Mechanism, Status, Summary};
use thinning::scene::Scene;

use crate::common::{onset_fields, run_text, scratch, thinning};

/// A free neo-Hookean film (equibiaxial, no dead load, beta = 0), 32^2 on 16 x 16, thermal
/// fluctuations, ramped slowly through E_c = 0.680 and the Hessian peak E_h = 0.68736.
const COARSE_THERMAL: &str = r#"
name = "coarse-thermal"
[film]
kind = "unconstrained"
material = "neo-hookean"
closure = "equibiaxial"
dead_load = 0.0
beta = 0.0
[grid]
n = [32, 32]
length = [16.0, 16.0]
[initial]
noise = 0.0
seed = 4
[fluctuations]
temperature = 1e-8
seed = 5
[voltage]
points = [[0.0, 0.60], [10.0, 0.675], [40.0, 0.69]]
[time]
scheme = "euler"
dt = 1e-2
t_end = 50.0
[output]
every = 0.25
"#;

/// A free Gent film (J_m = 97.2, no dead load), 64^2 on 4 x 4, ramped 0.64 -> 0.72 over
/// t = 40 without fluctuations: its branch jumps to a stiffened one past the Hessian peak.
const GENT_SNAP: &str = r#"
name = "gent-snap"
[film]
kind = "unconstrained"
material = "gent:jm=97.2"
closure = "equibiaxial"
dead_load = 0.0
beta = 0.0
[grid]
n = [64, 64]
length = [4.0, 4.0]
[initial]
noise = 1e-4
seed = 4
[voltage]
points = [[0.0, 0.64], [40.0, 0.72]]
[time]
scheme = "euler"
dt = 1e-2
t_end = 40.0
[output]
every = 0.25
"#;

/// A free WLC-Gent film (b = -5, J_m = 65) under dead load 2 (no Hessian peak, E_c = 0.2127),
/// beta = 0, 128^2 on 0.25 x 0.25, ramped 0.205 -> 0.235.
const DEADLOAD_UNREGULARISED: &str = r#"
name = "deadload-unregularised"
[film]
kind = "unconstrained"
material = "wlc-gent:b=-5,jm=65"
closure = "equibiaxial"
dead_load = 2.0
beta = 0.0
[grid]
n = [128, 128]
length = [0.25, 0.25]
[initial]
noise = 1e-4
seed = 5
[voltage]
points = [[0.0, 0.205], [1.0, 0.235]]
[time]
scheme = "euler"
dt = 1e-4
t_end = 1.0
[output]
every = 0.01
"#;

/// E_c and the Hessian peak E_h of the scene's film (none for a film without a peak).
fn thresholds(text: &str) -> (f64, Option<f64>) {
    onset_fields(&Scene::parse(text, &[]).unwrap().problem.film)
}

/// The index of the output at field `e`.
fn output_at(s: &Summary, e: f64) -> usize {
    s.series.iter().position(|o| o.diagnostics.e == e).unwrap()
}

/// The coarse thermal film loses its branch while uniform, one output past E_h (the ramp moves E
/// by 0.015 / 30 x 0.25 = 1.25e-4 an output), and collapses later: a snap-through at the fold,
/// not localised thinning at the collapse; with beta = 0 the grid is not resolved.
#[test]
fn a_film_that_loses_its_branch_while_uniform_snaps_through_at_the_fold() {
    let (_, eh) = thresholds(COARSE_THERMAL);
    let eh = eh.unwrap();
    let s = run_text(COARSE_THERMAL, &[]);
    let f = s.failure;
    assert_eq!(f.mechanism, Mechanism::SnapThrough);
    let e = f.e_failure.unwrap();
    assert_eq!(f.e_fold, Some(e));
    assert!(eh < e && e <= eh + 1.25e-4 + 1e-12, "fold at {e}, E_h {eh}");
    let at = &s.series[output_at(&s, e)].diagnostics;
    assert!(at.max_lambda3 - at.min_lambda3 < 0.01 * at.min_lambda3, "{at:?}");
    assert_eq!(s.status, Status::Runaway);
    assert!(s.e_final > e);
    let r = s.resolution;
    assert!(!r.resolved && r.fastest_wavelength.is_none() && r.points_per_wavelength.is_none());
}

/// The Gent film snaps onto its stiffened branch: the branch jumps one output past E_h, then a
/// few points sit on the stiff branch while the rest thickens (max / min > 10), and the run
/// completes: a snap-through at the jump, never none.
#[test]
fn a_coexistence_after_a_jump_is_a_snap_through_though_the_run_completes() {
    let (_, eh) = thresholds(GENT_SNAP);
    let eh = eh.unwrap();
    let s = run_text(GENT_SNAP, &[]);
    assert_eq!(s.status, Status::Completed);
    let f = s.failure;
    assert_eq!(f.mechanism, Mechanism::SnapThrough);
    let e = f.e_failure.unwrap();
    assert_eq!(f.e_fold, Some(e));
    // the ramp moves E by 0.08 / 40 x 0.25 = 5e-4 an output
    assert!(eh < e && e <= eh + 5e-4 + 1e-12, "jump at {e}, E_h {eh}");
    let jump = output_at(&s, e);
    let (before, after) = (&s.series[jump - 1], &s.series[jump]);
    let (l0, l1) = (before.lambda3_homogeneous.unwrap(), after.lambda3_homogeneous.unwrap());
    assert!(l1 < 0.1 * l0, "lambda3^0 {l0} -> {l1}");
    let last = &s.series.last().unwrap().diagnostics;
    assert!(last.max_lambda3 > 10.0 * last.min_lambda3, "{last:?}");
}

/// The unregularised film under dead load has no fold; its grid-scale pattern localises
/// (RMS / mean >= 0.05 or depth half the mean) above E_c within the ramp, and the run, which
/// completes, is localised thinning that the grid decides: not resolved.
#[test]
fn an_unregularised_pattern_that_localises_is_localised_thinning_and_unresolved() {
    let (ec, eh) = thresholds(DEADLOAD_UNREGULARISED);
    assert_eq!(eh, None);
    let s = run_text(DEADLOAD_UNREGULARISED, &[]);
    assert_eq!(s.status, Status::Completed);
    let f = s.failure;
    assert_eq!((f.mechanism, f.e_fold), (Mechanism::LocalisedThinning, None));
    let e = f.e_failure.unwrap();
    assert!(ec < e && e < 0.235, "failure at {e}, E_c {ec}");
    // an event before the end of a run that completed: read from the history, not the end
    assert!(e < s.e_final, "failure at {e}, final {}", s.e_final);
    assert!(!s.resolution.resolved && !s.resolution.long_wave);
}

/// An unresolved run warns on stderr, saying what to set, unless --quiet; the JSON has the keys.
#[test]
fn an_unresolved_run_warns_on_stderr_unless_quiet() {
    let dir = scratch("verdicts-warning");
    let scene = dir.join("coarse.toml");
    std::fs::write(&scene, COARSE_THERMAL.replace("t_end = 50.0", "t_end = 36.0")).unwrap();
    let out = thinning(&["run", scene.to_str().unwrap(), "--json"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("warning: the outcome of this run depends on the grid")
            && stderr.contains("film.beta > 0")
            && stderr.contains("grid.n"),
        "{stderr}"
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["resolved"], false);
    assert!(v["fastest_wavelength"].is_null() && v["points_per_wavelength"].is_null());
    assert_eq!(v["mechanism"], "snap-through");
    assert!(v["e_fold"].as_f64().unwrap() > 0.687);
    let quiet = thinning(&["run", scene.to_str().unwrap(), "--json", "--quiet"]);
    assert_eq!(quiet.status.code(), Some(0));
    assert!(!String::from_utf8_lossy(&quiet.stderr).contains("warning"));
    let v: serde_json::Value = serde_json::from_slice(&quiet.stdout).unwrap();
    assert_eq!(
        (&v["mechanism"], &v["resolved"]),
        (&"snap-through".into(), &false.into())
    );
}
