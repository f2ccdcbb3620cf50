//! Observers: diagnostics of a state, computed only at output times and from the spectrum and
//! the evaluation the stepper already has (no extra transforms).

pub mod diagnostics;

pub use diagnostics::{amplitude, max_growth_rate, pattern, Pattern, PatternKind};

use serde::{Deserialize, Serialize};

/// The diagnostics of one output time: computed once by the run, then handed to observers,
/// kept in the summary's series and recorded as `/stats` (its field names are that topic's).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Diagnostics {
    /// simulated time
    pub t: f64,
    /// E(t)
    pub e: f64,
    /// E / E_c (null if the model has no E_c for the film)
    pub e_over_ec: Option<f64>,
    /// mean psi
    pub energy: f64,
    /// psi of the homogeneous state at E (none beyond a snap-through)
    pub energy_homogeneous: Option<f64>,
    /// RMS of lambda3 - mean
    pub amplitude: f64,
    /// min lambda3
    pub min_lambda3: f64,
    /// max lambda3
    pub max_lambda3: f64,
}
