//! The linear theory: `threshold`, `table`, `precursor` (the reports of `thinning threshold`,
//! `table` and `precursor --json`, as JSON text) and `curve` (the columns of `thinning curve`'s
//! CSV).

use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use thinning::io::units::{parse_length, parse_pressure, VoltageScale};
use thinning::model::{Closure, Film, Material};
use thinning::number::Num;
use thinning::paper::figures::{creasing_uniaxial, pullin_deadload, pullin_fixed_lambda1, Figure};
use thinning::paper::table::table_one;
use thinning::report::linear::{
    constrained_threshold, precursor_report, unconstrained_threshold, LinearError, DEFAULT_KAPPA,
};

use crate::{json, runtime_error, value_error};

/// A number, or a string with a unit (`"20.5kPa"`, `"0.5mm"`) read by `parse`.
#[derive(FromPyObject)]
pub(crate) enum Quantity {
    Number(f64),
    Text(String),
}

impl Quantity {
    fn value(&self, name: &str, parse: fn(&str) -> Result<f64, thinning::io::units::UnitError>) -> PyResult<f64> {
        match self {
            Quantity::Number(v) => Ok(*v),
            Quantity::Text(t) => parse(t).map_err(|e| value_error(name, e)),
        }
    }
}

/// One film as the keyword arguments give it, and the arguments that gave it (for messages).
struct FilmSpec {
    material: Material,
    kind: FilmKind,
    at: String,
}

enum FilmKind {
    Constrained { stretch: (f64, f64), kappa: Option<f64> },
    Unconstrained { closure: Closure },
}

/// Refuse the argument `name` if it was given but does not apply to `context`.
fn refuse(name: &str, given: bool, context: &str) -> PyResult<()> {
    if given {
        return Err(value_error("", format!("{name} does not apply to {context}")));
    }
    Ok(())
}

/// The film of the keyword arguments, refusing those that do not go with it.
#[allow(clippy::too_many_arguments)]
fn film_spec(
    film: &str,
    material: &str,
    stretch: Option<(f64, f64)>,
    kappa: Option<f64>,
    closure: Option<&str>,
    dead_load: Option<f64>,
    lambda1: Option<f64>,
    traction: Option<f64>,
) -> PyResult<FilmSpec> {
    let material: Material = material.parse().map_err(|e| value_error("material", e))?;
    let (kind, at) = match (film, closure) {
        ("constrained", _) => {
            let context = "film='constrained'";
            refuse("closure", closure.is_some(), context)?;
            refuse("dead_load", dead_load.is_some(), context)?;
            refuse("lambda1", lambda1.is_some(), context)?;
            refuse("traction", traction.is_some(), context)?;
            let (l1, l2) = stretch.ok_or_else(|| value_error("", "film='constrained' needs stretch=(L1, L2)"))?;
            let at = format!("stretch=({}, {})", Num(l1), Num(l2));
            (
                FilmKind::Constrained {
                    stretch: (l1, l2),
                    kappa,
                },
                at,
            )
        }
        ("unconstrained", c) => {
            refuse("stretch", stretch.is_some(), "film='unconstrained' (use closure)")?;
            refuse("kappa", kappa.is_some(), "film='unconstrained' (it is incompressible)")?;
            let (closure, at) = match c {
                Some("equibiaxial") => {
                    refuse("lambda1", lambda1.is_some(), "closure='equibiaxial'")?;
                    refuse("traction", traction.is_some(), "closure='equibiaxial' (use dead_load)")?;
                    let s = dead_load.unwrap_or(0.0);
                    (Closure::Equibiaxial { dead_load: s }, format!("dead_load={}", Num(s)))
                }
                Some("fixed-lambda1") => {
                    refuse(
                        "dead_load",
                        dead_load.is_some(),
                        "closure='fixed-lambda1' (use traction)",
                    )?;
                    let lambda1 = lambda1.ok_or_else(|| value_error("", "closure='fixed-lambda1' needs lambda1"))?;
                    let s2 = traction.unwrap_or(0.0);
                    let at = format!("lambda1={}, traction={}", Num(lambda1), Num(s2));
                    (Closure::FixedLambda1 { lambda1, traction: s2 }, at)
                }
                Some(other) => {
                    return Err(value_error(
                        "",
                        format!("closure='{other}' is not a closure (equibiaxial or fixed-lambda1)"),
                    ))
                }
                None => return Err(value_error("", "film='unconstrained' needs closure")),
            };
            (FilmKind::Unconstrained { closure }, at)
        }
        (other, _) => {
            return Err(value_error(
                "",
                format!("film='{other}' is not a film (constrained or unconstrained)"),
            ))
        }
    };
    Ok(FilmSpec {
        material,
        kind,
        at: format!("material='{material}', {at}"),
    })
}

/// A report's error naming the arguments `at` that led to it.
fn linear_error(at: &str, e: LinearError) -> PyErr {
    match e {
        LinearError::Unit(e) => value_error("", e),
        e => value_error(at, e),
    }
}

/// The voltage scale of `mu`, `eps_r` and `thickness`, if all three are given; an error naming
/// the missing ones if only some are.
fn scale(mu: Option<Quantity>, eps_r: Option<f64>, thickness: Option<Quantity>) -> PyResult<Option<VoltageScale>> {
    let mu = mu.map(|q| q.value("mu", parse_pressure)).transpose()?;
    let h = thickness.map(|q| q.value("thickness", parse_length)).transpose()?;
    VoltageScale::from_parts(mu, eps_r, h, ["mu", "eps_r", "thickness"]).map_err(|e| value_error("", e))
}

/// The onset of catastrophic thinning of one film, as `thinning threshold --json` (JSON text).
#[pyfunction]
#[pyo3(signature = (film, material="neo-hookean", stretch=None, kappa=None, closure=None, dead_load=None,
                    lambda1=None, traction=None, mu=None, eps_r=None, thickness=None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn threshold(
    film: &str,
    material: &str,
    stretch: Option<(f64, f64)>,
    kappa: Option<f64>,
    closure: Option<&str>,
    dead_load: Option<f64>,
    lambda1: Option<f64>,
    traction: Option<f64>,
    mu: Option<Quantity>,
    eps_r: Option<f64>,
    thickness: Option<Quantity>,
) -> PyResult<String> {
    let spec = film_spec(film, material, stretch, kappa, closure, dead_load, lambda1, traction)?;
    let scale = scale(mu, eps_r, thickness)?;
    match spec.kind {
        FilmKind::Constrained { stretch, kappa } => {
            json(&constrained_threshold(&spec.material, stretch, kappa, scale).map_err(|e| linear_error(&spec.at, e))?)
        }
        FilmKind::Unconstrained { closure } => {
            json(&unconstrained_threshold(spec.material, closure, scale).map_err(|e| linear_error(&spec.at, e))?)
        }
    }
}

/// The paper's Table 1 with the computed values, as `thinning table --json` (JSON text).
#[pyfunction]
pub(crate) fn table() -> PyResult<String> {
    json(&table_one().map_err(runtime_error)?)
}

/// The linear theory of one homogeneous state, as `thinning precursor --json` (JSON text).
#[pyfunction]
#[pyo3(signature = (film, e, material="neo-hookean", stretch=None, kappa=None, closure=None, dead_load=None,
                    lambda1=None, traction=None, beta=None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn precursor(
    film: &str,
    e: f64,
    material: &str,
    stretch: Option<(f64, f64)>,
    kappa: Option<f64>,
    closure: Option<&str>,
    dead_load: Option<f64>,
    lambda1: Option<f64>,
    traction: Option<f64>,
    beta: Option<f64>,
) -> PyResult<String> {
    if let Some(b) = beta.filter(|b| !(b.is_finite() && *b >= 0.0)) {
        return Err(value_error(
            "",
            format!("beta={} is not allowed: beta must be finite and >= 0", Num(b)),
        ));
    }
    if !(e.is_finite() && e >= 0.0) {
        return Err(value_error(
            "",
            format!("e={} is not allowed: the field must be finite and >= 0", Num(e)),
        ));
    }
    let spec = film_spec(film, material, stretch, kappa, closure, dead_load, lambda1, traction)?;
    let built = match spec.kind {
        FilmKind::Constrained {
            stretch: (l1, l2),
            kappa,
        } => Film::constrained(spec.material, l1, l2, kappa.unwrap_or(DEFAULT_KAPPA)),
        FilmKind::Unconstrained { closure } => Film::unconstrained(spec.material, closure),
    };
    let film = built.map_err(|e| value_error(&spec.at, e))?;
    let at = format!("{}, e={}", spec.at, Num(e));
    json(&precursor_report(&film, e, beta).map_err(|e| linear_error(&at, e))?)
}

/// A figure's curves and markers as `thinning curve`'s CSV columns: `curve` and `param` lists
/// of strings, `lambda` and `e` float64 arrays (`dead_load_kpa` or `param`, and `voltage_kv`,
/// for a figure in physical units).
fn columns<'py>(py: Python<'py>, figure: &Figure) -> PyResult<Bound<'py, PyDict>> {
    let (mut kind, mut param, mut lambda, mut e) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for c in &figure.curves {
        for &(l, v) in &c.points {
            kind.push(c.kind.name());
            param.push(c.param.clone());
            lambda.push(l);
            e.push(v);
        }
    }
    for m in &figure.markers {
        kind.push(m.kind.name());
        param.push(m.param.clone());
        lambda.push(m.lambda);
        e.push(m.e);
    }
    let out = PyDict::new(py);
    // the CSV's column names: in kV and kPa where the figure is in physical units
    let (param_name, value_name) = figure.units.map_or(("param", "e"), |u| (u.param, u.value));
    out.set_item("curve", kind)?;
    out.set_item(param_name, param)?;
    out.set_item("lambda", lambda.into_pyarray(py))?;
    out.set_item(value_name, e.into_pyarray(py))?;
    out.set_item("title", &figure.title)?;
    Ok(out)
}

/// The data of one of the paper's figures, as `thinning curve NAME`'s CSV (in kV and kPa with
/// `mu`, `eps_r` and `thickness`, as `--mu`, `--eps-r` and `--thickness` give it).
#[pyfunction]
#[pyo3(signature = (name, materials=None, dead_load=None, lambda1=None, traction=0.0, points=1000,
                    mu=None, eps_r=None, thickness=None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn curve<'py>(
    py: Python<'py>,
    name: &str,
    materials: Option<Vec<String>>,
    dead_load: Option<Vec<f64>>,
    lambda1: Option<Vec<f64>>,
    traction: f64,
    points: usize,
    mu: Option<Quantity>,
    eps_r: Option<f64>,
    thickness: Option<Quantity>,
) -> PyResult<Bound<'py, PyDict>> {
    let units = scale(mu, eps_r, thickness)?
        .map(|s| s.figure_units())
        .transpose()
        .map_err(|e| value_error("", e))?;
    let parse = |specs: Vec<String>| -> PyResult<Vec<Material>> {
        specs
            .iter()
            .map(|s| s.parse().map_err(|e| value_error("material", e)))
            .collect()
    };
    let one = |specs: Option<Vec<String>>, default: &str| -> PyResult<Material> {
        let specs = parse(specs.unwrap_or_else(|| vec![default.to_string()]))?;
        match specs[..] {
            [m] => Ok(m),
            _ => Err(value_error("materials", format!("{name} takes one material"))),
        }
    };
    let figure = match name {
        "creasing-uniaxial" => {
            if units.is_some() {
                return Err(value_error(
                    "",
                    "mu, eps_r and thickness do not apply to creasing-uniaxial (E_c / sqrt(2/3) has no unit)",
                ));
            }
            let specs = materials.unwrap_or_else(|| (2..=7).map(|n| format!("arruda-boyce:n={n}")).collect());
            creasing_uniaxial(&parse(specs)?, points)
        }
        "pullin-deadload" => pullin_deadload(
            one(materials, "wlc-gent:b=-5,jm=65")?,
            &dead_load.unwrap_or_else(|| vec![0.5, 1.0, 2.0, 3.0]),
            points,
            units,
        ),
        "pullin-fixed-lambda1" => pullin_fixed_lambda1(
            one(materials, "neo-hookean")?,
            &lambda1.unwrap_or_else(|| vec![1.5, 2.0, 3.0]),
            traction,
            points,
            units,
        ),
        other => {
            return Err(value_error(
                "",
                format!("'{other}' is not a curve (creasing-uniaxial, pullin-deadload, pullin-fixed-lambda1)"),
            ))
        }
    };
    columns(py, &figure.map_err(|e| value_error(name, e))?)
}
