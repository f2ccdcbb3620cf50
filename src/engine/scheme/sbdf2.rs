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
//!
//! With thermal fluctuations ([`crate::engine::noise`]) the increments telescope as in the
//! BDF2-Maruyama scheme (Buckwar & Winkler 2006): with c = sqrt(2 T dt / dA) and xi^n the unit
//! noise of step n,
//!
//! ```text
//! u^{n+1} = (4 u^n - u^{n-1} + 2 dt (2 N^n - N^{n-1}) + c (3 xi^n - xi^{n-1})) / (3 + 2 dt Lambda)
//! ```
//!
//! (the start step is euler's with noise, which adds c xi^n). For a linear mode, N = (Lambda - s) u
//! with s = s_k = -sigma(k) of (5.2), this is the ARMA(2, 1) recursion
//! (3 + 2a) u^{n+1} = 4 (1 + a - b) u^n - (1 + 2 (a - b)) u^{n-1} + c (3 xi^n - xi^{n-1}) with
//! a = dt Lambda, b = dt s. Its stationary covariances (the Lyapunov equation of the state
//! (u^n, u^{n-1}, xi^{n-1}), solved in closed form) give the variance of u_k = u^_k / N:
//!
//! ```text
//! <|u_k|^2> = (T / (A s)) (4 + 4a + b) / ((1 + b) (4 + 4a - 3b)) = (T / (A s)) (1 - dt^2 s (Lambda - 3 s / 4) + O(dt^3))
//! ```
//!
//! i.e. the Langevin equation's T / (A s_k) to second order in dt (a slight deficit, since the
//! stabilisation makes Lambda >= s). The simpler 2 c xi^n alone (the same noise per unit time,
//! no memory) gives 2 (2 + 2a - b) / ((1 + b) (4 + 4a - 3b)) = 1 - 3 dt s / 4 + O(dt^2) of it, a
//! first-order bias like euler's. The weak order with noise is 1 (the noise enters only
//! through its increments); Buckwar & Winkler bound the mean-square error of such two-step
//! schemes with additive noise of intensity eps (here sqrt(2 T)) by O(dt^2 + eps dt), so order 2
//! returns as T -> 0.

use super::{explicit, Buffers, Context, Euler, Factors, Scheme, SchemeInfo, State};
use crate::engine::noise::Increment;
use crate::model::ModelError;
use rayon::prelude::*;
use rustfft::num_complex::Complex64;

/// sbdf2's row of [`super::SCHEMES`].
pub const SBDF2: SchemeInfo = SchemeInfo {
    name: "sbdf2",
    order: 2,
    adaptive: false,
    stage_evaluations: 0,
    make: |n| Box::new(Sbdf2::new(n)),
    buffers: Buffers {
        factors: 2,
        stages: 0,
        previous: true,
        noise_factors: 0,
    },
};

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

/// The deterministic numerator of one mode, 4 u^n - u^{n-1} + 2 dt (2 N^n - N^{n-1}).
#[inline]
fn numerator(u: Complex64, g: Complex64, up: Complex64, gp: Complex64, ls: f64, dt: f64) -> Complex64 {
    let (n, np) = (explicit(u, g, ls), explicit(up, gp, ls));
    u * 4.0 - up + (n * 2.0 - np) * (2.0 * dt)
}

impl Scheme for Sbdf2 {
    /// A step without the previous state, or with noise but without the previous step's unit,
    /// is the start step.
    fn step(&mut self, ctx: Context<'_>, out: &mut State) -> Result<Option<f64>, ModelError> {
        let noise = match ctx.noise {
            None => None,
            Some(Increment {
                unit,
                previous: Some(previous),
                scale,
            }) => Some((unit, previous, scale)),
            // no noise of the step before (step 0): the start step
            Some(_) => return self.start.step(ctx, out),
        };
        let Some(prev) = ctx.prev else {
            return self.start.step(ctx, out);
        };
        let dt = ctx.dt;
        self.factors.ensure(ctx.lin, dt, |l, dt| [1.0 / (3.0 + 2.0 * dt * l)]);
        let cur = ctx.cur;
        let modes = out
            .u_hat
            .par_iter_mut()
            .zip(cur.u_hat.par_iter().zip(cur.g_hat.par_iter()))
            .zip(prev.u_hat.par_iter().zip(prev.g_hat.par_iter()))
            .zip(ctx.lin.lambda_s().par_iter().zip(self.factors.f.par_iter()));
        // the pass with the noise is its own, so that T = 0 reads no noise array
        if let Some((unit, previous, c)) = noise {
            modes.zip(unit.par_iter().zip(previous.par_iter())).for_each(
                |((((o, (&u, &g)), (&up, &gp)), (&ls, f)), (&xi, &xp))| {
                    *o = (numerator(u, g, up, gp, ls, dt) + (xi * 3.0 - xp) * c) * f[0];
                },
            );
            return Ok(None);
        }
        modes.for_each(|(((o, (&u, &g)), (&up, &gp)), (&ls, f))| {
            *o = numerator(u, g, up, gp, ls, dt) * f[0];
        });
        Ok(None)
    }
}
