//! One step of each scheme (euler, sbdf2, etdrk2, etdrk4) at N = 128..1024 on 1 and 2 threads,
//! beside the transform pair of the solver's default strategy, and the step's cost in pair-times
//! (median step / median pair, both from this run: every criterion sample is recorded here as
//! well and the table is printed after each group).
//!
//! Problem: the creasing-spots film (constrained neo-Hookean, no pre-stretch, kappa = 2,
//! beta = 2e-4) at E = 0.7, grid spacing 1/8 (L = N/8), noise 1e-4 about the homogeneous state,
//! fixed dt = 2e-2 as in the scene. `cargo bench --bench step`.

use std::collections::BTreeMap;
use std::sync::Mutex;
use std::time::{Duration, Instant};

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use thinning::engine::fft::Strategy;
use thinning::engine::{lookup, Flow, Grid, StepSize, Stepper};
use thinning::model::{Film, Material};
use thinning::protocol::Voltage;
use thinning::study::fft_timing::{Planned, Subject};

const SIZES: [usize; 4] = [128, 256, 512, 1024];
const THREADS: [usize; 2] = [1, 2];
const SCHEMES: [&str; 4] = ["euler", "sbdf2", "etdrk2", "etdrk4"];
const E: f64 = 0.7;
const DT: f64 = 2e-2;

/// Seconds per iteration of every sample, by benchmark id (samples run on pool threads).
static SAMPLES: Mutex<BTreeMap<String, Vec<f64>>> = Mutex::new(BTreeMap::new());

fn record(id: &str, per_iter: f64) {
    SAMPLES
        .lock()
        .unwrap()
        .entry(id.to_string())
        .or_default()
        .push(per_iter);
}

fn median(id: &str) -> f64 {
    let mut v = SAMPLES.lock().unwrap().get(id).cloned().unwrap_or_default();
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
}

fn stepper(scheme: &str, n: usize) -> Stepper {
    let film = Film::constrained(Material::NeoHookean, 1.0, 1.0, 2.0).unwrap();
    let l = n as f64 / 8.0;
    let grid = Grid::new([n, n], [l, l]).unwrap();
    let l3 = film.homogeneous_lambda3(E).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let u0: Vec<f64> = (0..n * n).map(|_| l3 + 1e-4 * (2.0 * rng.gen::<f64>() - 1.0)).collect();
    let flow = Flow::new(film, 2e-4, grid.clone());
    let scheme = lookup(scheme).unwrap().scheme(grid.nc() * n);
    Stepper::new(flow, scheme, Voltage::constant(E).unwrap(), &u0, StepSize::Fixed(DT)).unwrap()
}

fn steps(c: &mut Criterion) {
    for threads in THREADS {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let mut group = c.benchmark_group(format!("step/{threads}t"));
        group
            .sample_size(10)
            .warm_up_time(Duration::from_millis(200))
            .measurement_time(Duration::from_millis(800));
        for n in SIZES {
            let strategy = pool.install(|| Strategy::fastest_for(n, n));
            let pair_id = format!("{threads}t/pair/{n}");
            // plans, steppers and factors are made once, outside the samples (criterion calls
            // the closure once per sample)
            let mut p = pool.install(|| Planned::new(Subject::Ours(strategy), n));
            group.bench_with_input(BenchmarkId::new(format!("pair {strategy}"), n), &n, |b, _| {
                pool.install(|| {
                    b.iter_custom(|iters| {
                        let start = Instant::now();
                        for _ in 0..iters {
                            p.pair();
                        }
                        let d = start.elapsed();
                        record(&pair_id, d.as_secs_f64() / iters as f64);
                        d
                    })
                })
            });
            for scheme in SCHEMES {
                let id = format!("{threads}t/{scheme}/{n}");
                let mut st = pool.install(|| {
                    let mut st = stepper(scheme, n);
                    // the first step builds the scheme's factors
                    st.advance_to(DT, false, 0.0).unwrap();
                    st
                });
                group.bench_with_input(BenchmarkId::new(scheme, n), &n, |b, _| {
                    pool.install(|| {
                        b.iter_custom(|iters| {
                            let start = Instant::now();
                            for _ in 0..iters {
                                st.advance_to(st.time() + DT, false, 0.0).unwrap();
                            }
                            let d = start.elapsed();
                            record(&id, d.as_secs_f64() / iters as f64);
                            d
                        })
                    })
                });
                assert_eq!(
                    st.rejected(),
                    0,
                    "{id}: a rejected step would be timed as part of one step"
                );
            }
        }
        group.finish();
        println!("\nstep cost in pair-times, {threads} thread(s) (medians of this run's samples)");
        println!(
            "{:>5} {:<8} {:>10} {:>12} {:>12} {:>11}",
            "N", "scheme", "transforms", "step s", "pair s", "pair-times"
        );
        for n in SIZES {
            let pair = median(&format!("{threads}t/pair/{n}"));
            for scheme in SCHEMES {
                let st = pool.install(|| stepper(scheme, 16));
                let transforms = st.flow().transforms_per_evaluation() * (1 + st.scheme().stage_evaluations());
                let step = median(&format!("{threads}t/{scheme}/{n}"));
                println!(
                    "{n:>5} {scheme:<8} {transforms:>10} {step:>12.4e} {pair:>12.4e} {:>11.2}",
                    step / pair
                );
            }
        }
    }
}

criterion_group!(benches, steps);
criterion_main!(benches);
