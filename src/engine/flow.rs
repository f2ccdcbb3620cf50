//! The gradient flow, docs/model.md (5.1), in Fourier space: G(u) = dPsi/dlambda3 without the beta term,
//! in the flux (variational) form
//!
//! ```text
//! dPsi/du = G(u) + 2 beta Lap^2 u,   G = phi' + a1' g1^2 + a2' g2^2 - 2 D1(a1 g1) - 2 D2(a2 g2)
//! ```
//!
//! with u = lambda3, g_i = D_i u and D_i the spectral derivative (i k_i, Nyquist zeroed).
//! This is exactly N times the gradient of the discrete energy
//! Psi_N(u) = mean_x [phi(u) + a1(u) (D1 u)^2 + a2(u) (D2 u)^2 + beta (L u)^2] (L the spectral
//! Laplacian), because D_i^T = -D_i on the periodic grid. The expanded form
//! -2 a_i D_ii u - 2 a_i' g_i^2 is the same in the continuum but not on the grid (the product rule
//! fails for spectral derivatives of products), and with it the discrete energy can rise under the
//! flow of rough data; the flux form makes the stabilised schemes energy-stable for the energy
//! they report.
//!
//! The beta term is linear and is treated exactly by every scheme (part of the operator Lambda of
//! [`super::operator`]).
//!
//! One evaluation from the spectrum u^ costs inverse transforms of u, D1 u, D2 u and forward
//! transforms of r = phi' + a1' g1^2 + a2' g2^2, a1 g1 and a2 g2: 6 transforms on 2D grids, 4 on
//! one-dimensional grids (no D2). The beta part of the energy at output times needs no transform:
//! by Parseval, mean_x (L u)^2 = sum_k w |k|^4 |u^_k|^2 / N^2 over the half spectrum (w = 1 on the
//! m1 = 0 and Nyquist columns, 2 elsewhere; N points, unnormalised DFT).
//!
//! Where the transforms can ([`Fft2::evaluate`]: `transposed`, and `packed` with even nx, on 2D
//! grids), the evaluation runs in their stages: the scaling of u^ on each spectrum row before its
//! column inverses, the pointwise pass on each block of field rows between the row inverses and
//! the row forwards, the assembly of G^ on each spectrum row after its column forwards; three
//! parallel passes per evaluation ([`Skips::separate_passes`]). `packed` gives the separate
//! passes' G^ bit for bit; `transposed` shares the column transforms of u and D1 u, and of r and
//! the D1 flux ([`Stages`]), the same G^ to round-off.
//!
//! The same pointwise pass returns the bounds the stabilisation needs (second variation of Psi,
//! see [`Bounds`]), min/max of u, and at output times the mean energy density psi (3.1); a
//! scheme's inner stages take G^ alone ([`Flow::evaluate_stage`]), without the second
//! derivatives only the bounds use.

use std::sync::Mutex;

use ndarray::{Array2, ArrayView2};
use rayon::prelude::*;
use rustfft::num_complex::Complex64;

use super::bounds::Bounds;
use super::fft::{plus_times_i, times_i, Derivative, Fft2, Stages, Strategy};
use super::grid::Grid;
use super::pass::{Lanes, Pass, Reduce};
use crate::model::table::Table;
use crate::model::{Film, ModelError, Pointwise};

/// Work a run leaves out where its result does not need it. The defaults skip; a field set to
/// `false` turns its skip off and does the general case, which `tests/skips.rs`,
/// `tests/flow_skips.rs` and `tests/staged.rs` use to show that the result is the same. The flow
/// reads `one_dimensional`, `equal_coefficients`, `separate_passes` and `tabulated_closure`; the run
/// ([`crate::run::run_with`]) reads `diagnostics_at_outputs_only`.
///
/// Other work is skipped without a switch: MCAP is encoded only by the recorder, an observer the
/// caller registers where a recording is asked for; the quasi-static approach below E_c takes
/// large steps because the step-size controller grows the step while the estimate allows it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Skips {
    /// On a one-dimensional grid (ny = 1): no D2 derivative, no a2 flux, 4 transforms per
    /// evaluation instead of 6 (the transforms themselves run rows only, see [`super::fft`]).
    pub one_dimensional: bool,
    /// With a2 = a1 identically (equal pre-stretch, equibiaxial closure): one coefficient per
    /// point ([`crate::model::Pointwise::equal_coefficients`]).
    pub equal_coefficients: bool,
    /// Energy, amplitude and pattern only at output times. Turned off, every step evaluates the
    /// energy of its state and the run computes the amplitude and the pattern of every step's
    /// spectrum, then drops them: nothing between outputs reads them.
    pub diagnostics_at_outputs_only: bool,
    /// The passes over the spectrum (the scalings of u^ for the inverses, the assembly of G^)
    /// and the pointwise pass done inside the transforms' stages, where the transforms can
    /// ([`Fft2::evaluate`]): three parallel passes per evaluation instead of about sixteen.
    /// Turned off, each transform runs on its own between separate passes. G^ and the bounds
    /// are the same bit for bit with `packed`, to round-off with `transposed` (which shares the
    /// derivative pair's column transforms, [`Stages`]); the energy's sum runs in another order.
    /// With the tabulated closure, `packed` too only to round-off where the two cut the points
    /// into different blocks (a block takes the closed forms or a piece of the table as a whole).
    pub separate_passes: bool,
    /// The pointwise pass from the piecewise polynomials of a [`Table`] (a few FMAs a value)
    /// on every block of points inside one of its pieces, where the loop has FMA
    /// ([`Lanes::fuses`]); elsewhere the closed forms. Turned off, the closed forms everywhere:
    /// r, the fluxes and the bounds agree with the tabulated ones to 1e-13 of each value's scale
    /// (`model::table`), not bit for bit.
    pub tabulated_closure: bool,
}

impl Default for Skips {
    fn default() -> Self {
        Self {
            one_dimensional: true,
            equal_coefficients: true,
            diagnostics_at_outputs_only: true,
            separate_passes: true,
            tabulated_closure: true,
        }
    }
}

/// Result of one evaluation: bounds, and the energy sum when asked for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Evaluation {
    /// pointwise bounds
    pub bounds: Bounds,
    /// mean of psi (3.1), when requested
    pub energy: Option<f64>,
}

/// Evaluator of G for one film on one grid, with its transforms and work buffers.
pub struct Flow {
    film: Film,
    skips: Skips,
    beta: f64,
    grid: Grid,
    fft: Fft2,
    /// the loop of the pointwise pass
    lanes: Lanes,
    /// the film's densities as piecewise polynomials ([`Skips::tabulated_closure`])
    table: Option<Table>,
    /// ny > 1
    two_d: bool,
    /// the evaluation runs in the transforms' stages ([`Skips::separate_passes`])
    staged: bool,
    /// per part of the transforms, the pointwise pass's result on its rows (staged evaluations)
    parts: Vec<Mutex<Result<(Bounds, Compensated), ModelError>>>,
    /// separate passes: u^ / N staged for its inverse, then the spectrum of the flux a1 g1;
    /// staged: the transforms' spectrum 1, (D1 u)^ / N then the flux a1 g1's, with `packed`
    /// only (u^ / N is staged in the caller's G^; `transposed` leaves this buffer alone)
    u_then_flux1_hat: Vec<Complex64>,
    /// separate passes: (D1 u)^ staged for its inverse, then the spectrum of the flux a2 g2;
    /// staged: (D2 u)^ / N, then the flux a2 g2's
    g1_then_flux2_hat: Vec<Complex64>,
    /// physical fields `[ny, nx]`: u, g1 = D1 u (then a1 g1), g2 = D2 u (then a2 g2), r
    u: Array2<f64>,
    g1: Array2<f64>,
    g2: Array2<f64>,
    r: Array2<f64>,
}

/// Rows of the physical grid per parallel chunk of the pointwise pass.
const ROWS_PER_TASK: usize = 4;

/// The pointwise pass's bounds and sum of psi over some rows, or its error.
type Partial = Result<(Bounds, f64), ModelError>;

/// A sum with Neumaier's compensation, for the sums of psi over chunks of [`ROWS_PER_TASK`] rows
/// in a staged evaluation: as accurate as the separate pass's tree of chunk sums, or more, where
/// a plain running sum over the chunks of a part would lose digits.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Compensated {
    sum: f64,
    carry: f64,
}

impl Compensated {
    const ZERO: Compensated = Compensated { sum: 0.0, carry: 0.0 };

    fn add(self, x: f64) -> Self {
        let sum = self.sum + x;
        let lost = if self.sum.abs() >= x.abs() {
            (self.sum - sum) + x
        } else {
            (x - sum) + self.sum
        };
        Self {
            sum,
            carry: self.carry + lost,
        }
    }

    fn value(self) -> f64 {
        self.sum + self.carry
    }
}

impl Flow {
    /// An evaluator with the fastest transforms for the grid ([`Strategy::fastest_for`]) and the
    /// default [`Skips`]; plans and buffers are made here, once.
    pub fn new(film: Film, beta: f64, grid: Grid) -> Self {
        let strategy = Strategy::fastest_for(grid.n[0], grid.n[1]);
        Self::with(film, beta, grid, strategy, Skips::default())
    }

    /// An evaluator whose transforms use `strategy` and that skips only what `skips` allows.
    ///
    /// # Panics
    /// If `strategy` is a benchmark-only kernel (not [`Strategy::for_solver`]): the contract
    /// (scenes check it).
    pub fn with(film: Film, beta: f64, grid: Grid, strategy: Strategy, skips: Skips) -> Self {
        assert!(strategy.for_solver(), "{strategy} does not write the solver's layout");
        let fft = Fft2::with_strategy(grid.n[0], grid.n[1], strategy);
        let ns = fft.spectral_len();
        let shape = (grid.n[1], grid.n[0]);
        let field = || Array2::zeros(shape);
        Self {
            film,
            skips,
            beta,
            two_d: !(grid.is_1d() && skips.one_dimensional),
            staged: skips.separate_passes && fft.stages(),
            parts: (0..fft.parts())
                .map(|_| Mutex::new(Ok((Bounds::EMPTY, Compensated::ZERO))))
                .collect(),
            grid,
            u_then_flux1_hat: vec![Complex64::default(); ns],
            g1_then_flux2_hat: vec![Complex64::default(); ns],
            u: field(),
            g1: field(),
            g2: field(),
            r: field(),
            fft,
            lanes: Lanes::detect(),
            table: skips
                .tabulated_closure
                .then(|| Table::new(film, skips.equal_coefficients)),
        }
    }

    /// The evaluator with its pointwise pass in the loop `lanes` instead of the widest this
    /// CPU runs ([`Lanes::detect`]); every loop gives the same result bit for bit.
    ///
    /// # Panics
    /// If this CPU does not run `lanes` ([`Lanes::runs_here`]): the contract.
    pub fn with_lanes(mut self, lanes: Lanes) -> Self {
        assert!(lanes.runs_here(), "this CPU does not run the {lanes:?} loop");
        self.lanes = lanes;
        self
    }

    /// The grid.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// The film.
    pub fn film(&self) -> &Film {
        &self.film
    }

    /// beta of (3.1).
    pub fn beta(&self) -> f64 {
        self.beta
    }

    /// Transforms per evaluation (see the module doc).
    pub fn transforms_per_evaluation(&self) -> usize {
        if self.two_d {
            6
        } else {
            4
        }
    }

    /// Does the evaluation run in the transforms' stages ([`Skips::separate_passes`], where
    /// the strategy can: [`Fft2::stages`])?
    pub fn staged(&self) -> bool {
        self.staged
    }

    /// The physical field u of the last evaluation, `[ny, nx]`.
    pub fn field(&self) -> ArrayView2<'_, f64> {
        self.u.view()
    }

    /// Forward transform of a physical field (used for initial conditions): `u` is copied.
    pub fn forward_copy(&mut self, u: &[f64], out: &mut [Complex64]) {
        slice(&mut self.r).copy_from_slice(u);
        self.fft.forward(slice(&mut self.r), out);
    }

    /// u, D1 u and (2D) D2 u from `u_hat` into `u`, `g1`, `g2`: one pass over the spectrum
    /// writes the three scaled spectra (into the two staging buffers, and `scratch` for D2), then
    /// three inverses.
    fn gradients(&mut self, u_hat: &[Complex64], scratch: &mut [Complex64]) {
        let (grid, two_d) = (&self.grid, self.two_d);
        let d = derivative(grid);
        let ny = grid.n[1];
        self.u_then_flux1_hat
            .par_chunks_mut(ny)
            .zip(self.g1_then_flux2_hat.par_chunks_mut(ny))
            .zip(scratch.par_chunks_mut(ny))
            .zip(u_hat.par_chunks(ny))
            .enumerate()
            .for_each(|(m1, (((s_u, s_1), s_2), inp))| {
                scale_row(grid, inp, s_u, two_d.then_some(s_2));
                d.row_in(m1, s_u, s_1);
            });
        self.fft.inverse(&mut self.u_then_flux1_hat, slice(&mut self.u));
        self.fft.inverse(&mut self.g1_then_flux2_hat, slice(&mut self.g1));
        if two_d {
            self.fft.inverse(scratch, slice(&mut self.g2));
        }
    }

    /// mean_x (L u)^2 from the spectrum (Parseval, see the module doc).
    fn laplacian_energy(&self, u_hat: &[Complex64]) -> f64 {
        let grid = &self.grid;
        let ny = grid.n[1];
        let n = grid.len() as f64;
        let sum: f64 = u_hat
            .par_chunks(ny)
            .enumerate()
            .map(|(m1, row)| {
                let k1sq = grid.k1sq[m1];
                grid.half_weight(m1)
                    * row
                        .iter()
                        .zip(&grid.k2sq)
                        .map(|(v, k2sq)| (k1sq + k2sq).powi(2) * v.norm_sqr())
                        .sum::<f64>()
            })
            .sum();
        sum / (n * n)
    }

    /// G^ of the state with spectrum `u_hat` at field `e` into `g_hat`, with the bounds and,
    /// if `energy`, the mean of psi. A point outside the film's domain (lambda3 <= 0, not
    /// finite, past a lock) is an error: the caller rejects the state.
    pub fn evaluate(
        &mut self,
        u_hat: &[Complex64],
        e: f64,
        g_hat: &mut [Complex64],
        energy: bool,
    ) -> Result<Evaluation, ModelError> {
        let (bounds, sum) = self.evaluate_reducing(u_hat, e, g_hat, Reduce::with_bounds(energy))?;
        let beta_energy = if energy && self.beta > 0.0 {
            self.beta * self.laplacian_energy(u_hat)
        } else {
            0.0
        };
        Ok(Evaluation {
            bounds,
            energy: energy.then(|| sum / self.grid.len() as f64 + beta_energy),
        })
    }

    /// G^ alone, as [`Self::evaluate`] writes it bit for bit, without the bounds: for a
    /// scheme's inner stages, whose bounds nothing reads (the stepper checks the bounds of every
    /// candidate, not of the stages on the way to it). The pointwise pass leaves out the second
    /// derivatives that only the bounds take. Errors as [`Self::evaluate`].
    pub fn evaluate_stage(&mut self, u_hat: &[Complex64], e: f64, g_hat: &mut [Complex64]) -> Result<(), ModelError> {
        self.evaluate_reducing(u_hat, e, g_hat, Reduce::Nothing).map(drop)
    }

    /// G^ into `g_hat`, with what `reduce` asks of the pointwise pass.
    fn evaluate_reducing(&mut self, u_hat: &[Complex64], e: f64, g_hat: &mut [Complex64], reduce: Reduce) -> Partial {
        if self.staged {
            self.evaluate_staged(u_hat, e, g_hat, reduce)
        } else {
            // g_hat is free until the forward transform of r: scratch for D2 u
            self.gradients(u_hat, g_hat);
            let pass = self.pointwise(e, reduce)?;
            self.assemble(g_hat);
            Ok(pass)
        }
    }

    /// The pointwise pass over the physical fields at field `e`: r = phi' + a1' g1^2 + a2' g2^2
    /// into `r`, the fluxes a_i g_i over the gradients, and as `reduce` asks the [`Bounds`] and
    /// the sum of psi without the beta term. One parallel pass, no allocation, in the loop of
    /// [`Self::with_lanes`].
    fn pointwise(&mut self, e: f64, reduce: Reduce) -> Result<(Bounds, f64), ModelError> {
        Pass {
            kernel: self.kernel(e),
            table: self.table.as_ref(),
            lanes: self.lanes,
            two_d: self.two_d,
            reduce,
            chunk: ROWS_PER_TASK * self.grid.n[0],
            u: view(&self.u),
            r: slice(&mut self.r),
            g1: slice(&mut self.g1),
            g2: slice(&mut self.g2),
        }
        .run()
    }

    /// The closed forms of the pointwise pass at field `e`.
    fn kernel(&self, e: f64) -> Pointwise {
        match self.film.pointwise(e) {
            k if self.skips.equal_coefficients => k,
            k => k.without_shortcut(),
        }
    }

    /// [`Self::gradients`], [`Self::pointwise`] and [`Self::assemble`] in the transforms' three
    /// stages ([`Fft2::evaluate`]), on a two-dimensional grid: u^/N, D1 u^/N, D2 u^/N staged in
    /// `g_hat` and the two buffers (D1 u^/N made from u^/N by the transforms, [`Stages`]), their
    /// inverses into u, g1, g2 (the `transposed` kernel keeps g1, g2 and r in rows of its own,
    /// so only u is written here), the pointwise pass on each block of field rows, the forwards of r
    /// plus the D1 flux's term into `g_hat` and of a2 g2 into the second buffer, G^ assembled row
    /// by row. The energy is summed per chunk of [`ROWS_PER_TASK`] rows as in the
    /// separate pass, and the chunks' sums with compensation, in the order of the rows (another
    /// order than the separate pass's tree: the last bits may differ).
    fn evaluate_staged(&mut self, u_hat: &[Complex64], e: f64, g_hat: &mut [Complex64], reduce: Reduce) -> Partial {
        let work = Staged {
            grid: &self.grid,
            u_hat,
            kernel: self.kernel(e),
            table: self.table.as_ref(),
            lanes: self.lanes,
            reduce,
            parts: &self.parts,
        };
        for p in &self.parts {
            *p.lock().expect("a part panicked") = Ok((Bounds::EMPTY, Compensated::ZERO));
        }
        self.fft.evaluate(
            [g_hat, &mut self.u_then_flux1_hat, &mut self.g1_then_flux2_hat],
            [
                slice(&mut self.u),
                slice(&mut self.g1),
                slice(&mut self.g2),
                slice(&mut self.r),
            ],
            &work,
        );
        let (bounds, sum) = self
            .parts
            .iter()
            .try_fold((Bounds::EMPTY, Compensated::ZERO), |(b, s), p| {
                let (pb, ps) = p.lock().expect("a part panicked").clone()?;
                Ok::<_, ModelError>((b.merge(pb), s.add(ps.value())))
            })?;
        Ok((bounds, sum.value()))
    }

    /// The flux assembly G^ = r^ - 2 i k1 (a1 g1)^ - 2 i k2 (a2 g2)^ into `g_hat`, from the
    /// fields of [`Self::pointwise`]: the forward transforms, then one pass over the spectrum.
    fn assemble(&mut self, g_hat: &mut [Complex64]) {
        let two_d = self.two_d;
        self.fft.forward(slice(&mut self.r), g_hat);
        self.fft.forward(slice(&mut self.g1), &mut self.u_then_flux1_hat);
        if self.two_d {
            self.fft.forward(slice(&mut self.g2), &mut self.g1_then_flux2_hat);
        }
        let grid = &self.grid;
        let d = derivative(grid);
        let ny = grid.n[1];
        g_hat
            .par_chunks_mut(ny)
            .zip(self.u_then_flux1_hat.par_chunks(ny))
            .zip(self.g1_then_flux2_hat.par_chunks(ny))
            .enumerate()
            .for_each(|(m1, ((row, q1), q2))| {
                d.row_out(m1, row, q1);
                if two_d {
                    add_flux2(grid, row, q2);
                }
            });
    }
}

/// The derivative pair of the evaluation ([`Stages`]): D1 u^ = i k1 u^ on the way in, the D1
/// flux's term -2 i k1 (a1 g1)^ of G^ on the way out.
fn derivative(grid: &Grid) -> Derivative<'_> {
    Derivative { k: &grid.k1, out: -2.0 }
}

/// Row m1 of u^/N and, if `s_2` is given, D2 u^/N = i k2 u^/N from row m1 of u^ (`inp`).
fn scale_row(grid: &Grid, inp: &[Complex64], s_u: &mut [Complex64], s_2: Option<&mut [Complex64]>) {
    let inv_n = 1.0 / grid.len() as f64;
    for (u, v) in s_u.iter_mut().zip(inp) {
        *u = v * inv_n;
    }
    if let Some(s_2) = s_2 {
        for ((d2, u), k2) in s_2.iter_mut().zip(s_u.iter()).zip(&grid.k2) {
            *d2 = times_i(*k2, *u);
        }
    }
}

/// Adds the D2 flux's term -2 i k2 (a2 g2)^ (`q2`, a spectrum row) to the row of G^ `row`.
fn add_flux2(grid: &Grid, row: &mut [Complex64], q2: &[Complex64]) {
    for ((g, q), k2) in row.iter_mut().zip(q2).zip(&grid.k2) {
        *g = plus_times_i(*g, -2.0 * k2, *q);
    }
}

/// The work of a staged evaluation ([`Flow::evaluate_staged`]) on a two-dimensional grid.
struct Staged<'a> {
    grid: &'a Grid,
    u_hat: &'a [Complex64],
    kernel: Pointwise,
    table: Option<&'a Table>,
    lanes: Lanes,
    reduce: Reduce,
    parts: &'a [Mutex<Result<(Bounds, Compensated), ModelError>>],
}

impl Stages for Staged<'_> {
    fn spectra_in(&self, m1: usize, rows: [&mut [Complex64]; 2]) {
        let ny = self.grid.n[1];
        let [s_u, s_2] = rows;
        scale_row(self.grid, &self.u_hat[m1 * ny..(m1 + 1) * ny], s_u, Some(s_2));
    }

    fn derivative(&self) -> Derivative<'_> {
        derivative(self.grid)
    }

    fn fields(&self, part: usize, rows: [&mut [f64]; 4]) {
        let [u, g1, g2, r] = rows;
        let chunk = ROWS_PER_TASK * self.grid.n[0];
        let mut acc = self.parts[part].lock().expect("a part panicked");
        let chunks = u
            .chunks(chunk)
            .zip(g1.chunks_mut(chunk))
            .zip(g2.chunks_mut(chunk))
            .zip(r.chunks_mut(chunk));
        for (((u, g1), g2), r) in chunks {
            let Ok((b, s)) = *acc else { return };
            let pass = Pass {
                kernel: self.kernel,
                table: self.table,
                lanes: self.lanes,
                two_d: true,
                reduce: self.reduce,
                chunk,
                u,
                r,
                g1,
                g2,
            }
            .run();
            *acc = pass.map(|(pb, ps)| (b.merge(pb), s.add(ps)));
        }
    }

    fn spectra_out(&self, rows: [&mut [Complex64]; 2]) {
        let [row, q2] = rows;
        add_flux2(self.grid, row, q2);
    }
}

/// The contiguous data of a field, read-only.
fn view(a: &Array2<f64>) -> &[f64] {
    a.as_slice().expect("fields are in standard layout")
}

/// The contiguous data of a field (fields are created in standard layout and never reshaped).
fn slice(a: &mut Array2<f64>) -> &mut [f64] {
    a.as_slice_mut().expect("fields are in standard layout")
}
