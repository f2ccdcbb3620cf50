//! The gradient flow (5.1) in Fourier space: G(u) = dPsi/dlambda3 without the beta term.
//!
//! With u = lambda3 and g_i = d_i u, expanding -2 d_i(a_i g_i) = -2 a_i d_ii u - 2 a_i' g_i^2:
//!
//! ```text
//! dPsi/du = G(u) + 2 beta Lap^2 u,   G = phi' - a1' g1^2 - a2' g2^2 - 2 a1 d11 u - 2 a2 d22 u
//! ```
//!
//! The beta term is linear and is treated exactly by every scheme (part of the operator
//! Lambda of [`super::linear`]). When a1 = a2 (equal pre-stretch, equibiaxial closure) the last
//! two terms are -2 a Lap u, so one Laplacian replaces two second derivatives.
//!
//! One evaluation from the spectrum u^ costs: inverse transforms of u, d1 u, d2 u and
//! Lap u (isotropic) or d11 u, d22 u (anisotropic), and one forward transform of G:
//! 5 transforms isotropic, 6 anisotropic, 3 on one-dimensional grids (u, d1 u, d11 u + forward).
//!
//! The same pointwise pass returns the bounds the stabilisation needs (second variation of
//! Psi, see [`Bounds`]), min/max of u, and at output times the mean energy density psi (3.1).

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

/// How many second-derivative fields the film needs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Layout {
    /// ny = 1: d1 u and d11 u only
    OneD,
    /// a1 = a2: d1 u, d2 u, Lap u
    Isotropic,
    /// a1 != a2: d1 u, d2 u, d11 u, d22 u
    Anisotropic,
}

/// Evaluator of G for one film on one grid, with its transforms and work buffers.
pub struct Flow {
    film: Film,
    beta: f64,
    grid: Grid,
    fft: Fft2,
    layout: Layout,
    /// spectral work buffer (destroyed by each inverse)
    sw: Vec<Complex64>,
    /// physical fields `[ny, nx]`: u, d1 u, d2 u, h1 (d11 u or Lap u), h2 (d22 u), G
    u: Array2<f64>,
    g1: Array2<f64>,
    g2: Array2<f64>,
    h1: Array2<f64>,
    h2: Array2<f64>,
    r: Array2<f64>,
}

/// Rows of the physical grid per parallel chunk of the pointwise pass.
const ROWS_PER_TASK: usize = 4;

impl Flow {
    /// An evaluator; plans and buffers are made here, once.
    pub fn new(film: Film, beta: f64, grid: Grid) -> Self {
        let layout = if grid.is_1d() {
            Layout::OneD
        } else if film.is_isotropic() {
            Layout::Isotropic
        } else {
            Layout::Anisotropic
        };
        let fft = Fft2::new(grid.n[0], grid.n[1]);
        let ns = fft.spectral_len();
        let shape = (grid.n[1], grid.n[0]);
        let field = || Array2::zeros(shape);
        Self {
            film,
            beta,
            grid,
            layout,
            sw: vec![Complex64::default(); ns],
            u: field(),
            g1: field(),
            g2: field(),
            h1: field(),
            h2: field(),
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
        match self.layout {
            Layout::OneD => 3,
            Layout::Isotropic => 5,
            Layout::Anisotropic => 6,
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
                        Derivative::D11 => v * (-grid.k1sq[m1] * inv_n),
                        Derivative::D22 => v * (-grid.k2sq[m2] * inv_n),
                        Derivative::Lap => v * (-(grid.k1sq[m1] + grid.k2sq[m2]) * inv_n),
                    };
                }
            });
        let dst = match dst {
            Buffer::U => &mut self.u,
            Buffer::G1 => &mut self.g1,
            Buffer::G2 => &mut self.g2,
            Buffer::H1 => &mut self.h1,
            Buffer::H2 => &mut self.h2,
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
        match self.layout {
            Layout::OneD => self.derivative(u_hat, Derivative::D11, Buffer::H1),
            Layout::Isotropic => {
                self.derivative(u_hat, Derivative::D2, Buffer::G2);
                self.derivative(u_hat, Derivative::Lap, Buffer::H1);
            }
            Layout::Anisotropic => {
                self.derivative(u_hat, Derivative::D2, Buffer::G2);
                self.derivative(u_hat, Derivative::D11, Buffer::H1);
                self.derivative(u_hat, Derivative::D22, Buffer::H2);
            }
        }
        let chunk = ROWS_PER_TASK * self.grid.n[0];
        let (film, beta, two_d) = (&self.film, self.beta, self.layout != Layout::OneD);
        let aniso = self.layout == Layout::Anisotropic;
        let (u, g1, g2, h1, h2) = (
            view(&self.u),
            view(&self.g1),
            view(&self.g2),
            view(&self.h1),
            view(&self.h2),
        );
        let (bounds, sum) = slice(&mut self.r)
            .par_chunks_mut(chunk)
            .zip(u.par_chunks(chunk))
            .zip(g1.par_chunks(chunk))
            .zip(g2.par_chunks(chunk))
            .zip(h1.par_chunks(chunk))
            .zip(h2.par_chunks(chunk))
            .map(|(((((r, u), g1), g2), h1), h2)| {
                let mut b = Bounds::EMPTY;
                let mut sum = 0.0;
                for k in 0..r.len() {
                    let d = film.density(u[k], e)?;
                    let (x1, x2) = (g1[k], if two_d { g2[k] } else { 0.0 });
                    let (y1, y2) = (h1[k], if aniso { h2[k] } else { 0.0 });
                    r[k] = d.phi.d - d.a1.d * x1 * x1 - d.a2.d * x2 * x2 - 2.0 * (d.a1.v * y1 + d.a2.v * y2);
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
                        let lap = y1 + y2;
                        sum += d.phi.v + d.a1.v * x1 * x1 + d.a2.v * x2 * x2 + beta * lap * lap;
                    }
                }
                Ok((b, sum))
            })
            .try_reduce(
                || (Bounds::EMPTY, 0.0),
                |(b1, s1), (b2, s2)| Ok((b1.merge(b2), s1 + s2)),
            )?;
        self.fft.forward(slice(&mut self.r), g_hat);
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
    D11,
    D22,
    Lap,
}

#[derive(Clone, Copy)]
enum Buffer {
    U,
    G1,
    G2,
    H1,
    H2,
}
