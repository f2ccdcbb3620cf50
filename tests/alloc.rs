//! The step loop allocates nothing (plans and buffers are made once, outside it): a counting global allocator in
//! this test binary counts every allocation (alloc, alloc_zeroed, realloc) made by any thread
//! while a [`Stepper`] advances a 64 x 64 constrained film, after a few warm-up steps, for each
//! scheme (and each with thermal fluctuations); the backtraces of the first few are kept to name the culprit if there is one.
//!
//! Found: driven from inside a rayon pool (`ThreadPool::install`, stepper built there) the step
//! loop allocates exactly nothing. Driven from a thread outside the pool, every parallel pass is
//! injected into the pool, and rayon's injector queue (crossbeam's `Injector`) allocates one block
//! per 63 jobs pushed: 17 .. 79 allocations per 50 steps here, none of them the engine's.
//!
//! Everything runs inside one test function; only allocations by the test's thread and by rayon
//! worker threads are counted (the harness's main thread may still be bookkeeping the test).

use std::alloc::{GlobalAlloc, Layout, System};
use std::backtrace::Backtrace;
use std::cell::Cell;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use thinning::engine::{lookup, Advance, Flow, Grid, Noise, StepSize, Stepper};
use thinning::model::{constrained_onset, Film, Material};
use thinning::protocol::Voltage;

/// Counts allocations while armed; keeps the backtraces of the first few.
struct Counting;

static ARMED: AtomicBool = AtomicBool::new(false);
static COUNT: AtomicUsize = AtomicUsize::new(0);
/// Backtraces of the first SAMPLES counted allocations (symbolised after disarming).
static SAMPLED: Mutex<Vec<Backtrace>> = Mutex::new(Vec::new());
const SAMPLES: usize = 256;

thread_local! {
    /// This thread is inside `note` (capturing allocates): do not count it again.
    static NOTING: Cell<bool> = const { Cell::new(false) };
    /// This thread drives the stepper (the test's thread).
    static DRIVER: Cell<bool> = const { Cell::new(false) };
}

impl Counting {
    fn note(&self) {
        if !ARMED.load(Ordering::Relaxed) || NOTING.with(Cell::get) {
            return;
        }
        // only the driving thread and rayon's workers (of any pool) run the engine; the test
        // harness's main thread may still be bookkeeping the test it just spawned
        if !DRIVER.with(Cell::get) && rayon::current_thread_index().is_none() {
            return;
        }
        NOTING.with(|n| n.set(true));
        COUNT.fetch_add(1, Ordering::Relaxed);
        // other threads wait here while one captures (same lock order everywhere: no deadlock)
        if let Ok(mut sampled) = SAMPLED.lock() {
            if sampled.len() < SAMPLES {
                sampled.push(Backtrace::force_capture());
            }
        }
        NOTING.with(|n| n.set(false));
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        self.note();
        System.alloc(layout)
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        self.note();
        System.alloc_zeroed(layout)
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        self.note();
        System.realloc(ptr, layout, new_size)
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout)
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made (by any thread) while `f` runs, and where the first few came from.
fn count_allocations(f: impl FnOnce()) -> (usize, Vec<String>) {
    COUNT.store(0, Ordering::SeqCst);
    {
        let mut sampled = SAMPLED.lock().unwrap();
        sampled.clear();
        sampled.reserve(SAMPLES);
    }
    ARMED.store(true, Ordering::SeqCst);
    f();
    ARMED.store(false, Ordering::SeqCst);
    let sites = SAMPLED.lock().unwrap().drain(..).map(|b| call_site(&b)).collect();
    (COUNT.load(Ordering::SeqCst), sites)
}

/// The innermost frames of a backtrace below the allocator and the standard library.
fn call_site(b: &Backtrace) -> String {
    let text = b.to_string();
    let frames: Vec<&str> = text
        .lines()
        .filter_map(|l| l.trim().split_once(": ").map(|(_, f)| f))
        .filter(|f| {
            !["alloc::", "<alloc::", "__rustc", "std::", "core::", "<core::", "<std::"]
                .iter()
                .any(|p| f.starts_with(p))
        })
        .take(4)
        .collect();
    frames.join(" <- ")
}

const N: usize = 64;
const DT: f64 = 1e-2;
const WARM_UP: usize = 5;
const COUNTED: usize = 50;
/// Outputs (with the energy) every this many counted steps, as a run does.
const OUTPUT_EVERY: usize = 10;

/// The suffix of a scheme name that runs it with thermal fluctuations.
const WITH_NOISE: &str = " with noise";

/// A 64 x 64 constrained film with beta > 0 and noise on a ramp of E from 0.9 E_c (every step
/// sees a new field strength), built by the caller's thread (inside a pool, for that pool); a
/// `scheme` ending in [`WITH_NOISE`] with thermal fluctuations.
fn film_stepper(scheme: &str) -> Stepper {
    let (scheme, temperature) = scheme.strip_suffix(WITH_NOISE).map_or((scheme, 0.0), |s| (s, 1e-8));
    let m = Material::NeoHookean;
    let ec = constrained_onset(&m, 1.0, 1.0, Some(2.0)).unwrap().e_c;
    let film = Film::constrained(m, 1.0, 1.0, 2.0).unwrap();
    let grid = Grid::new([N, N], [16.0, 16.0]).unwrap();
    let voltage = Voltage::new(vec![(0.0, 0.9 * ec), (10.0, 1.1 * ec)]).unwrap();
    let l3 = film.homogeneous_lambda3(voltage.at(0.0)).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let u0: Vec<f64> = (0..N * N).map(|_| l3 + 1e-3 * (2.0 * rng.gen::<f64>() - 1.0)).collect();
    let flow = Flow::new(film, 1e-3, grid.clone());
    let noise = (temperature > 0.0).then(|| Noise::new(&flow, temperature, 2));
    let scheme = lookup(scheme).unwrap();
    Stepper::new(flow, scheme, voltage, &u0, StepSize::Fixed(DT))
        .unwrap()
        .with_noise(noise)
}

/// Allocations during COUNTED steps of `scheme`, one advance_to per step, energy at outputs.
fn steps_allocate(scheme: &str) -> (usize, Vec<String>) {
    let mut st = film_stepper(scheme);
    for k in 1..=WARM_UP {
        assert_eq!(st.advance_to(k as f64 * DT, true, 0.0).unwrap(), Advance::Reached);
    }
    let before = st.steps();
    let counted = count_allocations(|| {
        for k in WARM_UP + 1..=WARM_UP + COUNTED {
            let output = k % OUTPUT_EVERY == 0;
            let how = st.advance_to(k as f64 * DT, output, 0.0);
            assert!(matches!(how, Ok(Advance::Reached)));
        }
    });
    assert_eq!(st.steps() - before, COUNTED as u64, "{scheme}: one step per target");
    assert_eq!(st.rejected(), 0, "{scheme}: no rejections expected in this run");
    counted
}

/// Distinct call sites with their multiplicities.
fn histogram(sites: &[String]) -> String {
    let mut distinct: Vec<(&String, usize)> = Vec::new();
    for s in sites {
        match distinct.iter_mut().find(|(d, _)| *d == s) {
            Some((_, c)) => *c += 1,
            None => distinct.push((s, 1)),
        }
    }
    distinct
        .iter()
        .map(|(s, c)| format!("  {c} x {s}"))
        .collect::<Vec<_>>()
        .join("\n")
}

/// Rayon's queue for jobs injected from a thread outside the pool (crossbeam's `Injector`)
/// allocates one block of 63 slots per 63 jobs pushed; nothing else may allocate.
const INJECTOR: &str = "crossbeam_deque::deque::Injector<T>::push <- rayon_core::registry::Registry::inject";

#[test]
fn the_step_loop_allocates_nothing() {
    DRIVER.with(|d| d.set(true));
    let schemes = [
        "euler",
        "sbdf2",
        "etdrk2",
        "etdrk4",
        "euler with noise",
        "sbdf2 with noise",
        "etdrk2 with noise",
        "etdrk4 with noise",
    ];
    let mut report = Vec::new();
    let mut failures = Vec::new();

    // Inside a pool (the stepper built there too, so its transforms are chunked for it): every
    // parallel pass is a job pushed on a worker's own deque, which does not allocate once warm.
    // The claim is exactly zero, not "few".
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
    // make sure both workers have started (a worker allocates its queues when it starts)
    pool.broadcast(|_| ());
    for scheme in schemes {
        let (count, sites) = pool.install(|| steps_allocate(scheme));
        report.push(format!(
            "inside a 2-thread pool, {scheme}: {count} allocations in {COUNTED} steps"
        ));
        if count > 0 {
            failures.push(format!(
                "inside a pool, {scheme}: {count} allocations from\n{}",
                histogram(&sites)
            ));
        }
    }

    // From a thread outside any pool (the test's own, on the global pool): every parallel pass is
    // injected, and rayon's injector queue allocates a block per 63 injections. The engine itself
    // still allocates nothing: every allocation must be that block.
    rayon::broadcast(|_| ());
    for scheme in schemes {
        let (count, sites) = steps_allocate(scheme);
        report.push(format!(
            "outside the pool (injected jobs), {scheme}: {count} allocations in {COUNTED} steps, sites:\n{}",
            histogram(&sites)
        ));
        assert_eq!(sites.len(), count.min(SAMPLES));
        if let Some(other) = sites.iter().find(|s| !s.contains(INJECTOR)) {
            failures.push(format!(
                "outside the pool, {scheme}: an allocation not from rayon's injector: {other}"
            ));
        }
    }
    println!("{}", report.join("\n"));
    assert!(
        failures.is_empty(),
        "{}\n\n{}",
        report.join("\n"),
        failures.join("\n\n")
    );
}
