//! One step of each scheme (euler, sbdf2, etdrk2, etdrk4) at N = 128..1024 on 1 and 2 threads,
//! beside the transform pair of the solver's default strategy, and the step's cost in pair-times
//! (median step / median pair, both from this run: every criterion sample is recorded here as
//! well and the table is printed after each group).
//!
//! Problem: [`step_problem`], the creasing-spots film (constrained neo-Hookean, no pre-stretch,
//! kappa = 2) with beta = 2e-4 at E = 0.7, grid spacing 1/8 (L = N/8), noise 1e-4 about the
//! homogeneous state, fixed dt = 2e-2 as in the scene; `thinning bench fft` times its steps too.
//! `cargo bench --bench step`.
//!
//! Beside them, `fluctuations/2t`: euler with thermal fluctuations (T = 1e-8, same problem) and
//! plain euler at N = 128..512 on 2 threads, interleaved step by step (criterion times the pair,
//! the table gives each step's median), and the draw of the noise alone; the cost of the
//! fluctuations as a fraction of the plain step, both as the difference of the two steps and as
//! the draw's time (`cargo bench --bench step -- fluctuations`).
//!
//! And `pass/1t`, `pass/2t`: euler with the reference pointwise pass ([`Lanes::Scalar`], point
//! by point) and with the block loop this CPU runs ([`Lanes::detect`]), N = 128..1024,
//! interleaved step by step as above; the table gives each step's median and their ratio
//! (`cargo bench --bench step -- pass`).
//!
//! And `tabulated/2t`: euler with the pointwise pass from the closed forms and from their
//! piecewise polynomials (`model::table`, [`Skips::tabulated_closure`]), N = 128..1024 on 2
//! threads, interleaved step by step; the table gives each step's median and their ratio
//! (`cargo bench --bench step -- tabulated`).
//!
//! And `memory/2t`: the machine's bandwidth against which a step's bytes are weighed, a triad
//! a = b + s c over three fields of N x N f64 on 2 threads, N = 128..2048 (in cache at the
//! small N, from memory at the large); criterion's throughput counts the 24 N^2 bytes read and
//! written, not the write-allocate reads of a (`cargo bench --bench step -- memory`).

use std::collections::BTreeMap;
use std::sync::Mutex;
use std::time::{Duration, Instant};

use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion};
use thinning::engine::fft::{Kernel, Strategy};
use thinning::engine::{Flow, Lanes, Noise, Skips, Stepper, SCHEMES};
use thinning::study::fft_timing::step_problem::{self, DT};
use thinning::study::fft_timing::{Planned, Subject};

const SIZES: [usize; 4] = [128, 256, 512, 1024];
const THREADS: [usize; 2] = [1, 2];
/// the fluctuations group: sizes, threads and temperature
const NOISE_SIZES: [usize; 3] = [128, 256, 512];
const NOISE_THREADS: usize = 2;
const TEMPERATURE: f64 = 1e-8;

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

/// The bench problem on `n` x `n` points stepped by `scheme`, with thermal fluctuations at
/// `temperature` if it is > 0.
fn stepper(scheme: &str, n: usize, temperature: f64) -> Stepper {
    let flow = step_problem::flow(n, Strategy::fastest_for(n, n), Lanes::detect());
    step_problem::stepper(flow, scheme, temperature)
}

/// Euler on the bench problem on `n` x `n` points with `skips`, its pointwise pass in the loop
/// `lanes`, without thermal fluctuations.
fn euler_with(n: usize, skips: Skips, lanes: Lanes) -> Stepper {
    let strategy = Strategy::fastest_for(n, n);
    let flow = Flow::with(step_problem::film(), 2e-4, step_problem::grid(n), strategy, skips);
    step_problem::stepper(flow.with_lanes(lanes), "euler", 0.0)
}

/// Times `st`'s steps under `id` (and records every sample) on `pool`; a rejected step would be
/// timed as part of one step, so there must be none.
fn bench_steps(
    group: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    pool: &rayon::ThreadPool,
    name: &str,
    n: usize,
    id: &str,
    st: &mut Stepper,
) {
    group.bench_with_input(BenchmarkId::new(name, n), &n, |b, _| {
        pool.install(|| {
            b.iter_custom(|iters| {
                let start = Instant::now();
                for _ in 0..iters {
                    st.advance_to(st.time() + DT, false, 0.0).unwrap();
                }
                let d = start.elapsed();
                record(id, d.as_secs_f64() / iters as f64);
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

/// A stepper of `scheme` on `n` points at `temperature`, built on `pool` and past its first
/// step (which builds the scheme's factors).
fn warmed(pool: &rayon::ThreadPool, scheme: &str, n: usize, temperature: f64) -> Stepper {
    warmed_on(pool, || stepper(scheme, n, temperature))
}

/// The stepper `make` builds on `pool`, past its first step.
fn warmed_on(pool: &rayon::ThreadPool, make: impl FnOnce() -> Stepper + Send) -> Stepper {
    pool.install(|| step_problem::warmed(make()))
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
            bench_pair(&mut group, &pool, Subject::Ours(strategy), n, &pair_id);
            for scheme in SCHEMES.map(|s| s.name) {
                let id = format!("{threads}t/{scheme}/{n}");
                let mut st = warmed(&pool, scheme, n, 0.0);
                bench_steps(&mut group, &pool, scheme, n, &id, &mut st);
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
            for scheme in SCHEMES.map(|s| s.name) {
                let st = pool.install(|| stepper(scheme, 16, 0.0));
                let transforms = st.flow().transforms_per_evaluation() * (1 + st.scheme().stage_evaluations);
                let step = median(&format!("{threads}t/{scheme}/{n}"));
                println!(
                    "{n:>5} {scheme:<8} {transforms:>10} {step:>12.4e} {pair:>12.4e} {:>11.2}",
                    step / pair
                );
            }
        }
    }
}

/// Times the transform pair of `subject` on `n` x `n` points under `id` (and records every
/// sample) on `pool`; plans are made once, outside the samples.
fn bench_pair(
    group: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    pool: &rayon::ThreadPool,
    subject: Subject,
    n: usize,
    id: &str,
) {
    let label = format!("pair {}", subject.label());
    let mut p = pool.install(|| Planned::new(subject, n));
    group.bench_with_input(BenchmarkId::new(label, n), &n, |b, _| {
        pool.install(|| {
            b.iter_custom(|iters| {
                let start = Instant::now();
                for _ in 0..iters {
                    p.pair();
                }
                let d = start.elapsed();
                record(id, d.as_secs_f64() / iters as f64);
                d
            })
        })
    });
}

/// Benchmarks the two `steppers` stepped alternately, one step of each per iteration, each timed
/// on its own so that the two medians (recorded under `ids`) come from the same moments of a
/// shared machine; a rejected step would be timed as part of one step, so there must be none.
fn alternately(
    group: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    pool: &rayon::ThreadPool,
    id: BenchmarkId,
    steppers: [&mut Stepper; 2],
    ids: [String; 2],
) {
    let [a, b] = steppers;
    group.bench_function(id, |bench| {
        pool.install(|| {
            bench.iter_custom(|iters| {
                let mut times = [Duration::ZERO; 2];
                for _ in 0..iters {
                    for (st, time) in [&mut *a, &mut *b].into_iter().zip(&mut times) {
                        let start = Instant::now();
                        st.advance_to(st.time() + DT, false, 0.0).unwrap();
                        *time += start.elapsed();
                    }
                }
                for (id, time) in ids.iter().zip(times) {
                    record(id, time.as_secs_f64() / iters as f64);
                }
                times[0] + times[1]
            })
        })
    });
    assert_eq!(
        a.rejected() + b.rejected(),
        0,
        "a rejected step would be timed as part of one step"
    );
}

/// Euler with and without thermal fluctuations, interleaved step by step, and the table of the
/// fluctuations' cost as a fraction of the plain step.
fn fluctuations(c: &mut Criterion) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(NOISE_THREADS)
        .build()
        .unwrap();
    let mut group = c.benchmark_group(format!("fluctuations/{NOISE_THREADS}t"));
    group
        .sample_size(20)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(2));
    let id = |temperature: f64, n: usize| format!("fluctuations/T={temperature:e}/{n}");
    let draw_id = |n: usize| format!("fluctuations/draw/{n}");
    for n in NOISE_SIZES {
        let mut plain = warmed(&pool, "euler", n, 0.0);
        let mut hot = warmed(&pool, "euler", n, TEMPERATURE);
        alternately(
            &mut group,
            &pool,
            BenchmarkId::new("euler T=0 then T=1e-8", n),
            [&mut plain, &mut hot],
            [id(0.0, n), id(TEMPERATURE, n)],
        );
        // the draw alone, on the same flow's grid: a new step index per iteration
        let st = pool.install(|| stepper("euler", n, 0.0));
        let flow = st.flow();
        let mut noise = Noise::new(flow, TEMPERATURE, 2);
        let mut step = 0;
        group.bench_with_input(BenchmarkId::new("draw", n), &n, |b, _| {
            pool.install(|| {
                b.iter_custom(|iters| {
                    let start = Instant::now();
                    for _ in 0..iters {
                        step += 1;
                        black_box(noise.increment(flow, step, DT).unit[0]);
                    }
                    let d = start.elapsed();
                    record(&draw_id(n), d.as_secs_f64() / iters as f64);
                    d
                })
            })
        });
    }
    group.finish();
    println!(
        "\neuler with fluctuations (T = {TEMPERATURE:e}), {NOISE_THREADS} threads (medians of this run's samples; \
         extra: T > 0 over plain, draw: the draw over plain)"
    );
    println!(
        "{:>5} {:>12} {:>12} {:>12} {:>10} {:>10}",
        "N", "plain s", "T > 0 s", "draw s", "extra", "draw"
    );
    for n in NOISE_SIZES {
        let (plain, hot, draw) = (median(&id(0.0, n)), median(&id(TEMPERATURE, n)), median(&draw_id(n)));
        println!(
            "{n:>5} {plain:>12.4e} {hot:>12.4e} {draw:>12.4e} {:>9.1}% {:>9.1}%",
            100.0 * (hot / plain - 1.0),
            100.0 * draw / plain
        );
    }
}

/// Euler with the reference pointwise pass and with the block loop, interleaved step by step,
/// and the table of their medians.
fn pass(c: &mut Criterion) {
    let fast = Lanes::detect();
    for threads in THREADS {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let mut group = c.benchmark_group(format!("pass/{threads}t"));
        group
            .sample_size(20)
            .warm_up_time(Duration::from_millis(300))
            .measurement_time(Duration::from_secs(2));
        let id = |lanes: Lanes, n: usize| format!("pass/{threads}t/{lanes:?}/{n}");
        for n in SIZES {
            // the closed forms in both: the block loop's tables agree to round-off only
            let skips = Skips {
                tabulated_closure: false,
                ..Skips::default()
            };
            let closed = |lanes: Lanes| warmed_on(&pool, || euler_with(n, skips, lanes));
            let (mut reference, mut blocks) = (closed(Lanes::Scalar), closed(fast));
            alternately(
                &mut group,
                &pool,
                BenchmarkId::new(format!("euler Scalar then {fast:?}"), n),
                [&mut reference, &mut blocks],
                [id(Lanes::Scalar, n), id(fast, n)],
            );
            assert_eq!(
                reference.spectrum(),
                blocks.spectrum(),
                "the two passes must step the same state"
            );
        }
        group.finish();
        println!("\neuler with the reference pass and the {fast:?} pass, {threads} thread(s) (medians of this run's samples)");
        println!(
            "{:>5} {:>12} {:>12} {:>8}",
            "N",
            "Scalar s",
            format!("{fast:?} s"),
            "ratio"
        );
        for n in SIZES {
            let (slow, quick) = (median(&id(Lanes::Scalar, n)), median(&id(fast, n)));
            println!("{n:>5} {slow:>12.4e} {quick:>12.4e} {:>8.2}", slow / quick);
        }
    }
}

/// The kernels that run an evaluation in their transforms' stages (`Fft2::evaluate`).
const STAGED: [Kernel; 2] = [Kernel::Transposed, Kernel::Packed];

/// Criterion id of euler's step (`staged`) or of the separate passes' with `kernel`.
fn staged_id(threads: usize, kernel: Kernel, staged: bool, n: usize) -> String {
    format!("staged/{threads}t/{}/{staged}/{n}", kernel.name())
}

/// Euler with the evaluation in the transforms' stages and with separate passes
/// ([`Skips::separate_passes`]), for each staging kernel at N = 128..1024, interleaved step by
/// step; the table gives each step's median, their ratio and the step in pair-times of the
/// kernel's own pair (timed in the same group).
fn staged(c: &mut Criterion) {
    for threads in THREADS {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let mut group = c.benchmark_group(format!("staged/{threads}t"));
        group
            .sample_size(20)
            .warm_up_time(Duration::from_millis(300))
            .measurement_time(Duration::from_secs(2));
        for n in SIZES {
            for kernel in STAGED {
                staged_against_separate(&mut group, &pool, threads, kernel, n);
            }
            #[cfg(feature = "fftw")]
            bench_pair(
                &mut group,
                &pool,
                Subject::Fftw,
                n,
                &format!("staged/{threads}t/fftw/{n}"),
            );
        }
        group.finish();
        staged_table(threads);
    }
}

/// Euler with `kernel` on N x N, staged and with separate passes, interleaved; checks that both
/// step the same state, and times the kernel's pair beside them.
fn staged_against_separate(
    group: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    pool: &rayon::ThreadPool,
    threads: usize,
    kernel: Kernel,
    n: usize,
) {
    let strategy = Strategy::new(kernel);
    let make = |staged: bool| {
        let skips = Skips {
            separate_passes: staged,
            ..Skips::default()
        };
        let flow = Flow::with(step_problem::film(), 2e-4, step_problem::grid(n), strategy, skips);
        step_problem::stepper(flow, "euler", 0.0)
    };
    let mut separate = warmed_on(pool, || make(false));
    let mut staged = warmed_on(pool, || make(true));
    assert!(staged.flow().staged() && !separate.flow().staged());
    let id = |staged: bool| staged_id(threads, kernel, staged, n);
    alternately(
        group,
        pool,
        BenchmarkId::new(format!("euler {strategy} separate then staged"), n),
        [&mut separate, &mut staged],
        [id(false), id(true)],
    );
    // packed stages the separate passes' operations; transposed shares the
    // derivative pair's column transforms, the same state to round-off
    let (a, b) = (separate.spectrum(), staged.spectrum());
    let worst = a.iter().zip(b).map(|(x, y)| (x - y).norm()).fold(0.0, f64::max);
    let largest = a.iter().map(|x| x.norm()).fold(0.0, f64::max);
    let exact = kernel == Kernel::Packed;
    assert!(
        if exact { a == b } else { worst <= 1e-12 * largest },
        "the two evaluations must step the same state ({kernel:?}: {worst:e} of {largest:e})"
    );
    bench_pair(group, pool, Subject::Ours(strategy), n, &format!("{}/pair", id(true)));
}

/// The table of [`staged`] for `threads` threads, from this run's samples.
fn staged_table(threads: usize) {
    let id = |kernel: Kernel, staged: bool, n: usize| staged_id(threads, kernel, staged, n);
    println!("\neuler with separate passes and staged, {threads} thread(s) (medians of this run's samples)");
    println!(
        "{:>5} {:<12} {:>12} {:>12} {:>8} {:>12} {:>11}",
        "N", "kernel", "separate s", "staged s", "ratio", "pair s", "pair-times"
    );
    for n in SIZES {
        for kernel in STAGED {
            let (sep, st) = (median(&id(kernel, false, n)), median(&id(kernel, true, n)));
            let pair = median(&format!("{}/pair", id(kernel, true, n)));
            println!(
                "{n:>5} {:<12} {sep:>12.4e} {st:>12.4e} {:>8.2} {pair:>12.4e} {:>11.2}",
                kernel.name(),
                sep / st,
                st / pair
            );
        }
        #[cfg(feature = "fftw")]
        {
            let fftw = median(&format!("staged/{threads}t/fftw/{n}"));
            println!(
                "{n:>5} FFTW pair {fftw:.4e} s: staged in FFTW pair-times {}",
                STAGED
                    .map(|k| format!("{} {:.2}", k.name(), median(&id(k, true, n)) / fftw))
                    .join(", ")
            );
        }
    }
}

/// Euler with the pointwise pass from the closed forms and from their tables
/// ([`Skips::tabulated_closure`]), interleaved step by step, checked to step the same state to
/// round-off, and the table of their medians.
fn tabulated(c: &mut Criterion) {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
    let mut group = c.benchmark_group("tabulated/2t");
    group
        .sample_size(20)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(2));
    let id = |tabulated: bool, n: usize| format!("tabulated/2t/{tabulated}/{n}");
    for n in SIZES {
        let make = |tabulated: bool| {
            let skips = Skips {
                tabulated_closure: tabulated,
                ..Skips::default()
            };
            warmed_on(&pool, || euler_with(n, skips, Lanes::detect()))
        };
        let (mut closed, mut tables) = (make(false), make(true));
        alternately(
            &mut group,
            &pool,
            BenchmarkId::new("euler closed forms then tables", n),
            [&mut closed, &mut tables],
            [id(false, n), id(true, n)],
        );
        let (a, b) = (closed.spectrum(), tables.spectrum());
        // the modes but the mean (1e4 times the others, whose noise is 1e-4) to the largest
        let worst = a[1..]
            .iter()
            .zip(&b[1..])
            .map(|(x, y)| (x - y).norm())
            .fold(0.0, f64::max);
        let largest = a[1..].iter().map(|x| x.norm()).fold(0.0, f64::max);
        assert!(
            worst <= 1e-11 * largest,
            "the two passes step apart: {worst:e} of {largest:e}"
        );
    }
    group.finish();
    println!("\neuler with the closed forms and with their tables, 2 threads (medians of this run's samples)");
    println!("{:>5} {:>12} {:>12} {:>8}", "N", "closed s", "tables s", "ratio");
    for n in SIZES {
        let (closed, tables) = (median(&id(false, n)), median(&id(true, n)));
        println!("{n:>5} {closed:>12.4e} {tables:>12.4e} {:>8.3}", closed / tables);
    }
}

/// Grid edges of the bandwidth group.
const MEMORY_SIZES: [usize; 5] = [128, 256, 512, 1024, 2048];

/// The triad of `memory/2t` (see the module doc).
fn memory(c: &mut Criterion) {
    use rayon::prelude::*;
    let mut group = c.benchmark_group("memory/2t");
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
    for n in MEMORY_SIZES {
        let len = n * n;
        let (b, c) = (vec![1.0f64; len], vec![2.0f64; len]);
        let mut a = vec![0.0f64; len];
        group.throughput(criterion::Throughput::Bytes(24 * len as u64));
        group.bench_function(BenchmarkId::new("triad", n), |bench| {
            bench.iter(|| {
                pool.install(|| {
                    a.par_chunks_mut(4096)
                        .zip(b.par_chunks(4096).zip(c.par_chunks(4096)))
                        .for_each(|(a, (b, c))| {
                            for ((a, b), c) in a.iter_mut().zip(b).zip(c) {
                                *a = b + 0.5 * c;
                            }
                        })
                });
                black_box(&a);
            })
        });
    }
    group.finish();
}

criterion_group!(benches, steps, fluctuations, pass, tabulated, staged, memory);
criterion_main!(benches);
