//! `tools/check_flow.py`, the flow advanced again in numpy from the recording's attached scene,
//! run on recordings of its two scenes (tools/flow-constrained.toml, tools/flow-free.toml): they
//! agree within its bounds (1e-10 relative for /stats, float32 rounding for /lambda3 frames), a
//! recording whose run differs from its attached scene by 0.1% in kappa fails it (exit 1), and a
//! scene with seeded noise is refused naming the key (exit 2). Needs python3 with numpy, mcap and
//! mcap-protobuf-support (`.ci/run` installs them); without them the tests say so on stderr and
//! pass, except under `CI=true`, where they fail.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use thinning::record::Recorder;
use thinning::run::run;
use thinning::scene::{Scene, DEFAULT_SCENE};

use crate::common::scratch;

/// The bounds tools/check_flow.py states: /stats to 1e-10, a float32 frame to 2^-24 more.
const STATS_BOUND: f64 = 1e-10;
const FRAME_BOUND: f64 = 5.960_464_477_539_063e-8 + STATS_BOUND;

/// Whether python3 imports what the check needs; under CI=true a missing one is a failure.
fn python_ready() -> bool {
    let ok = Command::new("python3")
        .args(["-c", "import numpy, mcap, mcap_protobuf"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !ok {
        let why = "python3 with numpy, mcap and mcap-protobuf-support is needed by tools/check_flow.py";
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "{why} (CI=true: not skipped)"
        );
        eprintln!("SKIPPED: {why}");
    }
    ok
}

/// A tools/ scene file's text.
fn tool_scene(name: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tools").join(name);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Run the scene `text` (with `sets`) recording to `dir`/`name`.mcap with `attached` as its
/// attached scene.
fn record(dir: &Path, name: &str, text: &str, sets: &[&str], attached: &str) -> PathBuf {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let mut scene = Scene::parse(text, &sets).unwrap();
    scene.source = attached.to_string();
    let path = dir.join(format!("{name}.mcap"));
    let mut rec = Recorder::create(&path, &scene, true).unwrap();
    let summary = run(&scene.problem, &mut |f| rec.observe(f)).unwrap();
    rec.finish(Ok(&summary)).unwrap();
    path
}

/// tools/check_flow.py on `recording`.
fn check_flow(recording: &Path) -> Output {
    Command::new("python3")
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("tools/check_flow.py"))
        .arg(recording)
        .output()
        .unwrap()
}

/// The largest relative difference the check prints for `what` (`/lambda3`, `/stats energy`).
fn largest(stdout: &str, what: &str) -> f64 {
    let head = format!("{what}: largest relative difference ");
    let line = stdout
        .lines()
        .find_map(|l| l.trim().strip_prefix(&head))
        .unwrap_or_else(|| panic!("no line for {what} in:\n{stdout}"));
    line.split_whitespace().next().unwrap().parse().unwrap()
}

#[test]
fn independent_flow_agrees_with_the_recordings_of_a_constrained_and_a_free_film() {
    if !python_ready() {
        return;
    }
    let dir = scratch("check-flow-agrees");
    for name in ["flow-constrained", "flow-free"] {
        let text = tool_scene(&format!("{name}.toml"));
        let out = check_flow(&record(&dir, name, &text, &[], &text));
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{name}:\n{stdout}{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(stdout.contains("41 outputs, 400 steps (0 rejected)"), "{stdout}");
        assert!(largest(&stdout, "/lambda3") <= FRAME_BOUND, "{stdout}");
        for q in [
            "energy",
            "energy_homogeneous",
            "min_lambda3",
            "max_lambda3",
            "amplitude",
        ] {
            assert!(
                largest(&stdout, &format!("/stats {q}")) <= STATS_BOUND,
                "{name} {q}:\n{stdout}"
            );
        }
    }
}

#[test]
fn a_recording_whose_run_differs_from_its_scene_by_a_thousandth_in_kappa_fails_the_check() {
    if !python_ready() {
        return;
    }
    let dir = scratch("check-flow-differs");
    let text = tool_scene("flow-constrained.toml");
    let out = check_flow(&record(&dir, "kappa", &text, &["film.kappa=2.002"], &text));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{stdout}");
    assert!(stdout.contains("FAIL  /stats energy at output 0 (t = 0)"), "{stdout}");
    // kappa enters phi through kappa Phi(J) (3.2): a 1e-3 change moves the energy far beyond 1e-10
    assert!(largest(&stdout, "/stats energy") > 1e3 * STATS_BOUND, "{stdout}");
}

#[test]
fn a_scene_with_seeded_initial_noise_is_refused_naming_the_key() {
    if !python_ready() {
        return;
    }
    let dir = scratch("check-flow-noise");
    let sets = ["grid.n=[16,16]", "time.t_end=0.1"];
    let out = check_flow(&record(&dir, "noise", DEFAULT_SCENE, &sets, DEFAULT_SCENE));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("cannot advance this recording's scene: the scene has seeded initial noise (initial.noise"),
        "{stderr}"
    );
}
