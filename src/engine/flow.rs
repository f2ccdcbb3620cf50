//! The gradient flow (5.1) in Fourier space: G(u) = dPsi/dlambda3 without the beta term,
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
//! [`super::linear`]).
//!
//! One evaluation from the spectrum u^ costs inverse transforms of u, D1 u, D2 u and forward
//! transforms of r = phi' + a1' g1^2 + a2' g2^2, a1 g1 and a2 g2: 6 transforms on 2D grids, 4 on
//! one-dimensional grids (no D2). At output times with beta > 0 one more inverse gives L u for the
//! energy.
//!
//! The same pointwise pass returns the bounds the stabilisation needs (second variation of Psi,
//! see [`Bounds`]), min/max of u, and at output times the mean energy density psi (3.1).

use ndarray::{Array2, ArrayView2};
use rayon::prelude::*;
use rustfft::num_complex::Complex64;

use super::fft::Fft2;
use super::grid::Grid;
use crate::model::{Film, ModelError};

/// Pointwise bounds from one evaluation.
///
/// The second variation of Psi in a direction v is
/// `int (phi'' + a1'' g1^2 + a2'' g2^2) v^2 + 4 a_i' g_i v d_i v + 2 a_i (d_i v)^2 + 2 beta (Lap v)^2`;
/// with |4 a' g v dv| <= 2|a' g| (v^2 + dv^2) it is bounded by
/// `int s_need v^2 + 2 a_need_i (d_i v)^2 + 2 beta (Lap v)^2`, which is what we store.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    /// max |phi''| + |a_i''| g_i^2 + 2 |a_i' g_i|
    pub s_need: f64,
    /// max |a1| + |a1' g1|
    pub a1_need: f64,
    /// max |a2| + |a2' g2|
    pub a2_need: f64,
    /// min of u
    pub min_u: f64,
    /// max of u
    pub max_u: f64,
}

impl Bounds {
    const EMPTY: Bounds = Bounds {
        s_need: 0.0,
        a1_need: 0.0,
        a2_need: 0.0,
        min_u: f64::INFINITY,
        max_u: f64::NEG_INFINITY,
    };

    fn merge(self, o: Bounds) -> Bounds {
        Bounds {
            s_need: self.s_need.max(o.s_need),
            a1_need: self.a1_need.max(o.a1_need),
            a2_need: self.a2_need.max(o.a2_need),
            min_u: self.min_u.min(o.min_u),
            max_u: self.max_u.max(o.max_u),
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
    beta: f64,
    grid: Grid,
    fft: Fft2,
    /// ny > 1
    two_d: bool,
    /// spectral work buffers (staging of inverses; spectra of the fluxes)
    sw: Vec<Complex64>,
    sw2: Vec<Complex64>,
    /// physical fields `[ny, nx]`: u, g1 = D1 u (then a1 g1), g2 = D2 u (then a2 g2), L u, r
    u: Array2<f64>,
    g1: Array2<f64>,
    g2: Array2<f64>,
    lap: Array2<f64>,
    r: Array2<f64>,
}

/// Rows of the physical grid per parallel chunk of the pointwise pass.
const ROWS_PER_TASK: usize = 4;

impl Flow {
    /// An evaluator; plans and buffers are made here, once.
    pub fn new(film: Film, beta: f64, grid: Grid) -> Self {
        let fft = Fft2::with_strategy(grid.n[0], grid.n[1], grid.fft_strategy());
        let ns = fft.spectral_len();
        let shape = (grid.n[1], grid.n[0]);
        let field = || Array2::zeros(shape);
        Self {
            film,
            beta,
            two_d: !grid.is_1d(),
            grid,
            sw: vec![Complex64::default(); ns],
            sw2: vec![Complex64::default(); ns],
            u: field(),
            g1: field(),
            g2: field(),
            lap: field(),
            r: field(),
            fft,
        }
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

    /// The physical field u of the last evaluation, `[ny, nx]`.
    pub fn field(&self) -> ArrayView2<'_, f64> {
        self.u.view()
    }

    /// Forward transform of a physical field (used for initial conditions): `u` is copied.
    pub fn forward_copy(&mut self, u: &[f64], out: &mut [Complex64]) {
        slice(&mut self.r).copy_from_slice(u);
        self.fft.forward(slice(&mut self.r), out);
    }

    /// `sw = u_hat * m(m1, m2) / N`, then inverse into `dst`.
    fn derivative(&mut self, u_hat: &[Complex64], which: Derivative, dst: Buffer) {
        let grid = &self.grid;
        let ny = grid.n[1];
        let inv_n = 1.0 / grid.len() as f64;
        self.sw
            .par_chunks_mut(ny)
            .zip(u_hat.par_chunks(ny))
            .enumerate()
            .for_each(|(m1, (out, inp))| {
                for m2 in 0..ny {
                    let v = inp[m2];
                    out[m2] = match which {
                        Derivative::Value => v * inv_n,
                        Derivative::D1 => Complex64::new(-v.im, v.re) * (grid.k1[m1] * inv_n),
                        Derivative::D2 => Complex64::new(-v.im, v.re) * (grid.k2[m2] * inv_n),
                        Derivative::Lap => v * (-(grid.k1sq[m1] + grid.k2sq[m2]) * inv_n),
                    };
                }
            });
        let dst = match dst {
            Buffer::U => &mut self.u,
            Buffer::G1 => &mut self.g1,
            Buffer::G2 => &mut self.g2,
            Buffer::Lap => &mut self.lap,
        };
        self.fft.inverse(&mut self.sw, slice(dst));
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
        self.derivative(u_hat, Derivative::Value, Buffer::U);
        self.derivative(u_hat, Derivative::D1, Buffer::G1);
        if self.two_d {
            self.derivative(u_hat, Derivative::D2, Buffer::G2);
        }
        let with_lap = energy && self.beta > 0.0;
        if with_lap {
            self.derivative(u_hat, Derivative::Lap, Buffer::Lap);
        }
        let chunk = ROWS_PER_TASK * self.grid.n[0];
        let (film, beta, two_d) = (&self.film, self.beta, self.two_d);
        let (u, lap) = (view(&self.u), view(&self.lap));
        let (g1, g2) = (slice(&mut self.g1), slice(&mut self.g2));
        let (bounds, sum) = slice(&mut self.r)
            .par_chunks_mut(chunk)
            .zip(u.par_chunks(chunk))
            .zip(g1.par_chunks_mut(chunk))
            .zip(g2.par_chunks_mut(chunk))
            .zip(lap.par_chunks(chunk))
            .map(|((((r, u), g1), g2), lap)| {
                let mut b = Bounds::EMPTY;
                let mut sum = 0.0;
                for k in 0..r.len() {
                    let d = film.density(u[k], e)?;
                    let (x1, x2) = (g1[k], if two_d { g2[k] } else { 0.0 });
                    r[k] = d.phi.d + d.a1.d * x1 * x1 + d.a2.d * x2 * x2;
                    // the fluxes overwrite the gradients
                    g1[k] = d.a1.v * x1;
                    g2[k] = d.a2.v * x2;
                    b.s_need = b.s_need.max(
                        d.phi.dd.abs()
                            + d.a1.dd.abs() * x1 * x1
                            + d.a2.dd.abs() * x2 * x2
                            + 2.0 * (d.a1.d * x1).abs()
                            + 2.0 * (d.a2.d * x2).abs(),
                    );
                    b.a1_need = b.a1_need.max(d.a1.v.abs() + (d.a1.d * x1).abs());
                    b.a2_need = b.a2_need.max(d.a2.v.abs() + (d.a2.d * x2).abs());
                    b.min_u = b.min_u.min(u[k]);
                    b.max_u = b.max_u.max(u[k]);
                    if energy {
                        let l = if with_lap { lap[k] } else { 0.0 };
                        sum += d.phi.v + d.a1.v * x1 * x1 + d.a2.v * x2 * x2 + beta * l * l;
                    }
                }
                Ok((b, sum))
            })
            .try_reduce(
                || (Bounds::EMPTY, 0.0),
                |(b1, s1), (b2, s2)| Ok((b1.merge(b2), s1 + s2)),
            )?;
        // G^ = r^ - 2 i k1 (a1 g1)^ - 2 i k2 (a2 g2)^
        self.fft.forward(slice(&mut self.r), g_hat);
        self.fft.forward(slice(&mut self.g1), &mut self.sw);
        if self.two_d {
            self.fft.forward(slice(&mut self.g2), &mut self.sw2);
        }
        let grid = &self.grid;
        let ny = grid.n[1];
        let (q1, q2) = (&self.sw, &self.sw2);
        g_hat.par_chunks_mut(ny).enumerate().for_each(|(m1, row)| {
            let k1 = grid.k1[m1];
            for (m2, g) in row.iter_mut().enumerate() {
                let (a, b) = (
                    q1[m1 * ny + m2],
                    if two_d { q2[m1 * ny + m2] } else { Complex64::default() },
                );
                let flux = a * k1 + b * grid.k2[m2];
                // -2 i (k . q^) = (2 Im, -2 Re)
                *g += Complex64::new(2.0 * flux.im, -2.0 * flux.re);
            }
        });
        Ok(Evaluation {
            bounds,
            energy: energy.then(|| sum / self.grid.len() as f64),
        })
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

#[derive(Clone, Copy)]
enum Derivative {
    Value,
    D1,
    D2,
    Lap,
}

#[derive(Clone, Copy)]
enum Buffer {
    U,
    G1,
    G2,
    Lap,
}
