//! Exponential time differencing RK4 of Cox & Matthews (2002) with the coefficients computed by
//! contour integrals as in Kassam & Trefethen (2005), order 4:
//!
//! ```text
//! a = E2 u + Q N(u, t)            b = E2 u + Q N(a, t + dt/2)
//! c = E2 a + Q (2 N(b, t + dt/2) - N(u, t))
//! u^{n+1} = E u + f1 N(u) + 2 f2 (N(a) + N(b)) + f3 N(c, t + dt)
//! E = e^{z}, E2 = e^{z/2}, z = -Lambda dt, Q = dt (e^{z/2} - 1)/z,
//! f1 = dt (-4 - z + e^z (4 - 3z + z^2))/z^3, f2 = dt (2 + z + e^z (z - 2))/z^3,
//! f3 = dt (-4 - 3z - z^2 + e^z (4 - z))/z^3
//! ```
//!
//! Three stage evaluations plus the stepper's: 24 transforms per step on 2D grids, 16 on 1D grids.
//!
//! In memory: one stage spectrum (a, then b, then c written over it) and five factors (E = E2^2). The
//! candidate's u^ accumulates the sum as the stages come, its G^ receives the stage evaluations,
//! and c recomputes a = E2 u + Q N(u) from the current state instead of keeping it.

use rayon::prelude::*;
use rustfft::num_complex::Complex64;

use super::phi::contour_mean;
use super::{explicit, Context, Factors, Scheme, State};
use crate::model::ModelError;

/// ETDRK4.
pub struct Etdrk4 {
    /// [E2, Q, f1, f2, f3]; E = E2^2 is formed as it is read
    factors: Factors<5>,
    /// the stage state: a, then b, then c
    stage: Vec<Complex64>,
}

impl Etdrk4 {
    /// Buffers for spectra of length `n`.
    pub fn new(n: usize) -> Self {
        Self {
            factors: Factors::new(n),
            stage: vec![Complex64::default(); n],
        }
    }
}

impl Scheme for Etdrk4 {
    fn name(&self) -> &'static str {
        "etdrk4"
    }

    fn order(&self) -> u32 {
        4
    }

    fn stage_evaluations(&self) -> usize {
        3
    }

    fn step(&mut self, ctx: Context<'_>, out: &mut State) -> Result<Option<f64>, ModelError> {
        let (t, dt) = (ctx.t, ctx.dt);
        self.factors.ensure(ctx.lin, dt, |l, dt| {
            let z = -l * dt;
            [
                (0.5 * z).exp(),
                dt * contour_mean(z, |w| ((0.5 * w).exp() - 1.0) / w),
                dt * contour_mean(z, |w| (-4.0 - w + w.exp() * (4.0 - 3.0 * w + w * w)) / (w * w * w)),
                dt * contour_mean(z, |w| (2.0 + w + w.exp() * (w - 2.0)) / (w * w * w)),
                dt * contour_mean(z, |w| (-4.0 - 3.0 * w - w * w + w.exp() * (4.0 - w)) / (w * w * w)),
            ]
        });
        let (f, cur, ls) = (&self.factors.f, ctx.cur, ctx.lin.lambda_s());
        let half = (ctx.field)(t + 0.5 * dt);
        let u_modes = || cur.u_hat.par_iter().zip(cur.g_hat.par_iter());
        // a = E2 u + Q N(u); the sum starts as E u + f1 N(u)
        self.stage
            .par_iter_mut()
            .zip(out.u_hat.par_iter_mut())
            .zip(u_modes().zip(ls.par_iter().zip(f.par_iter())))
            .for_each(|((a, o), ((&u, &g), (&ls, f)))| {
                let nu = explicit(u, g, ls);
                *a = u * f[0] + nu * f[1];
                *o = u * (f[0] * f[0]) + nu * f[2];
            });
        ctx.flow.evaluate(&self.stage, half, &mut out.g_hat, false)?;
        // b = E2 u + Q N(a), over a; the sum gains 2 f2 N(a)
        self.stage
            .par_iter_mut()
            .zip(out.u_hat.par_iter_mut().zip(out.g_hat.par_iter()))
            .zip(cur.u_hat.par_iter().zip(ls.par_iter().zip(f.par_iter())))
            .for_each(|((s, (o, &ga)), (&u, (&ls, f)))| {
                let na = explicit(*s, ga, ls);
                *o += na * (2.0 * f[3]);
                *s = u * f[0] + na * f[1];
            });
        ctx.flow.evaluate(&self.stage, half, &mut out.g_hat, false)?;
        // c = E2 a + Q (2 N(b) - N(u)) with a recomputed, over b; the sum gains 2 f2 N(b)
        self.stage
            .par_iter_mut()
            .zip(out.u_hat.par_iter_mut().zip(out.g_hat.par_iter()))
            .zip(u_modes().zip(ls.par_iter().zip(f.par_iter())))
            .for_each(|((s, (o, &gb)), ((&u, &g), (&ls, f)))| {
                let nb = explicit(*s, gb, ls);
                *o += nb * (2.0 * f[3]);
                let nu = explicit(u, g, ls);
                let a = u * f[0] + nu * f[1];
                *s = a * f[0] + (nb * 2.0 - nu) * f[1];
            });
        ctx.flow
            .evaluate(&self.stage, (ctx.field)(t + dt), &mut out.g_hat, false)?;
        // u^{n+1} = E u + f1 N(u) + 2 f2 (N(a) + N(b)) + f3 N(c)
        out.u_hat
            .par_iter_mut()
            .zip(self.stage.par_iter().zip(out.g_hat.par_iter()))
            .zip(ls.par_iter().zip(f.par_iter()))
            .for_each(|((o, (&c, &gc)), (&ls, f))| *o += explicit(c, gc, ls) * f[4]);
        Ok(None)
    }
}
