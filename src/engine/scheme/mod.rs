//! Time steppers for d u^/dt = -Lambda u^ + N^(u, t) (see [`super::operator`]).
//!
//! Every scheme has the same small shape: a struct holding its factor arrays (rebuilt only when
//! dt or the operator's version changes) and stage buffers, and `step`, which writes the
//! candidate spectrum for t + dt. The stepper owns the state, evaluates G at the candidate
//! (first-same-as-last: that evaluation is the next step's first) and accepts or rejects; the
//! stages in between take G^ alone ([`super::Flow::evaluate_stage`]): the stepper checks the
//! bounds of every candidate, not of the stages on the way to it.
//! The family is one table, [`SCHEMES`], of the rows the schemes' files export ([`SchemeInfo`]:
//! name, order, adaptivity, stage evaluations, buffers and constructor together); every message
//! that lists schemes is generated from it. `tests/schemes.rs` measures each order.
//!
//! Memory: a scheme keeps only what it cannot recompute. The explicit part
//! N^ = Lambda_s u^ - G^ is formed mode by mode from a state (`explicit`), never stored; the
//! candidate's own buffers serve as work space (its u^ accumulates the result, its G^ receives
//! stage evaluations until the stepper evaluates the candidate). In field-sized arrays at
//! N x N (a spectrum of N (N/2 + 1) complex values is one, a factor array of K reals K/2):
//! euler 0.5 (factors), sbdf2 1 (two factor arrays; the stepper keeps the previous state for
//! it), etdrk2 1.5 (three factors), etdrk4 3.5 (five factors, E = E2^2 formed as read, and one stage
//! spectrum). Each row of [`SCHEMES`] declares them ([`Buffers`]) for the memory estimate of
//! [`super::memory`]. With thermal fluctuations every scheme adds the noise of
//! [`Context::noise`] to its update (each scheme's doc derives its stationary variance);
//! etdrk2 and etdrk4 then hold one factor array more, their per-mode noise weights
//! (`NoiseWeights`, [`Buffers::noise_factors`]).

mod etdrk2;
mod etdrk4;
mod euler;
mod phi;
mod sbdf2;

pub use etdrk2::{Etdrk2, ETDRK2};
pub use etdrk4::{Etdrk4, ETDRK4};
pub use euler::{Euler, EULER};
pub use sbdf2::{Sbdf2, SBDF2};

use rustfft::num_complex::Complex64;

use thiserror::Error;

use super::flow::Flow;
use super::noise::Increment;
use super::operator::Operator;
use super::step_size::StepSize;
use crate::model::ModelError;

/// A state: spectrum u^ and G^(u) at its time.
pub struct State {
    /// u^ (unnormalised DFT of lambda3)
    pub u_hat: Vec<Complex64>,
    /// G^(u)
    pub g_hat: Vec<Complex64>,
}

impl State {
    /// Zeroed buffers of spectral length `n`.
    pub fn zeros(n: usize) -> Self {
        Self {
            u_hat: vec![Complex64::default(); n],
            g_hat: vec![Complex64::default(); n],
        }
    }
}

/// What a scheme sees during one step.
pub struct Context<'a> {
    /// evaluator of G for stage states
    pub flow: &'a mut Flow,
    /// the operator Lambda, Lambda_s
    pub lin: &'a Operator,
    /// E(t) of the voltage protocol
    pub field: &'a dyn Fn(f64) -> f64,
    /// time at the start of the step
    pub t: f64,
    /// step size
    pub dt: f64,
    /// the state at t
    pub cur: &'a State,
    /// the state at t - dt, when the previous step was accepted with the same dt
    pub prev: Option<&'a State>,
    /// the thermal noise of the step (none at temperature 0)
    pub noise: Option<Increment<'a>>,
}

/// One member of the family of schemes; what it is called and guarantees is its row of
/// [`SCHEMES`] ([`SchemeInfo`]).
pub trait Scheme: Send {
    /// Write the candidate u^ at t + dt into `out.u_hat`; return the embedded error estimate (RMS
    /// of the difference of the embedded pair, in lambda3 units) if the scheme has one.
    /// `out.g_hat` is work space: the stepper overwrites it with G^ of the candidate.
    fn step(&mut self, ctx: Context<'_>, out: &mut State) -> Result<Option<f64>, ModelError>;
}

/// One row of the family: what a scheme is called, what it guarantees, and how to make one.
/// Each scheme's file exports its own row; [`SCHEMES`] lists them.
#[derive(Clone, Copy)]
pub struct SchemeInfo {
    /// the name scenes and flags use (`time.scheme`, `--schemes`)
    pub name: &'static str,
    /// order of convergence in dt (`tests/schemes.rs` measures it)
    pub order: u32,
    /// has an embedded error estimate, and so supports adaptive stepping
    pub adaptive: bool,
    /// evaluations of G per step besides the stepper's first-same-as-last one
    pub stage_evaluations: usize,
    /// the scheme for spectra of length `n`
    pub make: fn(usize) -> Box<dyn Scheme>,
    /// what a run of it holds besides the stepper's and the evaluator's buffers (the memory estimate)
    pub buffers: Buffers,
}

/// The arrays over the half spectrum that a scheme holds, for [`crate::engine::memory::estimate`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Buffers {
    /// real factor arrays (one f64 per mode)
    pub factors: usize,
    /// stage spectra (one complex value per mode)
    pub stages: usize,
    /// does `step` use the previous state ([`Context::prev`]), which the stepper then keeps
    /// (two spectra)?
    pub previous: bool,
    /// real factor arrays it holds only with thermal fluctuations (per-mode noise weights)
    pub noise_factors: usize,
}

impl SchemeInfo {
    /// Does the scheme take steps of kind `step`? Adaptive steps need an embedded error estimate.
    pub fn takes(&self, step: &StepSize) -> Result<(), SchemeError> {
        if matches!(step, StepSize::Adaptive { .. }) && !self.adaptive {
            return Err(SchemeError::NotAdaptive {
                name: self.name.to_string(),
            });
        }
        Ok(())
    }
}

/// A row is known by its name: two rows of one name are the same row.
impl PartialEq for SchemeInfo {
    fn eq(&self, other: &Self) -> bool {
        self.name == other.name
    }
}

impl Eq for SchemeInfo {}

impl std::fmt::Debug for SchemeInfo {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SchemeInfo")
            .field("name", &self.name)
            .field("order", &self.order)
            .field("adaptive", &self.adaptive)
            .finish_non_exhaustive()
    }
}

/// The family of schemes, in the order they are listed to users.
pub const SCHEMES: [SchemeInfo; 4] = [EULER, SBDF2, ETDRK2, ETDRK4];

/// A scheme name the table does not hold, or a step size the scheme cannot take.
#[derive(Clone, Debug, Error, PartialEq, Eq)]
pub enum SchemeError {
    /// no scheme of that name
    #[error("unknown scheme '{name}' (known: {})", names(|_| true))]
    Unknown {
        /// the name given
        name: String,
    },
    /// adaptive stepping asked of a scheme without an embedded error estimate
    #[error(
        "scheme '{name}' has no embedded error estimate: give a fixed dt, or use an adaptive scheme ({})",
        names(|s| s.adaptive)
    )]
    NotAdaptive {
        /// the name given
        name: String,
    },
    /// thermal fluctuations asked of adaptive steps
    #[error(
        "adaptive steps cannot take thermal fluctuations (temperature > 0): the embedded error estimate of a noisy step measures the noise, of order sqrt(dt), not the error, and the step would only shrink; give a fixed time.dt, or set fluctuations.temperature = 0"
    )]
    AdaptiveNoise,
}

/// The names of the schemes that satisfy `keep`, comma-separated.
pub fn names(keep: impl Fn(&SchemeInfo) -> bool) -> String {
    let names: Vec<&str> = SCHEMES.iter().filter(|s| keep(s)).map(|s| s.name).collect();
    names.join(", ")
}

/// The table's row of scheme `name`.
pub fn lookup(name: &str) -> Result<&'static SchemeInfo, SchemeError> {
    SCHEMES
        .iter()
        .find(|s| s.name == name)
        .ok_or_else(|| SchemeError::Unknown { name: name.to_string() })
}

/// The scheme a scene gets when it names none: the table's first row that can take steps of
/// kind `step` (euler for fixed steps, etdrk2 for adaptive ones).
pub fn default_for(step: &StepSize) -> &'static SchemeInfo {
    let adaptive = matches!(step, StepSize::Adaptive { .. });
    SCHEMES
        .iter()
        .find(|s| s.adaptive || !adaptive)
        .expect("the table has an adaptive scheme")
}

/// The row of scheme `name`, checked to take steps of kind `step` (adaptive steps need an
/// embedded error estimate).
pub fn lookup_for(name: &str, step: &StepSize) -> Result<&'static SchemeInfo, SchemeError> {
    let info = lookup(name)?;
    info.takes(step)?;
    Ok(info)
}

/// Can steps of kind `step` take thermal fluctuations? Every scheme adds them (to first order in
/// dt, see each scheme's doc) with a fixed dt; adaptive steps are refused.
pub fn takes_noise(step: &StepSize) -> Result<(), SchemeError> {
    if matches!(step, StepSize::Adaptive { .. }) {
        return Err(SchemeError::AdaptiveNoise);
    }
    Ok(())
}

/// Factor arrays keyed on (dt, operator version): rebuilt only when either changes.
/// Stored mode by mode (`[f64; K]` per mode), so a rebuild is one parallel pass with no allocation.
pub(crate) struct Factors<const K: usize> {
    key: Option<(f64, u64)>,
    /// the K factors of every mode
    pub f: Vec<[f64; K]>,
}

impl<const K: usize> Factors<K> {
    pub(crate) fn new(n: usize) -> Self {
        Self {
            key: None,
            f: vec![[0.0; K]; n],
        }
    }

    /// Rebuild with `build(Lambda, dt) -> [f64; K]` per mode if (dt, version) changed (sized to
    /// the operator's modes at the first build if made with `new(0)`).
    pub(crate) fn ensure(&mut self, lin: &Operator, dt: f64, build: impl Fn(f64, f64) -> [f64; K] + Sync) {
        use rayon::prelude::*;
        let key = (dt, lin.version());
        if self.key == Some(key) {
            return;
        }
        self.key = Some(key);
        self.f.resize(lin.lambda_s().len(), [0.0; K]);
        self.f
            .par_iter_mut()
            .zip(lin.lambda())
            .for_each(|(f, l)| *f = build(l, dt));
    }
}

/// The per-mode weights g of the noise that an exponential scheme adds to its last update,
/// u^{n+1} = (deterministic update) + g c xi^ (c = [`Increment::scale`]). Sized and built at the
/// first step with noise, so that a run at T = 0 holds, computes and reads none of it.
pub(crate) struct NoiseWeights(Factors<1>);

impl NoiseWeights {
    pub(crate) fn new() -> Self {
        Self(Factors::new(0))
    }

    /// The weights [g] per mode, with `weight(Lambda, dt) = g` (rebuilt as the scheme's factors
    /// are), for a scheme that adds the noise in its own last pass.
    pub(crate) fn weights(&mut self, lin: &Operator, dt: f64, weight: impl Fn(f64, f64) -> f64 + Sync) -> &[[f64; 1]] {
        self.0.ensure(lin, dt, |l, dt| [weight(l, dt)]);
        &self.0.f
    }

    /// u^ += g c xi^ per mode, with `weight(Lambda, dt) = g` (rebuilt as the scheme's factors are).
    pub(crate) fn add(
        &mut self,
        lin: &Operator,
        dt: f64,
        weight: impl Fn(f64, f64) -> f64 + Sync,
        noise: Increment<'_>,
        u_hat: &mut [Complex64],
    ) {
        use rayon::prelude::*;
        let c = noise.scale;
        u_hat
            .par_iter_mut()
            .zip(noise.unit.par_iter().zip(self.weights(lin, dt, weight).par_iter()))
            .for_each(|(u, (&xi, g))| *u += xi * (c * g[0]));
    }
}

/// The explicit part of one mode, N^ = Lambda_s u^ - G^ ([`super::operator`]).
#[inline]
pub(crate) fn explicit(u: Complex64, g: Complex64, lambda_s: f64) -> Complex64 {
    u * lambda_s - g
}

/// RMS in physical space of a field given by its half spectrum, from the sums of |c|^2 over
/// each X1 mode's row of the transposed layout (Parseval, unnormalised DFT). Summed in row
/// order, so the result does not depend on how the rows were split among threads.
pub(crate) fn rms_of_rows(flow: &Flow, row_sums: &[f64]) -> f64 {
    let g = flow.grid();
    let sum: f64 = row_sums.iter().enumerate().map(|(m1, s)| g.half_weight(m1) * s).sum();
    sum.sqrt() / g.len() as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lookups_name_what_is_allowed() {
        assert_eq!(lookup("etdrk4").unwrap().order, 4);
        let e = lookup("rk45").unwrap_err().to_string();
        assert_eq!(e, "unknown scheme 'rk45' (known: euler, sbdf2, etdrk2, etdrk4)");
        let adaptive = StepSize::Adaptive {
            tolerance: 1e-6,
            initial: 1e-3,
        };
        assert!(lookup_for("etdrk2", &adaptive).is_ok());
        let e = lookup_for("euler", &adaptive).unwrap_err().to_string();
        assert!(e.ends_with("(etdrk2)"), "{e}");
        assert!(lookup_for("euler", &StepSize::Fixed(0.1)).is_ok());
        assert_eq!(default_for(&adaptive).name, "etdrk2");
        assert_eq!(default_for(&StepSize::Fixed(0.1)).name, "euler");
    }
}
