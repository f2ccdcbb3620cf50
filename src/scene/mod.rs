//! Scene files (TOML) parsed and validated once into a [`Problem`].
//!
//! Every unknown key, wrong type or out-of-range value is a [`SceneError`] naming the key and
//! the allowed range. `--set section.key=value` overrides are applied to the TOML tree before
//! validation, so they are checked exactly like the file.

use std::path::{Path, PathBuf};

use serde::Deserialize;
use thiserror::Error;

use crate::engine::fft::{names, KernelInfo, Strategy, StrategyError};
use crate::engine::memory::{estimate, Limit};
use crate::engine::{
    default_for, lookup_for, takes_noise, Buffers, Grid, GridError, SchemeError, SchemeInfo, StepSize,
};
use crate::io::toml::{parse as parse_toml, TomlError};
use crate::io::units::Dimension;
use crate::model::{Closure, Film, Material};
use crate::number::Num;
use crate::protocol::Voltage;
use crate::run::{Fluctuations, Initial, Problem, DEFAULT_MAX_STEPS};

mod entries;
mod initial_state;
mod units;
use entries::{Exactly, Mode};
use units::{Convert, Dimensional, UnitsSection};

/// A scene of `scenarios/`, embedded in the binary.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BuiltIn {
    /// its name, the file name without `.toml`
    pub name: &'static str,
    /// what it shows, in one line (`thinning scenes`)
    pub description: &'static str,
    /// the TOML text of `scenarios/NAME.toml`
    pub text: &'static str,
}

/// The scenes of `scenarios/`, embedded so that a command can name one from any directory; the
/// first is the default.
pub const BUILT_IN: [BuiltIn; 9] = [
    BuiltIn {
        name: "creasing-spots",
        description: "constrained film ramped through E_c with thermal fluctuations: runaway, localised thinning within 3% of E_c, circular spots, resolved",
        text: include_str!("../../scenarios/creasing-spots.toml"),
    },
    BuiltIn {
        name: "creasing-stripes",
        description: "constrained film pre-stretched along X1 (lambda1 = 1.5): runaway, localised thinning within 3% of E_c, stripes whose crests run along X1, resolved",
        text: include_str!("../../scenarios/creasing-stripes.toml"),
    },
    BuiltIn {
        name: "creasing-below",
        description: "constrained film held at 0.95 E_c: completed, no failure, a seeded mode of wavelength 8 decays at the linear-theory rate",
        text: include_str!("../../scenarios/creasing-below.toml"),
    },
    BuiltIn {
        name: "creasing-no-minimiser",
        description: "constrained film without regularisation (beta = 0) at 1.05 E_c: runaway, localised thinning at the grid scale, not resolved",
        text: include_str!("../../scenarios/creasing-no-minimiser.toml"),
    },
    BuiltIn {
        name: "pullin-snap",
        description:
            "free neo-Hookean film (beta = 1e-6), no fluctuations: snap-through at the fold, the first output past E_h = 0.6874, then runaway; resolved",
        text: include_str!("../../scenarios/pullin-snap.toml"),
    },
    BuiltIn {
        name: "pullin-thermal",
        description:
            "pullin-snap's film with thermal fluctuations: runaway, localised thinning between E_c = 0.6799 and E_h = 0.6874, before the fold; resolved",
        text: include_str!("../../scenarios/pullin-thermal.toml"),
    },
    BuiltIn {
        name: "pullin-deadload",
        description:
            "free WLC-Gent film under dead load s = 2, no Hessian peak: localised thinning within 3% of E_c = 0.2127, stripes whose crests run along X2, completed at the lock; resolved",
        text: include_str!("../../scenarios/pullin-deadload.toml"),
    },
    BuiltIn {
        name: "vhb-creasing",
        description:
            "1 mm VHB-like film in physical units (mu = 40 kPa, eps_r = 4.7) on a rigid substrate, 300 K, ramped at 0.1 kV/s from 20 kV: runaway, localised thinning within 3% of V_c = 24.87 kV, circular spots, resolved",
        text: include_str!("../../scenarios/vhb-creasing.toml"),
    },
    BuiltIn {
        name: "vhb-deadload",
        description:
            "vhb-creasing's film free under an equibiaxial dead load of 80 kPa, no Hessian peak: localised thinning within 3% of V_c = 6.605 kV, stripes whose crests run along X2, completed at the lock; resolved",
        text: include_str!("../../scenarios/vhb-deadload.toml"),
    },
];

/// The default scene (creasing-spots).
pub const DEFAULT_SCENE: &str = BUILT_IN[0].text;

/// The text of the built-in scene `name` (with or without `.toml`).
pub fn built_in(name: &str) -> Option<&'static str> {
    let name = name.strip_suffix(".toml").unwrap_or(name);
    BUILT_IN.iter().find(|s| s.name == name).map(|s| s.text)
}

/// A bad scene.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SceneError {
    /// TOML syntax, an unknown key or a wrong type (naming the key), located where the scene's
    /// text has it (line, column, the line with a caret; the file, once named by
    /// [`SceneError::in_file`])
    #[error("scene: {0}")]
    Parse(Box<TomlError>),
    /// a value out of range
    #[error("scene key {key}: {message}")]
    Invalid {
        /// dotted key, e.g. "grid.n"
        key: String,
        /// what is wrong and what is allowed
        message: String,
    },
    /// a malformed --set
    #[error("--set '{0}': expected section.key=value")]
    MalformedSet(String),
}

impl SceneError {
    /// The error, the scene's text being the file `path`: a syntax error then names it.
    pub fn in_file(self, path: &Path) -> Self {
        match self {
            SceneError::Parse(e) => SceneError::Parse(Box::new(e.in_file(path))),
            other => other,
        }
    }
}

fn invalid(key: &str, message: impl Into<String>) -> SceneError {
    SceneError::Invalid {
        key: key.to_string(),
        message: message.into(),
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneFile {
    name: String,
    film: FilmSection,
    grid: GridSection,
    #[serde(default)]
    initial: InitialSection,
    voltage: VoltageSection,
    time: TimeSection,
    #[serde(default)]
    output: OutputSection,
    #[serde(default)]
    fluctuations: FluctuationsSection,
    #[serde(default)]
    units: UnitsSection,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FilmSection {
    kind: String,
    material: String,
    stretch: Option<Exactly<f64, 2>>,
    kappa: Option<f64>,
    closure: Option<String>,
    /// nominal stress over mu, or a stress with a unit
    dead_load: Option<Dimensional>,
    lambda1: Option<f64>,
    beta: Option<f64>,
    /// the dielectric strength (a true field), in the units of E or with a unit
    breakdown_field: Option<Dimensional>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct GridSection {
    n: Exactly<i64, 2>,
    length: Exactly<Dimensional, 2>,
    /// transform strategy (`transposed`, `strided`, `packed`, with `/bBLOCK`, `/serial`); default: fastest
    fft: Option<String>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct InitialSection {
    noise: Option<f64>,
    seed: Option<u64>,
    modes: Option<Vec<Mode>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct VoltageSection {
    points: Vec<Exactly<Dimensional, 2>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct TimeSection {
    scheme: Option<String>,
    dt: Option<Dimensional>,
    tolerance: Option<f64>,
    /// first trial step of adaptive runs
    dt_initial: Option<Dimensional>,
    t_end: Dimensional,
    runaway_lambda3: Option<f64>,
    /// attempts (accepted + rejected steps) allowed; also bounds the fixed-step and output counts
    max_steps: Option<i64>,
}

/// `[fluctuations]`: thermal noise of the flow ([`crate::engine::noise`]).
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct FluctuationsSection {
    /// T >= 0 (default 0: no noise)
    temperature: Option<Dimensional>,
    /// default: initial.seed + 1
    seed: Option<u64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct OutputSection {
    every: Option<Dimensional>,
    summary: Option<PathBuf>,
    mcap: Option<PathBuf>,
}

/// A validated scene: the problem and where its outputs go.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// the problem
    pub problem: Problem,
    /// output.summary
    pub summary: Option<PathBuf>,
    /// output.mcap
    pub mcap: Option<PathBuf>,
    /// the scene as TOML, overrides applied (for recordings to reproduce themselves)
    pub source: String,
}

/// Apply `section.key=value` overrides to a TOML tree; values are TOML (`[64,64]`, `1e-3`,
/// `"sbdf2"`), bare words are taken as strings; a value that opens an array, a table or a string
/// and is not TOML is refused, naming the `--set` value and where it fails.
fn apply_set(tree: &mut toml::Table, set: &str) -> Result<(), SceneError> {
    let (path, value) = set
        .split_once('=')
        .ok_or_else(|| SceneError::MalformedSet(set.to_string()))?;
    let keys: Vec<&str> = path.trim().split('.').collect();
    if keys.iter().any(|k| k.is_empty()) {
        return Err(SceneError::MalformedSet(set.to_string()));
    }
    let value = value.trim();
    const PREFIX: &str = "v = ";
    let parsed = match parse_toml::<toml::Table>(&format!("{PREFIX}{value}")) {
        Ok(mut t) => t.remove("v").unwrap_or_else(|| toml::Value::String(value.to_string())),
        Err(e) if value.starts_with(['[', '{', '"', '\'']) => {
            let at = e.at.map_or(String::new(), |at| {
                format!(" at its character {}", at.column.saturating_sub(PREFIX.len()))
            });
            return Err(invalid(
                path.trim(),
                format!("--set value '{value}' is not TOML{at}: {}", e.message),
            ));
        }
        Err(_) => toml::Value::String(value.to_string()),
    };
    let mut table = tree;
    for k in &keys[..keys.len() - 1] {
        table = table
            .entry(k.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            .as_table_mut()
            .ok_or_else(|| invalid(path, format!("{k} is not a section")))?;
    }
    table.insert(keys[keys.len() - 1].to_string(), parsed);
    Ok(())
}

fn positive(key: &str, v: f64) -> Result<f64, SceneError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(invalid(key, format!("must be finite and > 0 (got {})", Num(v))))
    }
}

/// Why `t_end / step` `what` (rounded up) are more than `max_steps`, if they are.
pub fn too_many(what: &str, t_end: f64, step: f64, max_steps: u64) -> Option<String> {
    let count = (t_end / step).ceil();
    (count > max_steps as f64).then(|| {
        format!(
            "{} makes t_end / {} = {} {what}, more than time.max_steps = {max_steps}",
            Num(step),
            Num(step),
            Num(count)
        )
    })
}

/// [`too_many`] refused naming `key`.
fn within(key: &str, what: &str, t_end: f64, step: f64, max_steps: u64) -> Result<(), SceneError> {
    too_many(what, t_end, step, max_steps).map_or(Ok(()), |why| Err(invalid(key, why)))
}

/// Smallest `time.tolerance`: the embedded estimate is the RMS difference of two solutions of
/// lambda3 ~ 1, each carrying the round-off of its transforms (~1e-16 per operation, ~1e-14 over
/// the transforms of a step on large grids); below 1e-12 it measures that round-off, not the
/// error, and the step size only shrinks.
pub const MIN_TOLERANCE: f64 = 1e-12;

/// Smallest grid spacing, in film thicknesses: the model is a long-wave theory of the film, and
/// at this spacing k^2 ~ 1e13 already; below it the explicit terms S + 2 A k^2 dwarf the O(1)
/// physics by more than the digits of a double, and at 1e-300 the wavenumbers overflow.
pub const MIN_SPACING: f64 = 1e-6;

fn not_for(kind: &str, key: &str, given: bool) -> Result<(), SceneError> {
    if given {
        Err(invalid(key, format!("does not apply to a {kind} film; leave it out")))
    } else {
        Ok(())
    }
}

impl Scene {
    /// Parse and validate `text` with `--set` overrides, for a machine with
    /// [`Limit::FALLBACK`] available (see [`Scene::parse_within`]).
    pub fn parse(text: &str, sets: &[String]) -> Result<Self, SceneError> {
        Self::parse_within(text, sets, Limit::FALLBACK)
    }

    /// Parse and validate `text` with `--set` overrides; `grid.n` is refused when a recorded run
    /// of the scene is estimated ([`crate::engine::memory::estimate`]) to need more than `memory`,
    /// which is checked before the grid is made.
    pub fn parse_within(text: &str, sets: &[String], memory: Limit) -> Result<Self, SceneError> {
        let mut tree: toml::Table = parse_toml(text).map_err(|e| SceneError::Parse(Box::new(e)))?;
        for s in sets {
            apply_set(&mut tree, s)?;
        }
        let source =
            toml::to_string(&tree).map_err(|e| SceneError::Parse(Box::new(TomlError::unlocated(e.to_string()))))?;
        let file: SceneFile =
            parse_toml(&source).map_err(|e| SceneError::Parse(Box::new(units::hint(located_in(text, e)))))?;
        let problem = file.validate(memory)?;
        Ok(Scene {
            problem,
            summary: file.output.summary,
            mcap: file.output.mcap,
            source,
        })
    }
}

/// `e`, an error of the scene's tree (the text with the `--set` overrides), where `text` has it
/// too; unlocated where it has not (the error is a `--set`'s) or has another first.
fn located_in(text: &str, e: TomlError) -> TomlError {
    match parse_toml::<SceneFile>(text) {
        Err(there) if there.key == e.key && there.message == e.message => there,
        _ => TomlError { at: None, ..e },
    }
}

impl SceneFile {
    /// The problem, one validator per section; the grid after the time section, whose scheme
    /// the memory estimate needs. An error about a value written with a unit quotes it.
    fn validate(&self, memory: Limit) -> Result<Problem, SceneError> {
        let convert = Convert::new(self.units.validate()?);
        self.problem(&convert, memory).map_err(|e| convert.as_written(e))
    }

    /// [`SceneFile::validate`], the values with units converted by `convert`.
    fn problem(&self, convert: &Convert, memory: Limit) -> Result<Problem, SceneError> {
        let (film, beta) = self.film.validate(convert)?;
        let breakdown_field = convert
            .option("film.breakdown_field", &self.film.breakdown_field, Dimension::Field)?
            .map(|e| positive("film.breakdown_field", e))
            .transpose()?;
        let time = self.time.validate(convert)?;
        let initial = self.initial.validate()?;
        let fluctuations = self.fluctuations.validate(convert, &time, initial.seed)?;
        let noise = fluctuations.temperature > 0.0;
        let (grid, fft) = self.grid.validate(convert, &time.scheme.buffers, noise, memory)?;
        let voltage = self.voltage.validate(convert)?;
        let every = convert.option("output.every", &self.output.every, Dimension::Time)?;
        let every = positive("output.every", every.unwrap_or(time.t_end / 100.0))?;
        within("output.every", "outputs", time.t_end, every, time.max_steps)?;
        // the stiffest term of the operator, 2 beta |k|^4 at the corner of the grid, is a number
        let [dx, dy] = grid.spacing();
        let k2_max = (std::f64::consts::PI / dx).powi(2) + (std::f64::consts::PI / dy).powi(2);
        let stiffest = 2.0 * beta * k2_max * k2_max;
        if !stiffest.is_finite() {
            return Err(invalid(
                "film.beta",
                format!(
                    "2 beta |k|^4 = {} at the grid's largest wavenumber: beta = {} is too large",
                    Num(stiffest),
                    Num(beta)
                ),
            ));
        }
        let problem = Problem {
            name: self.name.clone(),
            film,
            beta,
            grid,
            fft,
            initial,
            fluctuations,
            voltage,
            scheme: time.scheme,
            step: time.step,
            t_end: time.t_end,
            runaway_lambda3: time.runaway_lambda3,
            breakdown_field,
            every,
            max_steps: time.max_steps,
            units: convert.units(),
        };
        // the one check across sections: the initial state against the model
        initial_state::check(&problem)?;
        Ok(problem)
    }
}

impl FilmSection {
    /// The film and beta.
    fn validate(&self, convert: &Convert) -> Result<(Film, f64), SceneError> {
        let material: Material = self
            .material
            .parse()
            .map_err(|e| invalid("film.material", format!("{e}")))?;
        let film = match self.kind.as_str() {
            "constrained" => self.constrained(material)?,
            "unconstrained" => self.unconstrained(material, convert)?,
            other => {
                return Err(invalid(
                    "film.kind",
                    format!("'{other}' is not allowed: constrained or unconstrained"),
                ))
            }
        };
        let beta = self.beta.unwrap_or(0.0);
        if !(beta.is_finite() && beta >= 0.0) {
            return Err(invalid(
                "film.beta",
                format!("must be finite and >= 0 (got {})", Num(beta)),
            ));
        }
        Ok((film, beta))
    }

    fn constrained(&self, material: Material) -> Result<Film, SceneError> {
        not_for("constrained", "film.closure", self.closure.is_some())?;
        not_for("constrained", "film.dead_load", self.dead_load.is_some())?;
        not_for("constrained", "film.lambda1", self.lambda1.is_some())?;
        let Exactly([l1, l2]) = self
            .stretch
            .ok_or_else(|| invalid("film.stretch", "required for a constrained film"))?;
        let l1 = positive("film.stretch", l1)?;
        let l2 = positive("film.stretch", l2)?;
        let kappa = positive("film.kappa", self.kappa.unwrap_or(1000.0))?;
        Film::constrained(material, l1, l2, kappa).map_err(|e| invalid("film", e.to_string()))
    }

    fn unconstrained(&self, material: Material, convert: &Convert) -> Result<Film, SceneError> {
        not_for("unconstrained", "film.stretch", self.stretch.is_some())?;
        not_for("unconstrained", "film.kappa", self.kappa.is_some())?;
        let load = convert
            .option("film.dead_load", &self.dead_load, Dimension::Stress)?
            .unwrap_or(0.0);
        if !load.is_finite() {
            return Err(invalid("film.dead_load", format!("must be finite (got {})", Num(load))));
        }
        let closure = match self.closure.as_deref() {
            Some("equibiaxial") | None => {
                not_for("equibiaxial", "film.lambda1", self.lambda1.is_some())?;
                Closure::Equibiaxial { dead_load: load }
            }
            Some("fixed-lambda1") => Closure::FixedLambda1 {
                lambda1: positive(
                    "film.lambda1",
                    self.lambda1
                        .ok_or_else(|| invalid("film.lambda1", "required for closure fixed-lambda1"))?,
                )?,
                traction: load,
            },
            Some(other) => {
                return Err(invalid(
                    "film.closure",
                    format!("'{other}' is not allowed: equibiaxial or fixed-lambda1"),
                ))
            }
        };
        Film::unconstrained(material, closure).map_err(|e| invalid("film", e.to_string()))
    }
}

impl GridSection {
    /// The grid and the transform strategy it forces, if any. A run of `n` points with a scheme
    /// holding `buffers`, recorded, with thermal `noise` or without, must fit in `memory`: checked
    /// before the grid is made.
    fn validate(
        &self,
        convert: &Convert,
        buffers: &Buffers,
        noise: bool,
        memory: Limit,
    ) -> Result<(Grid, Option<Strategy>), SceneError> {
        let Exactly([nx, ny]) = self.n;
        let (Ok(x), Ok(y)) = (usize::try_from(nx), usize::try_from(ny)) else {
            return Err(invalid(
                "grid.n",
                format!("both entries must be >= 1 (got [{nx}, {ny}])"),
            ));
        };
        memory
            .check(estimate([x, y], buffers, true, noise))
            .map_err(|e| invalid("grid.n", format!("a run on [{nx}, {ny}] points {e}: lower grid.n")))?;
        let Exactly([lx, ly]) = &self.length;
        let lx = convert.value("grid.length", lx, &[Dimension::Length])?;
        let ly = convert.value("grid.length", ly, &[Dimension::Length])?;
        let grid = Grid::new([x, y], [lx, ly]).map_err(|e| match e {
            GridError::BadLength { .. } => invalid("grid.length", e.to_string()),
            GridError::NoPoints { .. } | GridError::TooLarge { .. } => invalid("grid.n", e.to_string()),
        })?;
        let [dx, dy] = grid.spacing();
        if dx.min(dy) < MIN_SPACING {
            return Err(invalid(
                "grid.length",
                format!(
                    "spacing length / n = [{}, {}] film thicknesses; it must be >= {} \
                     (a long-wave model: below it the wavenumbers make the operator meaningless)",
                    Num(dx),
                    Num(dy),
                    Num(MIN_SPACING)
                ),
            ));
        }
        let Some(name) = &self.fft else {
            return Ok((grid, None));
        };
        let strategy: Strategy = name
            .parse()
            .map_err(|e: StrategyError| invalid("grid.fft", e.to_string()))?;
        if !strategy.for_solver() {
            return Err(invalid(
                "grid.fft",
                format!(
                    "'{name}' is a benchmark-only kernel; the solver takes one of {}",
                    names(KernelInfo::for_solver)
                ),
            ));
        }
        Ok((grid, Some(strategy)))
    }
}

impl InitialSection {
    fn validate(&self) -> Result<Initial, SceneError> {
        let noise = self.noise.unwrap_or(1e-4);
        if !(noise.is_finite() && noise >= 0.0) {
            return Err(invalid(
                "initial.noise",
                format!("must be finite and >= 0 (got {})", Num(noise)),
            ));
        }
        let modes: Vec<(i64, i64, f64)> = self
            .modes
            .iter()
            .flatten()
            .map(|&Mode(m1, m2, a)| (m1, m2, a))
            .collect();
        if let Some(m) = modes.iter().find(|m| !m.2.is_finite()) {
            return Err(invalid(
                "initial.modes",
                format!("amplitude must be finite (got {})", Num(m.2)),
            ));
        }
        Ok(Initial {
            noise,
            seed: self.seed.unwrap_or(1),
            modes,
        })
    }
}

/// A scheme error as the scene's: naming `time.tolerance` when the step size is at fault,
/// `time.scheme` otherwise.
fn scheme_invalid(e: SchemeError) -> SceneError {
    let key = match e {
        SchemeError::NotAdaptive { .. } | SchemeError::AdaptiveNoise => "time.tolerance",
        SchemeError::Unknown { .. } => "time.scheme",
    };
    invalid(key, e.to_string())
}

impl FluctuationsSection {
    /// The fluctuations, checked against the validated `[time]` section (which must be able to
    /// take them when T > 0); the seed defaults to `initial_seed + 1`.
    fn validate(&self, convert: &Convert, time: &Time, initial_seed: u64) -> Result<Fluctuations, SceneError> {
        let temperature = convert
            .option("fluctuations.temperature", &self.temperature, Dimension::Temperature)?
            .unwrap_or(0.0);
        if !(temperature.is_finite() && temperature >= 0.0) {
            return Err(invalid(
                "fluctuations.temperature",
                format!("must be finite and >= 0 (got {})", Num(temperature)),
            ));
        }
        if temperature > 0.0 {
            takes_noise(&time.step).map_err(scheme_invalid)?;
        }
        Ok(Fluctuations {
            temperature,
            seed: self.seed.unwrap_or(initial_seed.wrapping_add(1)),
        })
    }
}

impl VoltageSection {
    /// The protocol; a point's time may be a time and its value a voltage or a nominal field.
    fn validate(&self, convert: &Convert) -> Result<Voltage, SceneError> {
        let points = self
            .points
            .iter()
            .map(|Exactly([t, e])| {
                Ok((
                    convert.value("voltage.points", t, &[Dimension::Time])?,
                    convert.value("voltage.points", e, &[Dimension::Voltage, Dimension::Field])?,
                ))
            })
            .collect::<Result<Vec<(f64, f64)>, SceneError>>()?;
        Voltage::new(points).map_err(|e| invalid("voltage.points", e.to_string()))
    }
}

/// The validated `[time]` section.
struct Time {
    scheme: &'static SchemeInfo,
    step: StepSize,
    t_end: f64,
    runaway_lambda3: Option<f64>,
    max_steps: u64,
}

impl TimeSection {
    fn validate(&self, convert: &Convert) -> Result<Time, SceneError> {
        let t_end = positive(
            "time.t_end",
            convert.value("time.t_end", &self.t_end, &[Dimension::Time])?,
        )?;
        let dt = convert.option("time.dt", &self.dt, Dimension::Time)?;
        let dt_initial = convert.option("time.dt_initial", &self.dt_initial, Dimension::Time)?;
        let max_steps = match self.max_steps {
            None => DEFAULT_MAX_STEPS,
            Some(n) if n >= 1 => n as u64,
            Some(n) => return Err(invalid("time.max_steps", format!("must be >= 1 (got {n})"))),
        };
        let step = match (dt, self.tolerance) {
            (Some(dt), None) => {
                let dt = positive("time.dt", dt)?;
                within("time.dt", "steps", t_end, dt, max_steps)?;
                StepSize::Fixed(dt)
            }
            (None, Some(tol)) => {
                let tolerance = positive("time.tolerance", tol)?;
                if tolerance < MIN_TOLERANCE {
                    return Err(invalid(
                        "time.tolerance",
                        format!(
                            "must be >= {} (got {}): below it the embedded error estimate is round-off",
                            Num(MIN_TOLERANCE),
                            Num(tolerance)
                        ),
                    ));
                }
                StepSize::Adaptive {
                    tolerance,
                    initial: positive("time.dt_initial", dt_initial.unwrap_or(1e-3 * t_end))?,
                }
            }
            _ => return Err(invalid("time.dt", "give exactly one of time.dt and time.tolerance")),
        };
        let scheme = match &self.scheme {
            Some(name) => lookup_for(name, &step).map_err(scheme_invalid)?,
            None => default_for(&step),
        };
        if let Some(r) = self.runaway_lambda3 {
            positive("time.runaway_lambda3", r)?;
        }
        Ok(Time {
            scheme,
            step,
            t_end,
            runaway_lambda3: self.runaway_lambda3,
            max_steps,
        })
    }
}
