//! Studies of the solver, built on the run and the engine but no part of either: run time
//! against error over a ladder of steps ([`precision`]), a sweep of films and fields for NaNs and
//! energy rises ([`stress`]), and the timing harness of the transform pair ([`fft_timing`],
//! `thinning bench fft` and `benches/`), parameter sweeps of a scene over a grid of values run
//! several at once ([`sweep`]), a scene refined grid by grid ([`converge`]); and, of the model
//! alone, its calibration to measured loading branches ([`fit`]).

pub mod converge;
pub mod fft_timing;
pub mod fit;
pub mod precision;
pub mod stress;
pub mod sweep;
