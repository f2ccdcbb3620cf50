//! The files and reports of the studies ([`crate::study`]) and of the linear theory, read and
//! written in the formats of [`crate::io`]:
//!
//! - [`sweep_dir`]: a sweep's directory: its runs' files and the results table;
//! - [`sweep_run`]: a sweep run into that directory, resumable, its runs several at once;
//! - [`results`]: that results table read back;
//! - [`phase_map`]: a sweep's runs over two coordinates, coloured by a column of the table, and
//!   [`phase_map_plot`], its plot;
//! - [`work_precision`]: a work-precision ladder as CSV and as a log-log plot;
//! - [`fit_data`]: the measured points of a material calibration, read from CSV;
//! - [`fit_figure`]: a calibration's data beside its fitted branches, as a figure;
//! - [`linear`]: the linear theory's reports of one film: its threshold, its precursor at a field.

pub mod fit_data;
pub mod fit_figure;
pub mod linear;
pub mod phase_map;
pub mod phase_map_plot;
pub mod results;
pub mod sweep_dir;
pub mod sweep_run;
pub mod work_precision;
