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
//! In memory: one stage spectrum (a, then b, then c written over it) and five factors (E = E2^2),
//! held as [E2, Q] and f1, f2, f3 apart, so that each of the four passes over the spectrum reads
//! only the factors it uses. The candidate's G^ receives the stage evaluations and its u^ the sum:
//! 2 f2 N(a) when b is formed, then E u + f1 N(u) and 2 f2 N(b) when c is formed (where N(u) is
//! formed anyway: the first pass reads u, G and writes a alone), then f3 N(c) and, with noise,
//! g c xi^n in the last pass, added as (((E u + f1 N(u)) + 2 f2 N(a)) + 2 f2 N(b)) + f3 N(c).
//! c recomputes a = E2 u + Q N(u) from the current state instead of keeping it.
//!
//! With thermal fluctuations ([`crate::engine::noise`]) the last update gains g c xi^n, c =
//! sqrt(2 T dt / dA); the stages see no noise. For a linear mode (N = (Lambda - s) u, s = s_k =
//! -sigma(k) of (5.2), a = dt Lambda, b = dt s) each stage is u^n times a polynomial in
//! n = a - b, with the factors per unit dt (q = Q/dt, F_i = f_i/dt):
//!
//! ```text
//! A = E2 + q n,   B = E2 + q n A,   C = E2 A + q n (2 B - 1),
//! R = E + n (F1 + 2 F2 (A + B) + F3 C),           u^{n+1} = R u^n + g c xi^n
//! ```
//!
//! At b = 0 (n = a) the mode is neutral: q a = 1 - E2, A = B = C = R = 1. A slow mode relaxes
//! at rate rho s with rho = -dR/db at b = 0 = dR/dn at n = a,
//!
//! ```text
//! rho = F1 + 4 F2 + F3 + a (2 F2 (A' + B') + F3 C'),   A' = q, B' = q (1 + a q), C' = q (1 + E2) + 2 a q B'
//! ```
//!
//! (= 1 - O(a^4), order 4; 0.998 at a = 1, 0.513 at a = 10, 6/a for large a), and the
//! fluctuation-dissipation balance asks for g = sqrt(rho). The geometric series
//! g^2 c^2 / (1 - R^2) gives the variance of u_k = u^_k / N:
//!
//! ```text
//! <|u_k|^2> = (T / (A s)) 2 b rho / (1 - R^2) = (T / (A s)) (1 + b + b^2 / 3 + O(a^4 b))
//! ```
//!
//! a surplus of at most about dt s whatever Lambda (the coefficient of b falls from 1 at a = 0 to
//! 0.99, 0.42, 0.048 at a = 1, 10, 100). g = 1 gives the same to O(a^4) but grows like
//! a / 6 for large a; g = phi1(-a) and g^2 = (1 - e^{-2a}) / (2a) give 1 - a + b + ..., falling
//! to 0 and to 1/12; g^2 = phi1(-a) gives 1 - a/2 + b + ..., falling to 1/6. The weak order with
//! noise is 1, as Euler-Maruyama's for additive noise: a step adds to each mode the variance
//! g^2 c^2 = 2 T dt rho / dA, rho = 1 + O(a^4), where the Langevin equation adds 2 T dt (1 + O(dt s)) / dA;
//! the stages, which see no noise, change the step's variance only at relative order dt s
//! (the bias above), and its mean not at all.

use rayon::prelude::*;
use rustfft::num_complex::Complex64;

use super::phi::contour_mean;
use super::{explicit, Buffers, Context, Factors, NoiseWeights, Scheme, SchemeInfo, State};
use crate::model::ModelError;

/// etdrk4's row of [`super::SCHEMES`].
pub const ETDRK4: SchemeInfo = SchemeInfo {
    name: "etdrk4",
    order: 4,
    adaptive: false,
    stage_evaluations: 3,
    make: |n| Box::new(Etdrk4::new(n)),
    buffers: Buffers {
        factors: 5,
        stages: 1,
        previous: false,
        noise_factors: 1,
    },
};

/// ETDRK4.
pub struct Etdrk4 {
    /// [E2, Q] (every stage reads both); E = E2^2 is formed as it is read
    half: Factors<2>,
    /// [f1], [f2], [f3], apart: each pass reads only the ones it needs
    f1: Factors<1>,
    f2: Factors<1>,
    f3: Factors<1>,
    /// the stage state: a, then b, then c
    stage: Vec<Complex64>,
    /// [sqrt(rho)] per mode, with noise only
    noise: NoiseWeights,
}

impl Etdrk4 {
    /// Buffers for spectra of length `n`.
    pub fn new(n: usize) -> Self {
        Self {
            half: Factors::new(n),
            f1: Factors::new(n),
            f2: Factors::new(n),
            f3: Factors::new(n),
            stage: vec![Complex64::default(); n],
            noise: NoiseWeights::new(),
        }
    }
}

/// [E2, Q] of one mode, Q by the contour integral of [`contour_mean`].
fn half_factors(l: f64, dt: f64) -> [f64; 2] {
    let z = -l * dt;
    [(0.5 * z).exp(), dt * contour_mean(z, |w| ((0.5 * w).exp() - 1.0) / w)]
}

/// f1 of one mode, by the contour integral of [`contour_mean`].
fn f1_factor(l: f64, dt: f64) -> [f64; 1] {
    [dt * contour_mean(-l * dt, |w| {
        (-4.0 - w + w.exp() * (4.0 - 3.0 * w + w * w)) / (w * w * w)
    })]
}

/// f2 of one mode, by the contour integral of [`contour_mean`].
fn f2_factor(l: f64, dt: f64) -> [f64; 1] {
    [dt * contour_mean(-l * dt, |w| (2.0 + w + w.exp() * (w - 2.0)) / (w * w * w))]
}

/// f3 of one mode, by the contour integral of [`contour_mean`].
fn f3_factor(l: f64, dt: f64) -> [f64; 1] {
    [dt * contour_mean(-l * dt, |w| {
        (-4.0 - 3.0 * w - w * w + w.exp() * (4.0 - w)) / (w * w * w)
    })]
}

/// The noise weight g = sqrt(rho) of one mode (the module's doc).
fn noise_weight(l: f64, dt: f64) -> f64 {
    let [e2, q] = half_factors(l, dt);
    let [q, f1, f2, f3] = [q, f1_factor(l, dt)[0], f2_factor(l, dt)[0], f3_factor(l, dt)[0]].map(|f| f / dt);
    let a = l * dt;
    let (da, db) = (q, q * (1.0 + a * q));
    let dc = q * (1.0 + e2) + 2.0 * a * q * db;
    (f1 + 4.0 * f2 + f3 + a * (2.0 * f2 * (da + db) + f3 * dc)).sqrt()
}

impl Scheme for Etdrk4 {
    fn step(&mut self, ctx: Context<'_>, out: &mut State) -> Result<Option<f64>, ModelError> {
        let (t, dt, lin) = (ctx.t, ctx.dt, ctx.lin);
        self.half.ensure(lin, dt, half_factors);
        self.f1.ensure(lin, dt, f1_factor);
        self.f2.ensure(lin, dt, f2_factor);
        self.f3.ensure(lin, dt, f3_factor);
        let (h, f1, f2, f3) = (&self.half.f, &self.f1.f, &self.f2.f, &self.f3.f);
        let (cur, ls) = (ctx.cur, lin.lambda_s());
        let half = (ctx.field)(t + 0.5 * dt);
        // a = E2 u + Q N(u)
        self.stage
            .par_iter_mut()
            .zip(cur.u_hat.par_iter().zip(cur.g_hat.par_iter()))
            .zip(ls.par_iter().zip(h.par_iter()))
            .for_each(|((a, (&u, &g)), (&ls, &[e2, q]))| *a = u * e2 + explicit(u, g, ls) * q);
        ctx.flow.evaluate_stage(&self.stage, half, &mut out.g_hat)?;
        // b = E2 u + Q N(a), over a; the sum starts as 2 f2 N(a)
        self.stage
            .par_iter_mut()
            .zip(out.u_hat.par_iter_mut().zip(out.g_hat.par_iter()))
            .zip(cur.u_hat.par_iter().zip(ls.par_iter()))
            .zip(h.par_iter().zip(f2.par_iter()))
            .for_each(|(((s, (o, &ga)), (&u, &ls)), (&[e2, q], &[f2]))| {
                let na = explicit(*s, ga, ls);
                *o = na * (2.0 * f2);
                *s = u * e2 + na * q;
            });
        ctx.flow.evaluate_stage(&self.stage, half, &mut out.g_hat)?;
        // c = E2 a + Q (2 N(b) - N(u)) with a recomputed, over b; the sum becomes
        // (E u + f1 N(u)) + 2 f2 N(a) + 2 f2 N(b)
        self.stage
            .par_iter_mut()
            .zip(out.u_hat.par_iter_mut().zip(out.g_hat.par_iter()))
            .zip(cur.u_hat.par_iter().zip(cur.g_hat.par_iter()).zip(ls.par_iter()))
            .zip(h.par_iter().zip(f1.par_iter().zip(f2.par_iter())))
            .for_each(|(((s, (o, &gb)), ((&u, &g), &ls)), (&[e2, q], (&[f1], &[f2])))| {
                let nu = explicit(u, g, ls);
                let nb = explicit(*s, gb, ls);
                *o = (u * (e2 * e2) + nu * f1 + *o) + nb * (2.0 * f2);
                let a = u * e2 + nu * q;
                *s = a * e2 + (nb * 2.0 - nu) * q;
            });
        ctx.flow
            .evaluate_stage(&self.stage, (ctx.field)(t + dt), &mut out.g_hat)?;
        // u^{n+1} = E u + f1 N(u) + 2 f2 (N(a) + N(b)) + f3 N(c), and g c xi^n with noise
        let modes = out
            .u_hat
            .par_iter_mut()
            .zip(self.stage.par_iter().zip(out.g_hat.par_iter()))
            .zip(ls.par_iter().zip(f3.par_iter()));
        match ctx.noise {
            None => modes.for_each(|((o, (&c, &gc)), (&ls, &[f3]))| *o += explicit(c, gc, ls) * f3),
            Some(noise) => {
                let (scale, w) = (noise.scale, self.noise.weights(lin, dt, noise_weight));
                modes.zip(noise.unit.par_iter().zip(w.par_iter())).for_each(
                    |(((o, (&c, &gc)), (&ls, &[f3])), (&xi, &[g]))| {
                        *o += explicit(c, gc, ls) * f3;
                        *o += xi * (scale * g);
                    },
                );
            }
        }
        Ok(None)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// rho = dR/dn at n = a against its closed form evaluated at 50 digits (mpmath).
    #[test]
    fn the_noise_weight_is_the_slow_relaxation_rate() {
        let dt = 0.01;
        for (a, rho) in [
            (0.025, 0.999_999_999_308_800_3),
            (1.0, 0.998_140_143_776_844_3),
            (10.0, 0.512_602_453_016_133_9),
            (100.0, 0.059_108),
            (1000.0, 0.005_991_008),
        ] {
            let g = noise_weight(a / dt, dt);
            assert!((g * g / rho - 1.0).abs() < 1e-12, "a = {a}: {} vs {rho}", g * g);
        }
    }
}
