//! Stability stress: a sweep of films, loads and step sizes run at fixed E with the first-order
//! scheme, checking that no output is NaN, that the energy never rises between accepted steps,
//! and that every case ends completed or runaway.

use serde::Serialize;

use crate::engine::memory::estimate;
use crate::engine::scheme::EULER;
use crate::engine::{Advance, Flow, Grid, GridError, SchemeInfo, StepSize, Stepper};
use crate::model::{Closure, Film, Material};
use crate::protocol::Voltage;
use crate::run::{initial_field, Fluctuations, Initial, Problem, DEFAULT_MAX_STEPS};

/// The values swept.
#[derive(Clone, Debug, PartialEq)]
pub struct Sweep {
    /// grid points per side (square 2D grid)
    pub n: usize,
    /// steps per case
    pub steps: usize,
    /// step sizes
    pub dt: Vec<f64>,
    /// kappa/mu of constrained films
    pub kappa: Vec<f64>,
    /// in-plane pre-stretches (constrained: lambda1 with lambda2 = 1 and lambda1 = lambda2)
    pub stretch: Vec<f64>,
    /// E as multiples of the film's E_c
    pub e_over_ec: Vec<f64>,
    /// beta
    pub beta: Vec<f64>,
}

impl Sweep {
    /// The full sweep (`thinning stress`): dt 1e-6..1e2, kappa 1..1e6, stretches 0.5..6, E up to 10 E_c,
    /// beta 0..1, both films.
    pub fn full(n: usize) -> Self {
        Self {
            n,
            steps: 12,
            dt: vec![1e-6, 1e-3, 1e-1, 10.0, 1e2],
            kappa: vec![1.0, 1e2, 1e4, 1e6],
            stretch: vec![0.5, 1.0, 2.5, 6.0],
            e_over_ec: vec![0.0, 0.5, 0.99, 1.5, 10.0],
            beta: vec![0.0, 1e-2, 1.0],
        }
    }

    /// Estimated peak bytes of one case ([`crate::engine::memory::estimate`]; the cases run one
    /// after another), `None` if the count overflows.
    pub fn memory_estimate(&self) -> Option<u64> {
        estimate([self.n, self.n], &SCHEME.buffers, false, false)
    }
}

/// The scheme of every case: the first-order one.
const SCHEME: &SchemeInfo = &EULER;

/// One case and what happened.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Case {
    /// film in words
    pub film: String,
    /// E
    pub e: f64,
    /// beta
    pub beta: f64,
    /// step size
    pub dt: f64,
    /// "completed" or "runaway"
    pub status: &'static str,
    /// accepted steps
    pub steps: u64,
    /// rejected steps
    pub rejected: u64,
    /// largest energy rise between consecutive accepted outputs, over max(|energy at start|,
    /// |energy before the rise|) (<= 0 is good; round-off is ~1e-15)
    pub worst_energy_rise: f64,
    /// did any output hold a non-finite number?
    pub non_finite: bool,
}

/// The films of the sweep.
fn films(sweep: &Sweep) -> Vec<Film> {
    let m = Material::NeoHookean;
    let mut out = Vec::new();
    for &kappa in &sweep.kappa {
        for &s in &sweep.stretch {
            out.extend(Film::constrained(m, s, 1.0, kappa));
            if s != 1.0 {
                out.extend(Film::constrained(m, s, s, kappa));
            }
        }
    }
    for dead_load in [0.0, 1.0] {
        out.extend(Film::unconstrained(m, Closure::Equibiaxial { dead_load }));
    }
    for &lambda1 in &sweep.stretch {
        out.extend(Film::unconstrained(m, Closure::FixedLambda1 { lambda1, traction: 0.0 }));
    }
    out
}

fn describe(f: &Film) -> String {
    match f {
        Film::Constrained {
            lambda1,
            lambda2,
            kappa,
            ..
        } => format!("constrained l=({lambda1},{lambda2}) kappa={kappa}"),
        Film::Unconstrained { closure, .. } => match closure {
            Closure::Equibiaxial { dead_load } => format!("unconstrained equibiaxial s={dead_load}"),
            Closure::FixedLambda1 { lambda1, .. } => format!("unconstrained fixed-lambda1 l1={lambda1}"),
        },
    }
}

/// Run one case on `grid`: `steps` Euler steps of `dt` at fixed `e`, an output (with energy)
/// after each.
pub fn case(film: Film, e: f64, beta: f64, dt: f64, grid: &Grid, steps: usize) -> Case {
    let problem = Problem {
        name: "stress".to_string(),
        film,
        beta,
        grid: grid.clone(),
        fft: None,
        initial: Initial {
            noise: 1e-2,
            seed: 7,
            modes: vec![],
        },
        fluctuations: Fluctuations::default(),
        voltage: Voltage::constant(e).expect("E >= 0"),
        scheme: SCHEME,
        step: StepSize::Fixed(dt),
        t_end: dt * steps as f64,
        runaway_lambda3: None,
        breakdown_field: None,
        every: dt,
        max_steps: DEFAULT_MAX_STEPS,
        units: None,
    };
    let mut report = Case {
        film: describe(&film),
        e,
        beta,
        dt,
        status: "completed",
        steps: 0,
        rejected: 0,
        worst_energy_rise: f64::NEG_INFINITY,
        non_finite: false,
    };
    match start(&problem) {
        Some((st, below)) => take_steps(st, &mut report, steps, below),
        None => report.status = "runaway",
    }
    report
}

/// The stepper of a case's `problem` from the homogeneous state at E, or the unloaded one if
/// there is none (beyond a snap), and the runaway threshold, 0.1 x the least lambda3 of that
/// state; none where neither state exists or the first evaluation leaves the model.
fn start(problem: &Problem) -> Option<(Stepper, f64)> {
    let u0 = initial_field(problem).or_else(|_| {
        let at_rest = Problem {
            voltage: Voltage::constant(0.0).expect("0 is a field"),
            ..problem.clone()
        };
        initial_field(&at_rest)
    });
    let u0 = u0.ok()?;
    let below = 0.1 * u0.iter().cloned().fold(f64::INFINITY, f64::min);
    let flow = Flow::new(problem.film, problem.beta, problem.grid.clone());
    let st = Stepper::new(flow, SCHEME, problem.voltage.clone(), &u0, problem.step).ok()?;
    Some((st, below))
}

/// `steps` steps of the case's dt from `st`, each output checked into `report` (finite, the
/// energy's rise); a step that leaves the model, or thins below `below`, ends the case.
fn take_steps(mut st: Stepper, report: &mut Case, steps: usize, below: f64) {
    let dt = report.dt;
    let first = st.evaluation().energy.unwrap_or(f64::NAN);
    let mut last = first;
    for k in 1..=steps {
        let outcome = st.advance_to(k as f64 * dt, true, below);
        let ev = st.evaluation();
        let energy = ev.energy.unwrap_or(f64::NAN);
        let finite = energy.is_finite() && ev.bounds.min_u.is_finite() && ev.bounds.max_u.is_finite();
        report.non_finite |= !finite;
        if finite && last.is_finite() {
            // relative to the energy scale of the case: at a minimum with energy 0 a relative rise
            // of round-off would be meaningless
            let scale = first.abs().max(last.abs()).max(f64::MIN_POSITIVE);
            report.worst_energy_rise = report.worst_energy_rise.max((energy - last) / scale);
        }
        last = energy;
        match outcome {
            Ok(Advance::Reached) => {}
            // the sweep asks whether lambda3 stays in the model's domain: a step that cannot keep
            // it there ends the case as a thinning below the threshold does
            _ => {
                report.status = "runaway";
                break;
            }
        }
    }
    report.steps = st.steps();
    report.rejected = st.rejected();
}

/// Run the whole sweep on a square grid of `sweep.n` points a side, period 8.
pub fn run(sweep: &Sweep) -> Result<Vec<Case>, GridError> {
    let grid = Grid::new([sweep.n, sweep.n], [8.0, 8.0])?;
    let mut out = Vec::new();
    for film in films(sweep) {
        let ec = film.threshold().unwrap_or(1.0);
        for &r in &sweep.e_over_ec {
            for &beta in &sweep.beta {
                for &dt in &sweep.dt {
                    out.push(case(film, r * ec, beta, dt, &grid, sweep.steps));
                }
            }
        }
    }
    Ok(out)
}
