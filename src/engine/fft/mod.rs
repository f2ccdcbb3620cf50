//! The 2D real transform pair (r2c + c2r, f64) on the grid's layout (see [`super::grid`]),
//! with interchangeable kernels, RustFFT-style: one file per kernel behind one private trait,
//! plans and buffers made once by [`Fft2::with_strategy`], no allocation per transform.
//!
//! Conventions, for every kernel: the real field is `[ny, nx]` row-major and is used as scratch
//! by the forward transform; the spectrum is used as scratch by the inverse; neither direction
//! normalises, inverse(forward(f)) = nx ny f; the imaginary parts of the m1 = 0 and Nyquist
//! modes are dropped by the inverse (round-off for a real field). The solver's kernels
//! (`transposed`, `strided`, `packed`) leave the spectrum transposed, `[nc, ny]` with nc = nx/2 + 1 and X2
//! modes contiguous in FFT order ([`Layout::Transposed`]); every spectral operation is diagonal,
//! so the layout costs nothing. Two reference kernels are for benchmarks only: `natural`
//! (four transposes, `[ny, nc]`) and `complex` (the full complex 2D FFT). On a one-dimensional
//! grid (ny = 1) every solver kernel runs the row transforms only.
//!
//! The `transposed` and `packed` kernels also run the three inverse and three forward
//! transforms of one evaluation of the flow stage by stage, with the evaluation's work on each
//! row in between ([`Fft2::evaluate`], [`Stages`]): three parallel passes instead of six or more
//! per transform and the separate passes over the spectra and the fields.
//!
//! Work is split statically into one part per thread of the rayon pool current when the plan
//! is made (build the plan inside `pool.install` to plan for that pool), each part with its own
//! scratch; a serial plan runs inline without rayon.
//!
//! | kernel | forward passes over the data | transposes per pair |
//! |---|---|---|
//! | `transposed` | r2c rows -> tmp; blocked transpose -> spec; FFT in place on spec rows | 2 |
//! | `strided` | r2c rows -> tmp; gather bands of columns + FFT out of place -> spec | 0 (folded) |
//! | `packed` | complex rows FFT in place; gather bands of column pairs + FFT -> spec, split in cache | 0 (folded) |
//! | `natural` | as `transposed`, then a transpose back | 4 |
//! | `complex` | copy -> complex rows FFT; transpose; FFT on rows | 2 (of the full spectrum) |

mod complex;
#[cfg(feature = "fftw")]
pub mod fftw;
mod kernel;
mod natural;
mod packed;
mod rows;
mod split;
mod strided;
mod transpose;
mod transposed;

use std::fmt;
use std::str::FromStr;

use rustfft::num_complex::Complex64;
use thiserror::Error;

pub use kernel::{names, Kernel, KernelInfo, Layout, KERNELS};

/// One kernel of the pair: forward and inverse on its own plans and buffers, and, for the
/// kernels that can, the three pairs of one evaluation stage by stage ([`Fft2::evaluate`]).
trait Pair: Send + Sync {
    fn forward(&mut self, real: &mut [f64], spec: &mut [Complex64]);
    fn inverse(&mut self, spec: &mut [Complex64], real: &mut [f64]);

    /// Does [`Pair::evaluate`] run here?
    fn stages(&self) -> bool {
        false
    }

    /// See [`Fft2::evaluate`]; called only when [`Pair::stages`].
    fn evaluate(&mut self, _spec: [&mut [Complex64]; 3], _fields: [&mut [f64]; 4], _work: &dyn Stages) {
        unreachable!("the kernel runs its transforms one at a time")
    }
}

/// The work an evaluation does around its three inverse and three forward transforms
/// ([`Fft2::evaluate`]), given to the transforms' stages a row at a time while the row is in
/// cache. Spectrum rows are rows m1 of the transposed spectrum (`[ny]` each); field rows are
/// whole rows of the `[ny, nx]` fields.
///
/// Fields 0 and 1 are a derivative pair: on row m1 the spectrum of field 1 is i a times the
/// spectrum of field 0, and of the forwards only spectrum 0 + i b spectrum 1 is wanted, with
/// a = [`Derivative::a`]`(m1)`, b = [`Derivative::b`]`(m1)` of [`Stages::derivative`]. A factor constant on a spectrum row commutes with the column
/// transforms along it, so a kernel whose column transforms run next to the spectrum rows
/// (`transposed`) does two column inverses and two column forwards where the pair's own
/// transforms would take three of each.
pub trait Stages: Sync {
    /// Writes row m1 of spectra 0 and 2 that the inverses transform (spectrum 1 is i a times
    /// spectrum 0, see the trait's doc).
    fn spectra_in(&self, m1: usize, rows: [&mut [Complex64]; 2]);
    /// The factors of the derivative pair (see the trait's doc).
    fn derivative(&self) -> Derivative<'_>;
    /// On the same field rows of the four fields: fields 0, 1, 2 hold the inverses; writes
    /// fields 3, 1, 2 for the forward transforms. Called in order of the rows within a part
    /// (`part` < [`Fft2::parts`]), each row once.
    fn fields(&self, part: usize, rows: [&mut [f64]; 4]);
    /// Reads and writes a row of the forward spectra: of field 3 plus i b times of field 1's
    /// (row 0), of field 2 (row 1).
    fn spectra_out(&self, rows: [&mut [Complex64]; 2]);
}

/// The factors of the derivative pair of [`Stages`]: a = `k[m1]` on the way in, b = `out` a on
/// the way out (a wavenumber and the flux form's factor).
#[derive(Clone, Copy, Debug)]
pub struct Derivative<'a> {
    /// a per spectrum row, nc of them
    pub k: &'a [f64],
    /// b / a
    pub out: f64,
}

impl Derivative<'_> {
    /// a of row m1.
    #[inline(always)]
    pub fn a(&self, m1: usize) -> f64 {
        self.k[m1]
    }

    /// b of row m1.
    #[inline(always)]
    pub fn b(&self, m1: usize) -> f64 {
        self.out * self.k[m1]
    }

    /// Row m1 of the pair's spectrum 1 from row m1 of spectrum 0: `into = i a from`.
    pub fn row_in(&self, m1: usize, from: &[Complex64], into: &mut [Complex64]) {
        let a = self.a(m1);
        for (d, v) in into.iter_mut().zip(from) {
            *d = times_i(a, *v);
        }
    }

    /// Row m1 of the forwards' wanted spectrum: `g += i b pair`.
    pub fn row_out(&self, m1: usize, g: &mut [Complex64], pair: &[Complex64]) {
        let b = self.b(m1);
        for (g, v) in g.iter_mut().zip(pair) {
            *g = plus_times_i(*g, b, *v);
        }
    }
}

/// i a v, for a real a.
#[inline(always)]
pub fn times_i(a: f64, v: Complex64) -> Complex64 {
    Complex64::new(-(v.im * a), v.re * a)
}

/// g + i b v, for a real b.
#[inline(always)]
pub fn plus_times_i(g: Complex64, b: f64, v: Complex64) -> Complex64 {
    Complex64::new(g.re - v.im * b, g.im + v.re * b)
}

/// A kernel with its tuning: the tile or band edge `block`, and whether the passes run in
/// parallel over the current rayon pool. Written `kernel[/bBLOCK][/serial]`, e.g. `strided`,
/// `transposed/b32`, `strided/b8/serial`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Strategy {
    /// the algorithm
    pub kernel: Kernel,
    /// transpose tile edge (`transposed`, `natural`, `complex`) or band width (`strided`)
    pub block: usize,
    /// split passes over the rayon pool (else run inline on the calling thread)
    pub parallel: bool,
}

/// A strategy string that names no strategy.
#[derive(Clone, Debug, Error, PartialEq, Eq)]
#[error("FFT strategy '{given}' is not known: expected KERNEL[/bBLOCK][/serial] with KERNEL one of {allowed} and BLOCK >= 1")]
pub struct StrategyError {
    /// the string given
    pub given: String,
    /// the kernels allowed there
    pub allowed: String,
}

impl Strategy {
    /// `kernel` with its default block, parallel.
    pub fn new(kernel: Kernel) -> Self {
        Self {
            kernel,
            block: kernel.info().block,
            parallel: true,
        }
    }

    /// The same strategy with block `block`.
    pub fn with_block(self, block: usize) -> Self {
        Self { block, ..self }
    }

    /// The same strategy, serial.
    pub fn serial(self) -> Self {
        Self {
            parallel: false,
            ..self
        }
    }

    /// The layout of the spectrum this strategy writes.
    pub fn layout(&self) -> Layout {
        self.kernel.info().layout
    }

    /// Can the solver use it (does it write the transposed half spectrum)?
    pub fn for_solver(&self) -> bool {
        self.kernel.info().for_solver()
    }

    /// The solver's default for an `nx x ny` grid, from the measurements in BENCHMARKS.md
    /// (`thinning bench fft`, the step benchmark's `staged/` group; the figures behind each row
    /// are there):
    ///
    /// - up to 64 x 64 points: `transposed/b16/serial` (a pair is too short to pay for waking a
    ///   second thread);
    /// - larger: `transposed/b16`, parallel, whose staged evaluation shares the column transforms
    ///   of u and D1 u, and of r and the D1 flux ([`Stages`]): its euler step 10-13% faster than
    ///   `packed`'s at 128 x 128 (whole runs and the step benchmark's `staged/` group), level at
    ///   256 x 256, 18% faster at 512 x 512 and 17% at 1024 x 1024 (2 threads).
    ///
    /// A table rather than timing at plan time (FFTW_MEASURE-style): on a shared machine a
    /// measured choice changes with the load from one run to the next, and kernels differ in
    /// round-off, so the same scene would not give the same bits twice.
    pub fn fastest_for(nx: usize, ny: usize) -> Self {
        let points = nx * ny;
        if points <= 64 * 64 {
            Strategy::new(Kernel::Transposed).serial()
        } else {
            Strategy::new(Kernel::Transposed)
        }
    }
}

impl fmt::Display for Strategy {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/b{}", self.kernel.name(), self.block)?;
        if !self.parallel {
            write!(f, "/serial")?;
        }
        Ok(())
    }
}

impl FromStr for Strategy {
    type Err = StrategyError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let err = || StrategyError {
            given: s.to_string(),
            allowed: names(|_| true),
        };
        let mut parts = s.split('/');
        let name = parts.next().unwrap_or_default();
        let kernel = KERNELS.iter().find(|k| k.name == name).ok_or_else(err)?.kernel;
        let mut st = Strategy::new(kernel);
        for p in parts {
            if p == "serial" && st.parallel {
                st.parallel = false;
            } else if let Some(b) = p.strip_prefix('b') {
                st.block = b.parse().ok().filter(|&b| b >= 1).ok_or_else(err)?;
            } else {
                return Err(err());
            }
        }
        Ok(st)
    }
}

/// Plans and buffers of the 2D real transform pair for one grid size and strategy.
pub struct Fft2 {
    nx: usize,
    ny: usize,
    strategy: Strategy,
    parts: usize,
    imp: Box<dyn Pair>,
}

impl Fft2 {
    /// Plans for an `nx x ny` grid with the default strategy ([`Strategy::fastest_for`]),
    /// split for the current rayon pool.
    pub fn new(nx: usize, ny: usize) -> Self {
        Self::with_strategy(nx, ny, Strategy::fastest_for(nx, ny))
    }

    /// Plans for an `nx x ny` grid (both >= 1) with `strategy`, split for the current rayon pool.
    pub fn with_strategy(nx: usize, ny: usize, strategy: Strategy) -> Self {
        let (b, par) = (strategy.block.max(1), strategy.parallel);
        let imp = (strategy.kernel.info().plan)(nx, ny, b, par);
        Self {
            nx,
            ny,
            strategy,
            parts: split::parts(par),
            imp,
        }
    }

    /// The strategy in use.
    pub fn strategy(&self) -> Strategy {
        self.strategy
    }

    /// Length of a real field.
    pub fn real_len(&self) -> usize {
        self.nx * self.ny
    }

    /// Length of a spectrum (half spectrum, or the full one for [`Layout::Full`]).
    pub fn spectral_len(&self) -> usize {
        match self.strategy.layout() {
            Layout::Full => self.nx * self.ny,
            _ => (self.nx / 2 + 1) * self.ny,
        }
    }

    /// Forward transform of `real` (`[ny, nx]`, used as scratch: garbage afterwards) into
    /// `spec` (the strategy's [`Layout`]; `[nc, ny]` for the solver's kernels).
    pub fn forward(&mut self, real: &mut [f64], spec: &mut [Complex64]) {
        assert_eq!(real.len(), self.real_len(), "real field length");
        assert_eq!(spec.len(), self.spectral_len(), "spectrum length");
        self.imp.forward(real, spec);
    }

    /// Inverse transform of `spec` (used as scratch) into `real` (`[ny, nx]`), unnormalised.
    pub fn inverse(&mut self, spec: &mut [Complex64], real: &mut [f64]) {
        assert_eq!(real.len(), self.real_len(), "real field length");
        assert_eq!(spec.len(), self.spectral_len(), "spectrum length");
        self.imp.inverse(spec, real);
    }

    /// Parts the plan splits each pass into (one per thread of the pool it was planned for).
    pub fn parts(&self) -> usize {
        self.parts
    }

    /// Does [`Self::evaluate`] run with this strategy? The `transposed` and `packed` kernels
    /// on two-dimensional grids; `strided`, odd nx with `packed`, one-dimensional grids and the
    /// reference kernels run their transforms one at a time only.
    pub fn stages(&self) -> bool {
        self.imp.stages()
    }

    /// Three inverse transforms, the pointwise work and three forward transforms in three
    /// parallel passes, with `work` done in them (see [`Stages`]):
    ///
    /// 1. per spectrum row: [`Stages::spectra_in`] writes the row of `spec[0]` and `spec[2]`,
    ///    then the inverses' first stage on it;
    /// 2. per block of field rows: the inverses' last stage into `fields[0..3]`,
    ///    [`Stages::fields`], the forwards' first stage of `fields[3]`, `fields[1]`, `fields[2]`;
    /// 3. per spectrum row: the forwards' last stage into `spec[0]` (of field 3 plus i b times of
    ///    field 1) and `spec[2]`, then [`Stages::spectra_out`] on them.
    ///
    /// `spec[1]` is the kernel's scratch, and so are `fields[1..4]` for `transposed`, which keeps
    /// those fields in rows of its own, a block at a time: after the call only `fields[0]` is
    /// sure to hold its values. `packed` transforms the pair's spectrum 1 on its own
    /// (i a spectrum 0, and spectrum 0 + i b spectrum 1 after the forwards, by
    /// [`Derivative::row_in`] and [`Derivative::row_out`]): its transforms do the operations of [`Self::inverse`] and
    /// [`Self::forward`] in the same order on every value, the same spectra bit for bit.
    /// `transposed` shares the pair's column transforms (see [`Stages`]): the same spectra to
    /// round-off.
    ///
    /// # Panics
    /// If not [`Self::stages`], or a slice has the wrong length: the contract.
    pub fn evaluate(&mut self, spec: [&mut [Complex64]; 3], fields: [&mut [f64]; 4], work: &dyn Stages) {
        assert!(self.stages(), "{} runs its transforms one at a time", self.strategy);
        assert!(fields.iter().all(|f| f.len() == self.real_len()), "real field length");
        assert!(spec.iter().all(|s| s.len() == self.spectral_len()), "spectrum length");
        assert_eq!(
            work.derivative().k.len(),
            self.nx / 2 + 1,
            "a pair of factors per spectrum row"
        );
        self.imp.evaluate(spec, fields, work);
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Forward against a naive 2D DFT in the strategy's layout, for even and odd sizes and
    /// sizes that split into several parts and bands, in a 3-thread pool; and the round trip.
    pub(crate) fn check_against_naive(strategy: Strategy) {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(3).build().unwrap();
        pool.install(|| {
            for (nx, ny) in [(8, 6), (7, 5), (16, 1), (5, 1), (4, 9), (34, 21)] {
                let nc = nx / 2 + 1;
                let f: Vec<f64> = (0..nx * ny).map(|i| ((i * 7919) % 13) as f64 / 13.0 - 0.4).collect();
                let mut fft = Fft2::with_strategy(nx, ny, strategy);
                let mut spec = vec![Complex64::default(); fft.spectral_len()];
                let mut work = f.clone();
                fft.forward(&mut work, &mut spec);
                let layout = if ny == 1 && strategy.kernel != Kernel::Complex {
                    Layout::Transposed
                } else {
                    strategy.layout()
                };
                let m1_max = if layout == Layout::Full { nx } else { nc };
                for m1 in 0..m1_max {
                    for m2 in 0..ny {
                        let mut s = Complex64::default();
                        for y in 0..ny {
                            for x in 0..nx {
                                let ph = -2.0 * PI * ((m1 * x) as f64 / nx as f64 + (m2 * y) as f64 / ny as f64);
                                s += f[y * nx + x] * Complex64::from_polar(1.0, ph);
                            }
                        }
                        let got = match layout {
                            Layout::Transposed | Layout::Full => spec[m1 * ny + m2],
                            Layout::Natural => spec[m2 * nc + m1],
                        };
                        assert!(
                            (got - s).norm() < 1e-11,
                            "{strategy} ({nx},{ny}) mode ({m1},{m2}): {got} vs {s}"
                        );
                    }
                }
                let mut back = vec![0.0; nx * ny];
                fft.inverse(&mut spec, &mut back);
                for (b, a) in back.iter().zip(&f) {
                    assert!(
                        (b / (nx * ny) as f64 - a).abs() < 1e-14,
                        "{strategy} ({nx},{ny}) round trip"
                    );
                }
            }
        });
    }

    /// [`check_against_naive`] for `kernel` at every block in `blocks`, serial and parallel.
    pub(crate) fn check_every_block(kernel: Kernel, blocks: &[usize]) {
        for &block in blocks {
            for parallel in [false, true] {
                check_against_naive(Strategy {
                    kernel,
                    block,
                    parallel,
                });
            }
        }
    }

    #[test]
    fn default_plan_matches_naive_dft() {
        for n in [64, 128, 512, 1024] {
            check_against_naive(Strategy::fastest_for(n, n));
        }
        let mut fft = Fft2::new(8, 6);
        assert_eq!((fft.real_len(), fft.spectral_len()), (48, 30));
        let mut spec = vec![Complex64::default(); 30];
        fft.forward(&mut vec![1.0; 48], &mut spec);
        assert!((spec[0].re - 48.0).abs() < 1e-12);
    }

    /// The solver's kernels agree with each other to round-off on a large grid, in every split.
    #[test]
    fn solver_kernels_agree_at_256() {
        let (nx, ny) = (256, 192);
        let f: Vec<f64> = (0..nx * ny).map(|i| ((i * 7919) % 101) as f64 / 101.0).collect();
        let reference = {
            let mut fft = Fft2::with_strategy(nx, ny, Strategy::new(Kernel::Transposed).serial());
            let mut spec = vec![Complex64::default(); fft.spectral_len()];
            fft.forward(&mut f.clone(), &mut spec);
            spec
        };
        let scale = reference[0].norm();
        for st in [
            Strategy::new(Kernel::Strided),
            Strategy::new(Kernel::Strided).with_block(5).serial(),
            Strategy::new(Kernel::Transposed).with_block(32),
            Strategy::new(Kernel::Packed),
            Strategy::new(Kernel::Packed).with_block(7).serial(),
        ] {
            let mut fft = Fft2::with_strategy(nx, ny, st);
            let mut spec = vec![Complex64::default(); fft.spectral_len()];
            fft.forward(&mut f.clone(), &mut spec);
            let worst = spec
                .iter()
                .zip(&reference)
                .map(|(a, b)| (a - b).norm())
                .fold(0.0, f64::max);
            assert!(worst < 1e-13 * scale, "{st}: {worst}");
            let mut back = vec![0.0; nx * ny];
            fft.inverse(&mut spec, &mut back);
            let err = back
                .iter()
                .zip(&f)
                .map(|(b, a)| (b / (nx * ny) as f64 - a).abs())
                .fold(0.0, f64::max);
            assert!(err < 1e-14, "{st} round trip {err}");
        }
    }

    #[test]
    fn strategy_strings_round_trip_and_bad_ones_name_the_kernels() {
        for s in [
            "strided/b8",
            "transposed/b32/serial",
            "natural/b16",
            "complex/b4/serial",
        ] {
            assert_eq!(s.parse::<Strategy>().unwrap().to_string(), s);
        }
        assert_eq!("strided".parse::<Strategy>().unwrap(), Strategy::new(Kernel::Strided));
        for bad in ["fftw", "strided/b0", "strided/x", "strided/serial/serial", ""] {
            let e = bad.parse::<Strategy>().unwrap_err();
            assert!(
                e.to_string().contains("transposed, strided, packed, natural, complex"),
                "{e}"
            );
        }
        assert!(!Strategy::new(Kernel::Natural).for_solver());
        assert!(Strategy::new(Kernel::Strided).for_solver());
    }
}
