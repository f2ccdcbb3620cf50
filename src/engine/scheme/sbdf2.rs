//! Stabilised second-order semi-implicit backward differentiation (SBDF2), order 2:
//!
//! ```text
//! (3 u^{n+1} - 4 u^n + u^{n-1}) / (2 dt) = -Lambda u^{n+1} + 2 N^n - N^{n-1}
//! u^{n+1} = (4 u^n - u^{n-1} + 2 dt (2 N^n - N^{n-1})) / (3 + 2 dt Lambda)
//! ```
//!
//! with N = Lambda_s u - G. The first step, and any step after a change of dt or a rejection
//! (no previous state at the same dt), is a stabilised Euler step, which keeps global order 2.
//! One evaluation per step (the stepper's): 6 transforms on 2D grids, 4 on 1D grids.

use super::{explicit, Context, Euler, Factors, Scheme, State};
use crate::model::ModelError;
use rayon::prelude::*;

/// Stabilised SBDF2.
pub struct Sbdf2 {
    /// [1/(3 + 2 dt Lambda)] per mode
    factors: Factors<1>,
    start: Euler,
}

impl Sbdf2 {
    /// Factors for spectra of length `n`.
    pub fn new(n: usize) -> Self {
        Self {
            factors: Factors::new(n),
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

    fn uses_previous(&self) -> bool {
        true
    }

    fn step(&mut self, ctx: Context<'_>, out: &mut State) -> Result<Option<f64>, ModelError> {
        let Some(prev) = ctx.prev else {
            return self.start.step(ctx, out);
        };
        let dt = ctx.dt;
        self.factors.ensure(ctx.lin, dt, |l, dt| [1.0 / (3.0 + 2.0 * dt * l)]);
        let cur = ctx.cur;
        out.u_hat
            .par_iter_mut()
            .zip(cur.u_hat.par_iter().zip(cur.g_hat.par_iter()))
            .zip(prev.u_hat.par_iter().zip(prev.g_hat.par_iter()))
            .zip(ctx.lin.lambda_s().par_iter().zip(self.factors.f.par_iter()))
            .for_each(|(((o, (&u, &g)), (&up, &gp)), (&ls, f))| {
                let (n, np) = (explicit(u, g, ls), explicit(up, gp, ls));
                *o = (u * 4.0 - up + (n * 2.0 - np) * (2.0 * dt)) * f[0];
            });
        Ok(None)
    }
}
