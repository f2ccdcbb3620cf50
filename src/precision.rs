//! Run time against error (issue 5, section 3): a scene run over a ladder of step sizes (and
//! tolerances, for adaptive stepping) for each scheme, against a finer reference run.
//!
//! Errors: the relative L2 error of lambda3 at t_end, ||u - u_ref|| / ||u_ref||, and the error of
//! e_onset against the reference's. Wall time is the run's own (`Summary::wall_seconds`).

use std::ops::ControlFlow;

use ndarray::Array2;
use serde::Serialize;

use crate::engine::StepSize;
use crate::run::{run, Problem, RunError, Summary};

/// One run of the ladder.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Point {
    /// scheme
    pub scheme: String,
    /// fixed step, if fixed
    pub dt: Option<f64>,
    /// tolerance, if adaptive
    pub tolerance: Option<f64>,
    /// accepted steps
    pub steps: u64,
    /// rejected steps
    pub rejected_steps: u64,
    /// wall-clock seconds of the run
    pub wall_seconds: f64,
    /// relative L2 error of lambda3 at t_end
    pub error: f64,
    /// |e_onset - e_onset(reference)|, when both have one
    pub onset_error: Option<f64>,
    /// how the run ended
    pub completed: bool,
}

/// The reference run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Reference {
    /// scheme of the reference
    pub scheme: String,
    /// its step
    pub dt: f64,
    /// its e_onset
    pub e_onset: Option<f64>,
    /// its wall time
    pub wall_seconds: f64,
}

/// Run `problem` with `scheme` and `step` at the scene's output cadence; the summary and the
/// final field.
fn final_state(problem: &Problem, scheme: &str, step: StepSize) -> Result<(Summary, Array2<f64>), RunError> {
    let p = Problem {
        scheme: scheme.to_string(),
        step,
        ..problem.clone()
    };
    let mut last = Array2::<f64>::zeros((p.grid.n[1], p.grid.n[0]));
    let summary = run(&p, &mut |f| {
        if f.t >= p.t_end {
            last.assign(&f.lambda3);
        }
        ControlFlow::Continue(())
    })?;
    Ok((summary, last))
}

/// The ladder: every scheme at every `dts` (fixed steps), and the adaptive schemes at every
/// `tolerances`, against a reference with `reference_scheme` at `reference_dt`.
pub fn work_precision(
    problem: &Problem,
    schemes: &[String],
    dts: &[f64],
    tolerances: &[f64],
    reference_scheme: &str,
    reference_dt: f64,
) -> Result<(Reference, Vec<Point>), RunError> {
    let (rs, ru) = final_state(problem, reference_scheme, StepSize::Fixed(reference_dt))?;
    let norm = ru.iter().map(|v| v * v).sum::<f64>().sqrt();
    let reference = Reference {
        scheme: reference_scheme.to_string(),
        dt: reference_dt,
        e_onset: rs.e_onset,
        wall_seconds: rs.wall_seconds,
    };
    let mut points = Vec::new();
    let mut measure = |scheme: &str, step: StepSize| -> Result<(), RunError> {
        let (s, u) = final_state(problem, scheme, step)?;
        let err = (&u - &ru).iter().map(|v| v * v).sum::<f64>().sqrt() / norm;
        let (dt, tolerance) = match step {
            StepSize::Fixed(dt) => (Some(dt), None),
            StepSize::Adaptive { tolerance, .. } => (None, Some(tolerance)),
        };
        points.push(Point {
            scheme: scheme.to_string(),
            dt,
            tolerance,
            steps: s.steps,
            rejected_steps: s.rejected_steps,
            wall_seconds: s.wall_seconds,
            error: err,
            onset_error: s.e_onset.zip(reference.e_onset).map(|(a, b)| (a - b).abs()),
            completed: s.t_final >= problem.t_end,
        });
        Ok(())
    };
    for scheme in schemes {
        for &dt in dts {
            measure(scheme, StepSize::Fixed(dt))?;
        }
        if scheme == "etdrk2" {
            for &tol in tolerances {
                measure(
                    scheme,
                    StepSize::Adaptive {
                        tolerance: tol,
                        initial: 1e-3,
                    },
                )?;
            }
        }
    }
    Ok((reference, points))
}
