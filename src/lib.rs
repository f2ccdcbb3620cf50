//! `thinning`: catastrophic thinning of dielectric elastomer films.
//!
//! Conventions (docs/model.md section 1; equation numbers such as (5.1), and "MODEL 3a" for its
//! section 3a, in the docs are that document's): lengths in undeformed film thicknesses, stresses and energies in the
//! infinitesimal shear modulus mu = 2 W'(3), E = sqrt(eps/mu) V/h, time in eta/mu.
//!
//! Layers, lowest first (nothing imports from a layer above it): [`number`] (how numbers are
//! written in messages), [`model`] (materials, films, thresholds, the linear theory; pure),
//! [`paper`] (the paper's table and figures computed from the model, as plain structs), [`io`]
//! (file formats: CSV, plots, units, npy, VTK, files replaced whole), [`protocol`] (voltage),
//! [`engine`] (grid, transforms, flow, schemes, stepper), [`diagnostics`] (amplitude, growth
//! rate, pattern of a state), [`run`] (a problem driven to its end), [`scene`] (TOML parsed and
//! validated into a problem), [`study`] (run time against error, stress sweeps, the transform
//! timing harness, parameter sweeps, the calibration of a material), [`report`] (the studies'
//! files: a sweep's directory and phase maps, work-precision ladders, calibration data and
//! figures; the linear theory's reports of one film), [`record`] (MCAP recordings of runs, read
//! back and rendered; a run with its recorder); above them all, the command line (the binary's
//! `src/cli`) and the Python module (`python/`).
//!
//! # Example
//!
//! The default scene on a small grid, run to t = 1: the film is still below its threshold, so
//! the run completes, one output every 0.25 plus the initial one, and the noise has not grown.
//!
//! ```
//! use std::ops::ControlFlow;
//!
//! use thinning::run::{run, Status};
//! use thinning::scene::{Scene, DEFAULT_SCENE};
//!
//! let sets = ["grid.n=[16,16]", "time.t_end=1.0"].map(String::from);
//! let scene = Scene::parse(DEFAULT_SCENE, &sets)?;
//! let summary = run(&scene.problem, &mut |_frame| ControlFlow::Continue(()))?;
//! assert_eq!(summary.status, Status::Completed);
//! assert_eq!(summary.t_final, 1.0);
//! assert_eq!(summary.series.len(), 5);
//! let e_c = summary.e_c.expect("a constrained neo-Hookean film has a threshold");
//! assert!(summary.e_final < e_c && summary.e_onset.is_none());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

/// The crate's version (`thinning --version`, the recordings' metadata, `thinning.__version__`).
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

pub mod diagnostics;
pub mod engine;
pub mod io;
pub mod model;
pub mod number;
pub mod paper;
pub mod protocol;
pub mod record;
pub mod report;
pub mod run;
pub mod scene;
pub mod study;
