//! What a run does, whole: `run::run` of 300 euler steps on the step bench's problem (the
//! creasing-spots film, kappa = 2, beta = 2e-4, at a constant E = 0.7, grid spacing 1/8, noise
//! 1e-4, dt = 2e-2, no fluctuations), with 10 outputs (diagnostics, the homogeneous root) and no
//! recording, at N = 128, 256, 512 on the current rayon pool (`RAYON_NUM_THREADS`, default all
//! cores). Each iteration is a fresh run: the set-up (pool, plans, initial field, scheme buffers)
//! is in it. The table after the group splits the median run into set-up, steps and outputs
//! (the summary's own clocks) and gives the wall time per step, to set beside the step bench's
//! `euler` (`cargo bench --bench run`).

use std::collections::BTreeMap;
use std::ops::ControlFlow;
use std::sync::Mutex;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use thinning::run::{run, Summary};
use thinning::scene::{Scene, DEFAULT_SCENE};

const SIZES: [usize; 3] = [128, 256, 512];
const STEPS: u64 = 300;

/// The summary of every sample's last run, by size.
static RUNS: Mutex<BTreeMap<usize, Vec<Summary>>> = Mutex::new(BTreeMap::new());

fn scene(n: usize) -> Scene {
    let l = n as f64 / 8.0;
    let sets = [
        format!("grid.n=[{n},{n}]"),
        format!("grid.length=[{l},{l}]"),
        "film.beta=2e-4".to_string(),
        "fluctuations.temperature=0".to_string(),
        "voltage.points=[[0.0,0.7],[6.0,0.7]]".to_string(),
        "time.t_end=6.0".to_string(),
        "output.every=0.6".to_string(),
    ];
    Scene::parse(DEFAULT_SCENE, &sets).expect("the bench scene is valid")
}

fn runs(c: &mut Criterion) {
    let mut group = c.benchmark_group("run");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_secs(2))
        .measurement_time(Duration::from_secs(10));
    for n in SIZES {
        let problem = scene(n).problem;
        group.bench_with_input(BenchmarkId::new("euler 300 steps", n), &n, |b, _| {
            b.iter(|| {
                let summary = run(&problem, &mut |_| ControlFlow::Continue(())).expect("the bench run runs");
                assert_eq!((summary.steps, summary.rejected_steps), (STEPS, 0));
                RUNS.lock().unwrap().entry(n).or_default().push(summary);
            })
        });
    }
    group.finish();
    table();
}

/// Median wall time per run and its parts (each the median over the runs), per size.
fn table() {
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    println!("\nrun (median over the runs): N, wall ms/step, set-up ms (share), steps ms/step, outputs ms (share)");
    for (n, runs) in RUNS.lock().unwrap().iter() {
        let col = |f: fn(&Summary) -> f64| median(runs.iter().map(f).collect());
        let wall = col(|s| s.wall_seconds);
        let setup = col(|s| s.setup_seconds);
        let steps = col(|s| s.step_seconds);
        let outputs = col(|s| s.wall_seconds - s.setup_seconds - s.step_seconds);
        println!(
            "{n:5} {:8.3} {:8.2} ({:4.1}%) {:8.3} {:8.2} ({:4.1}%)",
            1e3 * wall / STEPS as f64,
            1e3 * setup,
            100.0 * setup / wall,
            1e3 * steps / STEPS as f64,
            1e3 * outputs,
            100.0 * outputs / wall
        );
    }
}

criterion_group!(benches, runs);
criterion_main!(benches);
