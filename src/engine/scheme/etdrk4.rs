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
//! Three stage evaluations plus the stepper's: 20 transforms per step isotropic, 24 anisotropic.

use rayon::prelude::*;
use rustfft::num_complex::Complex64;

use super::phi::contour_mean;
use super::{Context, Factors, Scheme};
use crate::model::ModelError;

/// ETDRK4.
pub struct Etdrk4 {
    /// [E, E2, Q, f1, f2, f3]
    factors: Factors<6>,
    n_u: Vec<Complex64>,
    a: Vec<Complex64>,
    b: Vec<Complex64>,
    g: Vec<Complex64>,
    n_a: Vec<Complex64>,
    n_b: Vec<Complex64>,
    n_c: Vec<Complex64>,
}

impl Etdrk4 {
    /// Buffers for spectra of length `n`.
    pub fn new(n: usize) -> Self {
        let z = || vec![Complex64::default(); n];
        Self {
            factors: Factors::new(n),
            n_u: z(),
            a: z(),
            b: z(),
            g: z(),
            n_a: z(),
            n_b: z(),
            n_c: z(),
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

    fn step(&mut self, ctx: Context<'_>, out: &mut [Complex64]) -> Result<Option<f64>, ModelError> {
        let (t, dt) = (ctx.t, ctx.dt);
        self.factors.ensure(ctx.lin, dt, |l, dt| {
            let z = -l * dt;
            [
                z.exp(),
                (0.5 * z).exp(),
                dt * contour_mean(z, |w| ((0.5 * w).exp() - 1.0) / w),
                dt * contour_mean(z, |w| (-4.0 - w + w.exp() * (4.0 - 3.0 * w + w * w)) / (w * w * w)),
                dt * contour_mean(z, |w| (2.0 + w + w.exp() * (w - 2.0)) / (w * w * w)),
                dt * contour_mean(z, |w| (-4.0 - 3.0 * w - w * w + w.exp() * (4.0 - w)) / (w * w * w)),
            ]
        });
        let f = &self.factors.f;
        let lin = ctx.lin;
        let half = (ctx.field)(t + 0.5 * dt);
        lin.explicit(&ctx.cur.u_hat, &ctx.cur.g_hat, &mut self.n_u);
        // a = E2 u + Q N(u)
        self.a
            .par_iter_mut()
            .zip(ctx.cur.u_hat.par_iter().zip(self.n_u.par_iter()))
            .zip(f.par_iter())
            .for_each(|((a, (u, n)), f)| *a = u * f[1] + n * f[2]);
        ctx.flow.evaluate(&self.a, half, &mut self.g, false)?;
        lin.explicit(&self.a, &self.g, &mut self.n_a);
        // b = E2 u + Q N(a)
        self.b
            .par_iter_mut()
            .zip(ctx.cur.u_hat.par_iter().zip(self.n_a.par_iter()))
            .zip(f.par_iter())
            .for_each(|((b, (u, n)), f)| *b = u * f[1] + n * f[2]);
        ctx.flow.evaluate(&self.b, half, &mut self.g, false)?;
        lin.explicit(&self.b, &self.g, &mut self.n_b);
        // c = E2 a + Q (2 N(b) - N(u)), written over b
        self.b
            .par_iter_mut()
            .zip(self.a.par_iter().zip(self.n_b.par_iter().zip(self.n_u.par_iter())))
            .zip(f.par_iter())
            .for_each(|((c, (a, (nb, nu))), f)| *c = a * f[1] + (nb * 2.0 - nu) * f[2]);
        ctx.flow.evaluate(&self.b, (ctx.field)(t + dt), &mut self.g, false)?;
        lin.explicit(&self.b, &self.g, &mut self.n_c);
        out.par_iter_mut()
            .zip(ctx.cur.u_hat.par_iter().zip(self.n_u.par_iter()))
            .zip(self.n_a.par_iter().zip(self.n_b.par_iter().zip(self.n_c.par_iter())))
            .zip(f.par_iter())
            .for_each(|(((o, (u, nu)), (na, (nb, nc))), f)| {
                *o = u * f[0] + nu * f[3] + (na + nb) * (2.0 * f[4]) + nc * f[5];
            });
        Ok(None)
    }
}
