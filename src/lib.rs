//! `thinning`: catastrophic thinning of dielectric elastomer films.
//!
//! Conventions (docs/model.md section 1; equation numbers such as (5.1) in the docs are that
//! document's): lengths in undeformed film thicknesses, stresses and energies in the
//! infinitesimal shear modulus mu = 2 W'(3), E = sqrt(eps/mu) V/h, time in eta/mu.
//!
//! Layers, lowest first (nothing imports from a layer above it): [`model`] (materials, films,
//! thresholds; pure), [`protocol`] (voltage), [`engine`] (grid, transforms, flow, schemes,
//! stepper), [`diagnostics`] (amplitude, growth rate, pattern of a state), [`run`] (a problem
//! driven to its end), [`scene`] (TOML parsed and validated into a problem), [`study`] (run time
//! against error, stress sweeps, the transform timing harness), [`record`] (MCAP recordings of
//! runs, read back and rendered), [`io`] (plots, tables, units, files); the command line is the
//! binary's (`src/cli`).

pub mod diagnostics;
pub mod engine;
pub mod io;
pub mod model;
pub mod protocol;
pub mod record;
pub mod run;
pub mod scene;
pub mod study;
