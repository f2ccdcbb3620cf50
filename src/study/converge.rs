//! A refinement study: one scene run on grids of N1, N2, ... points over the same domain
//! ([`Study`]), one row per grid made from its run's summary ([`Row::new`]), and the rule that
//! says whether the verdict has converged ([`disagreements`]).
//!
//! The runs are a sweep ([`crate::study::sweep`]) of the scene, its overrides applied, along one
//! axis, `grid.n`: grid N has `[N, N ny / nx]` points (`[N, 1]` for a one-dimensional scene), the
//! periods `grid.length` are the scene's, and so is everything else. The time step is kept: every
//! scheme treats the operator Lambda(k) = S + 2 A1 k1^2 + 2 A2 k2^2 + 2 beta |k|^4 implicitly
//! (euler, sbdf2: a diagonal solve, 1 / (1 + dt Lambda)) or exactly (etdrk2, etdrk4: e^{-Lambda
//! dt}), so no mode of a finer grid bounds dt, and the explicit rest N^ = Lambda_s u^ - G^ is
//! stabilised by constants S, A1, A2 that follow the state's bounds ([`crate::engine::operator`]),
//! not the grid spacing; the largest change of E per step ([`crate::run::e_step_bound`]) is the
//! film's. An adaptive run keeps its tolerance, and its steps follow. The thermal noise of a
//! step, sqrt(2 T dt / dA), is scaled by the cell's area dA: the same temperature on every grid.
//!
//! # The rule
//!
//! The verdict has converged when every run ended the same way (status and mechanism), none
//! ended `failed` or `interrupted` (no verdict), and the two finest grids agree in the field of
//! the failure, `e_failure` (in `e_onset` when neither failed), to [`FIELD_TOLERANCE`] and in the
//! final pattern's wavelength to [`WAVELENGTH_TOLERANCE`], relative to the finest grid's value.
//! Two nulls agree; a null and a number do not.
//!
//! # Example
//!
//! ```
//! use thinning::scene::{Scene, DEFAULT_SCENE};
//! use thinning::study::converge::Study;
//!
//! let scene = Scene::parse(DEFAULT_SCENE, &["grid.n=[32,16]".to_string()])?;
//! // the default grids: the scene's N and twice it, the aspect kept
//! let study = Study::new(&scene, &[])?;
//! assert_eq!(study.grids, [[32, 16], [64, 32]]);
//! assert_eq!(study.sweep.sets(1), ["grid.n=[64, 32]"]);
//! let problems = study.problems(thinning::engine::memory::Limit::FALLBACK)?;
//! assert_eq!(problems[1].grid.length, problems[0].grid.length);
//! assert_eq!(problems[1].step, problems[0].step);
//! // 20 points along X1 would need 10 along X2: fine; 25 would need 12.5
//! assert!(Study::new(&scene, &[20, 40]).is_ok());
//! let e = Study::new(&scene, &[25, 40]).unwrap_err().to_string();
//! assert_eq!(e, "grid 25: 25 x 16 / 32 = 12.5 points along X2 is not a whole number; give N a multiple of 2");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use serde::Serialize;
use thiserror::Error;

use crate::engine::memory::Limit;
use crate::number::Num;
use crate::run::{Mechanism, Physical, Problem, Status, Summary};
use crate::scene::{Scene, SceneError};
use crate::study::sweep::{Axis, Sweep};

/// The fewest points along X1 a grid of the study may have: below 4 an axis holds the mean and at
/// most one wave (and its Nyquist mode), no pattern.
pub const MIN_POINTS: usize = 4;

/// Relative difference of the two finest grids' `e_failure` (or `e_onset`) within which they agree.
pub const FIELD_TOLERANCE: f64 = 0.01;

/// Relative difference of the two finest grids' wavelengths within which they agree.
pub const WAVELENGTH_TOLERANCE: f64 = 0.10;

/// The scene key the study varies.
pub const GRID_KEY: &str = "grid.n";

/// Grids that cannot make a study of the scene.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ConvergeError {
    /// fewer than [`MIN_POINTS`] points
    #[error("grid {n}: fewer than {MIN_POINTS} points (an axis of them holds at most one wave)")]
    TooCoarse {
        /// the grid's N
        n: usize,
    },
    /// an N that does not give a whole number of points along X2
    #[error(
        "grid {n}: {n} x {ny} / {nx} = {} points along X2 is not a whole number; give N a multiple of {}",
        Num(*n as f64 * *ny as f64 / *nx as f64),
        nx / gcd(*nx, *ny)
    )]
    NotWhole {
        /// the grid's N
        n: usize,
        /// the scene's points along X1
        nx: usize,
        /// the scene's points along X2
        ny: usize,
    },
    /// more points than a scene's `grid.n` can hold
    #[error("grid {n}: more points than a grid can count (at most {} along each axis)", i64::MAX)]
    TooFine {
        /// the grid's N
        n: usize,
    },
    /// a grid given twice
    #[error("grid {n} is given twice; give each grid once")]
    Twice {
        /// the grid's N
        n: usize,
    },
    /// fewer than two grids
    #[error("only {count} grid given: the rule compares the two finest; give at least two")]
    TooFew {
        /// how many were given
        count: usize,
    },
    /// a grid on which the scene is not valid (e.g. one that needs more memory than there is)
    #[error("grid {n}: {source}")]
    Scene {
        /// the grid's N
        n: usize,
        /// what the scene said
        source: SceneError,
    },
}

/// The greatest common divisor (of two counts, not both zero).
fn gcd(a: usize, b: usize) -> usize {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

/// The grid of N points along X1 for a scene on `scene` points, its aspect kept: `[N, N ny / nx]`,
/// or `[N, 1]` for a one-dimensional scene (ny = 1), which stays one-dimensional; each entry at
/// most `i64::MAX`, as a scene's `grid.n` holds it.
pub fn grid_of(scene: [usize; 2], n: usize) -> Result<[usize; 2], ConvergeError> {
    let [nx, ny] = scene;
    if n < MIN_POINTS {
        return Err(ConvergeError::TooCoarse { n });
    }
    let along_x2 = if ny == 1 {
        1
    } else {
        // in u128: the product of two counts does not overflow
        let product = n as u128 * ny as u128;
        if !product.is_multiple_of(nx as u128) {
            return Err(ConvergeError::NotWhole { n, nx, ny });
        }
        product / nx as u128
    };
    let most = i64::MAX as u128;
    if n as u128 > most || along_x2 > most {
        return Err(ConvergeError::TooFine { n });
    }
    Ok([n, along_x2 as usize])
}

/// A refinement study of a scene: its runs, one per grid, coarsest first.
#[derive(Clone, Debug, PartialEq)]
pub struct Study {
    /// the grids, `[nx, ny]`, by increasing N
    pub grids: Vec<[usize; 2]>,
    /// the runs: the scene as parsed (its overrides applied), one axis, [`GRID_KEY`]
    pub sweep: Sweep,
}

impl Study {
    /// The study of `scene` on the grids of N in `ns` ([`grid_of`]), or without any on the scene's
    /// N and 2N; at least two grids, each once.
    pub fn new(scene: &Scene, ns: &[usize]) -> Result<Self, ConvergeError> {
        let n = scene.problem.grid.n;
        let mut ns = if ns.is_empty() {
            vec![n[0], 2 * n[0]]
        } else {
            ns.to_vec()
        };
        ns.sort_unstable();
        if let Some(w) = ns.windows(2).find(|w| w[0] == w[1]) {
            return Err(ConvergeError::Twice { n: w[0] });
        }
        if ns.len() < 2 {
            return Err(ConvergeError::TooFew { count: ns.len() });
        }
        let grids = ns.iter().map(|&k| grid_of(n, k)).collect::<Result<Vec<_>, _>>()?;
        // grid_of keeps every entry within i64
        let value = |g: &[usize; 2]| toml::Value::Array(g.iter().map(|&k| toml::Value::Integer(k as i64)).collect());
        let sweep = Sweep {
            scene: scene.problem.name.clone(),
            scene_text: scene.source.clone(),
            set: Vec::new(),
            axes: vec![Axis {
                key: GRID_KEY.to_string(),
                values: grids.iter().map(value).collect(),
            }],
            max_runs: None,
        };
        Ok(Study { grids, sweep })
    }

    /// The problem of every grid, for a machine with `memory` available; a grid on which the
    /// scene is not valid is an error naming it.
    pub fn problems(&self, memory: Limit) -> Result<Vec<Problem>, ConvergeError> {
        let problem = |(run, grid): (usize, &[usize; 2])| {
            self.sweep
                .scene(run, memory)
                .map(|s| s.problem)
                .map_err(|source| ConvergeError::Scene { n: grid[0], source })
        };
        self.grids.iter().enumerate().map(problem).collect()
    }
}

/// One grid's run, as the study's table and JSON show it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Row {
    /// the grid's N (points along X1)
    pub n: usize,
    /// its points, `[nx, ny]`
    pub grid: [usize; 2],
    /// how the run ended
    pub status: Status,
    /// how the film failed
    pub mechanism: Mechanism,
    /// the amplitude onset
    pub e_onset: Option<f64>,
    /// E at the failure event
    pub e_failure: Option<f64>,
    /// the final pattern's wavelength (`pattern.wavelength`)
    pub wavelength: Option<f64>,
    /// whether the grid resolves the fastest mode ([`crate::run::Resolution`])
    pub resolved: bool,
    /// grid points per fastest wavelength (null when nothing grew or the cut-off is fastest)
    pub points_per_wavelength: Option<f64>,
    /// accepted steps
    pub steps: u64,
    /// wall-clock seconds of the run
    pub wall_seconds: f64,
    /// the run's results in physical units, as its summary has them (a scene with `[units]`;
    /// absent without)
    #[serde(skip_serializing_if = "Option::is_none")]
    pub physical: Option<Physical>,
}

impl Row {
    /// The row of the run on `grid` that ended with `summary`: the one place a row is made.
    pub fn new(grid: [usize; 2], summary: &Summary) -> Self {
        Row {
            n: grid[0],
            grid,
            status: summary.status,
            mechanism: summary.failure.mechanism,
            e_onset: summary.e_onset,
            e_failure: summary.failure.e_failure,
            wavelength: summary.pattern.wavelength,
            resolved: summary.resolution.resolved,
            points_per_wavelength: summary.resolution.points_per_wavelength,
            steps: summary.steps,
            wall_seconds: summary.wall_seconds,
            physical: summary.physical,
        }
    }
}

/// A value of the two finest grids that the rule compares.
#[derive(Clone, Debug, PartialEq)]
pub struct Comparison {
    /// `e_failure`, `e_onset` or `wavelength`
    pub key: &'static str,
    /// the second finest grid's (N, value)
    pub coarse: (usize, Option<f64>),
    /// the finest grid's (N, value)
    pub fine: (usize, Option<f64>),
    /// the relative tolerance
    pub tolerance: f64,
}

impl Comparison {
    /// Whether the two values agree within the tolerance, relative to the finest grid's value:
    /// two nulls do, a null and a number do not.
    pub fn agrees(&self) -> bool {
        match (self.coarse.1, self.fine.1) {
            (None, None) => true,
            (Some(a), Some(b)) => relative(a, b) <= self.tolerance,
            _ => false,
        }
    }
}

/// A value of a row as the messages write it: 4 decimals, `null` for none.
fn value(v: Option<f64>) -> String {
    v.map_or("null".to_string(), |x| format!("{:.4}", Num(x)))
}

/// `e_failure 0.8000 on grid 64, 0.8300 on grid 128 (3.61% apart)`.
impl std::fmt::Display for Comparison {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (coarse, fine) = (self.coarse, self.fine);
        write!(
            f,
            "{} {} on grid {}, {} on grid {}",
            self.key,
            value(coarse.1),
            coarse.0,
            value(fine.1),
            fine.0
        )?;
        if let (Some(a), Some(b)) = (coarse.1, fine.1) {
            write!(f, " ({:.2}% apart)", Num(100.0 * relative(a, b)))?;
        }
        Ok(())
    }
}

/// |a - b| relative to the finer grid's value `b` (infinite for b = 0 != a).
pub fn relative(a: f64, b: f64) -> f64 {
    if a == b {
        0.0
    } else {
        (a - b).abs() / b.abs()
    }
}

/// The values the rule compares between the two finest grids (the two rows of largest N):
/// `e_failure` (`e_onset` when neither failed) and `wavelength`; none with fewer than two rows.
pub fn comparisons(rows: &[Row]) -> Vec<Comparison> {
    let mut by_n: Vec<&Row> = rows.iter().collect();
    by_n.sort_by_key(|r| r.n);
    let [.., coarse, fine] = by_n[..] else {
        return Vec::new();
    };
    let field = if coarse.e_failure.is_none() && fine.e_failure.is_none() {
        ("e_onset", coarse.e_onset, fine.e_onset)
    } else {
        ("e_failure", coarse.e_failure, fine.e_failure)
    };
    let checks = [
        (field, FIELD_TOLERANCE),
        (("wavelength", coarse.wavelength, fine.wavelength), WAVELENGTH_TOLERANCE),
    ];
    checks
        .into_iter()
        .map(|((key, a, b), tolerance)| Comparison {
            key,
            coarse: (coarse.n, a),
            fine: (fine.n, b),
            tolerance,
        })
        .collect()
}

/// Why a study has not converged: one of the rule's conditions that its rows break.
#[derive(Clone, Debug, PartialEq)]
pub enum Disagreement {
    /// a run that ended with no verdict (`failed`, `interrupted`)
    NoVerdict {
        /// its grid's N
        n: usize,
        /// how it ended
        status: Status,
    },
    /// two runs that ended differently
    Status {
        /// the first row's (N, status)
        first: (usize, Status),
        /// the first row of another status
        other: (usize, Status),
    },
    /// two runs whose film failed differently
    Mechanism {
        /// the first row's (N, mechanism)
        first: (usize, Mechanism),
        /// the first row of another mechanism
        other: (usize, Mechanism),
    },
    /// a value of the two finest grids that they do not agree in
    Value(Comparison),
}

impl std::fmt::Display for Disagreement {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Disagreement::NoVerdict { n, status } => write!(f, "the run on grid {n} ended {status}: no verdict"),
            Disagreement::Status { first, other } => write!(
                f,
                "status {} on grid {} but {} on grid {}",
                first.1, first.0, other.1, other.0
            ),
            Disagreement::Mechanism { first, other } => write!(
                f,
                "mechanism {} on grid {} but {} on grid {}",
                first.1, first.0, other.1, other.0
            ),
            Disagreement::Value(c) if c.coarse.1.is_some() && c.fine.1.is_some() => {
                write!(f, "{c}: more than {}%", Num(100.0 * c.tolerance))
            }
            Disagreement::Value(c) => write!(f, "{c}: a null and a number"),
        }
    }
}

/// The first row whose `key` differs from the first row's, as (first, other) with each row's N.
fn differs<T: PartialEq + Copy>(rows: &[Row], key: impl Fn(&Row) -> T) -> Option<((usize, T), (usize, T))> {
    let first = rows.first()?;
    let other = rows.iter().find(|r| key(r) != key(first))?;
    Some(((first.n, key(first)), (other.n, key(other))))
}

/// The conditions of the rule (the module's doc) that `rows` break; none: converged.
pub fn disagreements(rows: &[Row]) -> Vec<Disagreement> {
    let mut found: Vec<Disagreement> = rows
        .iter()
        .filter(|r| matches!(r.status, Status::Failed | Status::Interrupted))
        .map(|r| Disagreement::NoVerdict {
            n: r.n,
            status: r.status,
        })
        .collect();
    if let Some((first, other)) = differs(rows, |r| r.status) {
        found.push(Disagreement::Status { first, other });
    }
    if let Some((first, other)) = differs(rows, |r| r.mechanism) {
        found.push(Disagreement::Mechanism { first, other });
    }
    let values = comparisons(rows).into_iter().filter(|c| !c.agrees());
    found.extend(values.map(Disagreement::Value));
    found
}

/// A study's outcome, as `thinning converge --json` prints it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Convergence {
    /// the scene's name
    pub scene: String,
    /// one row per grid that ended, coarsest first
    pub rows: Vec<Row>,
    /// every grid ended and the rows break none of the rule's conditions
    pub converged: bool,
}

impl Convergence {
    /// The outcome of `rows` of a study of `grids` grids of the scene `scene`: converged only
    /// when every grid has its row and they break none of the rule's conditions.
    pub fn new(scene: &str, rows: Vec<Row>, grids: usize) -> Self {
        let converged = rows.len() == grids && disagreements(&rows).is_empty();
        Convergence {
            scene: scene.to_string(),
            rows,
            converged,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Whether `coarse` and `fine` agree within `tolerance`.
    fn agree(coarse: Option<f64>, fine: Option<f64>, tolerance: f64) -> bool {
        Comparison {
            key: "e_failure",
            coarse: (1, coarse),
            fine: (2, fine),
            tolerance,
        }
        .agrees()
    }

    /// A row of grid `n` (square) that ran away by localised thinning at `e_failure`, with
    /// `wavelength`.
    fn row(n: usize, e_failure: Option<f64>, wavelength: Option<f64>) -> Row {
        Row {
            n,
            grid: [n, n],
            status: Status::Runaway,
            mechanism: Mechanism::LocalisedThinning,
            e_onset: Some(0.81),
            e_failure,
            wavelength,
            resolved: true,
            points_per_wavelength: Some(8.0),
            steps: 1000,
            wall_seconds: 1.0,
            physical: None,
        }
    }

    #[test]
    fn rows_that_agree_within_the_tolerances_have_converged() {
        // e_failure 0.5% apart, wavelength 9% apart (of the finest grid's values)
        let rows = [row(64, Some(0.8040), Some(0.2725)), row(128, Some(0.8), Some(0.25))];
        assert_eq!(disagreements(&rows), []);
        assert!(Convergence::new("s", rows.to_vec(), 2).converged);
        // at the tolerances exactly (1 / 100 and 10 / 100 are the constants' doubles): agreeing
        assert!(agree(Some(101.0), Some(100.0), FIELD_TOLERANCE));
        assert!(agree(Some(90.0), Some(100.0), WAVELENGTH_TOLERANCE));
        assert!(!agree(Some(101.01), Some(100.0), FIELD_TOLERANCE));
    }

    #[test]
    fn only_the_two_finest_grids_are_compared_in_value() {
        // the coarsest is far off in both; 128 and 256 agree; the rows' order does not matter
        let rows = [
            row(256, Some(0.8001), Some(0.25)),
            row(32, Some(0.9), Some(2.8)),
            row(128, Some(0.8), Some(0.26)),
        ];
        assert_eq!(disagreements(&rows), []);
        let rows = [
            row(32, Some(0.8), Some(0.25)),
            row(64, Some(0.8), Some(0.25)),
            row(128, Some(0.83), Some(0.25)),
        ];
        let found = disagreements(&rows);
        assert_eq!(
            found,
            [Disagreement::Value(Comparison {
                key: "e_failure",
                coarse: (64, Some(0.8)),
                fine: (128, Some(0.83)),
                tolerance: FIELD_TOLERANCE,
            })]
        );
        // |0.8 - 0.83| / 0.83 = 3.61%
        assert_eq!(
            found[0].to_string(),
            "e_failure 0.8000 on grid 64, 0.8300 on grid 128 (3.61% apart): more than 1%"
        );
    }

    #[test]
    fn without_a_failure_the_onsets_are_compared_and_two_nulls_agree() {
        let quiet = |n: usize, e_onset: Option<f64>| Row {
            status: Status::Completed,
            mechanism: Mechanism::None,
            e_onset,
            ..row(n, None, None)
        };
        assert_eq!(disagreements(&[quiet(16, None), quiet(32, None)]), []);
        assert_eq!(disagreements(&[quiet(16, Some(0.700)), quiet(32, Some(0.705))]), []);
        let found = disagreements(&[quiet(16, Some(0.72)), quiet(32, Some(0.70))]);
        assert!(
            matches!(found[..], [Disagreement::Value(Comparison { key: "e_onset", .. })]),
            "{found:?}"
        );
        // a null and a number never agree
        let found = disagreements(&[quiet(16, None), quiet(32, Some(0.7))]);
        assert_eq!(
            found.iter().map(ToString::to_string).collect::<Vec<_>>(),
            ["e_onset null on grid 16, 0.7000 on grid 32: a null and a number"]
        );
        let found = disagreements(&[row(16, Some(0.8), Some(0.25)), row(32, Some(0.8), None)]);
        assert!(
            matches!(found[..], [Disagreement::Value(Comparison { key: "wavelength", .. })]),
            "{found:?}"
        );
    }

    #[test]
    fn another_status_or_mechanism_on_any_grid_is_no_convergence() {
        let mut snapped = row(64, Some(0.8), Some(0.25));
        snapped.mechanism = Mechanism::SnapThrough;
        let found = disagreements(&[
            snapped,
            row(128, Some(0.8), Some(0.25)),
            row(256, Some(0.8), Some(0.25)),
        ]);
        assert_eq!(
            found.iter().map(ToString::to_string).collect::<Vec<_>>(),
            ["mechanism snap-through on grid 64 but localised-thinning on grid 128"]
        );
        let mut completed = row(256, None, Some(0.25));
        (completed.status, completed.mechanism) = (Status::Completed, Mechanism::None);
        let found = disagreements(&[row(128, Some(0.8), Some(0.25)), completed]);
        assert_eq!(
            found.iter().map(ToString::to_string).collect::<Vec<_>>(),
            [
                "status runaway on grid 128 but completed on grid 256",
                "mechanism localised-thinning on grid 128 but none on grid 256",
                "e_failure 0.8000 on grid 128, null on grid 256: a null and a number",
            ]
        );
    }

    #[test]
    fn a_run_without_a_verdict_or_a_grid_missing_is_no_convergence() {
        let failed = |n| Row {
            status: Status::Failed,
            mechanism: Mechanism::None,
            ..row(n, None, None)
        };
        // the same status everywhere, but a failed run is no verdict
        let found = disagreements(&[failed(64), failed(128)]);
        assert_eq!(
            found.iter().map(ToString::to_string).collect::<Vec<_>>(),
            [
                "the run on grid 64 ended failed: no verdict",
                "the run on grid 128 ended failed: no verdict"
            ]
        );
        // rows that agree, one grid short of the study's three
        let rows = vec![row(64, Some(0.8), Some(0.25)), row(128, Some(0.8), Some(0.25))];
        assert_eq!(disagreements(&rows), []);
        assert!(!Convergence::new("s", rows.clone(), 3).converged);
        assert!(Convergence::new("s", rows, 2).converged);
    }

    #[test]
    fn the_relative_difference_is_of_the_finer_value() {
        assert_eq!(relative(1.1, 1.0), 0.10000000000000009);
        assert_eq!(relative(0.0, 0.0), 0.0);
        assert_eq!(relative(1.0, 0.0), f64::INFINITY);
        assert!(!agree(Some(1e-9), Some(0.0), FIELD_TOLERANCE));
    }

    #[test]
    fn grids_keep_the_scenes_aspect_and_refuse_what_cannot() {
        assert_eq!(grid_of([128, 128], 64), Ok([64, 64]));
        assert_eq!(grid_of([192, 128], 96), Ok([96, 64]));
        assert_eq!(grid_of([64, 1], 6), Ok([6, 1]));
        assert_eq!(grid_of([128, 128], 3), Err(ConvergeError::TooCoarse { n: 3 }));
        assert_eq!(
            grid_of([192, 128], 100),
            Err(ConvergeError::NotWhole {
                n: 100,
                nx: 192,
                ny: 128
            })
        );
        // 100 x 128 / 192 = 66.67; 192 / gcd(192, 128) = 3
        assert_eq!(
            grid_of([192, 128], 100).unwrap_err().to_string(),
            "grid 100: 100 x 128 / 192 = 66.66666666666667 points along X2 is not a whole number; give N a multiple of 3"
        );
        assert_eq!(
            grid_of([2, 4], usize::MAX / 2),
            Err(ConvergeError::TooFine { n: usize::MAX / 2 })
        );
    }

    #[test]
    fn a_study_runs_its_grids_coarsest_first_each_once() {
        let scene = Scene::parse(crate::scene::DEFAULT_SCENE, &["grid.n=[16,16]".to_string()]).unwrap();
        let study = Study::new(&scene, &[64, 32, 16]).unwrap();
        assert_eq!(study.grids, [[16, 16], [32, 32], [64, 64]]);
        assert_eq!(study.sweep.len(), 3);
        assert_eq!(study.sweep.sets(2), ["grid.n=[64, 64]"]);
        assert_eq!(Study::new(&scene, &[32, 16, 32]), Err(ConvergeError::Twice { n: 32 }));
        assert_eq!(Study::new(&scene, &[32]), Err(ConvergeError::TooFew { count: 1 }));
        // a grid beyond the memory is named
        let tight = Limit {
            bytes: 1 << 20,
            source: "a test",
        };
        let e = study.problems(tight).unwrap_err();
        assert!(matches!(e, ConvergeError::Scene { n: 16, .. }), "{e}");
    }
}
