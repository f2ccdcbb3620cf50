//! Typed errors of the model: each names the offending value and what is allowed.

use thiserror::Error;

use super::material::syntaxes;
use crate::number::Num;

/// Everything that can go wrong when the model is asked for a state or a threshold.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ModelError {
    /// A material spec string that is not one of the families of [`crate::model::material::MATERIALS`].
    #[error("unknown material '{spec}': allowed are {}", syntaxes(", "))]
    UnknownMaterial { spec: String },

    /// A material spec whose family is known but whose parameters are malformed.
    #[error("malformed material spec '{spec}': {reason}")]
    MalformedSpec { spec: String, reason: String },

    /// A parameter outside its allowed range.
    #[error("{name} = {} is not allowed: {allowed}", Num(*value))]
    InvalidParameter {
        name: &'static str,
        value: f64,
        allowed: &'static str,
    },

    /// A state beyond the material's domain (e.g. past the Gent locking stretch).
    #[error("{material}: invariant I - 3 = {} is outside the material's domain ({allowed})", Num(*excess))]
    OutsideDomain {
        material: String,
        excess: f64,
        allowed: String,
    },

    /// A bracketing search found no root in the range it was allowed to scan.
    #[error("no {what} found for {variable} in [{}, {}]", Num(*from), Num(*to))]
    NoRoot {
        what: &'static str,
        variable: &'static str,
        from: f64,
        to: f64,
    },

    /// A search whose first step already leaves the material's domain: the admissible range
    /// is too narrow to search (e.g. a Gent material whose jm locks it almost at once).
    #[error(
        "no {what} can be found: the material's domain ends between {variable} = {} and {}, the \
         first step of the search ({domain})",
        Num(*from),
        Num(*step)
    )]
    DomainTooNarrow {
        what: &'static str,
        variable: &'static str,
        /// where the search starts (inside the domain)
        from: f64,
        /// its first step (outside)
        step: f64,
        /// what the material said there
        domain: String,
    },
}

/// Shorthand for results of the model.
pub type Result<T> = std::result::Result<T, ModelError>;

/// Check that a stretch (or any strictly positive, finite parameter) is admissible.
pub fn positive(name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(ModelError::InvalidParameter {
            name,
            value,
            allowed: "must be finite and > 0",
        })
    }
}

/// Check that a parameter is finite (any sign).
pub fn finite(name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(ModelError::InvalidParameter {
            name,
            value,
            allowed: "must be finite",
        })
    }
}
