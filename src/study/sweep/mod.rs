//! Parameter sweeps: a scene, overrides common to every run (`[set]`) and axes of values
//! (`[[axis]]`), whose cartesian product is the sweep's runs.
//!
//! ```toml
//! scene = "creasing-spots"        # a built-in scene, or a scene file beside the sweep file
//! [set]
//! "grid.n" = [64, 64]
//! [[axis]]
//! key = "film.stretch"
//! values = [[1.0, 1.0], [1.25, 1.0], [1.5, 1.0]]
//! [[axis]]
//! key = "film.beta"
//! values = [2e-4, 1e-3]
//! ```
//!
//! Every key and value is a `--set KEY=VALUE` of `thinning run`, the value written as TOML
//! ([`Scene::parse`] applies them). The runs are numbered from 0 in axis order, the last axis
//! fastest: run `i` takes value `d_k` of axis `k`, where `i = sum_k d_k prod_{j > k} len_j`.
//! The runs are counted before anything is made of them, and a sweep of more than `max_runs`
//! runs ([`DEFAULT_MAX_RUNS`] unless the sweep file or the caller says otherwise) is refused
//! ([`SweepFile::with_scene`]). Every run is validated ([`Sweep::validate`]) before any starts,
//! one scene at a time (none is kept). A shard `I/N` of the sweep ([`Shard`]) holds the runs
//! whose index is `I` modulo `N`; [`execute`] runs some of the runs, several at once, each in a
//! rayon pool of its own, making each run's problem ([`Sweep::problem`]) as it starts.
//!
//! The scene is resolved by the caller (a built-in scene or a file) and kept inline in
//! `scene_text`: [`Sweep::to_toml`] writes the sweep with its scene, a sweep file that needs
//! nothing beside it.
//!
//! # Example
//!
//! ```
//! use thinning::scene::built_in;
//! use thinning::study::sweep::SweepFile;
//!
//! let text = r#"
//! scene = "creasing-spots"
//! [set]
//! "grid.n" = [16, 16]
//! [[axis]]
//! key = "film.stretch"
//! values = [[1.0, 1.0], [1.25, 1.0], [1.5, 1.0]]
//! [[axis]]
//! key = "film.beta"
//! values = [2e-4, 1e-3]
//! "#;
//! let file = SweepFile::parse(text)?;
//! let scene = built_in(&file.scene).expect("a built-in scene");
//! let sweep = file.with_scene(scene.to_string(), None)?;
//! assert_eq!(sweep.len(), 6);
//! // run 3: the second stretch, the second beta
//! assert_eq!(sweep.sets(3), ["grid.n=[16, 16]", "film.stretch=[1.25, 1.0]", "film.beta=0.001"]);
//! let memory = thinning::engine::memory::Limit::FALLBACK;
//! sweep.validate(memory)?;
//! assert_eq!(sweep.problem(3, memory)?.beta, 1e-3);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod execute;
mod shard;

pub use execute::{cores, execute, threads_per_run, BadCores};
pub use shard::{Shard, ShardError};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::engine::memory::Limit;
use crate::io::toml::{parse as parse_toml, TomlError};
use crate::run::Problem;
use crate::scene::{Scene, SceneError};

/// A bad sweep file, or a run of it that is not a valid scene.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SweepError {
    /// TOML syntax, an unknown key or a wrong type, located (line, column, the line with a caret;
    /// the file, once named by [`SweepError::in_file`])
    #[error("sweep: {0}")]
    Parse(Box<TomlError>),
    /// an axis without values
    #[error("sweep axis {key}: values is empty; give at least one value")]
    EmptyAxis {
        /// the axis's key
        key: String,
    },
    /// a key given twice, by two axes or by an axis and `[set]`
    #[error("sweep key {key} is given twice ({first} and {second}); give each key once")]
    Duplicate {
        /// the key
        key: String,
        /// where it was first given (`[set]`, `axis 0`)
        first: String,
        /// where again
        second: String,
    },
    /// more runs than the limit, or than an index can count
    #[error(
        "sweep: the axes ({axes}) make {} runs, more than the limit of {limit} ({by}); \
         raise it with max_runs = N in the sweep file or --max-runs N",
        runs.map_or(format!("more than {}", usize::MAX), |n| n.to_string())
    )]
    TooMany {
        /// each axis's key and number of values, `film.beta 1000 x film.kappa 1000`
        axes: String,
        /// the number of runs, `None` past [`usize::MAX`]
        runs: Option<usize>,
        /// the largest number of runs allowed
        limit: usize,
        /// where the limit comes from
        by: MaxRuns,
    },
    /// a value of an axis that makes a run invalid
    #[error("sweep axis {key}, value {index} ({value}) in run {run}: {source}")]
    AxisValue {
        /// the axis's key
        key: String,
        /// the value's index in the axis (from 0)
        index: usize,
        /// the value, as TOML
        value: String,
        /// the first run it fails in
        run: usize,
        /// what the scene said
        source: SceneError,
    },
    /// a value of `[set]` that makes the runs invalid
    #[error("sweep [set] {key} = {value}: {source}")]
    SetValue {
        /// the key
        key: String,
        /// the value, as TOML
        value: String,
        /// what the scene said
        source: SceneError,
    },
    /// a run that is invalid for a reason no single key of the sweep is named for (the scene
    /// itself, or a combination)
    #[error("sweep run {run} ({overrides}): {source}")]
    Run {
        /// the run's index
        run: usize,
        /// its axis values, `KEY[INDEX] = VALUE, ...`
        overrides: String,
        /// what the scene said
        source: SceneError,
    },
}

/// Where a sweep's limit on its number of runs comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MaxRuns {
    /// [`DEFAULT_MAX_RUNS`]
    Default,
    /// the sweep file's `max_runs`
    File,
    /// the caller's (`--max-runs`)
    Caller,
}

impl std::fmt::Display for MaxRuns {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            MaxRuns::Default => "the default",
            MaxRuns::File => "max_runs in the sweep file",
            MaxRuns::Caller => "--max-runs",
        })
    }
}

/// The most runs a sweep may have unless its file (`max_runs`) or its caller says otherwise:
/// at about 0.1 ms to validate a run, 10 s to check them all, and as many files in `runs/`.
pub const DEFAULT_MAX_RUNS: usize = 100_000;

impl SweepError {
    /// The error, the sweep's text being the file `path`: a TOML error then names it.
    pub fn in_file(self, path: &std::path::Path) -> Self {
        match self {
            SweepError::Parse(e) => SweepError::Parse(Box::new(e.in_file(path))),
            other => other,
        }
    }
}

/// One axis: a scene key and the values it takes, in order.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Axis {
    /// the dotted scene key, as `--set` takes it (`film.stretch`)
    pub key: String,
    /// its values, TOML
    pub values: Vec<toml::Value>,
}

/// A sweep file as written, checked but with its scene not yet resolved.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    /// a built-in scene's name, or a scene file's path relative to the sweep file
    pub scene: String,
    /// the scene's TOML, inline (as [`Sweep::to_toml`] writes it); when given, `scene` is only
    /// its name
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scene_text: Option<String>,
    /// the most runs the sweep may have (default [`DEFAULT_MAX_RUNS`]); it changes no run
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_runs: Option<usize>,
    /// overrides of every run, dotted key to value (sub-tables are flattened: `[set.grid] n = ...`
    /// is `"grid.n"`)
    #[serde(default)]
    pub set: toml::Table,
    /// the axes, in order (the last varies fastest)
    #[serde(default)]
    pub axis: Vec<Axis>,
}

impl SweepFile {
    /// Parse a sweep file: every axis has values, no key is given twice.
    pub fn parse(text: &str) -> Result<Self, SweepError> {
        let mut file: SweepFile = parse_toml(text).map_err(|e| SweepError::Parse(Box::new(e)))?;
        file.set = flatten(std::mem::take(&mut file.set));
        let mut seen: Vec<(&str, String)> = file.set.keys().map(|k| (k.as_str(), "[set]".to_string())).collect();
        for (k, axis) in file.axis.iter().enumerate() {
            if axis.values.is_empty() {
                return Err(SweepError::EmptyAxis { key: axis.key.clone() });
            }
            if let Some((_, first)) = seen.iter().find(|(key, _)| *key == axis.key) {
                return Err(SweepError::Duplicate {
                    key: axis.key.clone(),
                    first: first.clone(),
                    second: format!("axis {k}"),
                });
            }
            seen.push((&axis.key, format!("axis {k}")));
        }
        Ok(file)
    }

    /// The sweep of this file with its scene's TOML `scene_text`, its runs counted (without
    /// making them): more than `max_runs` (the caller's, else the file's, else
    /// [`DEFAULT_MAX_RUNS`]) is an error naming the axes and the count. The sweep keeps the
    /// caller's or the file's `max_runs`.
    pub fn with_scene(self, scene_text: String, max_runs: Option<usize>) -> Result<Sweep, SweepError> {
        let (limit, by) = match (max_runs, self.max_runs) {
            (Some(n), _) => (n, MaxRuns::Caller),
            (None, Some(n)) => (n, MaxRuns::File),
            (None, None) => (DEFAULT_MAX_RUNS, MaxRuns::Default),
        };
        let runs = self.axis.iter().try_fold(1usize, |n, a| n.checked_mul(a.values.len()));
        if runs.is_none_or(|n| n > limit) {
            let axes = self.axis.iter().map(|a| format!("{} {}", a.key, a.values.len()));
            return Err(SweepError::TooMany {
                axes: axes.collect::<Vec<_>>().join(" x "),
                runs,
                limit,
                by,
            });
        }
        Ok(Sweep {
            scene: self.scene,
            scene_text,
            set: self.set.into_iter().collect(),
            axes: self.axis,
            max_runs: max_runs.or(self.max_runs),
        })
    }
}

/// `table` with its sub-tables' keys joined to their parents' by dots.
fn flatten(table: toml::Table) -> toml::Table {
    let mut flat = toml::Table::new();
    for (key, value) in table {
        match value {
            toml::Value::Table(sub) => {
                for (k, v) in flatten(sub) {
                    flat.insert(format!("{key}.{k}"), v);
                }
            }
            v => {
                flat.insert(key, v);
            }
        }
    }
    flat
}

/// A sweep with its scene: what runs, and how each is made.
#[derive(Clone, Debug, PartialEq)]
pub struct Sweep {
    /// the scene's name as the sweep file gives it
    pub scene: String,
    /// the scene's TOML
    pub scene_text: String,
    /// overrides of every run, in key order
    pub set: Vec<(String, toml::Value)>,
    /// the axes, in order
    pub axes: Vec<Axis>,
    /// the limit on the number of runs the sweep was made within, where not the default
    pub max_runs: Option<usize>,
}

impl Sweep {
    /// Which part of the sweep makes different runs from `other`'s, if any: `"scene"`, `"[set]"`
    /// or `"axes"`. Scenes are compared as parsed TOML, so that a comment or a layout change in
    /// a scene file (or a built-in scene's) changes nothing; a scene that does not parse is
    /// compared as text. `max_runs` changes no run and is not compared.
    pub fn differs_from(&self, other: &Sweep) -> Option<&'static str> {
        let table = |text: &str| text.parse::<toml::Table>().ok();
        let same_scene = match (table(&self.scene_text), table(&other.scene_text)) {
            (Some(a), Some(b)) => a == b,
            _ => self.scene_text == other.scene_text,
        };
        if self.scene != other.scene || !same_scene {
            Some("scene")
        } else if self.set != other.set {
            Some("[set]")
        } else if self.axes != other.axes {
            Some("axes")
        } else {
            None
        }
    }

    /// The number of runs: the product of the axes' lengths (1 without axes), within
    /// `usize` and the sweep's limit ([`SweepFile::with_scene`] counted them).
    pub fn len(&self) -> usize {
        self.axes.iter().map(|a| a.values.len()).product()
    }

    /// Whether the sweep has no runs (never, once parsed: every axis has a value).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The index of each axis's value in run `run` (`run < len()`).
    pub fn digits(&self, run: usize) -> Vec<usize> {
        let mut rest = run;
        let mut digits: Vec<usize> = self
            .axes
            .iter()
            .rev()
            .map(|a| {
                let d = rest % a.values.len();
                rest /= a.values.len();
                d
            })
            .collect();
        digits.reverse();
        digits
    }

    /// The axes' values of run `run`: (key, value), in axis order.
    pub fn overrides(&self, run: usize) -> Vec<(&str, &toml::Value)> {
        self.axes
            .iter()
            .zip(self.digits(run))
            .map(|(a, d)| (a.key.as_str(), &a.values[d]))
            .collect()
    }

    /// The `--set KEY=VALUE` overrides of run `run`: `[set]`, then the axes' values.
    pub fn sets(&self, run: usize) -> Vec<String> {
        let set = self.set.iter().map(|(k, v)| (k.as_str(), v));
        set.chain(self.overrides(run))
            .map(|(k, v)| format!("{k}={}", toml_text(v)))
            .collect()
    }

    /// The scene of run `run`, for a machine with `memory` available.
    pub fn scene(&self, run: usize, memory: Limit) -> Result<Scene, SceneError> {
        Scene::parse_within(&self.scene_text, &self.sets(run), memory)
    }

    /// The problem of run `run`; a run that is not a valid scene is an error naming the key at
    /// fault: the axis (with its value's index) or the `[set]` key the scene error names, else
    /// the run with all its axis values.
    pub fn problem(&self, run: usize, memory: Limit) -> Result<Problem, SweepError> {
        self.scene(run, memory)
            .map(|s| s.problem)
            .map_err(|e| self.blame(run, e))
    }

    /// Check every run's problem ([`Sweep::problem`]), on the current rayon pool, each dropped
    /// once made; the error of the first run in index order that is not valid.
    pub fn validate(&self, memory: Limit) -> Result<(), SweepError> {
        match (0..self.len())
            .into_par_iter()
            .find_map_first(|run| self.problem(run, memory).err())
        {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }

    /// The error of run `run` that failed with `source`, naming the key of the sweep it is about.
    fn blame(&self, run: usize, source: SceneError) -> SweepError {
        let at = scene_key(&source);
        let digits = self.digits(run);
        let axis = unique(self.axes.iter().enumerate(), |(_, a)| about(&at, &a.key));
        if let Some((k, a)) = axis {
            return SweepError::AxisValue {
                key: a.key.clone(),
                index: digits[k],
                value: toml_text(&a.values[digits[k]]),
                run,
                source,
            };
        }
        if let Some((key, value)) = unique(self.set.iter(), |(k, _)| about(&at, k)) {
            return SweepError::SetValue {
                key: key.clone(),
                value: toml_text(value),
                source,
            };
        }
        let overrides = self
            .axes
            .iter()
            .zip(&digits)
            .map(|(a, &d)| format!("{}[{d}] = {}", a.key, toml_text(&a.values[d])))
            .collect::<Vec<_>>()
            .join(", ");
        SweepError::Run { run, overrides, source }
    }

    /// The sweep as a sweep file with its scene inline (`scene_text`): parsed back with
    /// [`SweepFile::parse`] and [`SweepFile::with_scene`] of its `scene_text` (and no
    /// `max_runs` of the caller's), the same sweep.
    pub fn to_toml(&self) -> String {
        let file = SweepFile {
            scene: self.scene.clone(),
            scene_text: Some(self.scene_text.clone()),
            set: self.set.iter().cloned().collect(),
            max_runs: self.max_runs,
            axis: self.axes.clone(),
        };
        toml::to_string(&file).expect("a sweep of TOML values is TOML")
    }
}

/// `value` as TOML text, as `--set` and the results' columns take it: `[1.25, 1.0]`, `0.001`.
pub fn toml_text(value: &toml::Value) -> String {
    value.to_string()
}

/// The dotted scene key a scene error is about: the key of a bad value, or the key path of a
/// parse error (`film.betta`, `voltage.points[1]`) without its list indices; none for a TOML
/// syntax error or a malformed `--set`.
fn scene_key(e: &SceneError) -> Option<String> {
    match e {
        SceneError::Invalid { key, .. } => Some(key.clone()),
        SceneError::Parse(e) => (!e.key.is_empty()).then(|| match e.key.split_once('[') {
            Some((key, _)) => key.to_string(),
            None => e.key.clone(),
        }),
        SceneError::MalformedSet(set) => set.split_once('=').map(|(k, _)| k.trim().to_string()),
    }
}

/// Whether an error about scene key `at` is about the sweep key `key`: the same key, or one
/// of them a section of the other.
fn about(at: &Option<String>, key: &str) -> bool {
    at.as_deref().is_some_and(|at| {
        at == key || key.strip_prefix(at).is_some_and(|r| r.starts_with('.')) || {
            at.strip_prefix(key).is_some_and(|r| r.starts_with('.'))
        }
    })
}

/// The item of `items` that `pred` holds for, if it holds for exactly one.
fn unique<T: Copy>(items: impl Iterator<Item = T>, pred: impl Fn(&T) -> bool) -> Option<T> {
    let mut found = items.filter(|t| pred(t));
    let first = found.next()?;
    found.next().is_none().then_some(first)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sweep file of `axes` axes of `values` values each, with `extra` lines first.
    fn file(extra: &str, axes: usize, values: usize) -> SweepFile {
        let list: Vec<String> = (0..values).map(|v| v.to_string()).collect();
        let axis = |k: usize| format!("[[axis]]\nkey = \"a.k{k}\"\nvalues = [{}]\n", list.join(", "));
        let axes: String = (0..axes).map(axis).collect();
        SweepFile::parse(&format!("scene = \"s\"\n{extra}\n{axes}")).unwrap()
    }

    fn too_many(e: SweepError) -> (Option<usize>, usize, MaxRuns) {
        match e {
            SweepError::TooMany { runs, limit, by, .. } => (runs, limit, by),
            e => panic!("{e}"),
        }
    }

    #[test]
    fn the_runs_are_counted_within_the_callers_limit_else_the_files_else_the_default() {
        let e = file("", 3, 1000).with_scene(String::new(), None).unwrap_err();
        assert!(
            e.to_string()
                .contains("(a.k0 1000 x a.k1 1000 x a.k2 1000) make 1000000000 runs"),
            "{e}"
        );
        assert_eq!(too_many(e), (Some(1_000_000_000), DEFAULT_MAX_RUNS, MaxRuns::Default));
        let e = file("", 7, 1000)
            .with_scene(String::new(), Some(usize::MAX))
            .unwrap_err();
        assert_eq!(too_many(e), (None, usize::MAX, MaxRuns::Caller));
        let e = file("max_runs = 5", 2, 3).with_scene(String::new(), None).unwrap_err();
        assert_eq!(too_many(e), (Some(9), 5, MaxRuns::File));
        let e = file("max_runs = 10", 2, 3)
            .with_scene(String::new(), Some(8))
            .unwrap_err();
        assert_eq!(too_many(e), (Some(9), 8, MaxRuns::Caller));
        // within: the sweep keeps the limit, which its TOML carries and no comparison reads
        let sweep = file("max_runs = 5", 2, 3).with_scene(String::new(), Some(9)).unwrap();
        assert_eq!((sweep.len(), sweep.max_runs), (9, Some(9)));
        let back = SweepFile::parse(&sweep.to_toml()).unwrap();
        assert_eq!(back.max_runs, Some(9));
        let unlimited = file("", 2, 3).with_scene(String::new(), None).unwrap();
        assert_eq!(unlimited.max_runs, None);
        assert_eq!(unlimited.differs_from(&sweep), None);
    }
}
