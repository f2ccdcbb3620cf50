//! A problem driven to its end: the initial state, the stepper, outputs at a fixed cadence
//! (counted, never by floating-point modulo), the runaway test, and the summary. Equation
//! numbers are docs/model.md's.
//!
//! Outputs are handed to an observer registered by the caller (the CLI's progress bar, a
//! recorder); the observer may stop the run, and so may an interrupt flag asked between any two
//! steps ([`run_until`]). Nothing here prints or writes files.
//!
//! Steps are bounded: at most [`Problem::max_steps`] attempts, and on a film whose homogeneous
//! branch has a fold (an unconstrained film with a Hessian peak E_h) no step changes E by more
//! than |E_h - E_c| / [`FOLD_RESOLUTION`] ([`e_step_bound`]).

use std::ops::ControlFlow;
use std::time::Instant;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rustfft::num_complex::Complex64;
use serde::Serialize;
use thiserror::Error;

use crate::diagnostics::{amplitude, max_growth_rate, mean, pattern, thermal_amplitude, Diagnostics, Pattern};
use crate::engine::{Advance, Flow, Grid, Limits, Noise, SchemeError, Skips, Stepper, DT_MIN};
use crate::io::units::Units;
use crate::model::threshold::Branch;
use crate::model::{Film, ModelError};
use crate::number::Num;

pub mod failure;
mod physical;
mod problem;
pub mod resolution;
pub use failure::{Failure, Mechanism};
pub use physical::Physical;
pub use problem::{Fluctuations, Initial, Problem, DEFAULT_MAX_STEPS};
pub use resolution::Resolution;

/// How a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// t_end reached
    Completed,
    /// min lambda3 thinned below the runaway threshold (the physics)
    Runaway,
    /// the true field E / min lambda3 at an output reached the breakdown field (the physics)
    Breakdown,
    /// stopped by the observer or the interrupt flag (e.g. Ctrl-C)
    Interrupted,
    /// a numerical failure: the step size collapsed, or max_steps attempts were made
    Failed,
}

impl std::fmt::Display for Status {
    /// The serde name (as in the summary JSON), so every output says the same.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        serde_name(self, f)
    }
}

/// Write the serde name of the unit variant `v` (as in the summary JSON).
fn serde_name<T: Serialize>(v: &T, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
    match serde_json::to_value(v) {
        Ok(serde_json::Value::String(name)) => f.write_str(&name),
        _ => Err(std::fmt::Error),
    }
}

/// What the run computes at one output time: one entry of the summary's series.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Output {
    /// the diagnostics (what `/stats` records)
    #[serde(flatten)]
    pub diagnostics: Diagnostics,
    /// lambda3^0(E)
    pub lambda3_homogeneous: Option<f64>,
    /// largest linear growth rate over the grid at the homogeneous state
    pub max_growth_rate: Option<f64>,
}

/// One output: what observers see.
pub struct Frame<'a> {
    /// the output's diagnostics
    pub output: Output,
    /// the field, `[ny, nx]`
    pub lambda3: ndarray::ArrayView2<'a, f64>,
    /// the grid
    pub grid: &'a Grid,
    /// accepted steps so far
    pub steps: u64,
    /// rejected steps so far
    pub rejected_steps: u64,
    /// wall-clock seconds so far
    pub wall_seconds: f64,
}

/// The series as the summary JSON holds it: one array per field of [`Output`] (the pinned
/// shape, docs/simulator.md), the keys as serde names them (also for an empty series).
fn columns<S: serde::Serializer>(rows: &[Output], s: S) -> Result<S::Ok, S::Error> {
    use serde::ser::{Error, SerializeMap};
    use serde_json::Value;
    let object = |o: &Output| match serde_json::to_value(o) {
        Ok(Value::Object(m)) => Ok(m),
        _ => Err(S::Error::custom("an output serialises to an object")),
    };
    let mut cols: Vec<(String, Vec<Value>)> = object(&Output::default())?
        .into_iter()
        .map(|(k, _)| (k, Vec::with_capacity(rows.len())))
        .collect();
    for o in rows {
        let mut m = object(o)?;
        for (k, col) in &mut cols {
            col.push(m.remove(k.as_str()).unwrap_or(Value::Null));
        }
    }
    let mut map = s.serialize_map(Some(cols.len()))?;
    for (k, col) in &cols {
        map.serialize_entry(k, col)?;
    }
    map.end()
}

/// The summary of a run (pinned fields; docs/simulator.md, "The report, the flags and the summary").
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// scene name
    pub name: String,
    /// completed, runaway, breakdown, interrupted or failed
    pub status: Status,
    /// why a runaway, a breakdown or a failed run stopped, in words
    pub reason: Option<String>,
    /// how the film failed, read from the outputs ([`failure`]): `mechanism` (none,
    /// localised-thinning, snap-through or breakdown), `e_failure` and `t_failure` (E and time
    /// of the first failure event's output: a runaway, a breakdown, the fold passed,
    /// localisation; null for none), `e_fold` (E of the first output past the fold)
    #[serde(flatten)]
    pub failure: Failure,
    /// whether the grid resolves the fastest mode at the failure (or the final field) and
    /// whether that mode is long ([`resolution`]): `fastest_wavelength`,
    /// `points_per_wavelength`, `resolved`, `long_wave`, `resolution_field`
    #[serde(flatten)]
    pub resolution: Resolution,
    /// accepted steps
    pub steps: u64,
    /// rejected steps
    pub rejected_steps: u64,
    /// final time
    pub t_final: f64,
    /// final E
    pub e_final: f64,
    /// the model's threshold for the film
    pub e_c: Option<f64>,
    /// first output E at which the amplitude exceeds 10 x max(its minimum so far, the thermal
    /// amplitude at E(0), 1e-9); the thermal amplitude is
    /// [`thermal_amplitude`], zero without fluctuations, so
    /// that noise settling to its stationary level from a quieter initial field is no onset
    pub e_onset: Option<f64>,
    /// time of that output
    pub t_onset: Option<f64>,
    /// first output E at which the largest linear growth rate turns positive
    pub e_linear_onset: Option<f64>,
    /// the scene's `[units]`, if it has them
    #[serde(skip_serializing_if = "Option::is_none")]
    pub units: Option<Units>,
    /// the results in those units
    #[serde(skip_serializing_if = "Option::is_none")]
    pub physical: Option<Physical>,
    /// wall-clock seconds, from before the set-up to the summary
    pub wall_seconds: f64,
    /// of which the set-up: the rayon pool's first use, the transform plans, the initial field
    /// and its spectrum, the noise's tables, the scheme's buffers, the thermal reference of the
    /// onset
    pub setup_seconds: f64,
    /// of which the steps (the stepper's advance between outputs, with the evaluation each
    /// output's diagnostics read); the rest is the outputs: diagnostics, the homogeneous root, the
    /// observers (a recording's encoding and writing)
    pub step_seconds: f64,
    /// the final pattern
    pub pattern: Pattern,
    /// the scheme
    pub scheme: String,
    /// transforms per evaluation of G
    pub transforms_per_evaluation: usize,
    /// the most E may change over one step ([`e_step_bound`]); none: unbounded
    pub e_step_bound: Option<f64>,
    /// accepted steps that bound shortened (a fixed dt above it runs as substeps)
    pub bounded_steps: u64,
    /// one entry per output (serialised column by column: one array per field of [`Output`])
    #[serde(serialize_with = "columns")]
    pub series: Vec<Output>,
}

/// What can stop a run before it starts or in its middle.
#[derive(Debug, Error)]
pub enum RunError {
    /// the model refused a state (e.g. no homogeneous state at E(0))
    #[error(transparent)]
    Model(#[from] ModelError),
    /// an unknown scheme, or adaptive steps asked of a scheme without an error estimate
    #[error(transparent)]
    Scheme(#[from] SchemeError),
    /// the observer failed (e.g. a recorder could not write)
    #[error("observer failed: {0}")]
    Observer(String),
}

/// The initial field: homogeneous at E(0) plus seeded noise and modes.
pub fn initial_field(problem: &Problem) -> Result<Vec<f64>, ModelError> {
    let l3 = problem.film.homogeneous_lambda3(problem.voltage.at(0.0))?;
    let [nx, ny] = problem.grid.n;
    let [lx, ly] = problem.grid.length;
    let [dx, dy] = problem.grid.spacing();
    let mut rng = ChaCha8Rng::seed_from_u64(problem.initial.seed);
    let mut u = vec![l3; nx * ny];
    for y in 0..ny {
        for x in 0..nx {
            let v = &mut u[y * nx + x];
            if problem.initial.noise > 0.0 {
                *v += problem.initial.noise * (2.0 * rng.gen::<f64>() - 1.0);
            }
            for &(m1, m2, a) in &problem.initial.modes {
                let ph = 2.0 * std::f64::consts::PI * (m1 as f64 * x as f64 * dx / lx + m2 as f64 * y as f64 * dy / ly);
                *v += a * ph.cos();
            }
        }
    }
    Ok(u)
}

/// Run `problem` to t_end (or runaway, or until `observer` breaks), calling `observer` at t = 0,
/// at every output time and at the final state.
pub fn run(problem: &Problem, observer: &mut dyn FnMut(&Frame<'_>) -> ControlFlow<()>) -> Result<Summary, RunError> {
    run_with(problem, Skips::default(), observer)
}

/// [`run`], skipping only the work that `skips` allows.
pub fn run_with(
    problem: &Problem,
    skips: Skips,
    observer: &mut dyn FnMut(&Frame<'_>) -> ControlFlow<()>,
) -> Result<Summary, RunError> {
    run_until(problem, skips, observer, &|| false)
}

/// [`run_with`], asking `interrupted` before every step: once it says true the run ends
/// `interrupted` at the current time (not an output time, in general), with a final output
/// there that `observer` sees.
pub fn run_until(
    problem: &Problem,
    skips: Skips,
    observer: &mut dyn FnMut(&Frame<'_>) -> ControlFlow<()>,
    interrupted: &dyn Fn() -> bool,
) -> Result<Summary, RunError> {
    let start = Instant::now();
    let e_bound = e_step_bound(&problem.film);
    let (mut st, transforms) = stepper(problem, skips, e_bound)?;
    let e_c = problem.film.threshold();
    let mut seen = Seen {
        series: Vec::new(),
        onsets: Onsets::new(onset_floor(problem)?),
        watch: failure::Watch::default(),
    };
    let setup_seconds = start.elapsed().as_secs_f64();
    let mut stepping = std::time::Duration::ZERO;
    let mut ending = (Status::Completed, None);
    let mut k_out: u64 = 0;
    loop {
        let output = seen.output(problem, &st, e_c, &mut ending);
        let frame = Frame {
            output,
            lambda3: st.lambda3(),
            grid: &problem.grid,
            steps: st.steps(),
            rejected_steps: st.rejected(),
            wall_seconds: start.elapsed().as_secs_f64(),
        };
        let stop = observer(&frame).is_break();
        // a run that has ended (runaway, breakdown, failed, interrupted, t_end) ended so, whatever the
        // observer says of its last output
        if ending.0 != Status::Completed || output.diagnostics.t >= problem.t_end {
            break;
        }
        if stop {
            ending.0 = Status::Interrupted;
            break;
        }
        k_out += 1;
        let below = problem
            .runaway_lambda3
            .unwrap_or_else(|| 0.1 * seen.watch.branch().unwrap_or(output.diagnostics.min_lambda3.max(0.0)));
        let started = Instant::now();
        ending = advance(&mut st, problem, skips, k_out, below, interrupted)?;
        stepping += started.elapsed();
        if ending.0 == Status::Interrupted && st.time() == output.diagnostics.t {
            // interrupted before its first step: the output just made is the last
            break;
        }
    }
    let (status, reason) = ending;
    let resolution = seen.resolution(problem);
    let Seen { series, onsets, watch } = seen;
    let mut summary = Summary {
        name: problem.name.clone(),
        status,
        reason,
        failure: watch.failure(),
        resolution,
        steps: st.steps(),
        rejected_steps: st.rejected(),
        t_final: st.time(),
        e_final: st.field_strength(),
        e_c,
        e_onset: onsets.amplitude.map(|o| o.1),
        t_onset: onsets.amplitude.map(|o| o.0),
        e_linear_onset: onsets.linear,
        units: problem.units,
        physical: None,
        wall_seconds: start.elapsed().as_secs_f64(),
        setup_seconds,
        step_seconds: stepping.as_secs_f64(),
        pattern: pattern(&problem.grid, st.spectrum(), onsets.amplitude.is_some()),
        scheme: problem.scheme.name.to_string(),
        transforms_per_evaluation: transforms,
        e_step_bound: e_bound,
        bounded_steps: st.bounded(),
        series,
    };
    summary.physical = problem.units.map(|u| Physical::of(&u, &summary));
    Ok(summary)
}

/// How a run stands: completed so far, or how and why it ended.
type Ending = (Status, Option<String>);

/// What the outputs of a run have shown so far.
struct Seen {
    /// every output
    series: Vec<Output>,
    onsets: Onsets,
    watch: failure::Watch,
}

impl Seen {
    /// The resolution of the run's grid at its first failure event's output (the last output
    /// without one).
    fn resolution(&self, problem: &Problem) -> Resolution {
        let reference = self
            .watch
            .failure_index()
            .unwrap_or(self.series.len().saturating_sub(1));
        Resolution::of(
            &problem.film,
            problem.beta,
            &problem.grid,
            &self.series,
            reference,
            self.watch.fold_index(),
        )
    }

    /// The output at the current time of `st`, seen and kept. If the run has not ended
    /// (`ending`), a breakdown at it ends the run; the failure watch sees the end of a run that
    /// ended in the physics (runaway, breakdown).
    fn output(&mut self, problem: &Problem, st: &Stepper, e_c: Option<f64>, ending: &mut Ending) -> Output {
        let l3_prev = self.series.last().and_then(|o: &Output| o.lambda3_homogeneous);
        let output = output(problem, st, e_c, l3_prev);
        self.onsets.see(&output);
        let mean = mean(&problem.grid, st.spectrum());
        self.watch.see(&output, mean);
        if ending.0 == Status::Completed {
            if let Some(why) = problem
                .breakdown_field
                .and_then(|e_b| breakdown(&output, e_b, &problem.grid, st.lambda3()))
            {
                *ending = (Status::Breakdown, Some(why));
            }
        }
        match ending.0 {
            Status::Runaway => self.watch.ended(&output, failure::Ending::Runaway),
            Status::Breakdown => self.watch.ended(&output, failure::Ending::Breakdown),
            _ => {}
        }
        self.series.push(output);
        output
    }
}

/// Why the run breaks down at `output`, if the true field there, E / min lambda3 (the largest
/// over the grid; infinite where the film has thinned to nothing), reaches `e_b`: the field and
/// the point (X1, X2) of the thinnest film in `lambda3` (`[ny, nx]`) on `grid`.
fn breakdown(output: &Output, e_b: f64, grid: &Grid, lambda3: ndarray::ArrayView2<'_, f64>) -> Option<String> {
    let d = &output.diagnostics;
    let field = if d.min_lambda3 > 0.0 {
        d.e.abs() / d.min_lambda3
    } else {
        f64::INFINITY
    };
    (field >= e_b).then(|| {
        let ((y, x), _) = lambda3.indexed_iter().fold(
            ((0, 0), f64::INFINITY),
            |best, (at, &v)| if v < best.1 { (at, v) } else { best },
        );
        let [dx, dy] = grid.spacing();
        format!(
            "the true field E/lambda3 = {:.4} (min lambda3 = {:.4} at (X1, X2) = ({:.3}, {:.3})) reached \
             film.breakdown_field = {}",
            Num(field),
            Num(d.min_lambda3),
            Num(x as f64 * dx),
            Num(y as f64 * dy),
            Num(e_b)
        )
    })
}

/// The step bound resolves the window between E_c and the fold into this many steps at least.
pub const FOLD_RESOLUTION: f64 = 200.0;

/// The most E may change over one step: |E_h - E_c| / [`FOLD_RESOLUTION`] for a film whose
/// homogeneous branch has a fold (the Hessian peak E_h of an unconstrained film), none otherwise.
///
/// The runaway of such a film starts between E_c and E_h, and near the fold the homogeneous
/// relaxation slows; a step that carries E through a good part of that window (a fixed dt of
/// the ramp's length, say) relaxes towards a branch that is no longer there, or is not there
/// yet, and can miss the runaway. 200 steps across the window locate the onset to 0.5% of it.
pub fn e_step_bound(film: &Film) -> Option<f64> {
    let onset = Branch::of(film)?.onset().ok()?;
    let window = (onset.e_hessian? - onset.e_c).abs();
    (window > 0.0).then(|| window / FOLD_RESOLUTION)
}

/// The stepper of a problem at t = 0, with its limits (max_steps, the E bound `e_bound`), and the
/// transforms per evaluation of its flow.
fn stepper(problem: &Problem, skips: Skips, e_bound: Option<f64>) -> Result<(Stepper, usize), RunError> {
    problem.check_steps()?;
    let temperature = problem.fluctuations.temperature;
    let grid = problem.grid.clone();
    let mut flow = Flow::with(problem.film, problem.beta, grid, problem.fft_strategy(), skips);
    let transforms = flow.transforms_per_evaluation();
    // the physical initial field is gone before the scheme's buffers are made (peak memory)
    let n_spec = problem.grid.nc() * problem.grid.n[1];
    let mut u_hat = vec![Complex64::default(); n_spec];
    flow.forward_copy(&initial_field(problem)?, &mut u_hat);
    let noise = (temperature > 0.0).then(|| Noise::new(&flow, temperature, problem.fluctuations.seed));
    let st = Stepper::from_spectrum(flow, problem.scheme, problem.voltage.clone(), u_hat, problem.step)?
        .with_limits(Limits {
            max_attempts: problem.max_steps,
            max_de: e_bound,
        })
        .with_noise(noise);
    Ok((st, transforms))
}

/// The output of the stepper's current state. The homogeneous state is continued from the
/// previous output's (`l3_prev`), or solved afresh at the first output or when it was lost.
fn output(problem: &Problem, st: &Stepper, e_c: Option<f64>, l3_prev: Option<f64>) -> Output {
    let film = &problem.film;
    let (t, e) = (st.time(), st.field_strength());
    let l3_hom = match l3_prev {
        Some(prev) => film.homogeneous_lambda3_near(e, prev).ok(),
        None => film.homogeneous_lambda3(e).ok(),
    };
    let ev = *st.evaluation();
    Output {
        diagnostics: Diagnostics {
            t,
            e,
            e_over_ec: e_c.map(|c| e / c),
            energy: ev.energy.expect("outputs are evaluated with their energy"),
            energy_homogeneous: l3_hom.and_then(|l| film.density(l, e).ok()).map(|d| d.phi.v),
            amplitude: amplitude(&problem.grid, st.spectrum()),
            min_lambda3: ev.bounds.min_u,
            max_lambda3: ev.bounds.max_u,
        },
        lambda3_homogeneous: l3_hom,
        max_growth_rate: l3_hom.and_then(|l| max_growth_rate(film, problem.beta, &problem.grid, l, e).ok()),
    }
}

/// The least reference of the amplitude onset: the thermal amplitude at the initial field's E
/// (the level the fluctuations hold the amplitude at from the start), and 1e-9.
fn onset_floor(problem: &Problem) -> Result<f64, ModelError> {
    let temperature = problem.fluctuations.temperature;
    if temperature == 0.0 {
        return Ok(1e-9);
    }
    let e = problem.voltage.at(0.0);
    let l3 = problem.film.homogeneous_lambda3(e)?;
    let thermal = thermal_amplitude(&problem.film, problem.beta, &problem.grid, l3, e, temperature)?;
    Ok(thermal.max(1e-9))
}

/// The onsets seen so far in the outputs (see [`Summary::e_onset`], [`Summary::e_linear_onset`]).
struct Onsets {
    /// (t, E) of the first output whose amplitude exceeds 10 x max(its minimum so far, floor)
    amplitude: Option<(f64, f64)>,
    /// E of the first output with a positive linear growth rate
    linear: Option<f64>,
    /// the least amplitude so far (infinite before the first output)
    min_amplitude: Option<f64>,
    /// the least reference ([`onset_floor`])
    floor: f64,
}

impl Onsets {
    fn new(floor: f64) -> Self {
        Self {
            amplitude: None,
            linear: None,
            min_amplitude: None,
            floor,
        }
    }

    fn see(&mut self, o: &Output) {
        let d = &o.diagnostics;
        let min = self.min_amplitude.unwrap_or(f64::INFINITY).min(d.amplitude);
        self.min_amplitude = Some(min);
        if self.amplitude.is_none() && d.amplitude > 10.0 * min.max(self.floor) {
            self.amplitude = Some((d.t, d.e));
        }
        if self.linear.is_none() && o.max_growth_rate.is_some_and(|r| r > 0.0) {
            self.linear = Some(d.e);
        }
    }
}

/// Advance to output `k_out` (or t_end), asking `interrupted` before every step; how the run
/// stands after it: completed so far, or why it ended (runaway below the threshold `below`,
/// interrupted, failed).
fn advance(
    st: &mut Stepper,
    problem: &Problem,
    skips: Skips,
    k_out: u64,
    below: f64,
    interrupted: &dyn Fn() -> bool,
) -> Result<Ending, RunError> {
    let target = (k_out as f64 * problem.every).min(problem.t_end);
    let how = if skips.diagnostics_at_outputs_only {
        st.advance_until(target, true, below, interrupted)?
    } else {
        advance_with_diagnostics(st, &problem.grid, target, below, interrupted)?
    };
    let (t, min) = (st.time(), st.evaluation().bounds.min_u);
    Ok(match how {
        Advance::Reached => (Status::Completed, None),
        Advance::Runaway => {
            st.advance_to(t, true, 0.0)?;
            (Status::Runaway, Some(format!("min lambda3 fell below {below:.4}")))
        }
        Advance::Stopped => (Status::Interrupted, None),
        Advance::StepTooSmall => (
            Status::Failed,
            Some(format!(
                "step size fell below {} at t = {}, min lambda3 = {:.4}: no step was accepted",
                Num(DT_MIN),
                Num(t),
                Num(min)
            )),
        ),
        Advance::OutOfSteps => (
            Status::Failed,
            Some(format!(
                "time.max_steps = {} attempts (accepted + rejected steps) made by t = {}, min lambda3 = {:.4}",
                problem.max_steps,
                Num(t),
                Num(min)
            )),
        ),
    })
}

/// [`Stepper::advance_until`] with the diagnostics of an output evaluated at every step and
/// dropped ([`Skips::diagnostics_at_outputs_only`] turned off): the same steps, the same states.
fn advance_with_diagnostics(
    st: &mut Stepper,
    grid: &Grid,
    target: f64,
    below: f64,
    interrupted: &dyn Fn() -> bool,
) -> Result<Advance, ModelError> {
    while st.time() < target {
        if interrupted() {
            return st.stop_here();
        }
        if let Some(stop) = st.step_toward(target, below)? {
            return Ok(stop);
        }
        let spectrum = st.spectrum();
        std::hint::black_box((
            st.evaluation().energy,
            amplitude(grid, spectrum),
            pattern(grid, spectrum, true),
        ));
    }
    Ok(Advance::Reached)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_series_serialises_column_by_column() {
        #[derive(Serialize)]
        struct S {
            #[serde(serialize_with = "columns")]
            series: Vec<Output>,
        }
        let mut o = Output::default();
        o.diagnostics.t = 0.5;
        o.max_growth_rate = Some(-1.0);
        let v = serde_json::to_value(S {
            series: vec![Output::default(), o],
        })
        .unwrap();
        let keys = [
            "t",
            "e",
            "e_over_ec",
            "energy",
            "energy_homogeneous",
            "lambda3_homogeneous",
            "amplitude",
            "min_lambda3",
            "max_lambda3",
            "max_growth_rate",
        ];
        let series = v["series"].as_object().unwrap();
        assert_eq!(series.len(), keys.len());
        for k in keys {
            assert_eq!(series[k].as_array().unwrap().len(), 2, "{k}");
        }
        assert_eq!(series["t"][1], 0.5);
        assert_eq!(series["max_growth_rate"][1], -1.0);
        assert!(series["max_growth_rate"][0].is_null());
        let empty = serde_json::to_value(S { series: vec![] }).unwrap();
        assert_eq!(empty["series"].as_object().unwrap().len(), keys.len());
    }
}
