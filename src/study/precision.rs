//! Run time against error: a scene run over a ladder of step sizes (and
//! tolerances, for adaptive stepping) for each scheme, against a finer reference run.
//!
//! Errors, against the reference:
//! - the relative L2 error of lambda3 at t_end, ||u - u_ref||_2 / ||u_ref||_2 over the grid points;
//! - the error of the onset field |e_onset - e_onset(ref)|. The summary's `e_onset` is the first
//!   *output* past the amplitude threshold (`run::Summary`), so it moves in steps of E per output
//!   and could not see errors below that; here the crossing is located between the two outputs that
//!   bracket it, linear in log amplitude ([`interpolated_onset`]), with the same threshold.
//!
//! Wall time is the run's own (`Summary::wall_seconds`: stepper set-up, steps and per-output
//! diagnostics), the least over `Ladder::repeat` runs of the rung. The reference is checked against the same scheme at twice its step: for a scheme
//! of order p the reference's own error is about that difference / (2^p - 1).
//!
//! Nothing here prints; progress goes to an observer.

use std::ops::ControlFlow;

use ndarray::Array2;
use serde::Serialize;
use thiserror::Error;

use crate::engine::{lookup, StepSize};
use crate::number::Num;
use crate::run::{run, Output, Problem, RunError, Status, Summary};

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
    /// relative L2 error of lambda3 at t_end (none if the run did not reach t_end)
    pub error: Option<f64>,
    /// the onset field, interpolated between outputs ([`interpolated_onset`])
    pub e_onset: Option<f64>,
    /// |e_onset - e_onset(reference)|, when both have one
    pub onset_error: Option<f64>,
    /// did the run reach t_end
    pub completed: bool,
}

/// The reference run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Reference {
    /// scheme of the reference
    pub scheme: String,
    /// its step
    pub dt: f64,
    /// its onset field, interpolated between outputs
    pub e_onset: Option<f64>,
    /// its wall time
    pub wall_seconds: f64,
    /// relative L2 difference at t_end between the reference and the same scheme at 2 dt
    /// (the reference's own error is about this / (2^order - 1))
    pub check: Option<f64>,
    /// order of the reference scheme
    pub order: u32,
}

impl Reference {
    /// Estimated relative L2 error of the reference itself, check / (2^order - 1).
    pub fn estimated_error(&self) -> Option<f64> {
        self.check.map(|c| c / (2f64.powi(self.order as i32) - 1.0))
    }
}

/// What to run: schemes, step ladder, tolerances and the reference.
#[derive(Clone, Debug, PartialEq)]
pub struct Ladder {
    /// registry names of the schemes
    pub schemes: Vec<String>,
    /// fixed steps, run by every scheme (largest first)
    pub dts: Vec<f64>,
    /// tolerances, run by every adaptive scheme (largest first)
    pub tolerances: Vec<f64>,
    /// first trial step of adaptive runs
    pub adaptive_initial: f64,
    /// scheme of the reference
    pub reference_scheme: String,
    /// step of the reference
    pub reference_dt: f64,
    /// run the reference scheme at 2 x reference_dt too, to estimate the reference's error
    pub check_reference: bool,
    /// a scheme's ladder stops once its error falls below this (it is then measuring the
    /// reference, not itself)
    pub stop_below: Option<f64>,
    /// runs per rung: the rung's wall time is the least of them (on a shared machine the
    /// least is the run that was interrupted least); results are the first run's
    pub repeat: usize,
}

/// Where the ladder is, for progress reports.
#[derive(Clone, Debug, PartialEq)]
pub enum Progress<'a> {
    /// an output of run `index` (0-based) of at most `runs`, at simulated time `t`
    Output {
        /// which run
        index: usize,
        /// planned runs, reference and check included
        runs: usize,
        /// e.g. "reference etdrk4 dt 3.1e-3" or "euler dt 0.1"
        label: &'a str,
        /// simulated time
        t: f64,
        /// final time
        t_end: f64,
    },
    /// run `index` finished, with its point (none for the reference and its check)
    Done {
        /// which run
        index: usize,
        /// planned runs
        runs: usize,
        /// what was run
        label: &'a str,
        /// wall seconds of the run
        wall_seconds: f64,
        /// the measured point
        point: Option<&'a Point>,
    },
    /// the rest of a scheme's ladder is skipped: its error is below `stop_below`
    Skipped {
        /// the scheme (with " (adaptive)" for a tolerance ladder)
        label: &'a str,
        /// rungs left out
        rungs: usize,
    },
}

/// What stops a ladder.
#[derive(Debug, Error)]
pub enum PrecisionError {
    /// a run failed
    #[error(transparent)]
    Run(#[from] RunError),
    /// the reference ran away or was stopped before t_end: there is no field to compare with
    #[error(
        "the reference ({scheme} dt {}) ended {status:?} at t = {:.4} before t_end = {}: \
         shorten the scene (--set time.t_end=...)",
        Num(*dt),
        Num(*t_final),
        Num(*t_end)
    )]
    ReferenceIncomplete {
        /// scheme of the reference
        scheme: String,
        /// its step
        dt: f64,
        /// how it ended
        status: Status,
        /// where it stopped
        t_final: f64,
        /// the scene's final time
        t_end: f64,
    },
}

/// The onset field of a run, with the threshold of `run::Summary::e_onset` (amplitude above
/// 10 x max(its minimum so far, 1e-9)) but located between the outputs i-1 and i that bracket the
/// first crossing: s = (ln thr - ln a_{i-1}) / (ln a_i - ln a_{i-1}), E = E_{i-1} + s (E_i - E_{i-1}).
pub fn interpolated_onset(series: &[Output]) -> Option<f64> {
    let mut min_amp = f64::INFINITY;
    for (i, o) in series.iter().enumerate() {
        let a = o.diagnostics.amplitude;
        let thr = 10.0 * min_amp.max(1e-9);
        if i > 0 && a > thr {
            let a0 = series[i - 1].diagnostics.amplitude;
            let (e0, e1) = (series[i - 1].diagnostics.e, o.diagnostics.e);
            let s = if a0 > 0.0 {
                ((thr.ln() - a0.ln()) / (a.ln() - a0.ln())).clamp(0.0, 1.0)
            } else {
                1.0
            };
            return Some(e0 + s * (e1 - e0));
        }
        min_amp = min_amp.min(a);
    }
    None
}

/// [`final_state`] reporting each output as [`Progress::Output`] of run `at` = (index, runs).
fn traced(
    problem: &Problem,
    scheme: &str,
    step: StepSize,
    at: (usize, usize),
    label: &str,
    progress: &mut dyn FnMut(&Progress<'_>),
) -> Result<(Summary, Array2<f64>), RunError> {
    let ((index, runs), t_end) = (at, problem.t_end);
    final_state(problem, scheme, step, &mut |t| {
        progress(&Progress::Output {
            index,
            runs,
            label,
            t,
            t_end,
        })
    })
}

/// Run `problem` with `scheme` and `step` at the scene's output cadence; the summary and the
/// final field. `output` sees the time of every output.
fn final_state(
    problem: &Problem,
    scheme: &str,
    step: StepSize,
    output: &mut dyn FnMut(f64),
) -> Result<(Summary, Array2<f64>), RunError> {
    let p = problem.with_steps(scheme, step)?;
    let mut last = Array2::<f64>::zeros((p.grid.n[1], p.grid.n[0]));
    let summary = run(&p, &mut |f| {
        output(f.output.diagnostics.t);
        if f.output.diagnostics.t >= p.t_end {
            last.assign(&f.lambda3);
        }
        ControlFlow::Continue(())
    })?;
    Ok((summary, last))
}

/// ||a - b||_2 / ||b||_2.
fn relative_l2(a: &Array2<f64>, b: &Array2<f64>) -> f64 {
    let norm = b.iter().map(|v| v * v).sum::<f64>().sqrt();
    let diff = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>().sqrt();
    diff / norm
}

fn is_adaptive(scheme: &str) -> bool {
    lookup(scheme).is_ok_and(|s| s.adaptive)
}

fn order(scheme: &str) -> u32 {
    lookup(scheme).map_or(1, |s| s.order)
}

/// Label of a ladder point, e.g. "euler dt 0.05" or "etdrk2 tol 1e-6".
fn label(scheme: &str, step: StepSize) -> String {
    match step {
        StepSize::Fixed(dt) => format!("{scheme} dt {}", Num(dt)),
        StepSize::Adaptive { tolerance, .. } => format!("{scheme} tol {tolerance:e}"),
    }
}

/// The ladder: the reference (and its check at 2 dt), then every scheme at every `dts` (fixed
/// steps, largest first), and the adaptive schemes at every `tolerances` (largest first); a
/// scheme's rungs stop once its error falls below `stop_below`.
pub fn run_ladder(
    problem: &Problem,
    ladder: &Ladder,
    progress: &mut dyn FnMut(&Progress<'_>),
) -> Result<(Reference, Vec<Point>), PrecisionError> {
    let plan = rungs(ladder);
    let runs = plan.len() + 1 + usize::from(ladder.check_reference);
    let mut index = 0;
    let (reference, ru) = reference(problem, ladder, runs, &mut index, progress)?;
    let mut points: Vec<Point> = Vec::new();
    // (scheme, adaptive) whose error fell below stop_below
    let mut done: Vec<(String, bool)> = Vec::new();
    for (k, (scheme, step)) in plan.iter().enumerate() {
        let adaptive = matches!(step, StepSize::Adaptive { .. });
        if done.iter().any(|d| d.0 == *scheme && d.1 == adaptive) {
            continue;
        }
        let at = (index, runs);
        let point = rung(problem, ladder, scheme, *step, at, (&reference, &ru), progress)?;
        index += 1;
        if let (Some(e), Some(floor)) = (point.error, ladder.stop_below) {
            if e < floor {
                let rest = plan[k + 1..]
                    .iter()
                    .filter(|(s2, st2)| s2 == scheme && matches!(st2, StepSize::Adaptive { .. }) == adaptive)
                    .count();
                if rest > 0 {
                    let what = if adaptive {
                        format!("{scheme} (adaptive)")
                    } else {
                        scheme.clone()
                    };
                    progress(&Progress::Skipped {
                        label: &what,
                        rungs: rest,
                    });
                }
                done.push((scheme.clone(), adaptive));
            }
        }
        points.push(point);
    }
    Ok((reference, points))
}

/// The rungs of a ladder in the order they run: per scheme its steps, largest first, then (if
/// adaptive) its tolerances, largest first.
fn rungs(ladder: &Ladder) -> Vec<(String, StepSize)> {
    let mut dts = ladder.dts.clone();
    dts.sort_by(|a, b| b.total_cmp(a));
    let mut tols = ladder.tolerances.clone();
    tols.sort_by(|a, b| b.total_cmp(a));
    let mut plan: Vec<(String, StepSize)> = Vec::new();
    for s in &ladder.schemes {
        plan.extend(dts.iter().map(|&dt| (s.clone(), StepSize::Fixed(dt))));
        if is_adaptive(s) {
            plan.extend(tols.iter().map(|&tolerance| {
                (
                    s.clone(),
                    StepSize::Adaptive {
                        tolerance,
                        initial: ladder.adaptive_initial,
                    },
                )
            }));
        }
    }
    plan
}

/// The reference run (and its check, if the ladder asks for it) as runs `*index`.. of `runs`:
/// the reference and its final field.
fn reference(
    problem: &Problem,
    ladder: &Ladder,
    runs: usize,
    index: &mut usize,
    progress: &mut dyn FnMut(&Progress<'_>),
) -> Result<(Reference, Array2<f64>), PrecisionError> {
    let rs = &ladder.reference_scheme;
    let rlabel = format!("reference {}", label(rs, StepSize::Fixed(ladder.reference_dt)));
    let at = (*index, runs);
    let (summary, ru) = traced(problem, rs, StepSize::Fixed(ladder.reference_dt), at, &rlabel, progress)?;
    if summary.status != Status::Completed {
        return Err(PrecisionError::ReferenceIncomplete {
            scheme: rs.clone(),
            dt: ladder.reference_dt,
            status: summary.status,
            t_final: summary.t_final,
            t_end: problem.t_end,
        });
    }
    progress(&Progress::Done {
        index: *index,
        runs,
        label: &rlabel,
        wall_seconds: summary.wall_seconds,
        point: None,
    });
    *index += 1;
    let mut reference = Reference {
        scheme: rs.clone(),
        dt: ladder.reference_dt,
        e_onset: interpolated_onset(&summary.series),
        wall_seconds: summary.wall_seconds,
        check: None,
        order: order(rs),
    };
    if ladder.check_reference {
        let step = StepSize::Fixed(2.0 * ladder.reference_dt);
        let clabel = format!("check {}", label(rs, step));
        let (s, u) = traced(problem, rs, step, (*index, runs), &clabel, progress)?;
        reference.check = (s.status == Status::Completed).then(|| relative_l2(&u, &ru));
        progress(&Progress::Done {
            index: *index,
            runs,
            label: &clabel,
            wall_seconds: s.wall_seconds,
            point: None,
        });
        *index += 1;
    }
    Ok((reference, ru))
}

/// One rung, run `at` = (index, runs): `scheme` with `step`, repeated for the least wall time,
/// measured against the reference and its final field `against`.
fn rung(
    problem: &Problem,
    ladder: &Ladder,
    scheme: &str,
    step: StepSize,
    at: (usize, usize),
    against: (&Reference, &Array2<f64>),
    progress: &mut dyn FnMut(&Progress<'_>),
) -> Result<Point, PrecisionError> {
    let (reference, ru) = against;
    let plabel = label(scheme, step);
    let (s, u) = traced(problem, scheme, step, at, &plabel, progress)?;
    // the same run again: only the wall time can differ; keep the least
    let mut wall_seconds = s.wall_seconds;
    for r in 1..ladder.repeat.max(1) {
        let rlabel = format!("{plabel} (repeat {}/{})", r + 1, ladder.repeat);
        let (again, _) = traced(problem, scheme, step, at, &rlabel, progress)?;
        wall_seconds = wall_seconds.min(again.wall_seconds);
    }
    let completed = s.status == Status::Completed;
    let error = completed.then(|| relative_l2(&u, ru));
    let e_onset = interpolated_onset(&s.series);
    let (dt, tolerance) = match step {
        StepSize::Fixed(dt) => (Some(dt), None),
        StepSize::Adaptive { tolerance, .. } => (None, Some(tolerance)),
    };
    let point = Point {
        scheme: scheme.to_string(),
        dt,
        tolerance,
        steps: s.steps,
        rejected_steps: s.rejected_steps,
        wall_seconds,
        error,
        e_onset,
        onset_error: e_onset.zip(reference.e_onset).map(|(a, b)| (a - b).abs()),
        completed,
    };
    progress(&Progress::Done {
        index: at.0,
        runs: at.1,
        label: &plabel,
        wall_seconds,
        point: Some(&point),
    });
    Ok(point)
}

/// The ladder: every scheme at every `dts` (fixed steps), and the adaptive schemes at every
/// `tolerances`, against a reference with `reference_scheme` at `reference_dt` (no check run,
/// no early stop, no progress).
pub fn work_precision(
    problem: &Problem,
    schemes: &[String],
    dts: &[f64],
    tolerances: &[f64],
    reference_scheme: &str,
    reference_dt: f64,
) -> Result<(Reference, Vec<Point>), PrecisionError> {
    let ladder = Ladder {
        schemes: schemes.to_vec(),
        dts: dts.to_vec(),
        tolerances: tolerances.to_vec(),
        adaptive_initial: match problem.step {
            StepSize::Adaptive { initial, .. } => initial,
            StepSize::Fixed(_) => 1e-3 * problem.t_end,
        },
        reference_scheme: reference_scheme.to_string(),
        reference_dt,
        check_reference: false,
        stop_below: None,
        repeat: 1,
    };
    run_ladder(problem, &ladder, &mut |_| {})
}

/// The wall time a scheme needs for a given error ([`wall_at_error`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum WallAt {
    /// log-log interpolation between the two consecutive rungs whose errors bracket the target
    Interpolated(f64),
    /// every rung is below the target: the cheapest rung's wall time, an upper bound
    AtMost(f64),
}

impl WallAt {
    /// The seconds, exact or bound.
    pub fn seconds(self) -> f64 {
        match self {
            WallAt::Interpolated(w) | WallAt::AtMost(w) => w,
        }
    }
}

/// Wall time at which the series of `scheme` (fixed steps, or tolerances if `adaptive`) reaches
/// relative L2 error `target`: log-log interpolation between the two consecutive rungs (in ladder
/// order) whose errors bracket it; if even the first (cheapest) rung is below the target, its
/// wall time as an upper bound; none if every rung is above it (never extrapolated).
pub fn wall_at_error(points: &[Point], scheme: &str, adaptive: bool, target: f64) -> Option<WallAt> {
    let rungs: Vec<(f64, f64)> = points
        .iter()
        .filter(|p| p.scheme == scheme && p.tolerance.is_some() == adaptive)
        .filter_map(|p| p.error.filter(|&e| e > 0.0).map(|e| (p.wall_seconds, e)))
        .collect();
    let bracketed = rungs.windows(2).find_map(|w| {
        let ((w0, e0), (w1, e1)) = (w[0], w[1]);
        let brackets = (e0 - target) * (e1 - target) <= 0.0 && e0 != e1;
        brackets.then(|| {
            let s = (target.ln() - e0.ln()) / (e1.ln() - e0.ln());
            WallAt::Interpolated((w0.ln() + s * (w1.ln() - w0.ln())).exp())
        })
    });
    bracketed.or_else(|| rungs.first().filter(|r| r.1 <= target).map(|r| WallAt::AtMost(r.0)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(scheme: &str, dt: f64, wall: f64, error: f64) -> Point {
        Point {
            scheme: scheme.to_string(),
            dt: Some(dt),
            tolerance: None,
            steps: 1,
            rejected_steps: 0,
            wall_seconds: wall,
            error: Some(error),
            e_onset: None,
            onset_error: None,
            completed: true,
        }
    }

    #[test]
    fn wall_at_error_interpolates_log_log_and_never_extrapolates() {
        // error = 1e-3 dt, wall = 1 / dt: at 1e-6, dt = 1e-3 and wall = 1000
        let pts: Vec<Point> = [1e-1, 1e-2, 1e-3 / 2.0]
            .iter()
            .map(|&dt| point("euler", dt, 1.0 / dt, 1e-3 * dt))
            .collect();
        let Some(WallAt::Interpolated(w)) = wall_at_error(&pts, "euler", false, 1e-6) else {
            panic!("1e-6 is bracketed");
        };
        assert!((w / 1000.0 - 1.0).abs() < 1e-12, "{w}");
        assert_eq!(wall_at_error(&pts, "euler", false, 1e-8), None);
        assert_eq!(wall_at_error(&pts, "euler", true, 1e-6), None);
        // every rung below the target: the cheapest one bounds the wall time
        assert_eq!(wall_at_error(&pts, "euler", false, 1e-3), Some(WallAt::AtMost(10.0)));
    }

    #[test]
    fn onset_is_located_between_the_bracketing_outputs() {
        // amplitude e^{t}, threshold 1e-8 (10 x 1e-9): crossing at ln(1e-8) = -18.42, between
        // outputs at t = -19 and -18; E = t here
        let series: Vec<Output> = (-25..=-15)
            .map(|t| {
                let t = f64::from(t);
                let mut o = Output::default();
                o.diagnostics.t = t;
                o.diagnostics.e = t;
                o.diagnostics.amplitude = t.exp();
                o
            })
            .collect();
        let e = interpolated_onset(&series).unwrap();
        assert!((e - 1e-8f64.ln()).abs() < 1e-12, "{e}");
    }
}
