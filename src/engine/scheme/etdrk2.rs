//! Exponential time differencing, Cox & Matthews (2002) ETD2RK, order 2, with the embedded
//! exponential Euler (ETD1) solution as error estimate:
//!
//! ```text
//! a       = e^{-Lambda dt} u^n + dt phi1(-Lambda dt) N(u^n, t)            (ETD1, order 1)
//! u^{n+1} = a + dt phi2(-Lambda dt) (N(a, t + dt) - N(u^n, t))           (order 2)
//! error   = RMS of dt phi2 (N(a) - N(u^n)) = u^{n+1} - a
//! ```
//!
//! One stage evaluation plus the stepper's: 12 transforms per step on 2D grids, 8 on 1D grids.

use rayon::prelude::*;

use super::phi::{phi1, phi2};
use super::{explicit, rms_of_rows, Context, Factors, Scheme, State};
use crate::model::ModelError;

/// ETD2RK with embedded ETD1. The stage a is formed in the candidate's u^ and evaluated into
/// its G^; N^ is formed mode by mode, so the scheme stores only its factors.
pub struct Etdrk2 {
    /// [e^{-Lambda dt}, dt phi1, dt phi2]
    factors: Factors<3>,
    /// sum of |u^{n+1} - a|^2 over each X1 mode's row (sized at the first step: one per row of
    /// the layout), for the error estimate
    row_sums: Vec<f64>,
}

impl Etdrk2 {
    /// Factors for spectra of length `n`.
    pub fn new(n: usize) -> Self {
        Self {
            factors: Factors::new(n),
            row_sums: Vec::new(),
        }
    }
}

impl Scheme for Etdrk2 {
    fn name(&self) -> &'static str {
        "etdrk2"
    }

    fn order(&self) -> u32 {
        2
    }

    fn stage_evaluations(&self) -> usize {
        1
    }

    fn has_error_estimate(&self) -> bool {
        true
    }

    fn step(&mut self, ctx: Context<'_>, out: &mut State) -> Result<Option<f64>, ModelError> {
        let dt = ctx.dt;
        self.factors.ensure(ctx.lin, dt, |l, dt| {
            let z = -l * dt;
            [z.exp(), dt * phi1(z), dt * phi2(z)]
        });
        let (f, cur, ls) = (&self.factors.f, ctx.cur, ctx.lin.lambda_s());
        // a = e^{-Lambda dt} u + dt phi1 N(u), in the candidate
        out.u_hat
            .par_iter_mut()
            .zip(cur.u_hat.par_iter().zip(cur.g_hat.par_iter()))
            .zip(ls.par_iter().zip(f.par_iter()))
            .for_each(|((a, (&u, &g)), (&ls, f))| *a = u * f[0] + explicit(u, g, ls) * f[1]);
        ctx.flow
            .evaluate(&out.u_hat, (ctx.field)(ctx.t + dt), &mut out.g_hat, false)?;
        // u^{n+1} = a + d, d = dt phi2 (N(a) - N(u)), the correction and the error estimate
        let ny = ctx.flow.grid().n[1];
        self.row_sums.resize(cur.u_hat.len() / ny, 0.0);
        self.row_sums
            .par_iter_mut()
            .zip(out.u_hat.par_chunks_mut(ny).zip(out.g_hat.par_chunks(ny)))
            .zip(cur.u_hat.par_chunks(ny).zip(cur.g_hat.par_chunks(ny)))
            .zip(ls.par_chunks(ny).zip(f.par_chunks(ny)))
            .for_each(|(((sum, (a, ga)), (u, gu)), (ls, f))| {
                *sum = 0.0;
                for m2 in 0..a.len() {
                    let d = (explicit(a[m2], ga[m2], ls[m2]) - explicit(u[m2], gu[m2], ls[m2])) * f[m2][2];
                    *sum += d.norm_sqr();
                    a[m2] += d;
                }
            });
        Ok(Some(rms_of_rows(ctx.flow, &self.row_sums)))
    }
}
