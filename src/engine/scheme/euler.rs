//! Linearly stabilised semi-implicit Euler (MODEL 6; Shen & Yang 2010), order 1:
//!
//! ```text
//! (u^{n+1} - u^n)/dt = -Lambda u^{n+1} + N^n   =>   u^{n+1} = (u^n + dt (Lambda_s u^n - G^n)) / (1 + dt Lambda)
//! ```
//!
//! With thermal fluctuations ([`crate::engine::noise`]) the noise increment joins the explicit
//! part: u^{n+1} = (u^n + dt N^n + sqrt(2 T dt / dA) xi^n) / (1 + dt Lambda), weak order 1. For a
//! linear mode (G^ = (s - 2 beta |k|^4) u^, s = s_k = -sigma(k) of (5.2)) this is
//! u^{n+1} = r u^n + c xi^n with r = 1 - dt s / (1 + dt Lambda), c = sqrt(2 T dt / dA) / (1 + dt Lambda),
//! and the geometric series sum_j r^{2j} c^2 gives the stationary variance of u_k = u^_k / N:
//!
//! ```text
//! <|u_k|^2> = (T / (A s)) / (1 + dt (Lambda - s / 2))
//! ```
//!
//! i.e. the Langevin equation's T / (A s_k) to O(dt (Lambda - s/2)) (the stabilisation makes
//! Lambda >= s: the bias is a slight deficit).
//!
//! No stage evaluations: with the stepper's evaluation at the candidate, one evaluation of G
//! per step, i.e. 6 transforms on 2D grids, 4 on 1D grids (see [`crate::engine::flow`]).

use super::{explicit, Buffers, Context, Factors, Scheme, SchemeInfo, State};
use crate::model::ModelError;
use rayon::prelude::*;

/// euler's row of [`super::SCHEMES`].
pub const EULER: SchemeInfo = SchemeInfo {
    name: "euler",
    order: 1,
    adaptive: false,
    stage_evaluations: 0,
    make: |n| Box::new(Euler::new(n)),
    buffers: Buffers {
        factors: 1,
        stages: 0,
        previous: false,
        noise_factors: 0,
    },
};

/// Stabilised semi-implicit Euler.
pub struct Euler {
    /// [1/(1 + dt Lambda)] per mode
    factors: Factors<1>,
}

impl Euler {
    /// Factors for spectra of length `n`.
    pub fn new(n: usize) -> Self {
        Self {
            factors: Factors::new(n),
        }
    }
}

impl Scheme for Euler {
    fn step(&mut self, ctx: Context<'_>, out: &mut State) -> Result<Option<f64>, ModelError> {
        let dt = ctx.dt;
        self.factors.ensure(ctx.lin, dt, |l, dt| [1.0 / (1.0 + dt * l)]);
        let cur = ctx.cur;
        // the pass with the noise is its own, so that T = 0 reads no noise array
        if let Some(noise) = ctx.noise {
            let c = noise.scale;
            out.u_hat
                .par_iter_mut()
                .zip(cur.u_hat.par_iter().zip(cur.g_hat.par_iter()))
                .zip(ctx.lin.lambda_s().par_iter().zip(self.factors.f.par_iter()))
                .zip(noise.unit.par_iter())
                .for_each(|(((o, (&u, &g)), (&ls, f)), &xi)| *o = (u + explicit(u, g, ls) * dt + xi * c) * f[0]);
            return Ok(None);
        }
        out.u_hat
            .par_iter_mut()
            .zip(cur.u_hat.par_iter().zip(cur.g_hat.par_iter()))
            .zip(ctx.lin.lambda_s().par_iter().zip(self.factors.f.par_iter()))
            .for_each(|((o, (&u, &g)), (&ls, f))| *o = (u + explicit(u, g, ls) * dt) * f[0]);
        Ok(None)
    }
}
