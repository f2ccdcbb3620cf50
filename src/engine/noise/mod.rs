//! Thermal fluctuations: the increments of the Langevin form of the flow (5.1),
//!
//! ```text
//! d lambda3 = -(dPsi/dlambda3) dt + sqrt(2 T) dW,    Psi = integral of psi over the area (lengths in h)
//! ```
//!
//! with dW white in time and in space with respect to area. On the grid a step of dt adds
//! sqrt(2 T dt / dA) xi(x) at every point, xi independent N(0, 1) and dA = dx dy the cell area;
//! the mean mode is not removed (it diffuses, held by phi'' > 0 below E_c). The stationary
//! density of the continuous flow is proportional to exp(-Psi / T): linearised about a
//! homogeneous state, <|u_k|^2> = T / (A s_k) with u_k = (1/N) sum_x w(x) e^{-i k.x},
//! s_k = -sigma(k) of (5.2) and A = Lx Ly.
//!
//! The schemes add the noise in Fourier space, so xi is drawn there, as its unnormalised DFT
//! xi^ in the flow's layout (`[nc, ny]`, see [`super::grid`]), with no transform: xi^ has the
//! law of the DFT of N = nx ny independent N(0, 1), E[xi^_k conj(xi^_k')] = N delta(k, k') and
//! E[xi^_k xi^_k'] = N delta(k, -k'). So
//! - a mode that is not its own conjugate has re and im independent N(0, N/2);
//! - a self-conjugate mode (m1 in {0, nx/2 for even nx}, m2 in {0, ny/2 for even ny}) is real
//!   N(0, N);
//! - in the real columns ([`Grid::is_real_column`]: m1 = 0 and m1 = nx/2 for even nx) the modes
//!   0 < m2 < ny/2 are drawn and (m1, -m2) is stored as their exact conjugate, so xi^ is the
//!   spectrum of a real field: inverse then forward returns it to round-off.
//!
//! Reproducible and parallel: the spectrum is cut into blocks of whole rows (one row is one m1)
//! of at least `MODES_PER_BLOCK` modes, filled in parallel. Block b of accepted step n is
//! drawn row by row, m2 in storage order, re before im, by the ziggurat of `ziggurat` (the
//! stream of `rand_distr`'s `StandardNormal`, about one u64 a normal) from its own xoshiro256++,
//! whose state is the first four u64 of ChaCha8 keyed with (seed, n) on stream b. Distinct
//! (seed, n, b) are distinct (key, stream) pairs of ChaCha8, so the blocks' states are
//! independent 256-bit words, and B blocks of at most L words each overlap in xoshiro's period
//! 2^256 - 1 with probability at most B^2 L / 2^256 (below 2^-100 for 2^40 steps of 2^20
//! blocks of 2^35 words). The value of a
//! mode depends only on the seed, the step index, the grid and the mode's index, neither on the
//! threads nor on the order the blocks are filled nor on rejected attempts. A step retried with
//! a smaller dt gets the same xi^, scaled by the new sqrt(dt).
//!
//! For a two-step scheme (sbdf2) the noise also keeps the unit of step n - 1: handed on from the
//! step before when step n follows it, drawn again otherwise, so a retried step sees the same
//! pair.

mod ziggurat;

use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_xoshiro::Xoshiro256PlusPlus;
use rayon::prelude::*;
use rustfft::num_complex::Complex64;

use super::flow::Flow;
use super::grid::Grid;

/// Least number of modes a generator fills: a block is this many modes rounded up to whole rows
/// (one row on two-dimensional grids of ny >= 256; seeding a generator costs one ChaCha8
/// refill, 256 bytes, and a row of a one-dimensional grid is a single mode).
const MODES_PER_BLOCK: usize = 256;

/// The temperature and seed of the fluctuations, and the unit noise of the step at hand.
pub struct Noise {
    temperature: f64,
    seed: u64,
    /// xi^, the unnormalised DFT of the unit field, the flow's layout
    xi_hat: Vec<Complex64>,
    /// the accepted-step index `xi_hat` was drawn for
    drawn_for: Option<u64>,
    /// xi^ of the accepted step before `drawn_for`, kept only for a scheme that
    /// [uses the previous state](super::Buffers::previous)
    previous: Option<Vec<Complex64>>,
}

/// The noise increment of one step, as a scheme adds it to the explicit part: `scale * unit`
/// per mode, i.e. sqrt(2 T dt / dA) xi^.
#[derive(Clone, Copy)]
pub struct Increment<'a> {
    /// xi^ (unnormalised DFT of the unit field)
    pub unit: &'a [Complex64],
    /// sqrt(2 T dt / dA)
    pub scale: f64,
    /// xi^ of the accepted step before, if the noise keeps it ([`Noise::keeping_previous`]) and
    /// there is one (none at step 0)
    pub previous: Option<&'a [Complex64]>,
}

impl Noise {
    /// Fluctuations at `temperature` (> 0; T = 0 is no `Noise` at all) from `seed`, for `flow`'s grid.
    pub fn new(flow: &Flow, temperature: f64, seed: u64) -> Self {
        let g = flow.grid();
        Self {
            temperature,
            seed,
            xi_hat: vec![Complex64::default(); g.nc() * g.n[1]],
            drawn_for: None,
            previous: None,
        }
    }

    /// The noise keeping, if `keep`, the unit of the step before as well (one spectrum more),
    /// for [`Increment::previous`].
    pub fn keeping_previous(self, keep: bool) -> Self {
        let previous = keep.then(|| vec![Complex64::default(); self.xi_hat.len()]);
        Self { previous, ..self }
    }

    /// The increment of accepted step `step` with size `dt` on `flow`'s grid (drawn once per
    /// step index). With the previous unit kept, step n right after step n - 1 hands xi^{n-1}
    /// on by a swap and draws one field; any other step draws both.
    pub fn increment(&mut self, flow: &Flow, step: u64, dt: f64) -> Increment<'_> {
        let grid = flow.grid();
        if self.drawn_for != Some(step) {
            if let Some(previous) = self.previous.as_mut().filter(|_| step > 0) {
                if self.drawn_for == Some(step - 1) {
                    std::mem::swap(previous, &mut self.xi_hat);
                } else {
                    draw(grid, self.seed, step - 1, previous);
                }
            }
            draw(grid, self.seed, step, &mut self.xi_hat);
            self.drawn_for = Some(step);
        }
        let [dx, dy] = grid.spacing();
        Increment {
            unit: &self.xi_hat,
            scale: (2.0 * self.temperature * dt / (dx * dy)).sqrt(),
            previous: self.previous.as_deref().filter(|_| step > 0),
        }
    }
}

/// xi^ of accepted step `step` from `seed` on `grid` into `out` (`[nc, ny]`), as the module doc
/// says: blocks of whole rows in parallel, each from its own generator, normal variates by [`ziggurat::sample`].
fn draw(grid: &Grid, seed: u64, step: u64, out: &mut [Complex64]) {
    let ny = grid.n[1];
    let n = grid.len() as f64;
    let (real_sd, part_sd) = (n.sqrt(), (0.5 * n).sqrt());
    let rows = MODES_PER_BLOCK.div_ceil(ny);
    out.par_chunks_mut(rows * ny).enumerate().for_each(|(block, modes)| {
        let mut rng = generator(seed, step, block as u64);
        for (i, row) in modes.chunks_mut(ny).enumerate() {
            if grid.is_real_column(block * rows + i) {
                real_column(row, real_sd, part_sd, &mut || ziggurat::sample(&mut rng));
            } else {
                complex_row(row, part_sd, &mut rng);
            }
        }
    });
}

/// The generator of `block` of step `step`: xoshiro256++ (Blackman and Vigna, ACM TOMS 47, 2021;
/// `rand_xoshiro`) from the first 32 bytes of ChaCha8 keyed with (seed, step) (little-endian,
/// the rest of the key zero) on stream `block`: it makes the draw about twice as fast as ChaCha8
/// for every word did (0.15 against 0.32 ms at 256^2 on one thread, BENCHMARKS.md).
fn generator(seed: u64, step: u64, block: u64) -> Xoshiro256PlusPlus {
    let mut key = [0u8; 32];
    key[..8].copy_from_slice(&seed.to_le_bytes());
    key[8..16].copy_from_slice(&step.to_le_bytes());
    let mut chacha = ChaCha8Rng::from_seed(key);
    chacha.set_stream(block);
    let mut state = [0u8; 32];
    chacha.fill_bytes(&mut state);
    Xoshiro256PlusPlus::from_seed(state)
}

/// A row of modes that are not their own conjugates, re and im of deviation `sd`, by
/// [`ziggurat::sample`] with `rng`: on a local copy of the generator, whose address is never
/// taken, so that its state stays in registers over the row.
fn complex_row(row: &mut [Complex64], sd: f64, rng: &mut Xoshiro256PlusPlus) {
    let mut local = rng.clone();
    for v in row {
        *v = Complex64::new(sd * ziggurat::sample(&mut local), sd * ziggurat::sample(&mut local));
    }
    *rng = local;
}

/// A real column from unit normals `z`: m2 = 0 (and ny/2 for even ny) real with deviation
/// `real_sd`, 0 < m2 < ny/2 with re and im of deviation `part_sd`, and -m2 their conjugates.
fn real_column(row: &mut [Complex64], real_sd: f64, part_sd: f64, z: &mut impl FnMut() -> f64) {
    let ny = row.len();
    row[0] = Complex64::new(real_sd * z(), 0.0);
    for m2 in 1..ny.div_ceil(2) {
        let v = Complex64::new(part_sd * z(), part_sd * z());
        row[m2] = v;
        row[ny - m2] = v.conj();
    }
    if ny.is_multiple_of(2) {
        row[ny / 2] = Complex64::new(real_sd * z(), 0.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::fft::Fft2;
    use crate::model::{Film, Material};

    /// Even and odd point counts, a grid of several blocks and one-dimensional grids.
    const SHAPES: [[usize; 2]; 6] = [[16, 12], [15, 9], [64, 64], [8, 2], [16, 1], [7, 1]];

    fn grid(n: [usize; 2]) -> Grid {
        Grid::new(n, [n[0] as f64, n[1] as f64]).unwrap()
    }

    fn drawn(g: &Grid, seed: u64, step: u64) -> Vec<Complex64> {
        let mut out = vec![Complex64::default(); g.nc() * g.n[1]];
        draw(g, seed, step, &mut out);
        out
    }

    /// Is mode (m1, m2) its own conjugate?
    fn self_conjugate(g: &Grid, m1: usize, m2: usize) -> bool {
        let ny = g.n[1];
        g.is_real_column(m1) && (m2 == 0 || (ny.is_multiple_of(2) && m2 == ny / 2))
    }

    /// The draw is the spectrum of a real field: the inverse transform, then the forward one,
    /// return it to round-off (scaled by N, the pair being unnormalised).
    #[test]
    fn the_draw_is_the_spectrum_of_a_real_field() {
        for n in SHAPES {
            let g = grid(n);
            let xi_hat = drawn(&g, 7, 3);
            let mut fft = Fft2::new(n[0], n[1]);
            let (mut spec, mut real) = (xi_hat.clone(), vec![0.0; g.len()]);
            fft.inverse(&mut spec, &mut real);
            fft.forward(&mut real, &mut spec);
            let big = xi_hat.iter().map(|v| v.norm()).fold(0.0, f64::max);
            let n_points = g.len() as f64;
            for (i, (back, v)) in spec.iter().zip(&xi_hat).enumerate() {
                let err = (back / n_points - v).norm();
                assert!(err <= 1e-13 * big, "{n:?}, mode {i}: {back} / N vs {v}");
            }
        }
    }

    /// Over many draws, re and im of a mode that is not its own conjugate have mean 0 and
    /// variance N/2, a self-conjugate mode is real with variance N: within 4 standard errors
    /// (of the mean, sqrt(var / M), and of the variance, var sqrt(2 / M), for M samples).
    #[test]
    fn modes_have_the_variances_of_the_dft_of_white_noise() {
        for n in [[8, 6], [5, 3], [6, 1]] {
            let g = grid(n);
            let ny = g.n[1];
            let n_points = g.len() as f64;
            // [sum, sum of squares, count] for re and im of the complex modes, and the real ones
            let (mut complex, mut real) = ([0.0; 3], [0.0; 3]);
            for step in 0..4000 {
                for (i, v) in drawn(&g, 11, step).iter().enumerate() {
                    if self_conjugate(&g, i / ny, i % ny) {
                        assert_eq!(v.im, 0.0, "{n:?}, mode {i} is real");
                        real = [real[0] + v.re, real[1] + v.re * v.re, real[2] + 1.0];
                    } else {
                        let [s, q, m] = complex;
                        complex = [s + v.re + v.im, q + v.re * v.re + v.im * v.im, m + 2.0];
                    }
                }
            }
            for ([sum, squares, m], var) in [(complex, 0.5 * n_points), (real, n_points)] {
                let (mean, variance) = (sum / m, squares / m);
                assert!(mean.abs() < 4.0 * (var / m).sqrt(), "{n:?}: mean {mean} of {m} samples");
                assert!(
                    (variance / var - 1.0).abs() < 4.0 * (2.0 / m).sqrt(),
                    "{n:?}: variance {variance} vs {var} over {m} samples"
                );
            }
        }
    }

    /// Neighbouring modes, the same place in neighbouring blocks and the same mode at
    /// neighbouring steps are uncorrelated: each sample correlation of re within 4 / sqrt(M).
    #[test]
    fn blocks_and_steps_are_independent() {
        let g = grid([64, 64]);
        let stride = MODES_PER_BLOCK.div_ceil(64) * 64;
        // modes of complex rows only: rows 1..
        let (a, lags) = (64 + 1, [1, stride, 2 * stride]);
        let draws = 3000;
        let mut sums = [0.0; 4];
        let mut previous = drawn(&g, 5, 0);
        for step in 1..=draws {
            let xi = drawn(&g, 5, step);
            for (s, other) in sums.iter_mut().zip(lags.iter().map(|l| xi[a + l]).chain([previous[a]])) {
                *s += xi[a].re * other.re;
            }
            previous = xi;
        }
        let var = 0.5 * g.len() as f64;
        for (s, what) in sums
            .iter()
            .zip(["next mode", "next block", "block after", "previous step"])
        {
            let corr = s / (draws as f64 * var);
            assert!(corr.abs() < 4.0 / (draws as f64).sqrt(), "{what}: correlation {corr}");
        }
    }

    /// The increment of step n is the same whether or not steps before it were drawn, on 1 and
    /// 2 threads; another step or seed draws another field; a retried step keeps its unit and
    /// scales by sqrt(dt).
    #[test]
    fn the_draw_depends_on_seed_and_step_only() {
        let film = Film::constrained(Material::NeoHookean, 1.0, 1.0, 2.0).unwrap();
        for n in [[64, 64], [15, 9], [600, 1]] {
            let flow = Flow::new(film, 2e-4, grid(n));
            let on = |threads: usize, steps: std::ops::RangeInclusive<u64>, seed: u64| {
                let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
                pool.install(|| {
                    let mut noise = Noise::new(&flow, 1e-6, seed);
                    steps
                        .map(|s| noise.increment(&flow, s, 0.01).unit.to_vec())
                        .last()
                        .unwrap()
                })
            };
            let fifth = on(1, 0..=5, 2);
            assert_eq!(fifth, on(1, 5..=5, 2), "{n:?}");
            assert_eq!(fifth, on(2, 5..=5, 2), "{n:?}");
            assert_eq!(fifth, on(2, 0..=5, 2), "{n:?}");
            assert_ne!(fifth, on(2, 6..=6, 2), "{n:?}");
            assert_ne!(fifth, on(2, 5..=5, 3), "{n:?}");

            let mut noise = Noise::new(&flow, 1e-6, 2);
            let first = noise.increment(&flow, 5, 0.04);
            let (unit, scale) = (first.unit.to_vec(), first.scale);
            let retried = noise.increment(&flow, 5, 0.01);
            assert_eq!(retried.unit, &unit[..], "{n:?}");
            assert_eq!(unit, fifth, "{n:?}");
            assert!(
                (retried.scale / scale - 0.5).abs() < 1e-15,
                "{n:?}: {} / {scale}",
                retried.scale
            );
        }
    }
}
