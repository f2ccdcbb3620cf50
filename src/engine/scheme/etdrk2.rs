//! Exponential time differencing, Cox & Matthews (2002) ETD2RK, order 2, with the embedded
//! exponential Euler (ETD1) solution as error estimate:
//!
//! ```text
//! a       = e^{-Lambda dt} u^n + dt phi1(-Lambda dt) N(u^n, t)            (ETD1, order 1)
//! u^{n+1} = a + dt phi2(-Lambda dt) (N(a, t + dt) - N(u^n, t))           (order 2)
//! error   = RMS of dt phi2 (N(a) - N(u^n)) = u^{n+1} - a
//! ```
//!
//! One stage evaluation plus the stepper's: 10 transforms per step isotropic, 12 anisotropic.

use rayon::prelude::*;
use rustfft::num_complex::Complex64;

use super::phi::{phi1, phi2};
use super::{rms, Context, Factors, Scheme};
use crate::model::ModelError;

/// ETD2RK with embedded ETD1.
pub struct Etdrk2 {
    /// [e^{-Lambda dt}, dt phi1, dt phi2]
    factors: Factors<3>,
    n_u: Vec<Complex64>,
    a: Vec<Complex64>,
    g: Vec<Complex64>,
    n_a: Vec<Complex64>,
}

impl Etdrk2 {
    /// Buffers for spectra of length `n`.
    pub fn new(n: usize) -> Self {
        let z = || vec![Complex64::default(); n];
        Self {
            factors: Factors::new(n),
            n_u: z(),
            a: z(),
            g: z(),
            n_a: z(),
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

    fn step(&mut self, ctx: Context<'_>, out: &mut [Complex64]) -> Result<Option<f64>, ModelError> {
        let dt = ctx.dt;
        self.factors.ensure(ctx.lin, dt, |l, dt| {
            let z = -l * dt;
            [z.exp(), dt * phi1(z), dt * phi2(z)]
        });
        let f = &self.factors.f;
        ctx.lin.explicit(&ctx.cur.u_hat, &ctx.cur.g_hat, &mut self.n_u);
        self.a
            .par_iter_mut()
            .zip(ctx.cur.u_hat.par_iter().zip(self.n_u.par_iter()))
            .zip(f.par_iter())
            .for_each(|((a, (u, n)), f)| *a = u * f[0] + n * f[1]);
        ctx.flow
            .evaluate(&self.a, (ctx.field)(ctx.t + dt), &mut self.g, false)?;
        ctx.lin.explicit(&self.a, &self.g, &mut self.n_a);
        // n_a <- dt phi2 (N(a) - N(u)), the correction and the error estimate
        self.n_a
            .par_iter_mut()
            .zip(self.n_u.par_iter())
            .zip(f.par_iter())
            .for_each(|((na, nu), f)| *na = (*na - nu) * f[2]);
        let err = rms(ctx.flow, &self.n_a);
        out.par_iter_mut()
            .zip(self.a.par_iter().zip(self.n_a.par_iter()))
            .for_each(|(o, (a, d))| *o = a + d);
        Ok(Some(err))
    }
}
