//! `thinning`: catastrophic thinning of dielectric elastomer films.
//!
//! Conventions (MODEL 1): lengths in undeformed film thicknesses, stresses and energies in the
//! infinitesimal shear modulus mu = 2 W'(3), E = sqrt(eps/mu) V/h, time in eta/mu.
//!
//! Layers: [`model`] (materials, films, thresholds; pure), [`engine`] (grid, transforms, flow,
//! schemes, stepper), [`protocol`] (voltage), [`observe`] (diagnostics), [`run`] (a problem
//! driven to its end), [`record`] (MCAP recordings of runs, read back and rendered), [`io`]
//! (scenes, plots, units, files).

pub mod engine;
pub mod io;
pub mod model;
pub mod observe;
pub mod precision;
pub mod protocol;
pub mod record;
pub mod run;
pub mod scene;
pub mod stress;
