//! Linearly stabilised semi-implicit Euler (MODEL 6; Shen & Yang 2010), order 1:
//!
//! ```text
//! (u^{n+1} - u^n)/dt = -Lambda u^{n+1} + N^n   =>   u^{n+1} = (u^n + dt (Lambda_s u^n - G^n)) / (1 + dt Lambda)
//! ```
//!
//! No stage evaluations: with the stepper's evaluation at the candidate, one evaluation of G
//! per step, i.e. 6 transforms on 2D grids, 4 on 1D grids (see [`crate::engine::flow`]).

use rayon::prelude::*;
use rustfft::num_complex::Complex64;

use super::{Context, Factors, Scheme};
use crate::model::ModelError;

/// Stabilised semi-implicit Euler.
pub struct Euler {
    /// [1/(1 + dt Lambda)] per mode
    factors: Factors<1>,
    /// Lambda_s u^ - G^
    n_hat: Vec<Complex64>,
}

impl Euler {
    /// Buffers for spectra of length `n`.
    pub fn new(n: usize) -> Self {
        Self {
            factors: Factors::new(n),
            n_hat: vec![Complex64::default(); n],
        }
    }
}

impl Scheme for Euler {
    fn name(&self) -> &'static str {
        "euler"
    }

    fn order(&self) -> u32 {
        1
    }

    fn stage_evaluations(&self) -> usize {
        0
    }

    fn step(&mut self, ctx: Context<'_>, out: &mut [Complex64]) -> Result<Option<f64>, ModelError> {
        let dt = ctx.dt;
        self.factors.ensure(ctx.lin, dt, |l, dt| [1.0 / (1.0 + dt * l)]);
        ctx.lin.explicit(&ctx.cur.u_hat, &ctx.cur.g_hat, &mut self.n_hat);
        out.par_iter_mut()
            .zip(ctx.cur.u_hat.par_iter().zip(self.n_hat.par_iter()))
            .zip(self.factors.f.par_iter())
            .for_each(|((o, (u, n)), f)| *o = (u + n * dt) * f[0]);
        Ok(None)
    }
}
