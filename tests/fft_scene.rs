//! The scene key `grid.fft`: parsed into the problem (the flow is built with it), benchmark-only kernels and unknown names
//! refused with the key named, and a forced strategy gives the default's result to round-off.

use thinning::engine::fft::{Kernel, Strategy};
use thinning::run::run;
use thinning::scene::{Scene, SceneError, DEFAULT_SCENE};

fn scene(sets: &[&str]) -> Result<Scene, SceneError> {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Scene::parse(DEFAULT_SCENE, &sets)
}

#[test]
fn grid_fft_is_parsed_and_validated() {
    assert_eq!(scene(&[]).unwrap().problem.fft, None);
    let s = scene(&["grid.fft=\"strided/b16/serial\""]).unwrap();
    assert_eq!(
        s.problem.fft,
        Some(Strategy::new(Kernel::Strided).with_block(16).serial())
    );
    for bad in ["\"natural\"", "\"complex\"", "\"fftw\"", "\"strided/b0\""] {
        match scene(&[&format!("grid.fft={bad}")]) {
            Err(SceneError::Invalid { key, message }) => {
                assert_eq!(key, "grid.fft");
                assert!(message.contains("transposed"), "{message}");
            }
            other => panic!("{bad}: {other:?}"),
        }
    }
}

#[test]
fn forced_strategies_agree_with_each_other() {
    let base = [
        "grid.n=[32,32]",
        "grid.length=[8.0,8.0]",
        "time.t_end=2.0",
        "output.every=1.0",
    ];
    let mut finals = Vec::new();
    for fft in ["transposed/b16", "strided/b8", "strided/b3/serial"] {
        let mut sets = base.to_vec();
        let key = format!("grid.fft=\"{fft}\"");
        sets.push(&key);
        let problem = scene(&sets).unwrap().problem;
        let mut last = Vec::new();
        run(&problem, &mut |f| {
            last = f.lambda3.iter().copied().collect();
            std::ops::ControlFlow::Continue(())
        })
        .unwrap();
        finals.push(last);
    }
    for f in &finals[1..] {
        let worst = f.iter().zip(&finals[0]).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(worst < 1e-12, "max difference {worst}");
    }
}
