//! The recorder: an observer that queues each output for a writer thread.
//!
//! The solver's side ([`Recorder::observe`]) only copies lambda3 into an f32 buffer (recycled from
//! the writer thread once written) and sends it down a bounded queue of `QUEUE` (one) outputs:
//! when the writer falls behind the solver waits, so nothing is ever dropped. The writer thread
//! builds the three messages of the output and writes them as two zstd chunks, each flushed to
//! the file: the stats and the grid, then the image (a reader of the fields leaves the image's
//! chunk compressed, [`super::reader::read_skipping`]).
//!
//! The file is written under its own name beside the target, [`partial_path`]
//! (`run.partial-1234.mcap` for `run.mcap`: it says what it is and still opens as MCAP), and
//! moved into place whole once its footer is written and synced, whatever ended the run (completed,
//! runaway, breakdown, interrupted, failed): a reader of the target never finds a part of a recording, two
//! concurrent runs never write into one file, and a killed run leaves the previous recording
//! intact beside its own partial file. With `overwrite` the move replaces an existing target; without,
//! a target that appeared during the run is never replaced ([`crate::io::atomic::place`]): the
//! error names both files and the finished recording stays in its partial file. A recording that
//! cannot be written to its end (a full disk) stays in its partial file too, unfinished (nothing
//! is written after the chunk the error tore) and readable up to its last complete chunk; so does
//! one whose [`Recorder`] is dropped without [`Recorder::finish`].

use std::collections::BTreeMap;
use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Seek};
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{channel, sync_channel, Receiver, Sender, SyncSender};
use std::thread::JoinHandle;
use std::time::{SystemTime, UNIX_EPOCH};

use foxglove::schemas::{Grid, RawImage};
use foxglove::Encode;
use mcap::records::{MessageHeader, Metadata};
use mcap::{Attachment, Compression, WriteOptions, Writer};

use super::messages::{
    encode_grid, encode_image, log_time, Stats, EPOCH, EPOCH_NS, STATS_SCHEMA, STATS_SCHEMA_NAME, T_MAX,
};
use super::{
    RecordError, META_END, META_RANGE, META_RUN, SCENE_ATTACHMENT, SCENE_MEDIA_TYPE, TOPIC_GRID, TOPIC_IMAGE,
    TOPIC_STATS,
};
use crate::engine::StepSize;
use crate::io::atomic::{create_parent, place};
use crate::io::colormap::Colormap;
use crate::model::ModelError;
use crate::number::Num;
use crate::run::{initial_field, Frame, Problem, Summary};
use crate::scene::Scene;

/// Outputs that may wait for the writer before the solver blocks. One: at most three f32 copies
/// of lambda3 exist (being written, queued, being queued) and one encoded message, 4 + 4 + 4 + 4
/// MB at 1024^2 (the peak-memory bound); a deeper queue only absorbs jitter, at 4 MB an output.
const QUEUE: usize = 1;
/// Upper end of the colormap over the largest initial lambda3: room for the crests that rise as
/// the troughs thin (creasing-stripes ends with crests at 1.46 x its initial thickness).
const RANGE_HEADROOM: f64 = 1.5;

/// The colormap range of a problem, fixed before the run: [0, 1.5 x max of the initial field].
/// lambda3 = 0 is total thinning; the initial field is the thickest the film is at E(0).
pub fn colour_range(problem: &Problem) -> Result<(f64, f64), ModelError> {
    let u0 = initial_field(problem)?;
    let max = u0.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    Ok((0.0, RANGE_HEADROOM * max))
}

/// One output on its way to the writer.
struct Output {
    t: f64,
    stats: Stats,
    values: Vec<f32>,
}

/// What the writer thread is sent: an output, or how the run ended (the [`META_END`] record).
enum Job {
    Output(Output),
    End(BTreeMap<String, String>),
}

/// Channel ids.
struct Channels {
    grid: u16,
    image: u16,
    stats: u16,
}

/// Where the file's last whole record ends: the writer's file offset after a flush, read through
/// a second handle on the file (a `try_clone`, which shares the offset). An unfinished file is cut
/// back there ([`WriterThread::abandon`]).
struct WholeEnd {
    file: File,
    at: u64,
}

impl WholeEnd {
    fn new(file: &File) -> std::io::Result<Self> {
        Ok(Self {
            file: file.try_clone()?,
            at: 0,
        })
    }

    /// Note the writer's offset; called right after a flush, when all written is whole (a
    /// flushed chunk has its header filled in and the offset back at its end).
    fn mark(&mut self) -> std::io::Result<()> {
        self.at = self.file.stream_position()?;
        Ok(())
    }
}

/// What the writer thread owns.
struct WriterThread {
    /// the file being written
    path: PathBuf,
    /// where it goes when finished, and whether it may replace a file there
    target: PathBuf,
    overwrite: bool,
    writer: Writer<BufWriter<File>>,
    whole: WholeEnd,
    channels: Channels,
    map: Colormap,
    n: [usize; 2],
    spacing: [f64; 2],
}

/// A recording in progress.
pub struct Recorder {
    path: PathBuf,
    queue: Option<SyncSender<Job>>,
    spare: Receiver<Vec<f32>>,
    thread: Option<JoinHandle<Result<u64, RecordError>>>,
}

/// An MCAP error at `path`; an I/O error inside it (a full disk, from the file or through the
/// zstd stream) is reported as that I/O error, whose text says what happened.
fn mcap_err(path: &Path) -> impl Fn(mcap::McapError) -> RecordError + '_ {
    move |source| match source {
        mcap::McapError::Io(source) => io_err(path)(source),
        source => RecordError::Mcap {
            path: path.to_path_buf(),
            source,
        },
    }
}

fn io_err(path: &Path) -> impl Fn(std::io::Error) -> RecordError + '_ {
    move |source| RecordError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// The partial file of a recording at `target`, the `k`-th tried: `<stem>.partial-<pid>.mcap`
/// beside it (`-<k>` after the pid from the second on: a process id is reused, e.g. by containers,
/// while a killed run's partial file stays), keeping the target's extension.
pub fn partial_path(target: &Path, k: u32) -> PathBuf {
    let stem = target.file_stem().unwrap_or_default().to_string_lossy();
    let mut name = format!("{stem}.partial-{}", std::process::id());
    if k > 0 {
        name.push_str(&format!("-{k}"));
    }
    if let Some(ext) = target.extension() {
        name.push('.');
        name.push_str(&ext.to_string_lossy());
    }
    target.with_file_name(name)
}

/// Partial files tried before giving up (each an existing one of this process id).
const PARTIAL_TRIES: u32 = 100;

/// Open a new partial file for a recording at `target`, returning it and its path: the directory
/// is created; an existing target is an error unless `overwrite` (checked again when the file is
/// placed).
fn open(target: &Path, overwrite: bool) -> Result<(File, PathBuf), RecordError> {
    create_parent(target).map_err(io_err(target))?;
    if !overwrite && target.symlink_metadata().is_ok() {
        return Err(RecordError::Exists {
            path: target.to_path_buf(),
        });
    }
    let mut k = 0;
    loop {
        let partial = partial_path(target, k);
        match OpenOptions::new().write(true).create_new(true).open(&partial) {
            Ok(file) => return Ok((file, partial)),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists && k + 1 < PARTIAL_TRIES => k += 1,
            Err(e) => return Err(io_err(&partial)(e)),
        }
    }
}

/// The [`META_RUN`] record of a scene.
fn run_metadata(scene: &Scene) -> BTreeMap<String, String> {
    let p = &scene.problem;
    let step = match p.step {
        StepSize::Fixed(dt) => format!("dt={}", Num(dt)),
        StepSize::Adaptive { tolerance, .. } => format!("tolerance={}", Num(tolerance)),
    };
    let e_c = p.film.threshold().map_or("none".to_string(), |e| Num(e).to_string());
    [
        ("version", crate::VERSION.to_string()),
        ("name", p.name.clone()),
        ("seed", p.initial.seed.to_string()),
        ("grid", format!("{}x{}", p.grid.n[0], p.grid.n[1])),
        ("length", format!("{}x{}", Num(p.grid.length[0]), Num(p.grid.length[1]))),
        ("scheme", p.scheme.name.to_string()),
        ("step", step),
        ("t_end", Num(p.t_end).to_string()),
        ("every", Num(p.every).to_string()),
        ("e_c", e_c),
        ("epoch", EPOCH.to_string()),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v))
    .chain(p.units.iter().flat_map(numbers))
    .collect()
}

/// The numeric fields of `record` (a struct of numbers and optional numbers) as metadata entries,
/// the null ones left out.
fn numbers(record: impl serde::Serialize) -> Vec<(String, String)> {
    match serde_json::to_value(record) {
        Ok(serde_json::Value::Object(m)) => m
            .into_iter()
            .filter_map(|(k, v)| v.as_f64().map(|x| (k, Num(x).to_string())))
            .collect(),
        _ => Vec::new(),
    }
}

/// The [`META_END`] record of a summary (or of a run that failed with `error`).
fn end_metadata(ending: Result<&Summary, &str>) -> BTreeMap<String, String> {
    let mut m = BTreeMap::new();
    match ending {
        Ok(s) => {
            m.insert("status".to_string(), s.status.to_string());
            if let Some(r) = &s.reason {
                m.insert("reason".to_string(), r.clone());
            }
            let f = &s.failure;
            m.insert("mechanism".to_string(), f.mechanism.to_string());
            if let (Some(e), Some(t)) = (f.e_failure, f.t_failure) {
                m.insert("e_failure".to_string(), Num(e).to_string());
                m.insert("t_failure".to_string(), Num(t).to_string());
            }
            if let Some(e) = f.e_fold {
                m.insert("e_fold".to_string(), Num(e).to_string());
            }
            let r = &s.resolution;
            m.insert("resolved".to_string(), r.resolved.to_string());
            m.insert("long_wave".to_string(), r.long_wave.to_string());
            if let Some(w) = r.fastest_wavelength {
                m.insert("fastest_wavelength".to_string(), Num(w).to_string());
            }
            m.insert("steps".to_string(), s.steps.to_string());
            m.insert("rejected_steps".to_string(), s.rejected_steps.to_string());
            m.insert("t_final".to_string(), Num(s.t_final).to_string());
            m.insert("e_final".to_string(), Num(s.e_final).to_string());
            m.insert("wall_seconds".to_string(), Num(s.wall_seconds).to_string());
            m.extend(s.physical.iter().flat_map(numbers));
        }
        Err(error) => {
            m.insert("status".to_string(), "failed".to_string());
            m.insert("reason".to_string(), error.to_string());
        }
    }
    m
}

/// The scene attachment ([`SCENE_ATTACHMENT`]) and the [`META_RUN`] record. Each is written
/// outside any chunk (the mcap writer closes the open chunk first).
fn write_scene_records(writer: &mut Writer<BufWriter<File>>, scene: &Scene) -> Result<(), mcap::McapError> {
    let now = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(EPOCH_NS, |d| d.as_nanos() as u64);
    writer.attach(&Attachment {
        log_time: EPOCH_NS,
        create_time: now,
        name: SCENE_ATTACHMENT.to_string(),
        media_type: SCENE_MEDIA_TYPE.to_string(),
        data: scene.source.as_bytes().into(),
    })?;
    writer.write_metadata(&Metadata {
        name: META_RUN.to_string(),
        metadata: run_metadata(scene),
    })
}

/// The three schemas and channels, the colormap range `(lo, hi)` in the lambda3 channels'
/// metadata. The mcap writer puts them in the open chunk (opening one if needed).
fn add_channels(writer: &mut Writer<BufWriter<File>>, (lo, hi): (f64, f64)) -> Result<Channels, mcap::McapError> {
    let schema = |s: Option<foxglove::Schema>| s.expect("foxglove's well-known types carry their schema");
    let grid_schema = schema(Grid::get_schema());
    let image_schema = schema(RawImage::get_schema());
    let grid_id = writer.add_schema(&grid_schema.name, &grid_schema.encoding, &grid_schema.data)?;
    let image_id = writer.add_schema(&image_schema.name, &image_schema.encoding, &image_schema.data)?;
    let stats_id = writer.add_schema(STATS_SCHEMA_NAME, "jsonschema", STATS_SCHEMA.as_bytes())?;
    let mut range = BTreeMap::new();
    range.insert(META_RANGE[0].to_string(), Num(lo).to_string());
    range.insert(META_RANGE[1].to_string(), Num(hi).to_string());
    let mut image_meta = range.clone();
    image_meta.insert("colormap".to_string(), "viridis".to_string());
    image_meta.insert(
        "orientation".to_string(),
        "top row = largest X2, X1 to the right".to_string(),
    );
    Ok(Channels {
        grid: writer.add_channel(grid_id, TOPIC_GRID, &Grid::get_message_encoding(), &range)?,
        image: writer.add_channel(image_id, TOPIC_IMAGE, &RawImage::get_message_encoding(), &image_meta)?,
        stats: writer.add_channel(stats_id, TOPIC_STATS, "json", &BTreeMap::new())?,
    })
}

/// The MCAP writer on `file` (the partial file at `path`) with the header, scene attachment,
/// [`META_RUN`] record, schemas and channels written (the last two in the first output's chunk),
/// and the end of the records before that chunk.
fn begin(
    file: File,
    path: &Path,
    scene: &Scene,
    range: (f64, f64),
) -> Result<(Writer<BufWriter<File>>, Channels, WholeEnd), RecordError> {
    let merr = mcap_err(path);
    let mut whole = WholeEnd::new(&file).map_err(io_err(path))?;
    // two chunks per output (flushed by hand below), compressed on the writer thread itself
    let mut writer = WriteOptions::new()
        .compression(Some(Compression::Zstd))
        .compression_level(1)
        .compression_threads(0)
        .chunk_size(None)
        .library(format!("thinning {}", crate::VERSION))
        .create(BufWriter::new(file))
        .map_err(&merr)?;
    // The attachment and the run record first: each closes the open chunk, and a chunk closed
    // before any message is indexed with message_start_time 0 (Foxglove then starts its
    // timeline in 1970). The schemas and channels then open the first chunk, which the first
    // output's stats and grid join and close: every chunk starts at an output's log time.
    write_scene_records(&mut writer, scene).map_err(&merr)?;
    // no chunk is open yet: this only hands the records so far to the file
    writer.flush().map_err(&merr)?;
    whole.mark().map_err(io_err(path))?;
    let channels = add_channels(&mut writer, range).map_err(&merr)?;
    Ok((writer, channels, whole))
}

impl Recorder {
    /// Create the recording of `scene` for `path`: its partial file ([`partial_path`]) with the
    /// header, scene attachment, [`META_RUN`] record, schemas and channels, and the writer thread.
    /// Fails before the run if the path exists (without `overwrite`) or cannot be written; the
    /// partial file is then removed.
    pub fn create(path: &Path, scene: &Scene, overwrite: bool) -> Result<Self, RecordError> {
        let problem = &scene.problem;
        if problem.t_end > T_MAX {
            return Err(RecordError::TimeRange {
                t_end: problem.t_end,
                max: T_MAX,
            });
        }
        let (lo, hi) = colour_range(problem)?;
        let (file, partial) = open(path, overwrite)?;
        let started = begin(file, &partial, scene, (lo, hi)).and_then(|(writer, channels, whole)| {
            let work = WriterThread {
                path: partial.clone(),
                target: path.to_path_buf(),
                overwrite,
                writer,
                whole,
                channels,
                map: Colormap::new(lo, hi),
                n: problem.grid.n,
                spacing: problem.grid.spacing(),
            };
            let (queue, jobs) = sync_channel(QUEUE);
            let (give_back, spare) = channel();
            let thread = std::thread::Builder::new()
                .name("mcap-writer".to_string())
                .spawn(move || work.run(jobs, give_back))
                .map_err(io_err(&partial))?;
            Ok(Self {
                path: path.to_path_buf(),
                queue: Some(queue),
                spare,
                thread: Some(thread),
            })
        });
        if started.is_err() {
            // nothing was recorded yet; the error to report is the one above
            let _ = std::fs::remove_file(&partial);
        }
        started
    }

    /// Queue one output. Breaks (stopping the run) if the writer has failed; [`Self::finish`] then
    /// says why.
    pub fn observe(&mut self, f: &Frame<'_>) -> ControlFlow<()> {
        let Some(queue) = &self.queue else {
            return ControlFlow::Break(());
        };
        let mut values = self.spare.try_recv().unwrap_or_default();
        values.clear();
        values.extend(f.lambda3.iter().map(|&v| v as f32));
        let output = Output {
            t: f.output.diagnostics.t,
            stats: f.output.diagnostics,
            values,
        };
        match queue.send(Job::Output(output)) {
            Ok(()) => ControlFlow::Continue(()),
            Err(_) => {
                // the writer thread has stopped on an error
                self.queue = None;
                ControlFlow::Break(())
            }
        }
    }

    /// Write how the run ended (its summary, or the error that stopped it), the summary section
    /// and the footer, and move the file into place; wait for the writer. Returns the number of
    /// outputs written.
    pub fn finish(mut self, ending: Result<&Summary, &str>) -> Result<u64, RecordError> {
        if let Some(queue) = self.queue.take() {
            // a failed send means the writer stopped on an error, which join reports
            let _ = queue.send(Job::End(end_metadata(ending)));
        }
        let thread = self.thread.take().expect("finish consumes the recorder");
        thread.join().map_err(|_| RecordError::Panicked {
            path: self.path.clone(),
        })?
    }
}

impl WriterThread {
    /// Write outputs until the end, then finish the file, sync it and move it into place. On an
    /// error, or when the recorder is dropped without [`Recorder::finish`] (an error after
    /// [`Recorder::create`], a panic), the file is left unfinished in its partial file
    /// ([`Self::abandon`]): a run that did not end never replaces the target.
    fn run(mut self, jobs: Receiver<Job>, give_back: Sender<Vec<f32>>) -> Result<u64, RecordError> {
        match self.record(jobs, give_back) {
            Ok((written, true)) => self.close().map(|()| written),
            Ok((written, false)) => {
                self.abandon();
                Ok(written)
            }
            Err(e) => {
                self.abandon();
                Err(e)
            }
        }
    }

    /// Write outputs until the end; then, if the run's end was sent, the [`META_END`] record, the
    /// summary section and the footer. Returns the outputs written and whether the end was sent.
    fn record(&mut self, jobs: Receiver<Job>, give_back: Sender<Vec<f32>>) -> Result<(u64, bool), RecordError> {
        let mut written: u64 = 0;
        let mut buf = Vec::new();
        for job in jobs {
            match job {
                Job::Output(out) => {
                    self.write(&out, written as u32, &mut buf)?;
                    written += 1;
                    // the recorder may be gone already: then nobody needs the buffer
                    let _ = give_back.send(out.values);
                }
                Job::End(metadata) => {
                    let merr = mcap_err(&self.path);
                    self.writer
                        .write_metadata(&Metadata {
                            name: META_END.to_string(),
                            metadata,
                        })
                        .map_err(&merr)?;
                    self.writer.finish().map_err(&merr)?;
                    return Ok((written, true));
                }
            }
        }
        Ok((written, false))
    }

    /// Flush and sync the finished file and move it into place.
    fn close(self) -> Result<(), RecordError> {
        let file = self
            .writer
            .into_inner()
            .into_inner()
            .map_err(|e| io_err(&self.path)(e.into_error()))?;
        file.sync_all().map_err(io_err(&self.path))?;
        drop(file);
        place(&self.path, &self.target, self.overwrite).map_err(|source| RecordError::Place {
            partial: self.path.clone(),
            path: self.target.clone(),
            source,
        })
    }

    /// Close the file without finishing it, cut back to the end of its last whole record, so
    /// that it reads as unfinished. Dropped, mcap's `Writer` would write the summary section and
    /// footer after the chunk being written, torn by an error or only begun (its header still the
    /// placeholder of unknown length), and the file would read as corrupt. `into_inner` takes
    /// the stream out without writing anything; the bytes its `BufWriter` still holds, a part of
    /// that chunk at most, are dropped, and the part the file took is cut off. A file that cannot
    /// be cut keeps it.
    fn abandon(self) {
        let (file, _torn) = self.writer.into_inner().into_parts();
        drop(file);
        let _ = self.whole.file.set_len(self.whole.at);
    }

    /// The three messages of one output, as two chunks flushed to the file: the stats and the
    /// grid, then the image.
    fn write(&mut self, out: &Output, sequence: u32, buf: &mut Vec<u8>) -> Result<(), RecordError> {
        let merr = mcap_err(&self.path);
        let time = log_time(out.t);
        let header = |channel_id| MessageHeader {
            channel_id,
            sequence,
            log_time: time,
            publish_time: time,
        };
        // /stats first: a reader has the diagnostics of an output before its field
        buf.clear();
        serde_json::to_writer(&mut *buf, &out.stats).expect("stats are plain numbers");
        self.writer
            .write_to_known_channel(&header(self.channels.stats), buf)
            .map_err(&merr)?;
        encode_grid(self.n, self.spacing, &out.values, time, buf);
        self.writer
            .write_to_known_channel(&header(self.channels.grid), buf)
            .map_err(&merr)?;
        self.writer.flush().map_err(&merr)?;
        self.whole.mark().map_err(io_err(&self.path))?;
        encode_image(self.n, &out.values, &self.map, time, buf);
        self.writer
            .write_to_known_channel(&header(self.channels.image), buf)
            .map_err(&merr)?;
        self.writer.flush().map_err(&merr)?;
        self.whole.mark().map_err(io_err(&self.path))
    }
}

impl Drop for Recorder {
    /// Dropped without [`Recorder::finish`] (an error after [`Recorder::create`], a panic in the
    /// run): the writer stops after the outputs queued and leaves its partial file unfinished
    /// where it is; the target is not touched.
    fn drop(&mut self) {
        self.queue.take();
        if let Some(thread) = self.thread.take() {
            // nothing is left to report to
            let _ = thread.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn partial_files_keep_the_extension_and_an_existing_target() {
        let pid = std::process::id();
        let p = |t: &str, k| partial_path(Path::new(t), k).display().to_string();
        assert_eq!(p("out/run.mcap", 0), format!("out/run.partial-{pid}.mcap"));
        assert_eq!(p("a.b.mcap", 2), format!("a.b.partial-{pid}-2.mcap"));
        assert_eq!(p("run", 0), format!("run.partial-{pid}"));

        let dir = std::env::temp_dir().join(format!("thinning-open-{pid}"));
        let path = dir.join("a/b/rec.mcap");
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, b"keep").unwrap();
        assert!(matches!(open(&path, false), Err(RecordError::Exists { .. })));
        // a file in the way of the directory is named
        let e = open(&path.join("x.mcap"), false).unwrap_err().to_string();
        assert!(e.contains(&format!("'{}' is not a directory", path.display())), "{e}");
        // with overwrite the target is left alone until the recording is placed; a partial file
        // of this process id that is in the way is kept too
        let (_, first) = open(&path, true).unwrap();
        std::fs::write(&first, b"killed").unwrap();
        let (_, second) = open(&path, true).unwrap();
        assert_eq!(second, partial_path(&path, 1));
        assert_eq!(std::fs::read(&path).unwrap(), b"keep");
        assert_eq!(std::fs::read(&first).unwrap(), b"killed");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// An error between [`Recorder::create`] and [`Recorder::finish`] drops the recorder: the
    /// previous recording at the target stays byte for byte, even with `overwrite`; the outputs
    /// written stay in the partial file, which reads as unfinished (no summary, no corruption).
    #[test]
    fn a_recorder_dropped_unfinished_leaves_the_target_as_it_was() {
        let dir = std::env::temp_dir().join(format!("thinning-dropped-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let target = dir.join("run.mcap");
        std::fs::write(&target, b"the previous recording").unwrap();
        let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/creasing-spots.toml"));
        let sets = ["grid.n=[16,16]".to_string(), "time.t_end=2".to_string()];
        let scene = Scene::parse(&text.unwrap(), &sets).unwrap();
        for outputs in [false, true] {
            let mut recorder = Recorder::create(&target, &scene, true).unwrap();
            let written = if outputs {
                crate::run::run(&scene.problem, &mut |f| recorder.observe(f))
                    .unwrap()
                    .series
                    .len()
            } else {
                0
            };
            drop(recorder);
            let kept = std::fs::read(&target).unwrap() == b"the previous recording";
            assert!(kept, "the target was replaced");
            let partial = partial_path(&target, 0);
            let i = crate::record::inspect(&partial).unwrap();
            assert!(!i.finished && i.corrupt.is_none(), "{i:?}");
            assert_eq!(i.outputs as usize, written);
            std::fs::remove_file(&partial).unwrap();
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
