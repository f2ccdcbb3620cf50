//! Input and output: everything that touches files or text formats lives here, never in the model.
//!
//! - [`units`]: dimensional quantities (`20.5kPa`, `0.5mm`) and the voltage scale of MODEL 1;
//! - [`table`]: the paper's Table 1, computed from the model;
//! - [`figures`]: the data behind Fig. 4, Fig. 5 and the supplementary figure, as plain structs;
//! - [`csv`]: those figures as long-format CSV;
//! - [`fit_data`]: the measured points of a material calibration, read from CSV;
//! - [`plot`]: those figures as PNG or SVG, with a bundled font;
//! - [`atomic`]: files replaced whole (a temporary beside them, renamed into place);
//! - [`npy`]: numpy's `.npy` arrays and `.npz` archives;
//! - [`vtk`]: VTK XML ImageData (`.vti`) and time series (`.pvd`) for ParaView;
//! - [`colormap`]: viridis, the colour map of recordings, renderings and the linear theory's maps;
//! - [`linear`]: the linear theory's figures (precursor, energy landscape, threshold map) and CSV;
//! - [`sweep`]: a sweep's directory: its runs' files and the results table;
//! - [`results`]: that results table read back;
//! - [`phase_map`]: a sweep's runs over two coordinates, coloured by a column of the table.

pub mod atomic;
pub mod colormap;
pub mod csv;
pub mod figures;
pub mod fit_data;
pub mod linear;
pub mod npy;
pub mod phase_map;
pub mod plot;
pub mod results;
pub mod sweep;
pub mod table;
pub mod units;
pub mod vtk;
pub mod work_precision;
