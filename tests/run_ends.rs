//! How runs end: interrupted between two steps, failed (step size collapsed, max_steps made), and
//! runaways that a huge fixed dt does not hide (the E bound per step near a fold).

use std::cell::Cell;
use std::ops::ControlFlow;

use thinning::engine::{SchemeError, Skips, StepSize};
use thinning::run::{run, run_until, RunError, Status, Summary, FOLD_RESOLUTION};
use thinning::scene::{Scene, DEFAULT_SCENE};

use crate::common::closed_form::{free_neo_hookean_e_c, free_neo_hookean_e_h, free_neo_hookean_lambda3};
use crate::common::{adaptive_scene, scene_text, scratch, thinning, UNREGULARISED_PULLIN};

fn scene(text: &str, sets: &[&str]) -> Scene {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Scene::parse(text, &sets).unwrap()
}

fn quiet(s: &Scene) -> Summary {
    run(&s.problem, &mut |_| ControlFlow::Continue(())).unwrap()
}

/// The interrupt flag turns true at its 6th question: the run stops after 5 attempts, at
/// t = 5 dt, which is no output time (outputs every t_end), with a final output there.
#[test]
fn an_interrupt_stops_the_run_between_two_steps() {
    for diagnostics_at_outputs_only in [true, false] {
        let s = scene(DEFAULT_SCENE, &["output.every=60.0"]);
        let skips = Skips {
            diagnostics_at_outputs_only,
            ..Skips::default()
        };
        let asked = Cell::new(0u64);
        let interrupted = || {
            asked.set(asked.get() + 1);
            asked.get() > 5
        };
        let mut seen = Vec::new();
        let summary = run_until(
            &s.problem,
            skips,
            &mut |f| {
                seen.push((f.output.diagnostics.t, f.steps));
                ControlFlow::Continue(())
            },
            &interrupted,
        )
        .unwrap();
        assert_eq!(summary.status, Status::Interrupted);
        assert_eq!(summary.steps + summary.rejected_steps, 5);
        assert_eq!(summary.rejected_steps, 0);
        assert!((summary.t_final - 5.0 * 0.02).abs() < 1e-12, "{}", summary.t_final);
        assert_eq!(seen, [(0.0, 0), (summary.t_final, 5)]);
        assert_eq!(summary.series.len(), 2);
        assert_eq!(summary.series[1].diagnostics.t, summary.t_final);
        assert!(summary.series[1].diagnostics.energy.is_finite());
    }
}

#[test]
fn an_adaptive_run_that_makes_max_steps_attempts_fails() {
    let s = scene(
        &adaptive_scene(),
        &["time.tolerance=1e-10", "time.max_steps=200", "output.every=60.0"],
    );
    let summary = quiet(&s);
    assert_eq!(summary.status, Status::Failed);
    assert_eq!(summary.status.to_string(), "failed");
    assert_eq!(summary.steps + summary.rejected_steps, 200);
    assert!(summary.t_final < s.problem.t_end);
    let reason = summary.reason.unwrap();
    assert!(reason.contains("time.max_steps = 200 attempts"), "{reason}");
}

/// A problem edited by hand past its scene's checks: adaptive steps for euler (no error
/// estimate), then for etdrk2 with thermal fluctuations. The run refuses both before a step,
/// with the scene's errors, instead of stepping at a fixed dt or adding noise to adaptive steps.
#[test]
fn a_problem_whose_scheme_does_not_take_its_steps_is_refused() {
    let adaptive = StepSize::Adaptive {
        tolerance: 1e-4,
        initial: 1e-3,
    };
    let mut s = scene(DEFAULT_SCENE, &["grid.n=[16,16]"]);
    assert_eq!(s.problem.scheme.name, "euler");
    s.problem.step = adaptive;
    let err = run(&s.problem, &mut |_| ControlFlow::Continue(())).unwrap_err();
    assert!(
        matches!(&err, RunError::Scheme(SchemeError::NotAdaptive { name }) if name == "euler"),
        "{err}"
    );
    let mut s = scene(&adaptive_scene(), &["time.tolerance=1e-6"]);
    s.problem.fluctuations.temperature = 1e-8;
    let err = run(&s.problem, &mut |_| ControlFlow::Continue(())).unwrap_err();
    assert!(matches!(err, RunError::Scheme(SchemeError::AdaptiveNoise)), "{err}");
}

/// A tolerance no step meets (past the scene's bound, set on the problem directly): the step size
/// collapses below 1e-13 at t = 0. That is a numerical failure, not a runaway.
#[test]
fn a_collapsed_step_size_fails_and_is_no_runaway() {
    let mut s = scene(&adaptive_scene(), &["time.tolerance=1e-6"]);
    s.problem.step = StepSize::Adaptive {
        tolerance: 1e-300,
        initial: 1e-3,
    };
    let summary = quiet(&s);
    assert_eq!(summary.status, Status::Failed);
    assert_eq!((summary.steps, summary.t_final), (0, 0.0));
    assert!(summary.rejected_steps > 0);
    let reason = summary.reason.unwrap();
    assert!(
        reason.contains("step size fell below 1e-13 at t = 0") && reason.contains("min lambda3 = 0.92"),
        "{reason}"
    );
}

/// pullin-snap without regularisation ([`UNREGULARISED_PULLIN`]) at 64^2 runs away at E = 0.69873
/// with its dt = 1e-2. With dt = 1e3 (cut to one
/// step an output, 0.25, before the E bound) a stabilised step would lag the drift past the fold,
/// and a runaway threshold that followed the thinning field down would never be crossed (the run
/// would end `completed` at E = 0.72). Both run away below 0.1 x the homogeneous lambda3 of the
/// last output on the branch (the last ramp value at or below E_h; lambda3 solved here from
/// E^2 = lambda3 - lambda3^4: 0.644 at E = 0.687) with the E bound (E_h - E_c) / FOLD_RESOLUTION
/// of the closed forms (3.74e-5); dt = 1e3 runs as substeps of 3.74e-5 / 0.003 = 0.0125 and
/// stops at E = 0.69892 (measured: 1.9e-4 apart).
#[test]
fn a_huge_dt_near_the_fold_runs_away_like_the_scenes_dt() {
    let text = scene_text("pullin-snap");
    let fine = quiet(&scene(
        &text,
        &[&UNREGULARISED_PULLIN[..], &["grid.n=[64,64]"]].concat(),
    ));
    let huge = quiet(&scene(
        &text,
        &[&UNREGULARISED_PULLIN[..], &["grid.n=[64,64]", "time.dt=1e3"]].concat(),
    ));
    let problem = &scene(&text, &UNREGULARISED_PULLIN).problem;
    let e_h = free_neo_hookean_e_h();
    let on_branch = (0..)
        .map(|k| problem.voltage.at(k as f64 * problem.every))
        .take_while(|&e| e <= e_h)
        .last()
        .unwrap();
    let below = format!(
        "min lambda3 fell below {:.4}",
        0.1 * free_neo_hookean_lambda3(on_branch)
    );
    let bound = (e_h - free_neo_hookean_e_c()) / FOLD_RESOLUTION;
    for s in [&fine, &huge] {
        assert_eq!(s.status, Status::Runaway);
        assert_eq!(s.reason.as_deref(), Some(below.as_str()));
        let got = s.e_step_bound.unwrap();
        assert!(
            (got - bound).abs() < 1e-12 * bound,
            "{got}, (E_h - E_c) / 200 = {bound}"
        );
    }
    assert_eq!(fine.bounded_steps, 0);
    // every accepted step is cut to the bound but those that grow back after a rejection, at
    // most one a rejection: steps <= bounded + rejected
    assert!(huge.bounded_steps > 0 && huge.bounded_steps + huge.rejected_steps >= huge.steps);
    assert!(
        (huge.e_final - fine.e_final).abs() < 5e-4,
        "runaway at E = {} with dt = 1e3, {} with dt = 1e-2",
        huge.e_final,
        fine.e_final
    );
}

/// `thinning run` of a run that fails: its report (status failed and the reason) on stdout, the
/// summary written, exit code 1.
#[test]
fn a_failed_run_prints_its_report_and_exits_one() {
    let dir = scratch("run-ends-failed");
    let (scene, summary) = (dir.join("adaptive.toml"), dir.join("s.json"));
    std::fs::write(
        &scene,
        adaptive_scene().replace("[time]\n", "[time]\ntolerance = 1e-8\n"),
    )
    .unwrap();
    let out = thinning(&[
        "run",
        scene.to_str().unwrap(),
        "--quiet",
        "--set",
        "time.max_steps=20",
        "--set",
        "output.every=60.0",
        "--summary",
        summary.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(1),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("status     failed at t = "), "{stdout}");
    assert!(stdout.contains("time.max_steps = 20 attempts"), "{stdout}");
    let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    assert_eq!(s["status"], "failed");
    assert_eq!(s["steps"].as_u64().unwrap() + s["rejected_steps"].as_u64().unwrap(), 20);
}

/// An interrupt before the first step ends the run at the output just made, which is not
/// repeated; an observer that breaks at a runaway's last output leaves it a runaway.
#[test]
fn an_ending_is_reported_once_and_as_it_happened() {
    let s = scene(DEFAULT_SCENE, &[]);
    let mut seen = Vec::new();
    let at_once = run_until(
        &s.problem,
        Skips::default(),
        &mut |f| {
            seen.push(f.output.diagnostics.t);
            ControlFlow::Continue(())
        },
        &|| true,
    )
    .unwrap();
    assert_eq!(at_once.status, Status::Interrupted);
    assert_eq!((at_once.steps, at_once.t_final), (0, 0.0));
    assert_eq!(seen, [0.0]);
    assert_eq!(at_once.series.len(), 1);

    let runaway = scene(
        &scene_text("creasing-no-minimiser"),
        &["grid.n=[48,48]", "time.runaway_lambda3=0.2"],
    );
    let summary = run(&runaway.problem, &mut |f| {
        // break at the last output only: the runaway's, the first below the threshold
        if f.output.diagnostics.min_lambda3 < 0.2 {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    })
    .unwrap();
    assert_eq!(summary.status, Status::Runaway, "{:?}", summary.reason);
}

/// The wall time splits into set-up, steps and outputs: an observer that sleeps 20 ms at each of
/// the 3 outputs adds at least 60 ms to the wall time and nothing to the set-up or the steps.
#[test]
fn the_wall_time_splits_into_set_up_steps_and_outputs() {
    let s = scene(DEFAULT_SCENE, &["grid.n=[32,32]", "time.t_end=1.0", "output.every=0.5"]);
    let nap = std::time::Duration::from_millis(20);
    let summary = run(&s.problem, &mut |_| {
        std::thread::sleep(nap);
        ControlFlow::Continue(())
    })
    .unwrap();
    assert_eq!((summary.series.len(), summary.steps), (3, 50));
    let outputs = summary.wall_seconds - summary.setup_seconds - summary.step_seconds;
    assert!(summary.setup_seconds > 0.0 && summary.step_seconds > 0.0, "{summary:?}");
    assert!(outputs >= 0.06, "outputs {outputs} s of {summary:?}");
    assert!(summary.setup_seconds + summary.step_seconds < summary.wall_seconds - 0.06);
}
