//! Timing of the transform pair without criterion, for `thinning bench fft`: for each N, every
//! subject (our strategies, FFTW with the `fftw` feature, and whole solver steps of
//! [`step_problem`], in the same units) is planned in a rayon pool of each
//! thread count and timed in interleaved rounds (one sample of every subject on every pool per
//! round, so the machine's load falls on all of them alike). A sample is the mean
//! over enough back-to-back pairs (forward then inverse, unnormalised, on the plan's own
//! buffers) to last `min_sample`; the table gives the least over rounds (noise on a shared
//! machine only adds time), the median and the quartiles.
//! The input is refreshed before every sample; within a sample it grows by N^2 per pair, which
//! costs nothing (no denormals, and inf/NaN run at full speed on x86 SIMD).

use std::time::{Duration, Instant};

use rustfft::num_complex::Complex64;
use serde::Serialize;
use thiserror::Error;

use crate::engine::fft::{Fft2, Strategy, KERNELS};
use crate::engine::{Lanes, Stepper};

/// What is timed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Subject {
    /// one of our strategies
    Ours(Strategy),
    /// FFTW 3 r2c/c2r 2D plans, FFTW_MEASURE, threads = the pool's
    #[cfg(feature = "fftw")]
    Fftw,
    /// one step of the named scheme on [`step_problem`], with the solver's default strategy and
    /// the widest pointwise loop of this CPU: what a pair costs inside the solver
    Step(&'static str),
}

impl Subject {
    /// Label in tables.
    pub fn label(&self) -> String {
        match self {
            Subject::Ours(s) => s.to_string(),
            #[cfg(feature = "fftw")]
            Subject::Fftw => "fftw3 (measure)".to_string(),
            Subject::Step(scheme) => format!("{scheme} step"),
        }
    }

    /// Is this the FFTW row (the one others are compared with)?
    pub fn is_fftw(&self) -> bool {
        match self {
            Subject::Ours(_) | Subject::Step(_) => false,
            #[cfg(feature = "fftw")]
            Subject::Fftw => true,
        }
    }
}

/// A subject as its label (in `thinning bench fft --json`).
fn serialize_label<S: serde::Serializer>(subject: &Subject, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(&subject.label())
}

/// The strategies worth comparing: every kernel of [`KERNELS`] at its compared blocks (the
/// solver kernels at a few, the reference kernels at their default).
pub fn default_subjects() -> Vec<Subject> {
    #[cfg_attr(not(feature = "fftw"), allow(unused_mut))]
    let mut v: Vec<Subject> = KERNELS
        .iter()
        .flat_map(|k| k.compared_blocks.iter().map(|&b| Strategy::new(k.kernel).with_block(b)))
        .map(Subject::Ours)
        .collect();
    #[cfg(feature = "fftw")]
    v.push(Subject::Fftw);
    v
}

/// One row of the table.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Timing {
    /// grid edge (N x N)
    pub n: usize,
    /// rayon pool size
    pub threads: usize,
    /// what was timed (serialised as its label)
    #[serde(serialize_with = "serialize_label")]
    pub subject: Subject,
    /// the least seconds per pair over the rounds: on a shared machine noise only adds time, so
    /// the least round is the closest to what the code itself costs
    pub least: f64,
    /// median seconds per pair
    pub median: f64,
    /// first quartile
    pub q1: f64,
    /// third quartile
    pub q3: f64,
    /// pairs per sample
    pub reps: usize,
}

impl Timing {
    /// GFLOP/s at the least time, counting [`flops_per_pair`].
    pub fn gflops(&self) -> f64 {
        flops_per_pair(self.n, self.n) / self.least * 1e-9
    }
}

/// A measured table.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Table {
    /// rounds per (N, threads)
    pub rounds: usize,
    /// rows, by N, then threads, then subject
    pub rows: Vec<Timing>,
}

impl Table {
    /// The row of `subject` at (n, threads).
    pub fn get(&self, n: usize, threads: usize, subject: Subject) -> Option<&Timing> {
        self.rows
            .iter()
            .find(|r| r.n == n && r.threads == threads && r.subject == subject)
    }
}

/// Why a table could not be measured.
#[derive(Debug, Error)]
pub enum BenchError {
    /// a size or thread count of zero, or no subject
    #[error("{what} must be >= 1 (got {got})")]
    Empty {
        /// which list
        what: &'static str,
        /// the offending value
        got: usize,
    },
    /// the rayon pool could not be built
    #[error("cannot build a pool of {threads} threads: {source}")]
    Pool {
        /// requested size
        threads: usize,
        /// rayon's reason
        source: rayon::ThreadPoolBuildError,
    },
}

/// The conventional flop count of a pair: 2.5 n log2(n) per real transform of n = nx ny
/// points, two transforms.
pub fn flops_per_pair(nx: usize, ny: usize) -> f64 {
    let n = (nx * ny) as f64;
    2.0 * 2.5 * n * n.log2()
}

/// A subject planned in the current pool, with its buffers.
trait Runner: Send {
    /// refresh the input
    fn reset(&mut self);
    /// one forward + inverse
    fn pair(&mut self);
}

struct OursRunner {
    fft: Fft2,
    input: Vec<f64>,
    real: Vec<f64>,
    spec: Vec<Complex64>,
}

impl Runner for OursRunner {
    fn reset(&mut self) {
        self.real.copy_from_slice(&self.input);
    }

    fn pair(&mut self) {
        self.fft.forward(&mut self.real, &mut self.spec);
        self.fft.inverse(&mut self.spec, &mut self.real);
    }
}

/// A step subject: [`Runner::pair`] is one step. The state is not restored between samples:
/// below E_c it stays within the initial noise of the homogeneous state, and every step costs
/// the same.
struct StepRunner(Stepper);

impl Runner for StepRunner {
    fn reset(&mut self) {}

    fn pair(&mut self) {
        let st = &mut self.0;
        // the step problem's state is in the film's domain: a step cannot fail
        st.advance_to(st.time() + step_problem::DT, false, 0.0)
            .expect("a step of the bench problem");
    }
}

#[cfg(feature = "fftw")]
impl Runner for crate::engine::fft::fftw::FftwPair {
    fn reset(&mut self) {
        crate::engine::fft::fftw::FftwPair::reset(self)
    }

    fn pair(&mut self) {
        crate::engine::fft::fftw::FftwPair::pair(self)
    }
}

/// A field of O(1) values with every mode present.
fn input(n: usize) -> Vec<f64> {
    (0..n).map(|i| ((i * 7919) % 1009) as f64 / 1009.0 - 0.5).collect()
}

/// A subject planned for an N x N grid in the current rayon pool, with its buffers (for the
/// criterion benches, which time [`Planned::pair`] themselves).
pub struct Planned(Box<dyn Runner>);

impl Planned {
    /// Plan `subject` for an `n x n` grid in the current pool.
    pub fn new(subject: Subject, n: usize) -> Self {
        Self(plan(subject, n))
    }

    /// Restore the input field.
    pub fn reset(&mut self) {
        self.0.reset()
    }

    /// One forward and one inverse transform.
    pub fn pair(&mut self) {
        self.0.pair()
    }
}

fn plan(subject: Subject, n: usize) -> Box<dyn Runner> {
    match subject {
        Subject::Ours(st) => {
            let fft = Fft2::with_strategy(n, n, st);
            let spec = vec![Complex64::default(); fft.spectral_len()];
            Box::new(OursRunner {
                input: input(n * n),
                real: input(n * n),
                spec,
                fft,
            })
        }
        #[cfg(feature = "fftw")]
        Subject::Fftw => Box::new(crate::engine::fft::fftw::FftwPair::new(
            n,
            n,
            rayon::current_num_threads(),
            &input(n * n),
        )),
        Subject::Step(scheme) => {
            let flow = step_problem::flow(n, Strategy::fastest_for(n, n), Lanes::detect());
            Box::new(StepRunner(step_problem::warmed(step_problem::stepper(
                flow, scheme, 0.0,
            ))))
        }
    }
}

/// Seconds per pair over one sample of `reps` pairs.
fn sample(r: &mut dyn Runner, reps: usize) -> f64 {
    r.reset();
    let start = Instant::now();
    for _ in 0..reps {
        r.pair();
    }
    start.elapsed().as_secs_f64() / reps as f64
}

fn quantile(sorted: &[f64], q: f64) -> f64 {
    let x = q * (sorted.len() - 1) as f64;
    let (i, f) = (x.floor() as usize, x - x.floor());
    let j = (i + 1).min(sorted.len() - 1);
    sorted[i] * (1.0 - f) + sorted[j] * f
}

/// Measure every subject at every N (N x N grids) and thread count, `rounds` interleaved
/// rounds each, samples of at least `min_sample`.
pub fn pair_table(
    ns: &[usize],
    threads: &[usize],
    subjects: &[Subject],
    rounds: usize,
    min_sample: Duration,
) -> Result<Table, BenchError> {
    for (what, list) in [("--n", ns), ("--threads", threads)] {
        if let Some(&bad) = list.iter().find(|&&v| v == 0) {
            return Err(BenchError::Empty { what, got: bad });
        }
    }
    for (what, got) in [("rounds", rounds), ("subjects", subjects.len())] {
        if got == 0 {
            return Err(BenchError::Empty { what, got });
        }
    }
    let pools = threads
        .iter()
        .map(|&t| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(t)
                .build()
                .map_err(|source| BenchError::Pool { threads: t, source })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let mut rows = Vec::new();
    for &n in ns {
        // every subject planned in every pool, calibrated there
        let mut runners: Vec<Vec<(Box<dyn Runner>, usize)>> = pools
            .iter()
            .map(|pool| {
                pool.install(|| {
                    subjects
                        .iter()
                        .map(|&s| {
                            let mut r = plan(s, n);
                            let one = sample(r.as_mut(), 1).min(sample(r.as_mut(), 1));
                            let reps = ((min_sample.as_secs_f64() / one.max(1e-9)).ceil() as usize).max(1);
                            (r, reps)
                        })
                        .collect()
                })
            })
            .collect();
        // rounds interleave the thread counts as well as the subjects
        let mut times = vec![vec![Vec::with_capacity(rounds); subjects.len()]; pools.len()];
        for _ in 0..rounds {
            for (p, pool) in pools.iter().enumerate() {
                pool.install(|| {
                    for (i, (r, reps)) in runners[p].iter_mut().enumerate() {
                        times[p][i].push(sample(r.as_mut(), *reps));
                    }
                });
            }
        }
        for (p, &t) in threads.iter().enumerate() {
            for (i, s) in subjects.iter().enumerate() {
                let v = &mut times[p][i];
                v.sort_by(f64::total_cmp);
                rows.push(Timing {
                    n,
                    threads: t,
                    subject: *s,
                    least: v[0],
                    median: quantile(v, 0.5),
                    q1: quantile(v, 0.25),
                    q3: quantile(v, 0.75),
                    reps: runners[p][i].1,
                });
            }
        }
    }
    Ok(Table { rounds, rows })
}

/// The problem of the step subjects and of the step benchmarks (`benches/step.rs`): the
/// creasing-spots film (constrained neo-Hookean, no pre-stretch, kappa = 2) with beta = 2e-4 at
/// E = 0.7, below its E_c = 0.816, grid spacing 1/8 (L = N/8), noise 1e-4 about the homogeneous
/// state (seeded), fixed steps of [`step_problem::DT`] as in the scene.
pub mod step_problem {
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use crate::engine::fft::Strategy;
    use crate::engine::{lookup, Flow, Grid, Lanes, Noise, Skips, StepSize, Stepper};
    use crate::model::{Film, Material};
    use crate::protocol::Voltage;

    /// the field
    pub const E: f64 = 0.7;
    /// the fixed step
    pub const DT: f64 = 2e-2;

    /// The film.
    pub fn film() -> Film {
        Film::constrained(Material::NeoHookean, 1.0, 1.0, 2.0).expect("a valid film")
    }

    /// The grid on `n` x `n` points.
    pub fn grid(n: usize) -> Grid {
        let l = n as f64 / 8.0;
        Grid::new([n, n], [l, l]).expect("a valid grid")
    }

    /// The flow on `n` x `n` points with transforms `strategy` and pointwise loop `lanes`.
    pub fn flow(n: usize, strategy: Strategy, lanes: Lanes) -> Flow {
        Flow::with(film(), 2e-4, grid(n), strategy, Skips::default()).with_lanes(lanes)
    }

    /// `scheme` (a name of [`crate::engine::SCHEMES`]) stepping `flow` from the noisy homogeneous
    /// state, with thermal fluctuations at `temperature` if it is > 0.
    pub fn stepper(flow: Flow, scheme: &str, temperature: f64) -> Stepper {
        let grid = flow.grid().clone();
        let points = grid.n[0] * grid.n[1];
        let l3 = film().homogeneous_lambda3(E).expect("a homogeneous state below E_c");
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let u0: Vec<f64> = (0..points)
            .map(|_| l3 + 1e-4 * (2.0 * rng.gen::<f64>() - 1.0))
            .collect();
        let noise = (temperature > 0.0).then(|| Noise::new(&flow, temperature, 2));
        let scheme = lookup(scheme).expect("a scheme of the table");
        Stepper::new(
            flow,
            scheme,
            Voltage::constant(E).expect("a valid field"),
            &u0,
            StepSize::Fixed(DT),
        )
        .expect("a valid stepper")
        .with_noise(noise)
    }

    /// `st` past its first step, which builds the scheme's factors.
    pub fn warmed(mut st: Stepper) -> Stepper {
        st.advance_to(DT, false, 0.0).expect("a step of the bench problem");
        st
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flop_count_is_the_conventional_one() {
        // 2 transforms x 2.5 x 4096 x 12
        assert_eq!(flops_per_pair(64, 64), 2.0 * 2.5 * 4096.0 * 12.0);
    }

    #[test]
    fn table_has_one_ordered_row_per_case_and_rejects_empty_lists() {
        let subjects = [Subject::Ours(Strategy::new(crate::engine::fft::Kernel::Strided))];
        let t = pair_table(&[8, 16], &[1, 2], &subjects, 3, Duration::from_micros(50)).unwrap();
        assert_eq!(t.rows.len(), 4);
        for r in &t.rows {
            assert!(r.q1 <= r.median && r.median <= r.q3 && r.median > 0.0 && r.reps >= 1);
        }
        assert_eq!(
            t.get(16, 2, subjects[0]).map(|r| r.subject.label()).as_deref(),
            Some("strided/b8")
        );
        assert!(matches!(
            pair_table(&[0], &[1], &subjects, 3, Duration::ZERO),
            Err(BenchError::Empty { what: "--n", got: 0 })
        ));
        assert!(pair_table(&[8], &[1], &[], 3, Duration::ZERO).is_err());
    }
}
