//! Scenes: every bad-scene class is rejected naming its key; the shipped scenes show what the
//! manual (docs/simulator.md) says they show.

use std::f64::consts::PI;
use std::ops::ControlFlow;

use crate::common::closed_form::{bisect, free_neo_hookean_e_c, free_neo_hookean_e_h, ConstrainedNeoHookean};
use crate::common::{adaptive_scene, fails, onset_fields, run_text, scene_text};
use crate::linear_values::model::{Constrained, Free};
use crate::typed::material::Mat;
use thinning::model::{Closure, Film, Linearisation};
use thinning::run::{run, Frame, Mechanism, Problem, Status, Summary};
use thinning::scene::{Scene, SceneError, DEFAULT_SCENE};

fn rejected(sets: &[&str], key: &str) {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let err = Scene::parse(DEFAULT_SCENE, &sets).expect_err("accepted a bad scene");
    let msg = err.to_string();
    assert!(msg.contains(key), "{sets:?}: '{msg}' does not name {key}");
}

#[test]
fn bad_scenes_are_rejected_naming_the_key() {
    rejected(&["grid.n=[0,4]"], "grid.n");
    rejected(&["grid.length=[0.0,1.0]"], "grid.length");
    rejected(&["film.stretch=[-1.0,1.0]"], "film.stretch");
    rejected(&["film.kappa=-2.0"], "film.kappa");
    rejected(&["film.beta=-1e-3"], "film.beta");
    rejected(&["time.t_end=0.0"], "time.t_end");
    rejected(&["time.tolerance=1e-6"], "time.dt");
    rejected(&["voltage.points=[[1.0,0.5],[0.5,0.6]]"], "voltage.points");
    rejected(&["film.closure=\"equibiaxial\""], "film.closure");
    rejected(&["film.material=\"rubber\""], "film.material");
    rejected(&["time.scheme=\"rk45\""], "time.scheme");
    rejected(&["film.colour=\"red\""], "colour");
    rejected(&["grid.n=\"big\""], "grid");
    // neither dt nor tolerance
    let text = DEFAULT_SCENE.replace("dt = 2e-2\n", "");
    assert!(matches!(Scene::parse(&text, &[]), Err(SceneError::Invalid { key, .. }) if key == "time.dt"));
}

/// `thinning run SCENE` (a built-in scene), shortened, with `sets`: exit 2, one line naming every
/// one of `needles` (shortened so that a scene wrongly accepted is over quickly).
fn run_refused_in(scene: &str, sets: &[&str], needles: &[&str]) {
    let mut args = vec!["run", scene, "--quiet", "--set", "time.t_end=0.1"];
    for s in sets {
        args.extend(["--set", s]);
    }
    fails(2, &args, needles);
}

/// [`run_refused_in`] the default scene.
fn run_refused(sets: &[&str], needles: &[&str]) {
    run_refused_in("creasing-spots", sets, needles);
}

// Arrays take exactly their number of entries: serde's fixed arrays would read the first ones
// and drop the rest without a word.

#[test]
fn film_stretch_takes_exactly_two_entries() {
    run_refused(&["film.stretch=[1.5, 1.0, 7.0]"], &["film.stretch", "exactly 2", "3"]);
    run_refused(&["film.stretch=[1.5]"], &["film.stretch", "exactly 2", "1"]);
}

#[test]
fn grid_n_takes_exactly_two_entries() {
    run_refused(&["grid.n=[1, 1, 5]"], &["grid.n", "exactly 2", "3"]);
}

#[test]
fn grid_length_takes_exactly_two_entries() {
    run_refused(&["grid.length=[16.0, 16.0, 1.0]"], &["grid.length", "exactly 2", "3"]);
}

#[test]
fn a_voltage_point_takes_exactly_two_entries() {
    run_refused(
        &["voltage.points=[[0.0, 0.7], [10.0, 0.7, 9.0]]"],
        &["voltage.points[1]", "exactly 2", "3"],
    );
}

#[test]
fn an_initial_mode_takes_exactly_three_entries() {
    run_refused(
        &["initial.modes=[[1, 0, 1e-3, 5.0]]"],
        &["initial.modes[0]", "exactly 3", "[m1, m2, amplitude]"],
    );
    run_refused(
        &["initial.modes=[[1, 0, 1e-3], [2, 0]]"],
        &["initial.modes[1]", "exactly 3", "[m1, m2, amplitude]"],
    );
}

/// The default scene starts from lambda3 = 0.9229 at E(0) = 0.7: a threshold at or above it stops
/// the run at once.
#[test]
fn runaway_lambda3_must_lie_below_the_initial_state() {
    run_refused(&["time.runaway_lambda3=2"], &["time.runaway_lambda3", "below", "0.92"]);
    run_refused(&["time.runaway_lambda3=0.923"], &["time.runaway_lambda3", "below"]);
}

// Initial states outside the model are bad input naming the key, found when the scene is read.

#[test]
fn initial_noise_must_keep_lambda3_positive() {
    run_refused(&["initial.noise=10"], &["initial.noise", "> 0", "0.92"]);
}

#[test]
fn initial_modes_must_keep_lambda3_positive() {
    run_refused(&["initial.modes=[[8, 0, 1e6]]"], &["initial.modes", "> 0", "0.92"]);
}

/// Gent with Jm = 0.5 locks at Ibar - 3 = 0.5; noise 0.5 takes lambda3 down to 0.5, past it.
#[test]
fn initial_noise_must_keep_lambda3_inside_the_material() {
    run_refused(
        &["film.material=\"gent:jm=0.5\"", "initial.noise=0.5"],
        &["initial.noise", "domain"],
    );
}

#[test]
fn film_dead_load_must_leave_a_homogeneous_state() {
    run_refused_in(
        "pullin-snap",
        &["film.dead_load=1e300"],
        &["film.dead_load", "homogeneous"],
    );
}

#[test]
fn fixed_lambda1_must_leave_a_homogeneous_state() {
    run_refused_in(
        "pullin-snap",
        &["film.closure=\"fixed-lambda1\"", "film.lambda1=1e300"],
        &["film.lambda1", "homogeneous"],
    );
}

/// pullin-snap snaps through at E = 0.687: a protocol that starts above it has no initial state.
#[test]
fn a_voltage_that_starts_past_the_snap_through_is_bad_input() {
    run_refused_in(
        "pullin-snap",
        &["voltage.points=[[0.0, 0.75]]"],
        &["voltage.points", "E(0) = 0.75", "homogeneous"],
    );
}

/// Each output's E, homogeneous lambda3^0 and the mean, min and RMS of lambda3, recomputed from
/// the run's frames (the field itself, not the summary's diagnostics).
#[derive(Default)]
struct Outputs {
    e: Vec<f64>,
    branch: Vec<Option<f64>>,
    mean: Vec<f64>,
    min: Vec<f64>,
    rms: Vec<f64>,
}

impl Outputs {
    fn see(&mut self, frame: &Frame<'_>) {
        let field = frame.lambda3;
        let n = field.len() as f64;
        let mean = field.sum() / n;
        let var = field.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n;
        self.e.push(frame.output.diagnostics.e);
        self.branch.push(frame.output.lambda3_homogeneous);
        self.mean.push(mean);
        self.min.push(field.iter().copied().fold(f64::INFINITY, f64::min));
        self.rms.push(var.sqrt());
    }

    /// The first output past the fold: lambda3^0 gone, or jumped by more than 20% of its last value.
    fn fold(&self) -> Option<usize> {
        (1..self.e.len()).find(|&i| match (self.branch[i - 1], self.branch[i]) {
            (Some(old), Some(new)) => (new - old).abs() > 0.2 * old,
            (Some(_), None) => true,
            _ => false,
        })
    }

    /// The first localised output: (mean - min)/mean >= 0.5 or RMS/mean >= 0.05.
    fn localised(&self) -> Option<usize> {
        (0..self.e.len()).find(|&i| {
            let m = self.mean[i];
            (m - self.min[i]) / m >= 0.5 || self.rms[i] / m >= 0.05
        })
    }
}

/// A run's verdict under the rules of docs/simulator.md, found from its outputs: the mechanism,
/// the failure's and the fold's output, and the resolution of the fastest mode.
#[derive(Debug)]
struct Verdict {
    mechanism: Mechanism,
    e_failure: Option<f64>,
    e_fold: Option<f64>,
    /// the field the linear theory is taken at: the failure's (the last output without one;
    /// the last on the branch past a fold)
    e_reference: f64,
    /// grid points per fastest wavelength 2 pi / k_f, k_f = sqrt(-a / (2 beta)) (none when nothing
    /// grows or beta = 0)
    points_per_wavelength: Option<f64>,
    resolved: bool,
}

/// 4 sqrt 2 points per fastest wavelength: the Nyquist wavenumber holds the unstable band
/// (k < sqrt 2 k_f) and its quadratic products (up to 2 sqrt 2 k_f).
const RESOLVED: f64 = 4.0 * std::f64::consts::SQRT_2;

fn verdict(problem: &Problem, s: &Summary, o: &Outputs) -> Verdict {
    let fold = o.fold();
    let ended = matches!(s.status, Status::Runaway | Status::Breakdown).then(|| o.e.len() - 1);
    let thinned = [o.localised(), ended].into_iter().flatten().min();
    let failure = [fold, thinned].into_iter().flatten().min();
    let mechanism = match (fold, thinned) {
        (Some(f), t) if t.is_none_or(|t| f <= t) => Mechanism::SnapThrough,
        (_, Some(_)) => Mechanism::LocalisedThinning,
        _ => Mechanism::None,
    };
    let mut reference = failure.unwrap_or(o.e.len() - 1);
    if let Some(f) = fold.filter(|&f| reference >= f) {
        reference = f - 1;
    }
    let e_reference = o.e[reference];
    let lin = Linearisation::at(&problem.film, e_reference).unwrap();
    let (a, beta) = (lin.unstable_coefficient(), problem.beta);
    let grid = &problem.grid;
    let dx = (grid.length[0] / grid.n[0] as f64).max(grid.length[1] / grid.n[1] as f64);
    let (points_per_wavelength, resolved) = if a >= 0.0 || (beta > 0.0 && a * a / (2.0 * beta) <= lin.phi2) {
        (None, true)
    } else if beta == 0.0 {
        (None, false)
    } else {
        let ppw = 2.0 * PI / (-a / (2.0 * beta)).sqrt() / dx;
        (Some(ppw), ppw >= RESOLVED)
    };
    Verdict {
        mechanism,
        e_failure: failure.map(|i| o.e[i]),
        e_fold: fold.map(|i| o.e[i]),
        e_reference,
        points_per_wavelength,
        resolved,
    }
}

/// A built-in scene run with `sets`: its problem, summary and verdict.
fn judged(name: &str, sets: &[&str]) -> (Problem, Summary, Verdict) {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let problem = Scene::parse(&scene_text(name), &sets).unwrap().problem;
    let mut o = Outputs::default();
    let s = run(&problem, &mut |f| {
        o.see(f);
        ControlFlow::Continue(())
    })
    .unwrap();
    let v = verdict(&problem, &s, &o);
    assert_summary_says(&s, &v);
    (problem, s, v)
}

/// The summary's verdict keys are the verdict found here from the frames.
fn assert_summary_says(s: &Summary, v: &Verdict) {
    let f = s.failure;
    assert_eq!(
        (f.mechanism, f.e_failure, f.e_fold),
        (v.mechanism, v.e_failure, v.e_fold),
        "{v:?}"
    );
    let r = s.resolution;
    assert_eq!(r.resolved, v.resolved, "{r:?} {v:?}");
    match (r.points_per_wavelength, v.points_per_wavelength) {
        (Some(a), Some(b)) => assert!((a - b).abs() <= 1e-9 * b, "{a} {b}"),
        (a, b) => assert_eq!(a, b),
    }
    assert_eq!(r.resolution_field, Some(v.e_reference));
}

/// E_c and the Hessian peak E_h of pullin-snap's and pullin-thermal's film, the free neo-Hookean
/// film without dead load, in closed form (Table 1: 0.680 and 0.687).
fn pullin_fields() -> (f64, f64) {
    (free_neo_hookean_e_c(), free_neo_hookean_e_h())
}

/// The showcase onset: the failure by localised thinning within 3% of E_c (and above it).
fn assert_localised_within_3_percent(s: &Summary, v: &Verdict) {
    let ec = s.e_c.unwrap();
    let e = v.e_failure.unwrap();
    assert_eq!(v.mechanism, Mechanism::LocalisedThinning, "{v:?}");
    assert!(ec < e && e <= 1.03 * ec, "failure at {e}, E_c {ec}");
    assert!(v.resolved, "{v:?}");
}

/// creasing-spots (E_c = 0.8019 for kappa = 2, solved here as [`ConstrainedNeoHookean`]) runs
/// away by localised thinning within 3% of E_c, after the fastest mode first grows (its linear
/// onset, the first output past a^2 / (2 beta) = phi'', 0.8147, solved here), in circular spots (anisotropy <k2^2>/<k1^2> near 1), resolved (6.5 points per fastest
/// wavelength at 128^2).
#[test]
fn creasing_spots_runs_away_in_resolved_spots_within_3_percent_of_ec() {
    let (problem, s, v) = judged("creasing-spots", &[]);
    assert_eq!(s.status, Status::Runaway);
    assert_localised_within_3_percent(&s, &v);
    let Film::Constrained { kappa, .. } = problem.film else {
        panic!("{:?}", problem.film)
    };
    let film = ConstrainedNeoHookean { kappa };
    let (e_c, e_lin) = (film.e_c(), film.linear_onset(problem.beta));
    assert!((s.e_c.unwrap() - e_c).abs() < 1e-9, "E_c {:?}, {e_c}", s.e_c);
    // the first output at or past the continuum's onset: the output before it lies below
    let linear = s.e_linear_onset.unwrap();
    let at = s
        .series
        .iter()
        .find(|o| o.diagnostics.e == linear)
        .unwrap()
        .diagnostics
        .t;
    let before = problem.voltage.at(at - problem.every);
    assert!(
        before < e_lin && e_lin <= linear,
        "linear onset {linear}, {e_lin}, before {before}"
    );
    let (onset, e) = (s.e_onset.unwrap(), v.e_failure.unwrap());
    assert!(linear <= onset && onset <= e, "onset {onset}, failure {e}");
    assert!(e_lin < e && e <= 1.03 * e_c, "failure {e}, E_lin {e_lin}, E_c {e_c}");
    assert_eq!(format!("{:?}", s.pattern.kind), "Spots");
    let a = s.pattern.anisotropy.unwrap();
    assert!((0.5..=2.0).contains(&a), "anisotropy {a}");
}

/// creasing-stripes (lambda1 = 1.5, E_c = 0.5585 solved here as
/// [`linear_values::model::Constrained`](Constrained)) runs away by localised thinning within 3%
/// of E_c and past the continuum's linear onset (a2^2 / (2 beta) = phi'' at the homogeneous
/// state, solved here), in stripes whose wavevector lies along X2 (crests along X1), resolved.
#[test]
fn creasing_stripes_runs_away_in_resolved_stripes_along_x1_within_3_percent_of_ec() {
    let (problem, s, v) = judged("creasing-stripes", &[]);
    assert_eq!(s.status, Status::Runaway);
    assert_localised_within_3_percent(&s, &v);
    let Film::Constrained {
        material,
        lambda1,
        lambda2,
        kappa,
        ..
    } = problem.film
    else {
        panic!("{:?}", problem.film)
    };
    let film = Constrained {
        m: Mat::from(&material),
        l1: lambda1,
        l2: lambda2,
        kappa,
    };
    let e_c = film.e_c();
    assert!((s.e_c.unwrap() - e_c).abs() < 1e-9, "E_c {:?}, {e_c}", s.e_c);
    let sigma_max = |e: f64| {
        let x = film.state(e);
        let a = film.unstable(film.a(x, e)).min(0.0);
        a * a / (2.0 * problem.beta) - film.phi2(x, e)
    };
    let e_lin = bisect(sigma_max, e_c, 1.2 * e_c);
    let e = v.e_failure.unwrap();
    assert!(e_lin < e && e <= 1.03 * e_c, "failure {e}, E_lin {e_lin}, E_c {e_c}");
    assert_eq!(format!("{:?}", s.pattern.kind), "Stripes");
    let [k1, k2] = s.pattern.wavevector;
    assert!(k2.abs() > 10.0 * k1.abs(), "wavevector [{k1}, {k2}] not along X2");
    assert!(s.pattern.anisotropy.unwrap() > 10.0);
}

/// creasing-below at 0.95 E_c: nothing fails, nothing is unstable (a > 0), and the seeded mode
/// (2, 0) of wavelength 16 / 2 = 8 is the final pattern and decays at the linear-theory rate
/// s = phi'' + 2 a k^2 (3.630; phi'', a and E_c of the constrained neo-Hookean film evaluated
/// here, [`ConstrainedNeoHookean`], and the model's linearisation checked against them), slowed by the first-order scheme's stabilisation to
/// s / (1 + dt Lambda) per unit time: between 0.9 s and s at dt s = 0.07.
#[test]
fn creasing_below_completes_and_its_seeded_mode_decays_at_the_linear_rate() {
    let (problem, s, v) = judged("creasing-below", &[]);
    assert_eq!(s.status, Status::Completed);
    assert_eq!((v.mechanism, v.e_failure), (Mechanism::None, None));
    assert!(v.resolved && v.points_per_wavelength.is_none(), "{v:?}");
    assert_eq!(s.pattern.wavelength, Some(8.0));
    let Film::Constrained { kappa, .. } = problem.film else {
        panic!("{:?}", problem.film)
    };
    let (film, e) = (ConstrainedNeoHookean { kappa }, v.e_reference);
    assert!((e - 0.95 * film.e_c()).abs() < 1e-5, "E = {e}, E_c {}", film.e_c());
    let x = film.lambda3(e);
    let (phi2, a) = (film.phi2(x, e), film.a(x, e));
    let lin = Linearisation::at(&problem.film, e).unwrap();
    assert!(
        (lin.phi2 - phi2).abs() < 1e-9 * phi2 && (lin.a1 - a).abs() < 1e-9 * a && a > 0.0,
        "{lin:?}: phi'' {phi2}, a {a} at lambda3 = {x}"
    );
    let k = 2.0 * PI / 8.0;
    let rate = phi2 + 2.0 * a * k * k;
    let (first, last) = (&s.series[5], s.series.last().unwrap());
    let measured =
        (first.diagnostics.amplitude / last.diagnostics.amplitude).ln() / (last.diagnostics.t - first.diagnostics.t);
    assert!(
        0.9 * rate <= measured && measured <= rate,
        "decay {measured}, linear theory {rate}"
    );
}

/// creasing-no-minimiser (beta = 0, 1.05 E_c): runs away by localised thinning at the grid scale;
/// not resolved, since the fastest mode is the grid's cut-off.
#[test]
fn creasing_no_minimiser_runs_away_at_the_grid_scale_unresolved() {
    let (_, s, v) = judged("creasing-no-minimiser", &[]);
    assert_eq!(s.status, Status::Runaway);
    assert_eq!(v.mechanism, Mechanism::LocalisedThinning);
    assert!(!v.resolved && v.points_per_wavelength.is_none(), "{v:?}");
}

/// A snap-through at the fold: the failure is the first output whose E on the scene's protocol
/// lies past E_h (the output before it on the branch, at or below E_h), the fold's output; the
/// run goes on past it to its runaway; the grid resolves the fastest mode at the last state on
/// the branch.
fn assert_snaps_at_the_fold(problem: &Problem, s: &Summary, v: &Verdict) {
    let (_, eh) = pullin_fields();
    let k = (0..)
        .find(|&k| problem.voltage.at(k as f64 * problem.every) > eh)
        .unwrap();
    let (before, t) = ((k - 1) as f64 * problem.every, k as f64 * problem.every);
    let (e, t_failure) = (v.e_failure.unwrap(), s.failure.t_failure.unwrap());
    assert_eq!(v.mechanism, Mechanism::SnapThrough, "{v:?}");
    assert_eq!(v.e_fold, Some(e));
    assert!(
        (t_failure - t).abs() <= 1e-9 * t && e == problem.voltage.at(t_failure),
        "snap at E = {e}, t = {t_failure}; E_h {eh} is passed at t = {t}, E = {}",
        problem.voltage.at(t)
    );
    assert!(problem.voltage.at(before) <= eh && eh < e, "E_h {eh}, snap at {e}");
    assert!(s.t_final > t_failure, "runaway at t = {} not after the snap", s.t_final);
    assert!(v.resolved, "{v:?}");
}

/// pullin-snap (free neo-Hookean film, beta = 1e-6, E_h = 0.68736, ramp 0.001 per unit time from
/// E = 0.68, outputs every 0.1): a snap-through at the fold, at the first output past E_h, then
/// the run away; resolved.
#[test]
fn pullin_snap_snaps_through_at_the_fold_resolved() {
    let (problem, s, v) = judged("pullin-snap", &[]);
    assert_eq!(s.status, Status::Runaway);
    assert_snaps_at_the_fold(&problem, &s, &v);
}

/// pullin-thermal (pullin-snap's film with thermal fluctuations): localised thinning between
/// E_c = 0.6799 and E_h = 0.6874, before any fold; resolved (7.3 points per fastest wavelength).
#[test]
fn pullin_thermal_thins_locally_below_the_hessian_peak_resolved() {
    let (_, s, v) = judged("pullin-thermal", &[]);
    let (ec, eh) = pullin_fields();
    assert_eq!(s.status, Status::Runaway);
    assert_eq!((v.mechanism, v.e_fold), (Mechanism::LocalisedThinning, None), "{v:?}");
    let e = v.e_failure.unwrap();
    assert!(ec < e && e < eh, "failure at {e}, E_c {ec}, E_h {eh}");
    assert!(v.resolved, "{v:?}");
}

/// pullin-thermal without fluctuations (and without initial noise) stays homogeneous and snaps
/// through at the fold.
#[test]
fn pullin_thermal_without_fluctuations_snaps_through_at_the_fold() {
    let (problem, s, v) = judged("pullin-thermal", &["fluctuations.temperature=0"]);
    assert_eq!(s.status, Status::Runaway);
    assert_snaps_at_the_fold(&problem, &s, &v);
}

/// The onset E_c of a free WLC-Gent film (`b`, `jm`) under the equibiaxial dead load `s`, solved
/// here: the first crossing of E0^2 = 2 (lambda^-2 - lambda^-8) W'(I) - s lambda^-3 (4.2) with
/// E_c(lambda)^2 = (4/3) W'(I) / lambda^2 (4.1) as lambda grows from 1, with W' of docs/model.md's
/// WLC-Gent W by hand: W'(I) = (1/2) Jm^2 / ((Jm - u) (Jm + B u / (1 + B))), u = I - 3.
fn free_wlc_gent_e_c(b: f64, jm: f64, s: f64) -> f64 {
    let w1 = |l: f64| {
        let u = 2.0 * l * l + l.powi(-4) - 3.0;
        0.5 * jm * jm / ((jm - u) * (jm + b * u / (1.0 + b)))
    };
    let e_c2 = |l: f64| 4.0 / 3.0 * w1(l) / (l * l);
    let gap = |l: f64| 2.0 * (l.powi(-2) - l.powi(-8)) * w1(l) - s * l.powi(-3) - e_c2(l);
    let past = (1..).map(|k| 1.0 + 1e-3 * k as f64).find(|&l| gap(l) >= 0.0).unwrap();
    e_c2(bisect(gap, past - 1e-3, past)).sqrt()
}

/// pullin-deadload (WLC-Gent b = -5, Jm = 65, dead load 2: E_c = 0.2127 ([`free_wlc_gent_e_c`]),
/// no Hessian peak): fails
/// by localised thinning within 3% of E_c, in stripes whose wavevector lies along X1 (the strip
/// is narrower than any unstable wavelength across), resolved; the lock stops the thinning and the
/// run completes.
#[test]
fn pullin_deadload_thins_locally_within_3_percent_of_ec_resolved() {
    let (problem, s, v) = judged("pullin-deadload", &[]);
    assert!(onset_fields(&problem.film).1.is_none());
    let e_c = free_wlc_gent_e_c(-5.0, 65.0, 2.0);
    assert!((s.e_c.unwrap() - e_c).abs() < 1e-9, "E_c {:?}, {e_c}", s.e_c);
    assert_eq!(s.status, Status::Completed);
    assert_localised_within_3_percent(&s, &v);
    assert_eq!(format!("{:?}", s.pattern.kind), "Stripes");
    assert_eq!(s.pattern.wavevector[1], 0.0);
}

/// V = E h sqrt(mu / (eps_r eps0)) in kV for the vhb scenes' `[units]` (mu = 40.04087685259228
/// kPa, h = 1 mm, eps_r = 4.7), written out from the formula.
fn vhb_kilovolts(e: f64) -> f64 {
    let (mu, h, eps_r, eps0): (f64, f64, f64, f64) = (40.04087685259228e3, 1e-3, 4.7, 8.8541878128e-12);
    e * h * (mu / (eps_r * eps0)).sqrt() / 1e3
}

/// A vhb scene's failure in physical units: V_c from the model's `e_c` by the formula, the summary's
/// `physical` the same conversions, the failure within 3% above V_c, and on the scene's ramp
/// `v0 + rate t` (kV, kV/s) at its time in seconds (half the flow's time: eta/mu = 0.5 s). Returns
/// (V_c, V_failure, t_failure in s).
fn assert_vhb_failure(e_c: f64, s: &Summary, v: &Verdict, (v0, rate): (f64, f64)) -> (f64, f64, f64) {
    let units = s.units.unwrap();
    assert!(
        (units.mu_pa - 40e3).abs() < 0.1e3 && units.eps_r == 4.7 && units.thickness_m == 1e-3,
        "{units:?}"
    );
    let vc = vhb_kilovolts(e_c);
    let p = s.physical.unwrap();
    let (vf, tf) = (p.v_failure_kv.unwrap(), p.t_failure_s.unwrap());
    assert!((p.v_c_kv.unwrap() - vc).abs() <= 1e-9 * vc, "{p:?}, V_c {vc}");
    assert!((vf - vhb_kilovolts(v.e_failure.unwrap())).abs() <= 1e-9 * vf, "{p:?}");
    assert!(vc < vf && vf <= 1.03 * vc, "failure at {vf} kV, V_c {vc} kV");
    assert!((tf - 0.5 * s.failure.t_failure.unwrap()).abs() <= 1e-12 * tf, "{p:?}");
    assert!(
        (vf - (v0 + rate * tf)).abs() <= 1e-9 * vf,
        "{vf} kV at {tf} s off the ramp"
    );
    (vc, vf, tf)
}

/// vhb-creasing (a 1 mm VHB-like film, mu = 40 kPa, eps_r = 4.7, on a rigid substrate at 300 K,
/// ramped at 0.1 kV/s from 20 kV): runs away by localised thinning within 3% of V_c, in circular
/// spots; resolved. V_c is the compressible root of the constrained WLC-Gent film solved apart
/// from the library (`linear_values::model::Constrained`, (3.2)-(3.3) with the typed W'),
/// 24.873 kV. 300 K is k_B T / (mu h^3).
#[test]
fn vhb_creasing_thins_locally_within_3_percent_of_vc() {
    let (problem, s, v) = judged("vhb-creasing", &[]);
    let t = 1.380649e-23 * 300.0 / (40.04087685259228e3 * 1e-9);
    assert!((problem.fluctuations.temperature - t).abs() <= 1e-12 * t);
    assert_eq!(s.status, Status::Runaway);
    assert_localised_within_3_percent(&s, &v);
    let Film::Constrained { material, kappa, .. } = problem.film else {
        panic!("{:?}", problem.film)
    };
    let film = Constrained {
        m: Mat::from(&material),
        l1: 1.0,
        l2: 1.0,
        kappa,
    };
    let (vc, _, _) = assert_vhb_failure(film.e_c(), &s, &v, (20.0, 0.1));
    // the V_c its description gives
    assert_eq!(format!("{vc:.2}"), "24.87");
    assert_eq!(format!("{:?}", s.pattern.kind), "Spots");
}

/// vhb-deadload (vhb-creasing's film free under an equibiaxial dead load of 80 kPa, no Hessian
/// peak): localised thinning within 3% of V_c on the ramp 6.4 kV + 1.8 kV/s t, stripes whose
/// crests run along X2, completed at the lock; resolved. V_c is where the branch (4.2) meets
/// (4.1), solved apart from the library (`linear_values::model::Free` with the typed W'), 6.605 kV.
#[test]
fn vhb_deadload_thins_locally_within_3_percent_of_vc_resolved() {
    let (problem, s, v) = judged("vhb-deadload", &[]);
    let Film::Unconstrained {
        closure: Closure::Equibiaxial { dead_load },
        ..
    } = problem.film
    else {
        panic!("{:?}", problem.film)
    };
    assert!(
        (dead_load * 40.04087685259228e3 - 80e3).abs() <= 1e-9 * 80e3,
        "s = {dead_load}"
    );
    let Film::Unconstrained { material, .. } = &problem.film else {
        unreachable!("matched above")
    };
    let film = Free {
        m: Mat::from(material),
        s: dead_load,
    };
    assert!(film.peak().is_none(), "a Hessian peak at {:?}", film.peak());
    assert!(onset_fields(&problem.film).1.is_none());
    assert_eq!(s.status, Status::Completed);
    assert_localised_within_3_percent(&s, &v);
    let (vc, _, _) = assert_vhb_failure(film.crossing().1, &s, &v, (6.4, 1.8));
    // the V_c its description gives
    assert_eq!(format!("{vc:.3}"), "6.605");
    assert_eq!(format!("{:?}", s.pattern.kind), "Stripes");
    assert_eq!(s.pattern.wavevector[1], 0.0);
}

/// A slow ramp with beta = 0: E_c <= e_linear_onset <= e_onset <= 1.02 E_c, and e_linear_onset
/// approaches E_c as the grid is refined.
#[test]
fn slow_ramp_onsets_bracket_the_threshold_and_converge_with_n() {
    let base = scene_text("creasing-no-minimiser");
    let mut gaps = Vec::new();
    for n in [32, 64, 128] {
        let s = run_text(
            &base,
            &[
                &format!("grid.n=[{n},{n}]"),
                "grid.length=[4.0,4.0]",
                "voltage.points=[[0.0,0.78],[40.0,0.84]]",
                "time.t_end=40.0",
                "time.dt=1e-2",
                "output.every=0.1",
            ],
        );
        let ec = s.e_c.unwrap();
        let lin = s.e_linear_onset.expect("no linear onset");
        let on = s.e_onset.expect("no onset");
        assert!(
            ec <= lin && lin <= on && on <= 1.02 * ec,
            "N={n}: E_c {ec}, linear {lin}, onset {on}"
        );
        gaps.push(lin - ec);
    }
    assert!(
        gaps[1] < gaps[0] && gaps[2] < gaps[1],
        "linear onsets do not approach E_c: {gaps:?}"
    );
}

/// Every file in scenarios/ is a built-in scene with the same text, and nothing else is (its
/// directories, such as sweeps/, hold other files).
#[test]
fn the_built_in_scenes_are_the_scenario_files() {
    let dir = format!("{}/scenarios", env!("CARGO_MANIFEST_DIR"));
    let mut names = Vec::new();
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            continue;
        }
        let name = path.file_stem().unwrap().to_str().unwrap().to_string();
        assert_eq!(
            thinning::scene::built_in(&name),
            Some(std::fs::read_to_string(&path).unwrap().as_str()),
            "{name}"
        );
        names.push(name);
    }
    assert_eq!(names.len(), thinning::scene::BUILT_IN.len());
    assert_eq!(
        thinning::scene::built_in("creasing-spots.toml"),
        Some(thinning::scene::DEFAULT_SCENE)
    );
    assert_eq!(thinning::scene::built_in("no-such-scene"), None);
}

// Step counts, outputs, tolerances and grids that would make a run hang or overflow are bad
// input naming the key, the count and the limit.

#[test]
fn fixed_step_and_output_counts_are_bounded_by_max_steps() {
    // 0.1 / 1e-12 = 10^11 steps, 0.1 / 1e-300 = 10^299 outputs, both > the default 10^7
    run_refused(
        &["time.dt=1e-12"],
        &["time.dt", "100000000000 steps", "time.max_steps = 10000000"],
    );
    run_refused(
        &["output.every=1e-300"],
        &["output.every", "outputs", "time.max_steps = 10000000"],
    );
    // the key is read: 0.1 / 0.02 = 5 steps are more than 4
    run_refused(
        &["time.max_steps=4"],
        &["time.dt", "0.02 = 5 steps", "time.max_steps = 4"],
    );
    run_refused(&["time.max_steps=0"], &["time.max_steps", ">= 1", "got 0"]);
    // 60 / 0.02 = 3000 steps are allowed, 60 / 1e-3 = 60000 outputs are not
    rejected(&["time.max_steps=5000", "output.every=1e-3"], "output.every");
}

/// The default scene with adaptive steps: its `time.dt` removed, an adaptive scheme.
#[test]
fn tolerances_below_round_off_are_refused() {
    for tol in ["1e-16", "1e-300"] {
        let err = Scene::parse(&adaptive_scene(), &[format!("time.tolerance={tol}")]).unwrap_err();
        let msg = err.to_string();
        assert!(
            msg.contains("time.tolerance") && msg.contains(">= 1e-12") && msg.contains("round-off"),
            "{msg}"
        );
    }
    assert!(Scene::parse(&adaptive_scene(), &["time.tolerance=1e-12".to_string()]).is_ok());
}

#[test]
fn grids_finer_than_the_model_and_infinite_stiffness_are_refused() {
    run_refused(&["grid.length=[1e-300, 16]"], &["grid.length", "spacing", ">= 1e-6"]);
    // 1e-4 / 128 = 7.8e-7 thicknesses
    run_refused(&["grid.length=[1e-4, 1e-4]"], &["grid.length", "7.8125e-7"]);
    // 2 beta |k|^4 overflows at the default grid's corner
    run_refused(&["film.beta=1e305"], &["film.beta", "too large"]);
}
