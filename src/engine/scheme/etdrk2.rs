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
//!
//! With thermal fluctuations ([`crate::engine::noise`]) the last update gains g c xi^n, c =
//! sqrt(2 T dt / dA); the stage a sees no noise. For a linear mode (N = (Lambda - s) u, s = s_k =
//! -sigma(k) of (5.2), a = dt Lambda, b = dt s, p1 = phi1(-a), p2 = phi2(-a)) the step is
//! u^{n+1} = R u^n + g c xi^n with R = 1 - b rho + b^2 p1 p2, rho = p1 (1 + a p2) = p1 (2 - p1).
//! A slow mode (b -> 0) relaxes at rate rho s instead of s, so the fluctuation-dissipation
//! balance asks for noise of variance rho per unit: g = sqrt(rho) = sqrt(phi1(-a) (2 - phi1(-a))).
//! The geometric series g^2 c^2 / (1 - R^2) then gives the variance of u_k = u^_k / N:
//!
//! ```text
//! <|u_k|^2> = (T / (A s)) 2 rho / ((rho - b p1 p2) (2 - b rho + b^2 p1 p2))
//!           = (T / (A s)) (1 + b - 5 a b / 12 + b^2 / 2 + O(dt^3))
//! ```
//!
//! a surplus of at most about dt s whatever Lambda: its first-order coefficient
//! p1 p2 / rho + rho / 2 falls from 1 at a = 0 to 0 as a grows. The other weights at hand are
//! biased by the stabilisation: g = 1 gives 1 + a^2/4 + b + ..., growing like a / 2 for large a
//! (the noise outruns the slowed relaxation); the exponential-Euler weights g = phi1(-a) and
//! g^2 = (1 - e^{-2a}) / (2a) give 1 - a + b + ..., falling to 0 and to 1/4. Over the modes of
//! `tests/fluctuations.rs` (a <= 0.043, b <= 0.03) the weighted bias is +1.6..1.8% for g =
//! sqrt(rho) (and for g = 1, hardly different there: rho = 1 - a^2/4 + ...), -0.5..-0.7% for
//! phi1, +0.6% for g^2 = phi1(-a) (which falls to 1/2 at large a). The weak order with
//! noise is 1, as Euler-Maruyama's for additive noise: a step adds to each mode the variance
//! g^2 c^2 = 2 T dt rho / dA, rho = 1 + O(a^2), where the Langevin equation adds 2 T dt (1 + O(dt s)) / dA;
//! the stage a, which sees no noise, changes the step's variance only at relative order dt s
//! (the bias above), and its mean not at all.

use rayon::prelude::*;

use super::phi::{phi1, phi2};
use super::{explicit, rms_of_rows, Buffers, Context, Factors, NoiseWeights, Scheme, SchemeInfo, State};
use crate::model::ModelError;

/// etdrk2's row of [`super::SCHEMES`].
pub const ETDRK2: SchemeInfo = SchemeInfo {
    name: "etdrk2",
    order: 2,
    adaptive: true,
    stage_evaluations: 1,
    make: |n| Box::new(Etdrk2::new(n)),
    buffers: Buffers {
        factors: 3,
        stages: 0,
        previous: false,
        noise_factors: 1,
    },
};

/// ETD2RK with embedded ETD1. The stage a is formed in the candidate's u^ and evaluated into
/// its G^; N^ is formed mode by mode, so the scheme stores only its factors.
pub struct Etdrk2 {
    /// [e^{-Lambda dt}, dt phi1, dt phi2]
    factors: Factors<3>,
    /// sum of |u^{n+1} - a|^2 over each X1 mode's row (sized at the first step: one per row of
    /// the layout), for the error estimate
    row_sums: Vec<f64>,
    /// [sqrt(phi1 (2 - phi1))] per mode, with noise only
    noise: NoiseWeights,
}

impl Etdrk2 {
    /// Factors for spectra of length `n`.
    pub fn new(n: usize) -> Self {
        Self {
            factors: Factors::new(n),
            row_sums: Vec::new(),
            noise: NoiseWeights::new(),
        }
    }
}

impl Scheme for Etdrk2 {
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
            .evaluate_stage(&out.u_hat, (ctx.field)(ctx.t + dt), &mut out.g_hat)?;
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
        // the noise of the step, after the error estimate (adaptive steps take none)
        if let Some(noise) = ctx.noise {
            let weight = |l: f64, dt: f64| {
                let p1 = phi1(-l * dt);
                (p1 * (2.0 - p1)).sqrt()
            };
            self.noise.add(ctx.lin, dt, weight, noise, &mut out.u_hat);
        }
        Ok(Some(rms_of_rows(ctx.flow, &self.row_sums)))
    }
}
