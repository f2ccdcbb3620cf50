//! Stabilised second-order semi-implicit backward differentiation (SBDF2), order 2:
//!
//! ```text
//! (3 u^{n+1} - 4 u^n + u^{n-1}) / (2 dt) = -Lambda u^{n+1} + 2 N^n - N^{n-1}
//! u^{n+1} = (4 u^n - u^{n-1} + 2 dt (2 N^n - N^{n-1})) / (3 + 2 dt Lambda)
//! ```
//!
//! with N = Lambda_s u - G. The first step, and any step after a change of dt or a rejection
//! (no previous state at the same dt), is a stabilised Euler step, which keeps global order 2.
//! One evaluation per step (the stepper's): 5 transforms isotropic, 6 anisotropic, 3 in 1D.

use rayon::prelude::*;
use rustfft::num_complex::Complex64;

use super::{Context, Euler, Factors, Scheme};
use crate::model::ModelError;

/// Stabilised SBDF2.
pub struct Sbdf2 {
    factors: Factors<1>,
    n_cur: Vec<Complex64>,
    n_prev: Vec<Complex64>,
    start: Euler,
}

impl Sbdf2 {
    /// Buffers for spectra of length `n`.
    pub fn new(n: usize) -> Self {
        Self {
            factors: Factors::new(n),
            n_cur: vec![Complex64::default(); n],
            n_prev: vec![Complex64::default(); n],
            start: Euler::new(n),
        }
    }
}

impl Scheme for Sbdf2 {
    fn name(&self) -> &'static str {
        "sbdf2"
    }

    fn order(&self) -> u32 {
        2
    }

    fn stage_evaluations(&self) -> usize {
        0
    }

    fn step(&mut self, ctx: Context<'_>, out: &mut [Complex64]) -> Result<Option<f64>, ModelError> {
        let Some(prev) = ctx.prev else {
            return self.start.step(ctx, out);
        };
        let dt = ctx.dt;
        self.factors.ensure(ctx.lin, dt, |l, dt| [1.0 / (3.0 + 2.0 * dt * l)]);
        ctx.lin.explicit(&ctx.cur.u_hat, &ctx.cur.g_hat, &mut self.n_cur);
        ctx.lin.explicit(&prev.u_hat, &prev.g_hat, &mut self.n_prev);
        out.par_iter_mut()
            .zip(ctx.cur.u_hat.par_iter().zip(prev.u_hat.par_iter()))
            .zip(self.n_cur.par_iter().zip(self.n_prev.par_iter()))
            .zip(self.factors.f.par_iter())
            .for_each(|(((o, (u, up)), (n, np)), f)| *o = (u * 4.0 - up + (n * 2.0 - np) * (2.0 * dt)) * f[0]);
        Ok(None)
    }
}
