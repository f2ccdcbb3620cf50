//! Recordings of runs in MCAP, for the Foxglove app, for `thinning render` and for tests.
//!
//! A [`Recorder`] is an observer the CLI registers with [`crate::run::run`]: at every output it
//! copies lambda3 (as f32) and the diagnostics into a bounded queue, and a writer thread encodes,
//! colours, compresses (zstd, one thread: rayon keeps the cores) and writes them. Each output time
//! is two chunks (its stats and grid, then its image, which the readers of fields skip), each
//! flushed to the file as soon as it is written, so a killed run leaves every output
//! but the last few readable in the recording's partial file; a finished one is moved into place
//! whole (see [`writer`]). [`Recorder::finish`] writes how the run ended and the summary
//! section; its error is the caller's to report.
//!
//! The file (pinned names):
//! - topics [`TOPIC_GRID`] (`foxglove.Grid`, protobuf), [`TOPIC_IMAGE`] (`foxglove.RawImage`,
//!   protobuf, `rgb8`, colormap range in the channel metadata), [`TOPIC_STATS`] (JSON with a JSON
//!   Schema), one message of each per output time, all at `log_time` = [`messages::EPOCH_NS`] +
//!   simulated time in ns (see [`messages`]);
//! - attachment [`SCENE_ATTACHMENT`] (`application/toml`): the scene with its overrides, from which
//!   `thinning run --from-mcap` re-runs the recording;
//! - metadata [`META_RUN`] (crate version, scene name, seed, grid, scheme, step, E_c, epoch) at the
//!   start and [`META_END`] (status, reason, the failure verdict, steps, final time and field) at the end.
//!
//! Reading ([`reader`]) streams the file record by record with memory bounded by one chunk, and
//! reads a file without its footer (a killed run) up to its last complete chunk.
//! [`recorded`] runs a problem with its recorder.
//! [`export`] writes a recording's outputs for numpy (`.npz`) and ParaView (`.vti`, `.pvd`).
//! [`layout`](mod@layout) fits a Foxglove layout to a recording (the camera on its grid, colours
//! over its lambda3 range).

pub use crate::io::colormap;
pub mod export;
pub mod inspect;
pub mod layout;
pub mod messages;
pub mod reader;
pub mod recorded;
pub mod render;
pub mod writer;

use std::path::PathBuf;

use thiserror::Error;

use crate::number::Num;

pub use colormap::Colormap;
pub use inspect::{inspect, Inspection};
pub use layout::{fit, layout, Fit};
pub use messages::{BadMessage, GridField, ImageField, Stats};
pub use reader::{read, Ending, Item};
pub use render::{render, RenderOptions, RenderTarget};
pub use writer::{colour_range, Recorder};

/// The lambda3 field as a `foxglove.Grid`.
pub const TOPIC_GRID: &str = "/lambda3";
/// The lambda3 field through the colormap, a `foxglove.RawImage`.
pub const TOPIC_IMAGE: &str = "/lambda3/image";
/// The diagnostics of each output, JSON.
pub const TOPIC_STATS: &str = "/stats";
/// Name of the scene attachment.
pub const SCENE_ATTACHMENT: &str = "scene.toml";
/// Media type of the scene attachment.
pub const SCENE_MEDIA_TYPE: &str = "application/toml";
/// Metadata record written at the start.
pub const META_RUN: &str = "thinning";
/// Metadata record written at the end: how the run ended.
pub const META_END: &str = "thinning.end";
/// Channel metadata keys of the colormap range (on both lambda3 topics).
pub const META_RANGE: [&str; 2] = ["lambda3_min", "lambda3_max"];

/// Why a finished recording was not moved into place.
fn why_not_placed(source: &std::io::Error) -> String {
    if source.kind() == std::io::ErrorKind::AlreadyExists {
        "that file appeared during the run (pass --overwrite to replace it)".to_string()
    } else {
        source.to_string()
    }
}

/// What can go wrong writing or reading a recording.
#[derive(Debug, Error)]
pub enum RecordError {
    /// The output exists and overwriting was not asked for.
    #[error("'{}' exists; pass --overwrite to replace it", path.display())]
    Exists {
        /// the file
        path: PathBuf,
    },
    /// A file could not be created, opened, read or written.
    #[error("'{}': {source}", path.display())]
    Io {
        /// the file
        path: PathBuf,
        /// why
        source: std::io::Error,
    },
    /// A recording to read that cannot be opened.
    #[error("cannot read recording '{}': {source}", path.display())]
    Open {
        /// the file
        path: PathBuf,
        /// why
        source: std::io::Error,
    },
    /// A recording to read that is not a regular file (a directory, a named pipe, a device).
    #[error("'{}' is {kind}, not a recording: give an MCAP file", path.display())]
    NotAFile {
        /// the path
        path: PathBuf,
        /// what is there, e.g. "a directory"
        kind: &'static str,
    },
    /// A file that does not start as an MCAP recording.
    #[error("'{}' is not an MCAP recording: {source}", path.display())]
    NotMcap {
        /// the file
        path: PathBuf,
        /// what the reader met
        source: mcap::McapError,
    },
    /// The MCAP layer failed.
    #[error("'{}': {source}", path.display())]
    Mcap {
        /// the file
        path: PathBuf,
        /// why
        source: mcap::McapError,
    },
    /// A finished recording that could not be moved from its partial file into place (without
    /// `--overwrite`, a file that appeared at the target during the run is never replaced).
    #[error(
        "the finished recording '{}' was not moved to '{}': {}; it stays where it is",
        partial.display(),
        path.display(),
        why_not_placed(source)
    )]
    Place {
        /// the partial file, which holds the recording
        partial: PathBuf,
        /// the target
        path: PathBuf,
        /// why
        source: std::io::Error,
    },
    /// The writer thread panicked (a defect).
    #[error("'{}': the recording thread panicked", path.display())]
    Panicked {
        /// the file
        path: PathBuf,
    },
    /// A message that is not what its topic promises (see [`messages::BadMessage`]).
    #[error(
        "'{}': bad message on {topic} at output {index} (log time {log_time} ns, t = {}): {message}",
        path.display(),
        messages::sim_time(*log_time)
    )]
    Decode {
        /// the recording
        path: PathBuf,
        /// the topic
        topic: &'static str,
        /// the output: how many messages on the topic came before it
        index: u64,
        /// its log time, ns
        log_time: u64,
        /// which field is wrong, what it holds and what is allowed
        message: String,
    },
    /// A recording without something that was asked for.
    #[error("'{}' has no {what}", path.display())]
    Missing {
        /// the file
        path: PathBuf,
        /// e.g. "scene attachment"
        what: String,
    },
    /// A run whose simulated time does not fit a Foxglove timestamp.
    #[error("time.t_end = {} does not fit a recording's timestamps (at most {max:.3e})", Num(*t_end))]
    TimeRange {
        /// the scene's t_end
        t_end: f64,
        /// the largest allowed
        max: f64,
    },
    /// No colormap range can be chosen (no homogeneous state at E(0)).
    #[error("no colormap range for the recording: {0}")]
    Range(#[from] crate::model::ModelError),
    /// An MCAP file that is not a thinning recording.
    #[error("'{}' is not a thinning recording: it has no '{META_RUN}' metadata record before its channels", path.display())]
    NotThinning {
        /// the file
        path: PathBuf,
    },
    /// A recording damaged after some point (see [`reader::Ending::Corrupt`]).
    #[error(
        "'{}' is corrupt at byte {offset} ({reason}): {outputs} outputs were read before it",
        path.display()
    )]
    Corrupt {
        /// the file
        path: PathBuf,
        /// byte offset of the damaged record
        offset: u64,
        /// what the reader met
        reason: String,
        /// outputs read before it
        outputs: u64,
    },
    /// Frames too large for the format or for the memory available (found before the first
    /// frame is drawn).
    #[error("a frame of {}x{} pixels {why}: lower --scale", size[0], size[1])]
    FrameTooLarge {
        /// width, height in pixels (saturated where they overflow)
        size: [usize; 2],
        /// what they exceed
        why: String,
    },
    /// A recording that changed while it was read twice (an export counts its outputs first).
    #[error(
        "'{}' changed during the export: {first} outputs on the first read, {second} on the second",
        path.display()
    )]
    Changed {
        /// the file
        path: PathBuf,
        /// outputs read the first time
        first: usize,
        /// outputs read the second time
        second: usize,
    },
    /// A rendering could not be drawn or written.
    #[error("cannot render to '{}': {message}", path.display())]
    Render {
        /// the output
        path: PathBuf,
        /// why
        message: String,
    },
}
