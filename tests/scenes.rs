//! Scenes: every bad-scene class is rejected naming its key; the shipped scenes show what the
//! manual (docs/simulator.md) says they show.

use std::ops::ControlFlow;

use crate::common::{adaptive_scene, fails, scene_text};
use thinning::run::{run, Mechanism, Status, Summary};
use thinning::scene::{Scene, SceneError, DEFAULT_SCENE};

fn run_scene(text: &str, sets: &[&str]) -> Summary {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let s = Scene::parse(text, &sets).unwrap();
    run(&s.problem, &mut |_| ControlFlow::Continue(())).unwrap()
}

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

/// The showcase scenes grow their pattern from the thermal fluctuations within 3% of E_c (and
/// not below it) and fail by localised thinning.
fn assert_onset_within_3_percent_and_localised(s: &Summary) {
    let (ec, onset) = (s.e_c.unwrap(), s.e_onset.unwrap());
    assert!(ec < onset && onset <= 1.03 * ec, "onset {onset}, E_c {ec}");
    assert_eq!(s.status, Status::Runaway);
    assert_eq!(s.failure.mechanism, Mechanism::LocalisedThinning);
}

#[test]
fn creasing_spots_ends_in_spots() {
    let s = run_scene(DEFAULT_SCENE, &[]);
    let a = s.pattern.anisotropy.unwrap();
    assert_eq!(format!("{:?}", s.pattern.kind), "Spots");
    assert!((0.5..=2.0).contains(&a), "anisotropy {a}");
    assert_onset_within_3_percent_and_localised(&s);
}

#[test]
fn creasing_stripes_ends_in_stripes_along_x2() {
    let s = run_scene(&scene_text("creasing-stripes"), &[]);
    let a = s.pattern.anisotropy.unwrap();
    assert_eq!(format!("{:?}", s.pattern.kind), "Stripes");
    assert!(a > 10.0, "anisotropy {a}");
    let [k1, k2] = s.pattern.wavevector;
    assert!(k2.abs() > 10.0 * k1.abs(), "wavevector [{k1}, {k2}] not along X2");
    assert_onset_within_3_percent_and_localised(&s);
}

#[test]
fn below_threshold_noise_decays_and_pullin_snap_runs_away_in_window() {
    let s = run_scene(&scene_text("creasing-below"), &[]);
    assert_eq!(s.status, Status::Completed);
    let amp: Vec<f64> = s.series.iter().map(|o| o.diagnostics.amplitude).collect();
    assert!(
        amp.last().unwrap() < &(1e-3 * amp[0]),
        "noise did not decay: {} -> {}",
        amp[0],
        amp.last().unwrap()
    );
    let p = run_scene(&scene_text("pullin-snap"), &[]);
    assert_eq!(p.status, Status::Runaway);
    assert!((0.67..=0.70).contains(&p.e_final), "pull-in ran away at {}", p.e_final);
}

/// A slow ramp with beta = 0: E_c <= e_linear_onset <= e_onset <= 1.02 E_c, and e_linear_onset
/// approaches E_c as the grid is refined.
#[test]
fn slow_ramp_onsets_bracket_the_threshold_and_converge_with_n() {
    let base = scene_text("creasing-no-minimiser");
    let mut gaps = Vec::new();
    for n in [32, 64, 128] {
        let s = run_scene(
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
