//! Time steppers for d u^/dt = -Lambda u^ + N^(u, t) (see [`super::linear`]).
//!
//! Every scheme has the same small shape: a struct holding its factor arrays (rebuilt only when
//! dt or the operator's version changes) and stage buffers, and `step`, which writes the
//! candidate spectrum for t + dt. The stepper owns the state, evaluates G at the candidate
//! (first-same-as-last: that evaluation is the next step's first) and accepts or rejects.
//! Each scheme declares its order; `tests/schemes.rs` measures it.
//!
//! Memory (issue 5, section 5): a scheme keeps only what it cannot recompute. The explicit part
//! N^ = Lambda_s u^ - G^ is formed mode by mode from a state ([`explicit`]), never stored; the
//! candidate's own buffers serve as work space (its u^ accumulates the result, its G^ receives
//! stage evaluations until the stepper evaluates the candidate). In field-sized arrays at
//! N x N (a spectrum of N (N/2 + 1) complex values is one, a factor array of K reals K/2):
//! euler 0.5 (factors), sbdf2 1 (two factor arrays; the stepper keeps the previous state for
//! it), etdrk2 1.5 (three factors), etdrk4 3.5 (five factors, E = E2^2 formed as read, and one stage
//! spectrum).

mod etdrk2;
mod etdrk4;
mod euler;
mod phi;
mod sbdf2;

pub use etdrk2::Etdrk2;
pub use etdrk4::Etdrk4;
pub use euler::Euler;
pub use sbdf2::Sbdf2;

use rustfft::num_complex::Complex64;

use super::flow::Flow;
use super::linear::Linear;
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
    pub lin: &'a Linear,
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
}

/// One member of the family of schemes.
pub trait Scheme: Send {
    /// Registry name.
    fn name(&self) -> &'static str;
    /// Order of convergence in dt.
    fn order(&self) -> u32;
    /// Evaluations of G per step besides the stepper's first-same-as-last one.
    fn stage_evaluations(&self) -> usize;
    /// Does `step` return an embedded error estimate (and so support adaptive stepping)?
    fn has_error_estimate(&self) -> bool {
        false
    }
    /// Does `step` use the previous state ([`Context::prev`])? Only then does the stepper keep it.
    fn uses_previous(&self) -> bool {
        false
    }
    /// Write the candidate u^ at t + dt into `out.u_hat`; return the embedded error estimate (RMS
    /// of the difference of the embedded pair, in lambda3 units) if the scheme has one.
    /// `out.g_hat` is work space: the stepper overwrites it with G^ of the candidate.
    fn step(&mut self, ctx: Context<'_>, out: &mut State) -> Result<Option<f64>, ModelError>;
}

/// The registered schemes: name, order, whether adaptive.
pub const REGISTRY: [(&str, u32, bool); 4] = [
    ("euler", 1, false),
    ("sbdf2", 2, false),
    ("etdrk2", 2, true),
    ("etdrk4", 4, false),
];

/// A scheme by registry name for spectra of length `n`.
pub fn by_name(name: &str, n: usize) -> Option<Box<dyn Scheme>> {
    Some(match name {
        "euler" => Box::new(Euler::new(n)),
        "sbdf2" => Box::new(Sbdf2::new(n)),
        "etdrk2" => Box::new(Etdrk2::new(n)),
        "etdrk4" => Box::new(Etdrk4::new(n)),
        _ => return None,
    })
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

    /// Rebuild with `build(Lambda, dt) -> [f64; K]` per mode if (dt, version) changed.
    pub(crate) fn ensure(&mut self, lin: &Linear, dt: f64, build: impl Fn(f64, f64) -> [f64; K] + Sync) {
        use rayon::prelude::*;
        let key = (dt, lin.version());
        if self.key == Some(key) {
            return;
        }
        self.key = Some(key);
        self.f
            .par_iter_mut()
            .zip(lin.lambda())
            .for_each(|(f, l)| *f = build(l, dt));
    }
}

/// The explicit part of one mode, N^ = Lambda_s u^ - G^ ([`super::linear`]).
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
