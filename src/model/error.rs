//! Typed errors of the model: each names the offending value and what is allowed.

use thiserror::Error;

use crate::number::Num;

/// Everything that can go wrong when the model is asked for a state or a threshold.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ModelError {
    /// A material spec string that is not one of the families of [`crate::model::material::MATERIALS`];
    /// `allowed` lists their syntaxes (the table's, written by the parser that refused `spec`).
    #[error("unknown material '{spec}': allowed are {allowed}")]
    UnknownMaterial { spec: String, allowed: String },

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

    /// A field beyond an unconstrained film's homogeneous branch: E0(lambda) stays below `e`
    /// on the whole branch, so that the film has no homogeneous state there (it has snapped
    /// through, or its branch only approaches a bound). Bad input, like a stretch past a lock.
    #[error(
        "E = {} is beyond the film's homogeneous branch: no homogeneous state there ({})",
        Num(*e),
        match largest {
            Some(l) => format!("the branch's field E0 reaches {} at most", Num(*l)),
            None => "the branch's largest field is not known".to_string(),
        }
    )]
    BeyondBranch {
        /// the field asked for
        e: f64,
        /// the supremum of E0 along the branch, where known ([`crate::model::Branch::largest_field`])
        largest: Option<f64>,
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

/// What the model computes but cannot vouch for: the caller decides whether and how to say so
/// (the command line prints each on stderr); the model never prints.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ModelWarning {
    /// The five-term Arruda-Boyce series evaluated past the 8-chain model's lock I = 3n (its
    /// chains fully extended at stretch sqrt(n)): there the series is a polynomial in I, no
    /// longer the 8-chain model it truncates.
    #[error(
        "{material}: the five-term Arruda-Boyce series is evaluated past the 8-chain lock I = 3n = {} \
         (from {variable} = {:.4}, up to I = {:.1}), where it no longer stands for the 8-chain model",
        Num(*lock),
        Num(*from),
        Num(*reached)
    )]
    PastChainLock {
        /// the material's spec
        material: String,
        /// the lock's invariant, 3n
        lock: f64,
        /// the loading variable by name, e.g. `lambda`
        variable: &'static str,
        /// where the curve passes the lock
        from: f64,
        /// the largest invariant the curve reaches
        reached: f64,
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
