//! The initial state against the model, checked while the scene is validated: the one check that
//! needs several sections (film, voltage, initial, time), so it runs on the assembled [`Problem`],
//! before any grid is allocated.
//!
//! The initial field is lambda3^0 + noise + modes (see [`crate::run::initial_field`]), with
//! lambda3^0 the homogeneous state at E(0), so it lies within lambda3^0 -/+ [`Initial::spread`].
//! Ibar (3.2) and I (3.4) are each unimodal in lambda3 (one minimum, at lambda3^2 = (l1^2 + l2^2)/2,
//! resp. where the closure's I is least), so a material's domain I - 3 < Jm holds on the whole
//! range when it holds at the two ends: evaluating the model there is the whole check.

use super::{invalid, SceneError};
use crate::model::{Closure, Film, ModelError};
use crate::number::Num;
use crate::run::{Initial, Problem};

/// The homogeneous state at E(0) exists, the initial field's range is > 0 and inside the model's
/// domain, and a runaway threshold lies below the range (at or above it a run stops at once).
pub(super) fn check(problem: &Problem) -> Result<(), SceneError> {
    let film = &problem.film;
    let e0 = problem.voltage.at(0.0);
    let l3 = film
        .homogeneous_lambda3(e0)
        .map_err(|e| no_homogeneous_state(film, e0, e))?;
    let initial = &problem.initial;
    let noise_only = Initial {
        modes: Vec::new(),
        ..initial.clone()
    };
    if let Err(why) = inside(film, e0, l3, &noise_only) {
        return Err(invalid("initial.noise", why));
    }
    inside(film, e0, l3, initial).map_err(|why| invalid("initial.modes", why))?;
    let least = l3 - initial.spread();
    match problem.runaway_lambda3 {
        Some(r) if r >= least => Err(invalid(
            "time.runaway_lambda3",
            format!(
                "must be below the initial field's least lambda3, {} (the homogeneous state {} at \
                 E(0) = {} less noise + sum of |amplitudes|); at or above it the run stops at once (got {})",
                Num(least),
                Num(l3),
                Num(e0),
                Num(r)
            ),
        )),
        _ => Ok(()),
    }
}

/// Whether the field lambda3^0 -/+ `initial`'s spread stays > 0 and the model is defined and finite
/// at both ends; if not, why (what is allowed).
fn inside(film: &Film, e0: f64, l3: f64, initial: &Initial) -> Result<(), String> {
    let spread = initial.spread();
    if spread >= l3 {
        return Err(format!(
            "noise + sum of |amplitudes| = {} must be < {}, the homogeneous lambda3 at E(0) = {}, \
             so that lambda3 stays > 0",
            Num(spread),
            Num(l3),
            Num(e0)
        ));
    }
    for end in [l3 - spread, l3 + spread] {
        let finite = film.density(end, e0).and_then(|d| {
            if [d.phi, d.a1, d.a2]
                .iter()
                .all(|j| j.v.is_finite() && j.d.is_finite() && j.dd.is_finite())
            {
                Ok(())
            } else {
                Err(ModelError::InvalidParameter {
                    name: "lambda3",
                    value: end,
                    allowed: "the film energy must be finite there",
                })
            }
        });
        finite.map_err(|e| {
            format!(
                "the initial field reaches lambda3 = {} ({} at E(0) = {}, -/+ noise + sum of \
                 |amplitudes| = {}), outside the model's domain: {e}",
                Num(end),
                Num(l3),
                Num(e0),
                Num(spread)
            )
        })?;
    }
    Ok(())
}

/// The error of a film without a homogeneous state at E(0), naming the key to change: the voltage
/// if the film has a state at E = 0, else the load the film cannot carry.
fn no_homogeneous_state(film: &Film, e0: f64, err: ModelError) -> SceneError {
    let why = format!("the film has no homogeneous state at E(0) = {} ({err})", Num(e0));
    if e0 > 0.0 && film.homogeneous_lambda3(0.0).is_ok() {
        return invalid(
            "voltage.points",
            format!("{why}; it has one at E = 0: start the protocol at a lower E"),
        );
    }
    let key = match *film {
        Film::Constrained { .. } => "film.stretch",
        Film::Unconstrained { closure, material } => match closure {
            Closure::Equibiaxial { dead_load } if dead_load != 0.0 => "film.dead_load",
            Closure::Equibiaxial { .. } => "film.material",
            Closure::FixedLambda1 { lambda1, traction } => {
                let unloaded = Film::Unconstrained {
                    material,
                    closure: Closure::FixedLambda1 { lambda1, traction: 0.0 },
                };
                if traction != 0.0 && unloaded.homogeneous_lambda3(e0).is_ok() {
                    "film.dead_load"
                } else {
                    "film.lambda1"
                }
            }
        },
    };
    invalid(key, format!("{why}; allowed are values under which the film has one"))
}
