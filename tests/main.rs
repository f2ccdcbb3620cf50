//! The integration tests, one module a concern, linked into one test binary (the crate links
//! once, not once a file). `tests/alloc.rs` is a binary of its own: its counting global allocator
//! must see only the step loop it measures.

mod common;

mod bench_fft;
mod check_flow;
mod cli;
mod converge;
mod derivatives;
mod docs;
mod export;
mod failure;
mod fft_scene;
mod figures_kv;
mod fit;
mod flow_skips;
mod fluctuations;
mod growth;
mod layers;
mod linear_theory;
mod linear_values;
mod loaded;
mod long_wave;
mod materials_formula;
mod memory;
mod no_minimiser;
mod outputs;
mod placement;
mod record;
mod reliability;
mod run_ends;
mod scenes;
mod schemes;
mod signals;
mod skips;
mod staged;
mod stress;
mod sweep;
mod sweep_plot;
mod thresholds;
mod typed;
mod units;
mod units_outputs;
mod verdicts;
mod work_precision;
