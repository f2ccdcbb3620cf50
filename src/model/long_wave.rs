//! The model's long-wave range: the lowest field at which a mode with k h <= 1 grows.
//!
//! The film energy (3.1) expands the 3-D film's energy in the thickness over the wavelength, so it
//! stands for the film only where k h << 1. [`long_wave_onset`] is the lowest field E at which
//! some mode with 0 < |k| <= [`LONG_WAVE_K`](super::stability::LONG_WAVE_K) (lengths in
//! undeformed thicknesses) grows at the homogeneous state of E, sigma(k) > 0 in (5.2), through
//! the closed form
//! [`Linearisation::long_wave_growth`]. Below it every unstable mode the model predicts is
//! shorter than 2 pi thicknesses.
//!
//! The search range, from E = 0 to where the homogeneous state ends:
//! - an unconstrained film: its branch from the unloaded stretch to its first Hessian peak (the
//!   fold, beyond which the homogeneous state of E is another branch's), or, without a peak, to
//!   the branch's scan limit or the material's lock, walked in the loading stretch lambda as the
//!   branch's other searches are (the state of lambda is the homogeneous state of E0(lambda),
//!   and E0 rises with lambda below the peak). It is the state [`Linearisation::at`] finds for
//!   that field, except within about 5e-7 of the fold, where the two roots of d phi / d lambda3
//!   lie closer than the 0.5% step of [`Film::homogeneous_lambda3`]'s walk and it finds none
//!   (the free neo-Hookean film: from E = 0.6873643, E_h = 0.6873648), while the walk in lambda
//!   reaches the fold itself;
//! - a constrained film: E from 0 to [`CONSTRAINED_FIELD_CAP`], or to the first field of the walk
//!   at which its homogeneous state is not found.
//!
//! A bracketing walk ([`scan`]) finds the first sign change of the growth rate and Brent's method
//! refines it (to 1e-14 in lambda, 1e-12 in E): the onset to better than 1e-9.

use super::error::{ModelError, Result};
use super::film::Film;
use super::roots::{brent, scan, Named};
use super::stability::Linearisation;
use super::threshold::{Branch, LAMBDA_MAX, SCAN_RATIO};

/// The largest field a constrained film's search reaches (in E = sqrt(eps/mu) V/h): well above
/// every creasing threshold (4.1) of a film without in-plane compression, sqrt(2/3) = 0.816.
pub const CONSTRAINED_FIELD_CAP: f64 = 10.0;

/// The first field of a constrained film's walk (above E = 0, where it starts) and its ratio.
const FIELD_START: f64 = 1e-3;
const FIELD_RATIO: f64 = 1.01;

const NAME: Named = Named {
    what: "long-wave instability (a mode with k h <= 1 growing)",
    variable: "E",
};

/// The lowest field at which a mode with 0 < k h <= 1 grows at the homogeneous state of `film`
/// with regularisation `beta` >= 0 (see the module's docs for the range searched); none when no
/// such mode grows anywhere in the range. `beta` outside [0, inf) is
/// [`ModelError::InvalidParameter`]; an error of the homogeneous states other than "none in
/// range" is returned.
pub fn long_wave_onset(film: &Film, beta: f64) -> Result<Option<f64>> {
    if !(beta.is_finite() && beta >= 0.0) {
        return Err(ModelError::InvalidParameter {
            name: "beta",
            value: beta,
            allowed: "the regularisation must be finite and >= 0",
        });
    }
    let found = match Branch::of(film) {
        Some(branch) => along_branch(film, &branch, beta),
        None => along_field(film, beta),
    };
    match found {
        Err(ModelError::NoRoot { .. } | ModelError::DomainTooNarrow { .. }) => Ok(None),
        found => found.map(Some),
    }
}

/// A constrained film: E walked from 0 to [`CONSTRAINED_FIELD_CAP`].
fn along_field(film: &Film, beta: f64) -> Result<f64> {
    let growth = |e: f64| Linearisation::at(film, e).map(|l| l.long_wave_growth(beta));
    if growth(0.0)? > 0.0 {
        return Ok(0.0);
    }
    let (a, b) = if growth(FIELD_START)? > 0.0 {
        (0.0, FIELD_START)
    } else {
        scan(growth, FIELD_START, FIELD_RATIO, CONSTRAINED_FIELD_CAP, NAME)?
    };
    brent(growth, a, b, 1e-12, NAME)
}

/// An unconstrained film: its branch walked in lambda from the unloaded stretch to the first
/// Hessian peak (or [`LAMBDA_MAX`], or the material's lock). At the peak phi'' = 0, so a mode with
/// small k grows there if and only if a < 0; the walk's grid may end short of the peak, and then
/// the root lies between its last point and the peak.
fn along_branch(film: &Film, branch: &Branch, beta: f64) -> Result<f64> {
    let state = |lambda: f64| -> Result<(f64, Linearisation)> {
        let e = branch.e0_squared(lambda)?.0.max(0.0).sqrt();
        Ok((e, Linearisation::of_state(film, e, branch.stretches(lambda).2)?))
    };
    let growth = |lambda: f64| state(lambda).map(|(_, l)| l.long_wave_growth(beta));
    let start = branch.unloaded_stretch()?;
    if growth(start)? > 0.0 {
        return Ok(0.0);
    }
    let name = Named {
        variable: "lambda",
        ..NAME
    };
    let peak = branch.hessian_peak(start)?.map(|(lambda, _)| lambda);
    let end = peak.unwrap_or(LAMBDA_MAX);
    let lambda = match scan(growth, start, SCAN_RATIO, end, name) {
        Ok((a, b)) => brent(growth, a, b, 1e-14, name)?,
        Err(ModelError::NoRoot { .. }) if peak.is_some() && unstable_at_fold(&state(end)?.1) => {
            brent(growth, start, end, 1e-14, name)?
        }
        Err(e) => return Err(e),
    };
    Ok(state(lambda)?.0)
}

/// At a fold (phi'' = 0) a mode with small k grows if and only if a gradient coefficient is
/// negative.
fn unstable_at_fold(fold: &Linearisation) -> bool {
    fold.a1.min(fold.a2) < 0.0
}
