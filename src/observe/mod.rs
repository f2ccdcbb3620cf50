//! Observers: diagnostics of a state, computed only at output times and from the spectrum and
//! the evaluation the stepper already has (no extra transforms).

pub mod diagnostics;

pub use diagnostics::{amplitude, max_growth_rate, pattern, Pattern, PatternKind};
