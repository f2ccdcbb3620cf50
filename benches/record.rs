//! Cost of recording one 512 x 512 output (results and machine in BENCHMARKS.md).
//!
//! `record/output/{smooth,rough}`: [`Recorder::observe`] in steady state. The queue is full after
//! the first few calls, so each call waits for the writer thread to build the three messages,
//! colour the image, compress the chunk (zstd, one thread) and write it: the time per call is the
//! writer's cost per output. `smooth` is the homogeneous film with noise 1e-4 (what most of a run
//! looks like, compresses well); `rough` has noise 0.1 (compresses badly: the worst case). The
//! file is /dev/null, so the disk is not measured.
//!
//! Run with `cargo bench --bench record`.

use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion};
use ndarray::Array2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use thinning::diagnostics::Diagnostics;
use thinning::record::Recorder;
use thinning::run::{Frame, Output};
use thinning::scene::{Scene, DEFAULT_SCENE};

const N: usize = 512;

fn record(c: &mut Criterion) {
    let scene = Scene::parse(DEFAULT_SCENE, &[format!("grid.n=[{N},{N}]")]).unwrap();
    let grid = scene.problem.grid.clone();
    let mut g = c.benchmark_group("record/output");
    g.sample_size(20);
    for (name, noise) in [("smooth", 1e-4), ("rough", 0.1)] {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let field = Array2::from_shape_fn((N, N), |_| 0.92 + noise * (2.0 * rng.gen::<f64>() - 1.0));
        let mut rec = Recorder::create(Path::new("/dev/null"), &scene, true).unwrap();
        let mut t = 0.0;
        g.bench_function(name, |b| {
            b.iter(|| {
                t += 0.5;
                let frame = Frame {
                    output: Output {
                        diagnostics: Diagnostics {
                            t,
                            e: 0.8,
                            e_over_ec: Some(1.0),
                            energy: -0.3,
                            energy_homogeneous: Some(-0.3),
                            amplitude: noise,
                            min_lambda3: 0.92 - noise,
                            max_lambda3: 0.92 + noise,
                        },
                        lambda3_homogeneous: Some(0.92),
                        max_growth_rate: None,
                    },
                    lambda3: field.view(),
                    grid: &grid,
                    steps: 0,
                    rejected_steps: 0,
                    wall_seconds: 0.0,
                };
                assert!(rec.observe(&frame).is_continue());
            })
        });
        // dropping finishes the file (/dev/null cannot be synced; nobody needs to hear it)
        drop(rec);
    }
    g.finish();
}

criterion_group!(benches, record);
criterion_main!(benches);
