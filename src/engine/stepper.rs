//! The stepper: owns the state, the scheme and the operator; advances to a target time with
//! accepted and rejected steps; reports why it stopped.
//!
//! A step writes a candidate spectrum, which is then evaluated at t + dt (the next step's first
//! evaluation, first-same-as-last). The candidate is rejected, and retried with half the step,
//! when that evaluation finds a point outside the model (lambda3 <= 0 or non-finite, or past a
//! material lock), when a stage evaluation does, when the stabilisation constants in force were
//! less than half what the candidate needs (they are raised first), or when the embedded error
//! exceeds the tolerance. Buffers rotate by swapping: no field is copied and no step allocates.
//!
//! [`Limits`] bound the work: the attempts (accepted + rejected) a stepper may make, and the
//! change of E over one step. A step longer than the E bound allows is cut to it, so a fixed dt
//! larger than that runs as substeps of the same scheme.
//!
//! Memory: the current state and the candidate (u^ and G^ each, 4 field-sized arrays at N x N),
//! the previous state only for a scheme that uses it (sbdf2, 2 more), the operator (Lambda and
//! Lambda_s, 1), the scheme's own (see [`super::scheme`]), the evaluator's ([`super::flow`]: 5
//! real fields and 2 spectra) and, with thermal fluctuations, the noise's unit spectrum (two for
//! a scheme that uses the previous state, [`super::noise`]).

use rustfft::num_complex::Complex64;

use super::control::{Controller, Verdict};
use super::flow::{Evaluation, Flow};
use super::noise::Noise;
use super::operator::Operator;
use super::scheme::{Context, Scheme, SchemeInfo, State};
use super::step_size::StepSize;
use crate::model::ModelError;
use crate::protocol::Voltage;

/// Bounds on the steps of a stepper ([`Stepper::with_limits`]); the default bounds nothing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// attempts (accepted + rejected steps) after which [`Advance::OutOfSteps`] stops the stepper
    pub max_attempts: u64,
    /// the most E may change over one step: a step is at most this over the steepest slope of
    /// E(t) within the trial step ahead ([`Voltage::max_rate`]); none: unbounded
    pub max_de: Option<f64>,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            max_attempts: u64::MAX,
            max_de: None,
        }
    }
}

/// Why [`Stepper::advance_to`] returned.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Advance {
    /// the target time was reached
    Reached,
    /// min lambda3 fell below the runaway threshold
    Runaway,
    /// the step size fell below [`DT_MIN`]: no step, however small, was accepted (lambda3 left
    /// the model's domain, or the error estimate stayed above the tolerance)
    StepTooSmall,
    /// [`Limits::max_attempts`] attempts were made
    OutOfSteps,
    /// the caller's stop condition held between two steps ([`Stepper::advance_until`])
    Stopped,
}

/// Which steps evaluate the energy of their new state.
#[derive(Clone, Copy)]
enum Energy {
    Never,
    /// the step that lands on the target
    AtTarget,
    Always,
}

/// Smallest step tried before [`Advance::StepTooSmall`].
pub const DT_MIN: f64 = 1e-13;

/// Owner of the state and everything that advances it.
pub struct Stepper {
    flow: Flow,
    lin: Operator,
    info: &'static SchemeInfo,
    scheme: Box<dyn Scheme>,
    voltage: Voltage,
    cur: State,
    next: State,
    /// kept only for a scheme that [uses it](super::Buffers::previous)
    prev: Option<State>,
    /// dt of the step that produced `cur` from `prev`, if that step was accepted
    prev_dt: Option<f64>,
    t: f64,
    nominal: f64,
    trial: f64,
    control: Option<Controller>,
    eval: Evaluation,
    steps: u64,
    rejected: u64,
    limits: Limits,
    /// thermal fluctuations, if the temperature is > 0
    noise: Option<Noise>,
    /// accepted steps that the E bound shortened
    bounded: u64,
}

impl Stepper {
    /// A stepper of `scheme` from the initial physical field `u0` at t = 0.
    pub fn new(
        mut flow: Flow,
        scheme: &'static SchemeInfo,
        voltage: Voltage,
        u0: &[f64],
        step: StepSize,
    ) -> Result<Self, ModelError> {
        let n = flow.grid().nc() * flow.grid().n[1];
        let mut u_hat = vec![Complex64::default(); n];
        flow.forward_copy(u0, &mut u_hat);
        Self::from_spectrum(flow, scheme, voltage, u_hat, step)
    }

    /// A stepper from the spectrum `u_hat` of the initial field at t = 0 (unnormalised DFT,
    /// the flow's layout, as [`Flow::forward_copy`] writes it), which becomes the state: a caller
    /// that drops the physical field first never holds both.
    pub fn from_spectrum(
        mut flow: Flow,
        scheme: &'static SchemeInfo,
        voltage: Voltage,
        u_hat: Vec<Complex64>,
        step: StepSize,
    ) -> Result<Self, ModelError> {
        let n = u_hat.len();
        let mut cur = State {
            u_hat,
            g_hat: vec![Complex64::default(); n],
        };
        let eval = flow.evaluate(&cur.u_hat, voltage.at(0.0), &mut cur.g_hat, true)?;
        let lin = Operator::new(flow.grid(), flow.beta(), &eval.bounds);
        let (nominal, control) = match step {
            StepSize::Fixed(dt) => (dt, None),
            StepSize::Adaptive { tolerance, initial } => {
                let c = Controller::new(tolerance, scheme.order - 1);
                (initial, Some(c))
            }
        };
        let prev = scheme.buffers.previous.then(|| State::zeros(n));
        Ok(Self {
            flow,
            lin,
            info: scheme,
            scheme: (scheme.make)(n),
            voltage,
            cur,
            next: State::zeros(n),
            prev,
            prev_dt: None,
            t: 0.0,
            nominal,
            trial: nominal,
            control,
            eval,
            steps: 0,
            rejected: 0,
            limits: Limits::default(),
            noise: None,
            bounded: 0,
        })
    }

    /// The stepper with `limits` in force.
    pub fn with_limits(self, limits: Limits) -> Self {
        Self { limits, ..self }
    }

    /// The stepper with thermal fluctuations `noise`, none at temperature 0 (its steps must be
    /// fixed, see [`super::takes_noise`]). The noise keeps the
    /// previous step's unit only for a scheme that [uses the previous state](super::Buffers::previous).
    pub fn with_noise(self, noise: Option<Noise>) -> Self {
        let noise = noise.map(|n| n.keeping_previous(self.info.buffers.previous));
        Self { noise, ..self }
    }

    /// The linear operator in force (its stabilisation constants and Lambda per mode).
    pub fn operator(&self) -> &Operator {
        &self.lin
    }

    /// Simulated time.
    pub fn time(&self) -> f64 {
        self.t
    }

    /// E at the current time.
    pub fn field_strength(&self) -> f64 {
        self.voltage.at(self.t)
    }

    /// The physical lambda3 of the current state, `[ny, nx]`.
    pub fn lambda3(&self) -> ndarray::ArrayView2<'_, f64> {
        self.flow.field()
    }

    /// The current spectrum (unnormalised DFT of lambda3, transposed layout).
    pub fn spectrum(&self) -> &[Complex64] {
        &self.cur.u_hat
    }

    /// The evaluation of the current state (bounds; energy if it was asked for).
    pub fn evaluation(&self) -> &Evaluation {
        &self.eval
    }

    /// The evaluator (grid, film).
    pub fn flow(&self) -> &Flow {
        &self.flow
    }

    /// The scheme's row of [`super::SCHEMES`].
    pub fn scheme(&self) -> &'static SchemeInfo {
        self.info
    }

    /// Accepted steps so far.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Rejected steps so far.
    pub fn rejected(&self) -> u64 {
        self.rejected
    }

    /// Accepted steps so far that [`Limits::max_de`] shortened.
    pub fn bounded(&self) -> u64 {
        self.bounded
    }

    /// Advance to exactly `target` (energy evaluated there if `energy`), stopping early with
    /// [`Advance::Runaway`] once min lambda3 < `runaway_below`.
    pub fn advance_to(&mut self, target: f64, energy: bool, runaway_below: f64) -> Result<Advance, ModelError> {
        self.advance_until(target, energy, runaway_below, &|| false)
    }

    /// [`Self::advance_to`], asking `stop` before every attempt: when it says true the stepper
    /// stays at the current time, [`Self::stop_here`].
    pub fn advance_until(
        &mut self,
        target: f64,
        energy: bool,
        runaway_below: f64,
        stop: &dyn Fn() -> bool,
    ) -> Result<Advance, ModelError> {
        if target <= self.t {
            if energy && self.eval.energy.is_none() {
                self.reevaluate(true)?;
            }
            return Ok(Advance::Reached);
        }
        let energy = if energy { Energy::AtTarget } else { Energy::Never };
        while self.t < target {
            if stop() {
                return self.stop_here();
            }
            if let Some(stop) = self.attempt(target, energy, runaway_below)? {
                return Ok(stop);
            }
        }
        Ok(Advance::Reached)
    }

    /// Stop at the current time: its state evaluated again, with the energy (the field and the
    /// evaluation are the accepted state's, whatever was rejected since), for a final output.
    pub fn stop_here(&mut self) -> Result<Advance, ModelError> {
        self.reevaluate(true)?;
        Ok(Advance::Stopped)
    }

    /// One attempt of [`Self::advance_to`]: the step it would take next towards `target`,
    /// accepted or rejected ([`Self::steps`], [`Self::rejected`] tell which), with the energy of
    /// the new state evaluated whether or not it lands on `target`. `Some` if the run must stop
    /// there ([`Advance::Runaway`], [`Advance::StepTooSmall`], [`Advance::OutOfSteps`]). Repeated until the time reaches
    /// `target`, it takes exactly the steps of `advance_to(target, true, runaway_below)`.
    pub fn step_toward(&mut self, target: f64, runaway_below: f64) -> Result<Option<Advance>, ModelError> {
        if target <= self.t {
            return Ok(None);
        }
        self.attempt(target, Energy::Always, runaway_below)
    }

    fn attempt(&mut self, target: f64, energy: Energy, runaway_below: f64) -> Result<Option<Advance>, ModelError> {
        if self.steps + self.rejected >= self.limits.max_attempts {
            self.reevaluate(true)?;
            return Ok(Some(Advance::OutOfSteps));
        }
        // the trial, cut to the E bound (constant along a linear ramp, so the factors stay)
        let bound = self.limits.max_de.map_or(f64::INFINITY, |de| {
            de / self.voltage.max_rate(self.t, self.t + self.trial)
        });
        let bounded = bound < self.trial;
        let trial = self.trial.min(bound);
        let remaining = target - self.t;
        let lands = remaining <= trial * (1.0 + 1e-9);
        // land exactly on the target; a step within 1e-9 of the trial keeps the trial (and
        // its factors)
        let dt = if lands && (remaining - trial).abs() > 1e-9 * trial {
            remaining
        } else {
            trial
        };
        let with_energy = match energy {
            Energy::Never => false,
            Energy::AtTarget => lands,
            Energy::Always => true,
        };
        match self.try_step(dt, with_energy)? {
            Some(next_trial) => {
                self.t = if lands { target } else { self.t + dt };
                self.steps += 1;
                self.bounded += u64::from(bounded);
                if self.control.is_some() {
                    self.trial = next_trial;
                } else if !lands || dt == self.trial {
                    // grow back towards the nominal step after rejections
                    self.trial = (2.0 * self.trial).min(self.nominal);
                }
                if self.eval.bounds.min_u < runaway_below {
                    return Ok(Some(Advance::Runaway));
                }
            }
            None => {
                self.rejected += 1;
                if self.trial < DT_MIN {
                    self.reevaluate(true)?;
                    return Ok(Some(Advance::StepTooSmall));
                }
            }
        }
        Ok(None)
    }

    /// Evaluate the current state again (restores the physical field after rejections).
    fn reevaluate(&mut self, energy: bool) -> Result<(), ModelError> {
        let e = self.voltage.at(self.t);
        self.eval = self.flow.evaluate(&self.cur.u_hat, e, &mut self.cur.g_hat, energy)?;
        Ok(())
    }

    /// One trial step of size `dt`: `Some(next trial dt)` if accepted, `None` if rejected (and
    /// `self.trial` reduced).
    fn try_step(&mut self, dt: f64, energy: bool) -> Result<Option<f64>, ModelError> {
        let voltage = &self.voltage;
        let field = |t: f64| voltage.at(t);
        let prev = self.prev.as_ref().filter(|_| self.prev_dt == Some(dt));
        let noise = self.noise.as_mut().map(|n| n.increment(&self.flow, self.steps, dt));
        let ctx = Context {
            flow: &mut self.flow,
            lin: &self.lin,
            field: &field,
            t: self.t,
            dt,
            cur: &self.cur,
            prev,
            noise,
        };
        let estimate = match self.scheme.step(ctx, &mut self.next) {
            Ok(est) => est,
            Err(_) => return Ok(self.reject(0.5 * dt)),
        };
        let e_new = voltage.at(self.t + dt);
        let eval = match self
            .flow
            .evaluate(&self.next.u_hat, e_new, &mut self.next.g_hat, energy)
        {
            Ok(ev) => ev,
            Err(_) => return Ok(self.reject(0.5 * dt)),
        };
        let st = self.lin.stabilisation();
        let b = eval.bounds;
        let underestimated = b.s_need > 2.0 * st.s || b.a1_need > 2.0 * st.a1 || b.a2_need > 2.0 * st.a2;
        if underestimated {
            self.lin.cover(self.flow.grid(), &b);
            return Ok(self.reject(dt));
        }
        let next_trial = match (&mut self.control, estimate) {
            (Some(c), Some(est)) => match c.judge(dt, est) {
                Verdict::Accept(next) => next,
                Verdict::Reject(smaller) => return Ok(self.reject(smaller)),
            },
            _ => self.trial,
        };
        // accept: rotate prev <- cur <- next
        if let Some(prev) = &mut self.prev {
            std::mem::swap(prev, &mut self.cur);
        }
        std::mem::swap(&mut self.cur, &mut self.next);
        self.prev_dt = Some(dt);
        self.eval = eval;
        self.lin.cover(self.flow.grid(), &b);
        Ok(Some(next_trial))
    }

    fn reject(&mut self, retry: f64) -> Option<f64> {
        self.trial = retry;
        self.prev_dt = None;
        None
    }
}
