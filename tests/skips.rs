//! The work a run skips ([`Skips`]), each against the same run with the skip turned off.
//! The skips of the evaluator (one-dimensional transforms, one gradient coefficient) are tested
//! with the flow.
//!
//! Bit-identical comparisons run on one thread: the energy is a parallel sum, whose rounding
//! depends on how rayon splits the work between threads.

use std::ops::ControlFlow;

use thinning::engine::Skips;
use thinning::record::{read, Item, Recorder, TOPIC_GRID};
use thinning::run::{run, run_with, Frame, Status, Summary};
use thinning::scene::{Scene, DEFAULT_SCENE};

use crate::common::DETERMINISTIC;

/// creasing-spots made deterministic ([DETERMINISTIC]: 128^2 on [0, 16]^2), at that spacing on a
/// quarter of its area: 64^2 on [0, 8]^2.
fn scene(text: &str, sets: &[&str]) -> Scene {
    let mut all: Vec<String> = DETERMINISTIC.iter().map(|s| s.to_string()).collect();
    all.extend(["grid.n=[64,64]".to_string(), "grid.length=[8.0,8.0]".to_string()]);
    all.extend(sets.iter().map(|s| s.to_string()));
    Scene::parse(text, &all).expect("a valid scene")
}

/// The scene with adaptive etdrk2 steps at `tolerance`.
fn adaptive(tolerance: f64) -> String {
    DEFAULT_SCENE
        .replace("dt = 2e-2", &format!("tolerance = {tolerance:e}"))
        .replace("scheme = \"euler\"", "scheme = \"etdrk2\"")
}

fn one_thread<T: Send>(f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a pool")
        .install(f)
}

/// A summary without its wall-clock times.
fn unclocked(mut s: Summary) -> Summary {
    s.wall_seconds = 0.0;
    s.setup_seconds = 0.0;
    s.step_seconds = 0.0;
    s
}

fn quiet() -> impl FnMut(&Frame<'_>) -> ControlFlow<()> {
    |_| ControlFlow::Continue(())
}

#[test]
fn diagnostics_every_step_give_the_same_run_as_diagnostics_at_outputs() {
    // to the runaway: onset, pattern and the whole series
    let sc = scene(DEFAULT_SCENE, &["time.dt=0.05"]);
    let every_step = Skips {
        diagnostics_at_outputs_only: false,
        ..Skips::default()
    };
    let (skipped, computed) = one_thread(|| {
        let a = run(&sc.problem, &mut quiet()).unwrap();
        let b = run_with(&sc.problem, every_step, &mut quiet()).unwrap();
        (a, b)
    });
    assert_eq!(skipped.status, Status::Runaway);
    assert!(skipped.e_onset.is_some());
    let outputs = skipped.series.len() as u64;
    assert!(
        skipped.steps > 5 * outputs,
        "{} steps, {outputs} outputs",
        skipped.steps
    );
    assert_eq!(unclocked(skipped), unclocked(computed));
}

#[test]
fn without_a_recorder_nothing_is_converted_and_recording_changes_nothing() {
    let sc = scene(DEFAULT_SCENE, &["time.t_end=10.0"]);
    // without a recorder the observer sees the solver's own field, the same buffer at every
    // output: nothing was copied, converted or encoded for it
    let mut fields = Vec::new();
    let plain = one_thread(|| {
        run(&sc.problem, &mut |f| {
            assert!(f.lambda3.is_standard_layout());
            fields.push(f.lambda3.as_ptr() as usize);
            ControlFlow::Continue(())
        })
        .unwrap()
    });
    assert_eq!(fields.len(), plain.series.len());
    assert!(
        fields.iter().all(|&p| p == fields[0]),
        "every frame borrows the same field"
    );

    // with one, every output is encoded and the run is the same to the bit
    let dir = std::env::temp_dir().join(format!("thinning-skips-{}", std::process::id()));
    let path = dir.join("run.mcap");
    let mut recorder = Recorder::create(&path, &sc, true).unwrap();
    let recorded = one_thread(|| run(&sc.problem, &mut |f| recorder.observe(f)).unwrap());
    let outputs = recorder.finish(Ok(&recorded)).unwrap();
    assert_eq!(outputs as usize, recorded.series.len());
    let mut grids = 0;
    read(&path, |item| {
        if matches!(item, Item::Message { topic, .. } if topic == TOPIC_GRID) {
            grids += 1;
        }
        ControlFlow::Continue(())
    })
    .unwrap();
    assert_eq!(grids, outputs);
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(unclocked(plain), unclocked(recorded));
}

/// Accepted steps taken while E < 0.9 E_c, bounded above by the steps done at the first output
/// with E >= 0.9 E_c (outputs every 0.5, E up by 0.0025 between them), and all steps.
fn steps_below_09_ec(sc: &Scene) -> (u64, Summary) {
    let mut below = None;
    let summary = run(&sc.problem, &mut |f| {
        if below.is_none() && f.output.diagnostics.e_over_ec.is_some_and(|r| r >= 0.9) {
            below = Some(f.steps);
        }
        ControlFlow::Continue(())
    })
    .unwrap();
    (below.expect("the ramp crosses 0.9 E_c"), summary)
}

#[test]
fn the_approach_below_09_ec_takes_under_10_percent_of_the_adaptive_steps_and_changes_nothing() {
    let sc = scene(&adaptive(1e-5), &[]);
    let (below, large) = steps_below_09_ec(&sc);
    let fraction = below as f64 / large.steps as f64;
    println!(
        "adaptive etdrk2, tolerance 1e-5: {below} of {} steps below 0.9 E_c = {:.4} ({:.1}%)",
        large.steps,
        0.9 * large.e_c.unwrap(),
        100.0 * fraction
    );
    assert_eq!(large.status, Status::Runaway);
    assert!(fraction < 0.1, "{below} of {} steps below 0.9 E_c", large.steps);

    // the skip turned off: the same scheme at the scene's fixed step, small below E_c too
    let fixed = scene(DEFAULT_SCENE, &["time.scheme=etdrk2"]);
    let (below_fixed, small) = steps_below_09_ec(&fixed);
    println!(
        "fixed etdrk2, dt = 0.02: {below_fixed} of {} steps below 0.9 E_c",
        small.steps
    );
    assert!(below_fixed > below);
    // the same onset (to one output), pattern and runaway
    let (a, b) = (large.e_onset.unwrap(), small.e_onset.unwrap());
    assert!((a - b).abs() <= 0.0025 + 1e-12, "onset E {a} vs {b}");
    assert_eq!(large.pattern.kind, small.pattern.kind);
    // the dominant wavevector of a ring of near-equal unstable modes is picked by round-off:
    // the same ring, |k| to within one mode spacing 2 pi / L
    let (la, lb) = (large.pattern.wavelength.unwrap(), small.pattern.wavelength.unwrap());
    let spacing = std::f64::consts::TAU / sc.problem.grid.length[0];
    let (ka, kb) = (std::f64::consts::TAU / la, std::f64::consts::TAU / lb);
    assert!((ka - kb).abs() <= spacing, "wavelength {la} vs {lb}");
    assert_eq!(small.status, Status::Runaway);
    assert!(
        (large.t_final / small.t_final - 1.0).abs() < 0.01,
        "runaway at t = {} vs {}",
        large.t_final,
        small.t_final
    );
}

/// The flow's skips through a whole run (their bit-level checks on the stepper are in
/// tests/flow_skips.rs): a one-dimensional creasing run to the runaway, and the equal
/// pre-stretch of the default scene, each with the skip off.
#[test]
fn the_flows_skips_give_the_same_run_turned_off() {
    let one_d = scene(
        DEFAULT_SCENE,
        &[
            "grid.n=[256,1]",
            "grid.length=[32.0,1.0]",
            "film.beta=0.0",
            "time.dt=0.05",
        ],
    );
    let equal = scene(DEFAULT_SCENE, &["time.t_end=30.0"]);
    for (sc, off) in [
        (
            &one_d,
            Skips {
                one_dimensional: false,
                ..Skips::default()
            },
        ),
        (
            &equal,
            Skips {
                equal_coefficients: false,
                ..Skips::default()
            },
        ),
    ] {
        let (skipped, computed) = one_thread(|| {
            let a = run(&sc.problem, &mut quiet()).unwrap();
            let b = run_with(&sc.problem, off, &mut quiet()).unwrap();
            (a, b)
        });
        assert!(skipped.steps > 100, "{} steps", skipped.steps);
        // the one-dimensional skip shows in the transforms per evaluation and nowhere else
        let (mut skipped, computed) = (unclocked(skipped), unclocked(computed));
        if !off.one_dimensional {
            assert_eq!(
                (skipped.transforms_per_evaluation, computed.transforms_per_evaluation),
                (4, 6)
            );
            skipped.transforms_per_evaluation = 6;
        }
        assert!(skipped == computed, "{off:?}: the runs differ");
    }
}
