//! Input and output formats: everything that touches files or text formats lives here, never in
//! the model.
//!
//! - [`units`]: dimensional quantities (`20.5kPa`, `0.5mm`) and the voltage scale of MODEL 1;
//! - [`csv`]: the paper's figures ([`crate::paper`]) as CSV, and CSV fields quoted and read back;
//! - [`plot`]: those figures as PNG or SVG, with a bundled font;
//! - [`atomic`]: files replaced whole (a temporary beside them, renamed into place);
//! - [`npy`]: numpy's `.npy` arrays and `.npz` archives;
//! - [`toml`]: TOML read into typed values, its errors located (file, line, column, a caret);
//! - [`vtk`]: VTK XML ImageData (`.vti`) and time series (`.pvd`) for ParaView;
//! - [`colormap`]: viridis, the colour map of recordings, renderings and the linear theory's maps.

pub mod atomic;
pub mod colormap;
pub mod csv;
pub mod npy;
pub mod plot;
pub mod toml;
pub mod units;
pub mod vtk;
