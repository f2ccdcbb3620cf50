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
//! Every run is validated ([`Sweep::validate`]) before any starts. A shard `I/N` of the sweep
//! ([`Shard`]) holds the runs whose index is `I` modulo `N`; [`execute`] runs some of the runs,
//! several at once, each in a rayon pool of its own.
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
//! let sweep = file.with_scene(scene.to_string());
//! assert_eq!(sweep.len(), 6);
//! // run 3: the second stretch, the second beta
//! assert_eq!(sweep.sets(3), ["grid.n=[16, 16]", "film.stretch=[1.25, 1.0]", "film.beta=0.001"]);
//! let problems = sweep.validate(thinning::engine::memory::Limit::FALLBACK)?;
//! assert_eq!(problems[3].beta, 1e-3);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod execute;
mod shard;

pub use execute::{execute, threads_per_run};
pub use shard::{Shard, ShardError};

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
    /// more runs than an index can count
    #[error("sweep: the axes make more than {} runs", usize::MAX)]
    TooMany,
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
    /// overrides of every run, dotted key to value (sub-tables are flattened: `[set.grid] n = ...`
    /// is `"grid.n"`)
    #[serde(default)]
    pub set: toml::Table,
    /// the axes, in order (the last varies fastest)
    #[serde(default)]
    pub axis: Vec<Axis>,
}

impl SweepFile {
    /// Parse a sweep file: every axis has values, no key is given twice, the runs can be counted.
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
        file.axis
            .iter()
            .try_fold(1usize, |n, a| n.checked_mul(a.values.len()))
            .ok_or(SweepError::TooMany)?;
        Ok(file)
    }

    /// The sweep of this file with its scene's TOML `scene_text`.
    pub fn with_scene(self, scene_text: String) -> Sweep {
        Sweep {
            scene: self.scene,
            scene_text,
            set: self.set.into_iter().collect(),
            axes: self.axis,
        }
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
}

impl Sweep {
    /// Which part of the sweep makes different runs from `other`'s, if any: `"scene"`, `"[set]"`
    /// or `"axes"`. Scenes are compared as parsed TOML, so that a comment or a layout change in
    /// a scene file (or a built-in scene's) changes nothing; a scene that does not parse is
    /// compared as text.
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

    /// The number of runs: the product of the axes' lengths (1 without axes).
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

    /// Every run's problem, in index order; the first run that is not a valid scene is an error
    /// naming the key at fault: the axis (with its value's index) or the `[set]` key the scene
    /// error names, else the run with all its axis values.
    pub fn validate(&self, memory: Limit) -> Result<Vec<Problem>, SweepError> {
        (0..self.len())
            .map(|run| {
                self.scene(run, memory)
                    .map(|s| s.problem)
                    .map_err(|e| self.blame(run, e))
            })
            .collect()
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
    /// [`SweepFile::parse`] and [`SweepFile::with_scene`] of its `scene_text`, the same sweep.
    pub fn to_toml(&self) -> String {
        let file = SweepFile {
            scene: self.scene.clone(),
            scene_text: Some(self.scene_text.clone()),
            set: self.set.iter().cloned().collect(),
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
