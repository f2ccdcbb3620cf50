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

/// What a file of type `t` is, for a message that refuses it where a regular file is needed:
/// "a directory", "a named pipe", ...
pub fn file_kind(t: &std::fs::FileType) -> &'static str {
    if t.is_dir() {
        "a directory"
    } else if t.is_file() {
        "a regular file"
    } else {
        special_kind(t).unwrap_or("a special file")
    }
}

#[cfg(unix)]
fn special_kind(t: &std::fs::FileType) -> Option<&'static str> {
    use std::os::unix::fs::FileTypeExt;
    [
        (t.is_char_device(), "a character device"),
        (t.is_block_device(), "a block device"),
        (t.is_fifo(), "a named pipe"),
        (t.is_socket(), "a socket"),
    ]
    .into_iter()
    .find_map(|(is, kind)| is.then_some(kind))
}

#[cfg(not(unix))]
fn special_kind(_: &std::fs::FileType) -> Option<&'static str> {
    None
}
