//! Why a fit cannot be made, or failed: each error names the parameter, the bound or the points
//! concerned. A point is named by a function of its index, `point 3` (from 1) by default
//! ([`FitError::describe`] takes another, e.g. the line of a file).

use thiserror::Error;

use crate::model::{Material, ModelError};
use crate::number::Num;

/// A parameter is determined when its standard error is below its scale over this (two standard
/// errors inside the scale, the usual t > 2).
pub(super) const SIGNIFICANCE: f64 = 2.0;

/// Which number of a point is bad.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    /// [`super::Point::load`]
    Load,
    /// [`super::Point::stretch`]
    Stretch,
    /// [`super::Point::value`]
    Value,
}

/// Why a fit cannot be made, or failed.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum FitError {
    /// A point whose number is not allowed.
    #[error("{}: {} is not allowed: {allowed}", numbered(*.index), Num(*value))]
    BadPoint {
        /// its index in the data, from 0
        index: usize,
        /// which number
        quantity: Quantity,
        /// the number
        value: f64,
        /// what is allowed
        allowed: &'static str,
    },
    /// Fewer points than parameters plus one (no standard errors without a residual degree of freedom).
    #[error("{points} point(s) cannot fit {parameters} parameter(s): give at least {}", parameters + 1)]
    TooFewPoints {
        /// points given
        points: usize,
        /// parameters fitted
        parameters: usize,
    },
    /// The loading itself is not allowed (e.g. lambda1 <= 0).
    #[error(transparent)]
    Model(#[from] ModelError),
    /// No parameter values of the starting grid put every point on a branch (E0^2 > 0) inside
    /// the material's domain: the points off the branches of the closest material.
    #[error("{}", off_branch(.family, *.tried, .closest, *.everywhere, .strays, &numbered))]
    OffBranch {
        /// the family
        family: &'static str,
        /// the materials of the grid tried (those with a mu, for physical data)
        tried: usize,
        /// the material of the grid that leaves the fewest points off its branches, with its mu
        /// in Pa (physical data)
        closest: Option<(Material, Option<f64>)>,
        /// whether the strays are off the branches of every material tried
        everywhere: bool,
        /// the points off the branches of `closest`
        strays: Vec<Stray>,
    },
    /// A parameter the data cannot fix.
    #[error("the data cannot determine {parameter}: {detail}")]
    Undetermined {
        /// its name
        parameter: &'static str,
        /// why, and what would help
        detail: String,
    },
    /// The best fit lies on a lower bound of a parameter, or within two standard
    /// errors of it
    /// (the data cannot tell it from the bound).
    #[error("{}", at_bound(.parameter, *.value, *.stderr, *.bound, *.set_by, &numbered))]
    AtBound {
        /// its name
        parameter: &'static str,
        /// where it ended
        value: f64,
        /// its standard error
        stderr: f64,
        /// the bound
        bound: f64,
        /// the point that sets the bound (the lock: the largest I - 3 of the points)
        set_by: Option<usize>,
    },
    /// The predicted failure of a fitted branch cannot be found.
    #[error("the fitted branch under load {}: {source}", Num(*load))]
    NoFailure {
        /// the load as in the data
        load: f64,
        /// what the model said
        source: ModelError,
    },
    /// Levenberg-Marquardt did not converge.
    #[error("the fit did not converge in {iterations} iterations (rms residual {})", Num(*rms))]
    NotConverged {
        /// iterations taken
        iterations: usize,
        /// the rms residual reached
        rms: f64,
    },
}

/// A point off the branch of a material.
#[derive(Debug, Clone, PartialEq)]
pub struct Stray {
    /// its index in the data, from 0
    pub index: usize,
    /// why it is off
    pub why: Off,
}

/// Why a point is on no loading branch of a material.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum Off {
    /// E0^2 < 0 below the stretch the load alone sets (at zero field).
    #[error("it lies below the unloaded stretch {:.4} of its branch (E0^2 < 0)", Num(*unloaded))]
    Below {
        /// the unloaded stretch of the point's branch
        unloaded: f64,
    },
    /// E0^2 not positive (or not finite) at a stretch that is not below the unloaded one.
    #[error("E0^2 = {} there: no field holds the film at that stretch", Num(*e0_squared))]
    NoField {
        /// E0^2 at the point
        e0_squared: f64,
    },
    /// The model refuses the point (e.g. outside the material's domain).
    #[error(transparent)]
    Model(#[from] ModelError),
}

/// Points listed by name in a message, at most this many.
const LISTED: usize = 3;

/// How a message names point `index` when nothing else names it: `point 3` (from 1).
fn numbered(index: usize) -> String {
    format!("point {}", index + 1)
}

impl FitError {
    /// Whether the computation failed (the minimisation, a root search), rather than the data
    /// being unfit (bad input).
    pub fn is_runtime(&self) -> bool {
        matches!(
            self,
            FitError::NotConverged { .. } | FitError::NoFailure { .. } | FitError::Model(ModelError::NoRoot { .. })
        )
    }

    /// The message, each point it speaks of named by `name` (of its index in the data, from 0);
    /// [`std::fmt::Display`] names them `point 3` (from 1).
    pub fn describe(&self, name: &dyn Fn(usize) -> String) -> String {
        match self {
            FitError::BadPoint {
                index, value, allowed, ..
            } => format!("{}: {} is not allowed: {allowed}", name(*index), Num(*value)),
            FitError::OffBranch {
                family,
                tried,
                closest,
                everywhere,
                strays,
            } => off_branch(family, *tried, closest, *everywhere, strays, name),
            FitError::AtBound {
                parameter,
                value,
                stderr,
                bound,
                set_by,
            } => at_bound(parameter, *value, *stderr, *bound, *set_by, name),
            other => other.to_string(),
        }
    }
}

/// The message of [`FitError::OffBranch`].
fn off_branch(
    family: &str,
    tried: usize,
    closest: &Option<(Material, Option<f64>)>,
    everywhere: bool,
    strays: &[Stray],
    name: &dyn Fn(usize) -> String,
) -> String {
    let mut listed: Vec<String> = strays
        .iter()
        .take(LISTED)
        .map(|s| format!("{}: {}", name(s.index), s.why))
        .collect();
    if strays.len() > LISTED {
        listed.push(format!("and {} more", strays.len() - LISTED));
    }
    let listed = listed.join("; ");
    let Some((material, mu)) = closest else {
        // a grid's materials are all valid: none is closest only where none gives a mu > 0
        return format!(
            "no {family} material of the starting grid gives a shear modulus mu > 0 for these voltages: \
             are the columns, the closure, the permittivity and the thickness right?"
        );
    };
    if everywhere {
        return format!(
            "{} point(s) lie on no loading branch of any of the {tried} {family} materials tried \
             (E0^2 > 0 inside its domain); at {material}, {listed}",
            strays.len()
        );
    }
    let (with_mu, check) = match mu {
        Some(mu) => (
            format!(" with mu = {:.4} kPa", Num(mu * 1e-3)),
            ": the permittivity and the thickness set each point's field, are they right?",
        ),
        None => (String::new(), ""),
    };
    format!(
        "no single {family} material puts every point on a loading branch (E0^2 > 0 inside its domain); \
         the closest, {material}{with_mu}, leaves {} off: {listed}{check}",
        strays.len()
    )
}

/// The message of [`FitError::AtBound`].
fn at_bound(
    parameter: &str,
    value: f64,
    stderr: f64,
    bound: f64,
    set_by: Option<usize>,
    name: &dyn Fn(usize) -> String,
) -> String {
    let by = match set_by {
        Some(index) => format!(
            ", the largest I - 3 of the points, at {}, which {parameter} must exceed",
            name(index)
        ),
        None => String::new(),
    };
    format!(
        "the best fit puts {parameter} = {:.4} ± {:.4} on its lower bound {:.4} (less than {} standard \
         errors above it){by}: the data want a material outside the family's range",
        Num(value),
        Num(stderr),
        Num(bound),
        SIGNIFICANCE
    )
}
