//! Streaming reads: the file record by record, from the start, with memory bounded by a batch of
//! chunks (2 MiB decompressed, or one chunk when larger).
//!
//! Built on mcap's sans-io [`LinearReader`], which needs neither the summary section nor the
//! footer: a file whose writer was killed reads up to its last complete chunk and the read ends
//! with [`Ending::Unfinished`]. A torn chunk yields nothing: a file without the end magic is fed
//! to the reader only up to the end of its last whole record (`whole_prefix`), because the
//! chunk the writer was writing still has its placeholder header (length, sizes and CRC all
//! ones), whose data the reader would decompress as far as the file goes before any check.

use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::{Read, Seek, SeekFrom};
use std::ops::ControlFlow;
use std::path::Path;
use std::sync::{Mutex, PoisonError};

use foxglove::bytes::Bytes;
use mcap::records::Record;
use mcap::sans_io::{
    LinearReadEvent, LinearReader, LinearReaderOptions, SummaryReadEvent, SummaryReader, SummaryReaderOptions,
};

use super::{RecordError, META_RUN};
use crate::io::file_kind;

/// Longest record the reader accepts (guards memory against a corrupt length field).
const RECORD_LIMIT: usize = 1 << 30;

/// One thing read from a recording, in file order.
#[derive(Debug)]
pub enum Item<'a> {
    /// A channel (before its first message).
    Channel {
        /// topic name
        topic: &'a str,
        /// schema name (empty without a schema)
        schema: &'a str,
        /// message encoding
        encoding: &'a str,
        /// channel metadata
        metadata: &'a BTreeMap<String, String>,
    },
    /// A message.
    Message {
        /// its channel's topic
        topic: &'a str,
        /// log time, ns
        log_time: u64,
        /// the encoded message, a shared slice of the chunk it came in (decoding it from this
        /// `Bytes` can keep slices of it instead of copies)
        data: &'a Bytes,
    },
    /// An attachment.
    Attachment {
        /// attachment name
        name: &'a str,
        /// media type
        media_type: &'a str,
        /// content
        data: &'a [u8],
    },
    /// A metadata record.
    Metadata {
        /// record name
        name: &'a str,
        /// its key-value pairs
        metadata: &'a BTreeMap<String, String>,
    },
}

/// How a read ended.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Ending {
    /// The file has its summary section and footer: the writer finished it.
    Finished,
    /// The file simply stops, before its footer (a killed or still running writer); everything
    /// before the last complete chunk was read.
    Unfinished {
        /// what the reader met instead of the footer
        reason: String,
    },
    /// The file is damaged: a record at `offset` fails its CRC, does not decompress or does not
    /// parse (or a length runs past the end of a file that ends as a finished one); everything
    /// before it was read.
    Corrupt {
        /// byte offset of the damaged record (the chunk holding it, for a message)
        offset: u64,
        /// what the reader met
        reason: String,
    },
    /// The visitor stopped the read.
    Stopped,
}

impl Ending {
    /// An error for a corrupt file at `path` of which `outputs` outputs were read; `Ok` otherwise.
    pub fn check(&self, path: &Path, outputs: u64) -> Result<(), RecordError> {
        match self {
            Ending::Corrupt { offset, reason } => Err(RecordError::Corrupt {
                path: path.to_path_buf(),
                offset: *offset,
                reason: reason.clone(),
                outputs,
            }),
            _ => Ok(()),
        }
    }
}

/// Does `file` end with the MCAP magic, as a finished recording does? The file is left at its
/// start.
fn ends_with_magic(file: &mut File) -> std::io::Result<bool> {
    let mut tail = [0u8; 8];
    let read = file
        .seek(SeekFrom::End(-(tail.len() as i64)))
        .and_then(|_| file.read_exact(&mut tail));
    file.seek(SeekFrom::Start(0))?;
    Ok(read.is_ok() && tail[..] == *mcap::MAGIC)
}

/// The length of the file's records that are whole: walked record by record (opcode, u64
/// length, body) from after the leading magic until a record runs past the end of the file,
/// through a buffer (a record's body is skipped, not read); the whole file if it does not start
/// with the magic (the reader then says it is not MCAP). The file is left at its start.
fn whole_prefix(file: &mut File) -> std::io::Result<u64> {
    let len = file.metadata()?.len();
    let mut buffered = std::io::BufReader::new(&mut *file);
    let mut magic = [0u8; 8];
    if buffered.read_exact(&mut magic).is_err() || magic[..] != *mcap::MAGIC {
        drop(buffered);
        file.seek(SeekFrom::Start(0))?;
        return Ok(len);
    }
    let mut at = magic.len() as u64;
    while at + 9 <= len {
        let mut head = [0u8; 9];
        buffered.read_exact(&mut head)?;
        let body = u64::from_le_bytes(head[1..].try_into().expect("8 bytes"));
        match (at + 9).checked_add(body) {
            Some(end) if end <= len => {
                buffered.seek_relative(i64::try_from(body).expect("inside the file"))?;
                at = end;
            }
            _ => break,
        }
    }
    drop(buffered);
    file.seek(SeekFrom::Start(0))?;
    Ok(at.min(len))
}

/// Whether a read is of a thinning recording: ours write the [`META_RUN`] record before any
/// channel or message.
#[derive(Debug, Default)]
pub struct Provenance {
    seen: bool,
}

impl Provenance {
    /// Note `item`: a channel or message before the [`META_RUN`] record is
    /// [`RecordError::NotThinning`].
    pub fn see(&mut self, item: &Item<'_>, path: &Path) -> Result<(), RecordError> {
        match item {
            Item::Metadata { name, .. } if *name == META_RUN => {
                self.seen = true;
                Ok(())
            }
            Item::Channel { .. } | Item::Message { .. } if !self.seen => Err(RecordError::NotThinning {
                path: path.to_path_buf(),
            }),
            _ => Ok(()),
        }
    }
}

struct ChannelInfo {
    topic: String,
    /// its messages are left out of the read
    skipped: bool,
    schema_id: u16,
    encoding: String,
    metadata: BTreeMap<String, String>,
}

/// The bytes of a recording as mcap's reader asks for them: all of a finished file, the whole
/// records of another; and where the record being read starts.
struct Feed<'a> {
    path: &'a Path,
    file: File,
    /// the file ends with the MCAP magic, as a finished recording does
    finished: bool,
    /// bytes the reader may be given
    limit: u64,
    /// bytes handed to the reader
    fed: u64,
    /// where the record being read starts: the reader asks for exactly the bytes it needs, so
    /// after a record the bytes fed end where the next one starts
    at: u64,
    /// a record was read since the last request
    after_record: bool,
}

impl<'a> Feed<'a> {
    /// Open the recording at `path`, a regular file: anything else is refused before it is opened
    /// (a named pipe's open waits for a writer, and the read seeks), and the file is opened once.
    fn open(path: &'a Path) -> Result<Self, RecordError> {
        let open_error = |source| RecordError::Open {
            path: path.to_path_buf(),
            source,
        };
        let kind = std::fs::metadata(path).map_err(open_error)?.file_type();
        if !kind.is_file() {
            return Err(RecordError::NotAFile {
                path: path.to_path_buf(),
                kind: file_kind(&kind),
            });
        }
        let mut file = File::open(path).map_err(open_error)?;
        let finished = ends_with_magic(&mut file).map_err(|source| io_error(path, source))?;
        let limit = if finished {
            u64::MAX
        } else {
            whole_prefix(&mut file).map_err(|source| io_error(path, source))?
        };
        Ok(Self {
            path,
            file,
            finished,
            limit,
            fed: 0,
            at: 0,
            after_record: false,
        })
    }

    /// Hand the reader the `n` bytes it asks for (fewer at the limit or the end of the file).
    fn request(&mut self, reader: &mut LinearReader, n: usize) -> Result<(), RecordError> {
        if self.after_record {
            self.at = self.fed;
            self.after_record = false;
        }
        let n = n.min(usize::try_from(self.limit - self.fed).unwrap_or(usize::MAX));
        let got = self
            .file
            .read(reader.insert(n))
            .map_err(|source| io_error(self.path, source))?;
        reader.notify_read(got);
        self.fed += got as u64;
        Ok(())
    }

    /// The read's end at an error of the reader: a file that is no MCAP at all (nothing read
    /// yet) is an error; one that breaks off is unfinished, one damaged is corrupt.
    fn failed(&self, e: mcap::McapError, started: bool) -> Result<Ending, RecordError> {
        match e {
            e if !started => Err(RecordError::NotMcap {
                path: self.path.to_path_buf(),
                source: e,
            }),
            mcap::McapError::UnexpectedEof if !self.finished => Ok(Ending::Unfinished {
                reason: mcap::McapError::UnexpectedEof.to_string(),
            }),
            e => Ok(self.corrupt(e.to_string())),
        }
    }

    /// The record being read is damaged.
    fn corrupt(&self, reason: String) -> Ending {
        Ending::Corrupt {
            offset: self.at,
            reason,
        }
    }
}

fn io_error(path: &Path, source: std::io::Error) -> RecordError {
    RecordError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// The data section read so far: the schemas and channels met, and whether the summary
/// section and the footer were reached.
#[derive(Default)]
struct Section<'s> {
    /// topics whose messages are left out
    skip: &'s [&'s str],
    /// the header names thinning as the writer: every channel is in the first chunk
    ours: bool,
    schemas: HashMap<u16, String>,
    channels: HashMap<u16, ChannelInfo>,
    started: bool,
    in_summary: bool,
    footer: bool,
}

impl Section<'_> {
    /// Take one record, handing `visit` what it is to see; a message on a channel not met is
    /// the error (the reason the record is damaged).
    fn take(
        &mut self,
        record: Record<'_>,
        chunk: Option<&Bytes>,
        visit: &mut impl FnMut(Item<'_>) -> ControlFlow<()>,
    ) -> Result<ControlFlow<()>, String> {
        if self.in_summary {
            self.footer |= matches!(record, Record::Footer(_));
            return Ok(ControlFlow::Continue(()));
        }
        Ok(match record {
            Record::Schema { header, .. } => {
                self.schemas.insert(header.id, header.name);
                ControlFlow::Continue(())
            }
            Record::Header(h) => {
                self.ours = h.library.starts_with("thinning ");
                ControlFlow::Continue(())
            }
            Record::Channel(c) => self.channel(c, visit),
            Record::Message { header, data } => match self.channels.get(&header.channel_id) {
                Some(ch) if ch.skipped => ControlFlow::Continue(()),
                Some(ch) => visit(Item::Message {
                    topic: &ch.topic,
                    log_time: header.log_time,
                    // a message of a chunk borrows the chunk's bytes
                    data: &match chunk {
                        Some(chunk) => chunk.slice_ref(&data),
                        None => Bytes::from(data.into_owned()),
                    },
                }),
                None => return Err(format!("message on unknown channel {}", header.channel_id)),
            },
            Record::Attachment { header, data, .. } => visit(Item::Attachment {
                name: &header.name,
                media_type: &header.media_type,
                data: &data,
            }),
            Record::Metadata(m) => visit(Item::Metadata {
                name: &m.name,
                metadata: &m.metadata,
            }),
            Record::DataEnd(_) => {
                self.in_summary = true;
                ControlFlow::Continue(())
            }
            Record::Footer(_) => {
                self.footer = true;
                ControlFlow::Continue(())
            }
            _ => ControlFlow::Continue(()),
        })
    }

    /// Note a channel and show it to `visit`.
    fn channel(
        &mut self,
        c: mcap::records::Channel,
        visit: &mut impl FnMut(Item<'_>) -> ControlFlow<()>,
    ) -> ControlFlow<()> {
        let info = ChannelInfo {
            skipped: self.skip.contains(&c.topic.as_str()),
            topic: c.topic,
            schema_id: c.schema_id,
            encoding: c.message_encoding,
            metadata: c.metadata,
        };
        let flow = visit(Item::Channel {
            topic: &info.topic,
            schema: self.schemas.get(&info.schema_id).map_or("", String::as_str),
            encoding: &info.encoding,
            metadata: &info.metadata,
        });
        self.channels.insert(c.id, info);
        flow
    }

    /// May a chunk with messages on `channel` be left unread, as far as that channel goes? Only
    /// in a recording of ours, where a chunk defines no channel a later chunk needs, and only on
    /// a channel met whose topic is skipped.
    fn skips(&self, channel: u16) -> bool {
        self.ours && self.channels.get(&channel).is_some_and(|c| c.skipped)
    }

    /// How a read that reached the end of what it was given ended.
    fn ending(&self) -> Ending {
        if self.footer {
            Ending::Finished
        } else {
            Ending::Unfinished {
                reason: "no footer".to_string(),
            }
        }
    }
}

/// A batch's decompressed bytes at most (one chunk when larger): the chunks of a batch are
/// decompressed and checked side by side, then their records visited in file order.
const BATCH_BYTES: u64 = 2 << 20;

/// The first batch's bytes: a read that stops early (at the scene, say) decompresses little;
/// each batch doubles the last, up to [`BATCH_BYTES`].
const FIRST_BATCH_BYTES: u64 = 512 << 10;

/// A record read but not yet visited: a chunk (in the batch's slot of that index), or any other
/// record.
enum Pending {
    Chunk(usize),
    Other {
        /// where the record starts in the file
        offset: u64,
        record: Record<'static>,
    },
}

/// A chunk of a batch, its buffers kept from batch to batch.
struct Slot {
    /// where the chunk record starts in the file
    offset: u64,
    header: mcap::records::ChunkHeader,
    compressed: Vec<u8>,
    /// its records, once unpacked
    records: Vec<u8>,
    unpacked: Result<(), String>,
    /// whether the message indexes after the chunk name only skipped channels (`None` before
    /// the first); a skipped chunk is neither decompressed nor checked
    skip: Option<bool>,
}

impl Slot {
    /// The bytes the chunk will hold in memory: compressed if skipped, decompressed otherwise.
    fn held(&self) -> u64 {
        match self.skip {
            Some(true) => self.compressed.len() as u64,
            _ => self.header.uncompressed_size,
        }
    }

    /// Decompress the chunk into `records` and check it against its CRC (when it has one);
    /// a skipped chunk has no records.
    fn unpack(&mut self, zstd: &mut Option<zstd::bulk::Decompressor<'static>>) {
        self.unpacked = if self.skip == Some(true) {
            self.records.clear();
            Ok(())
        } else {
            self.try_unpack(zstd)
        };
    }

    fn try_unpack(&mut self, zstd: &mut Option<zstd::bulk::Decompressor<'static>>) -> Result<(), String> {
        let header = &self.header;
        let size = usize::try_from(header.uncompressed_size)
            .ok()
            .filter(|&n| n <= RECORD_LIMIT)
            .ok_or_else(|| {
                format!(
                    "a chunk of {} bytes decompressed, over the limit of {RECORD_LIMIT}",
                    header.uncompressed_size
                )
            })?;
        self.records.clear();
        match header.compression.as_str() {
            "" => self.records.extend_from_slice(&self.compressed),
            "zstd" => {
                self.records.reserve(size);
                let zstd = match zstd {
                    Some(z) => z,
                    None => zstd.insert(zstd::bulk::Decompressor::new().map_err(|e| format!("zstd: {e}"))?),
                };
                zstd.decompress_to_buffer(&self.compressed, &mut self.records)
                    .map_err(|e| format!("zstd: {e}"))?;
            }
            other => return Err(format!("unsupported compression '{other}'")),
        }
        if self.records.len() != size {
            return Err(format!(
                "a chunk of {} bytes decompressed, its header says {size}",
                self.records.len()
            ));
        }
        let crc = crc32fast::hash(&self.records);
        if header.uncompressed_crc != 0 && crc != header.uncompressed_crc {
            return Err(format!(
                "chunk CRC {crc:#010x} where its header says {:#010x}",
                header.uncompressed_crc
            ));
        }
        Ok(())
    }
}

/// The records read ahead of `visit`, and the bytes their chunks will hold (decompressed, or
/// compressed when skipped; a damaged size saturates rather than overflows).
struct Batch {
    pending: Vec<Pending>,
    slots: Vec<Slot>,
    /// slots in use
    used: usize,
    bytes: u64,
}

impl Batch {
    fn new() -> Self {
        Self {
            pending: Vec::new(),
            slots: Vec::new(),
            used: 0,
            bytes: 0,
        }
    }

    /// Add `record` (at `offset`).
    fn push(&mut self, record: Record<'_>, offset: u64) {
        let (header, data) = match record {
            Record::Chunk { header, data } => (header, data),
            other => {
                let record = other.into_owned();
                return self.pending.push(Pending::Other { offset, record });
            }
        };
        self.bytes = self.bytes.saturating_add(header.uncompressed_size);
        if self.used == self.slots.len() {
            self.slots.push(Slot {
                offset,
                header,
                compressed: data.into_owned(),
                records: Vec::new(),
                unpacked: Ok(()),
                skip: None,
            });
        } else {
            let slot = &mut self.slots[self.used];
            (slot.offset, slot.header, slot.skip) = (offset, header, None);
            slot.compressed.clear();
            slot.compressed.extend_from_slice(&data);
        }
        self.pending.push(Pending::Chunk(self.used));
        self.used += 1;
    }

    /// Note a message index of the chunk just added (they follow it), on a channel whose
    /// messages are `skipped` or not.
    fn index(&mut self, skipped: bool) {
        let Some(&Pending::Chunk(i)) = self.pending.last() else {
            return;
        };
        let slot = &mut self.slots[i];
        self.bytes = self.bytes.saturating_sub(slot.held());
        slot.skip = Some(slot.skip.unwrap_or(true) && skipped);
        self.bytes = self.bytes.saturating_add(slot.held());
    }

    /// The batch's chunks to unpack, shared by the threads that unpack them.
    fn work(&mut self) -> Mutex<std::slice::IterMut<'_, Slot>> {
        Mutex::new(self.slots[..self.used].iter_mut())
    }

    /// Hand every record of the (unpacked) batch to `section` in file order, and empty the
    /// batch. `Some` ending when a record is damaged (everything before it visited) or `visit`
    /// stops.
    fn visit(&mut self, section: &mut Section, visit: &mut impl FnMut(Item<'_>) -> ControlFlow<()>) -> Option<Ending> {
        (self.used, self.bytes) = (0, 0);
        for p in std::mem::take(&mut self.pending) {
            let (offset, flow) = match p {
                Pending::Chunk(i) => {
                    let slot = &mut self.slots[i];
                    let flow = slot.unpacked.clone().and_then(|()| {
                        let records = Bytes::from(std::mem::take(&mut slot.records));
                        let flow = chunk_records(&records, section, visit);
                        // the buffer is reused unless a visitor kept a slice of it
                        slot.records = records.try_into_mut().map(Vec::from).unwrap_or_default();
                        flow
                    });
                    (slot.offset, flow)
                }
                Pending::Other { offset, record } => (offset, section.take(record, None, visit)),
            };
            match flow {
                Ok(ControlFlow::Continue(())) => {}
                Ok(ControlFlow::Break(())) => return Some(Ending::Stopped),
                Err(reason) => return Some(Ending::Corrupt { offset, reason }),
            }
        }
        None
    }
}

/// Two batches in flight: `ready` (unpacked, to be visited next) and `next` (being read).
struct Pipeline {
    ready: Batch,
    next: Batch,
    /// the decompressed bytes at which `next` is full
    budget: u64,
}

impl Pipeline {
    fn new() -> Self {
        Self {
            ready: Batch::new(),
            next: Batch::new(),
            budget: FIRST_BATCH_BYTES,
        }
    }

    /// Take `record`; visit what is due: the batch before when `next` is full (while `next`
    /// decompresses), or `record` itself when nothing is waiting before it. A message index
    /// only marks its chunk (the last added) as skipped or not; a full batch is sent on at the
    /// next record after, so that its last chunk's indexes are in.
    fn push(
        &mut self,
        record: Record<'_>,
        offset: u64,
        section: &mut Section,
        visit: &mut impl FnMut(Item<'_>) -> ControlFlow<()>,
    ) -> Option<Ending> {
        if let Record::MessageIndex(index) = &record {
            self.next.index(section.skips(index.channel_id));
            return None;
        }
        if self.next.bytes >= self.budget {
            self.budget = (self.budget * 2).min(BATCH_BYTES);
            if let Some(ending) = self.advance(section, visit) {
                return Some(ending);
            }
        }
        self.next.push(record, offset);
        if self.ready.pending.is_empty() && self.next.used == 0 {
            return self.next.visit(section, visit);
        }
        None
    }

    /// Unpack `next` on a second thread while `ready` is visited on this one, which then helps
    /// with what is left; `next` is then the batch ready.
    fn advance(
        &mut self,
        section: &mut Section,
        visit: &mut impl FnMut(Item<'_>) -> ControlFlow<()>,
    ) -> Option<Ending> {
        let (ready, next) = (&mut self.ready, &mut self.next);
        let work = next.work();
        let ending = std::thread::scope(|s| {
            let unpacking = s.spawn(|| unpack(&work));
            let ending = ready.visit(section, visit);
            unpack(&work);
            if let Err(panic) = unpacking.join() {
                std::panic::resume_unwind(panic);
            }
            ending
        });
        std::mem::swap(&mut self.ready, &mut self.next);
        ending
    }

    /// Visit everything still in flight, in order.
    fn finish(&mut self, section: &mut Section, visit: &mut impl FnMut(Item<'_>) -> ControlFlow<()>) -> Option<Ending> {
        self.advance(section, visit)
            .or_else(|| self.ready.visit(section, visit))
    }
}

/// Unpack the slots of `work` until none is left.
fn unpack(work: &Mutex<std::slice::IterMut<'_, Slot>>) {
    let mut zstd = None;
    loop {
        let slot = work.lock().unwrap_or_else(PoisonError::into_inner).next();
        match slot {
            Some(slot) => slot.unpack(&mut zstd),
            None => return,
        }
    }
}

/// Hand each record of a decompressed chunk (opcode, u64 length, body) to `section`.
fn chunk_records(
    chunk: &Bytes,
    section: &mut Section,
    visit: &mut impl FnMut(Item<'_>) -> ControlFlow<()>,
) -> Result<ControlFlow<()>, String> {
    let mut bytes = &chunk[..];
    while !bytes.is_empty() {
        let (opcode, len) = match bytes {
            [opcode, len @ ..] if len.len() >= 8 => {
                (*opcode, u64::from_le_bytes(len[..8].try_into().expect("8 bytes")))
            }
            _ => return Err(format!("{} bytes at a chunk's end, not a record", bytes.len())),
        };
        let body = usize::try_from(len)
            .ok()
            .and_then(|len| bytes.get(9..9usize.checked_add(len)?))
            .ok_or_else(|| format!("a record of {len} bytes runs past its chunk's end"))?;
        let record = mcap::parse_record(opcode, body).map_err(|e| e.to_string())?;
        if section.take(record, Some(chunk), visit)?.is_break() {
            return Ok(ControlFlow::Break(()));
        }
        bytes = &bytes[9 + body.len()..];
    }
    Ok(ControlFlow::Continue(()))
}

/// Read `path` from the start, calling `visit` with each channel, message, attachment and
/// metadata record of its data section until the end or until `visit` breaks.
///
/// Chunks are read ahead in batches (2 MiB decompressed at most): a batch's chunks are
/// decompressed and checked on a second thread while the batch before is visited on this one
/// (which then helps), and `visit` still sees every record in file order.
/// A file that does not start as an MCAP is an error; one that breaks off later is read up to
/// there and ends [`Ending::Unfinished`], one damaged later up to the damage, [`Ending::Corrupt`].
pub fn read(path: &Path, visit: impl FnMut(Item<'_>) -> ControlFlow<()>) -> Result<Ending, RecordError> {
    read_skipping(path, &[], visit)
}

/// [`read`], leaving out the messages on the topics `skip`. In a recording of ours, a chunk
/// whose message indexes name only channels of those topics is neither decompressed nor
/// checked: damage there is not seen. A channel counts once its record has been visited, which
/// is two batches behind the reading (the first ~1.5 MiB of such chunks are still unpacked). Our recorder writes each
/// output's image in a chunk of its own, so that a reader of the fields skips it.
pub fn read_skipping(
    path: &Path,
    skip: &[&str],
    mut visit: impl FnMut(Item<'_>) -> ControlFlow<()>,
) -> Result<Ending, RecordError> {
    let mut feed = Feed::open(path)?;
    let mut reader = LinearReader::new_with_options(
        LinearReaderOptions::default()
            .with_emit_chunks(true)
            .with_record_length_limit(RECORD_LIMIT),
    );
    let mut section = Section {
        skip,
        ..Section::default()
    };
    let mut pipeline = Pipeline::new();
    let ending = loop {
        let (opcode, data) = match reader.next_event() {
            None => break None,
            Some(Ok(LinearReadEvent::ReadRequest(n))) => {
                feed.request(&mut reader, n)?;
                continue;
            }
            Some(Ok(LinearReadEvent::Record { opcode, data })) => (opcode, data),
            Some(Err(e)) => break Some(feed.failed(e, section.started)?),
        };
        section.started = true;
        feed.after_record = true;
        let record = match mcap::parse_record(opcode, data) {
            Ok(r) => r,
            Err(e) => break Some(feed.corrupt(e.to_string())),
        };
        if let Some(ending) = pipeline.push(record, feed.at, &mut section, &mut visit) {
            return Ok(ending);
        }
    };
    // what was read before the end (or the damage) is visited first
    Ok(pipeline
        .finish(&mut section, &mut visit)
        .or(ending)
        .unwrap_or_else(|| section.ending()))
}

/// The scene TOML attached to a recording (read up to its [`META_RUN`] record, which follows
/// the attachment); a file that is not a thinning recording is [`RecordError::NotThinning`], one
/// damaged before the attachment was read [`RecordError::Corrupt`].
pub fn scene_source(path: &Path) -> Result<String, RecordError> {
    let mut scene = None;
    let mut provenance = Provenance::default();
    let mut foreign = None;
    let ending = read(path, |item| {
        if let Err(e) = provenance.see(&item, path) {
            foreign = Some(e);
            return ControlFlow::Break(());
        }
        match item {
            Item::Attachment { name, data, .. } if name == super::SCENE_ATTACHMENT => {
                scene = Some(String::from_utf8_lossy(data).into_owned());
                ControlFlow::Continue(())
            }
            Item::Metadata { name, .. } if name == META_RUN => ControlFlow::Break(()),
            _ => ControlFlow::Continue(()),
        }
    })?;
    if let Some(e) = foreign {
        return Err(e);
    }
    if scene.is_none() {
        // what was not found may be in the damaged part
        ending.check(path, 0)?;
    }
    scene.ok_or_else(|| RecordError::Missing {
        path: path.to_path_buf(),
        what: format!("scene attachment '{}'", super::SCENE_ATTACHMENT),
    })
}

/// How many messages on `topic` the summary section of the recording at `path` counts, if it is
/// a regular file that has one with statistics. A hint (to make room for them), read from the
/// file's end and not checked against its data section, which [`read`] checks record by record.
pub fn summarised_count(path: &Path, topic: &str) -> Option<u64> {
    if !std::fs::metadata(path).ok()?.is_file() {
        return None;
    }
    let mut file = File::open(path).ok()?;
    let options = SummaryReaderOptions::default()
        .with_file_size(file.metadata().ok()?.len())
        .with_record_length_limit(RECORD_LIMIT);
    let mut reader = SummaryReader::new_with_options(options);
    while let Some(event) = reader.next_event() {
        match event.ok()? {
            SummaryReadEvent::ReadRequest(n) => {
                let got = file.read(reader.insert(n)).ok()?;
                reader.notify_read(got);
            }
            SummaryReadEvent::SeekRequest(to) => reader.notify_seeked(file.seek(to).ok()?),
        }
    }
    let summary = reader.finish()?;
    let (id, _) = summary.channels.iter().find(|(_, c)| c.topic == topic)?;
    summary.stats?.channel_message_counts.get(id).copied()
}
