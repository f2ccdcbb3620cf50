//! What a recording holds, from one streaming pass: topics and their message counts, the time
//! and E ranges of `/stats`, the scene, and how the run ended.

use std::collections::BTreeMap;
use std::ops::ControlFlow;
use std::path::Path;

use serde::Serialize;

use super::messages::{decode_grid, decode_image, decode_stats, sim_time};
use super::reader::{read, Ending, Item};
use super::{RecordError, META_END, META_RUN, TOPIC_GRID, TOPIC_IMAGE, TOPIC_STATS};

/// One topic of a recording.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Topic {
    /// topic name
    pub topic: String,
    /// schema name
    pub schema: String,
    /// message encoding
    pub encoding: String,
    /// messages read
    pub messages: u64,
    /// channel metadata
    pub metadata: BTreeMap<String, String>,
}

/// One attachment of a recording.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AttachmentInfo {
    /// name
    pub name: String,
    /// media type
    pub media_type: String,
    /// size in bytes
    pub bytes: usize,
}

/// A summary of a recording.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Inspection {
    /// did the writer finish the file (summary section and footer present)?
    pub finished: bool,
    /// why the read stopped short of a footer, if the file simply ends
    pub unfinished_reason: Option<String>,
    /// where the file is damaged and how, if it is (everything before was read)
    pub corrupt: Option<Corruption>,
    /// is it a thinning recording (the [`META_RUN`] record present)?
    pub thinning: bool,
    /// how the run ended: completed, runaway, breakdown, interrupted, failed (from the end record),
    /// unfinished (no end record: the writer was killed, or is still running), or unknown (not a
    /// thinning recording)
    pub status: String,
    /// the run's own reason for stopping, if any
    pub reason: Option<String>,
    /// scene name
    pub scene: Option<String>,
    /// the start metadata (version, seed, grid, scheme, E_c, ...)
    pub run: BTreeMap<String, String>,
    /// the end metadata (status, steps, t_final, ...)
    pub end: BTreeMap<String, String>,
    /// topics in the order their channels appear
    pub topics: Vec<Topic>,
    /// attachments
    pub attachments: Vec<AttachmentInfo>,
    /// output times recorded (messages on /stats)
    pub outputs: u64,
    /// first and last simulated time of a message
    pub t_range: Option<[f64; 2]>,
    /// least and largest E on /stats
    pub e_range: Option<[f64; 2]>,
    /// least and largest E/E_c on /stats
    pub e_over_ec_range: Option<[f64; 2]>,
}

/// Where a recording is damaged.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Corruption {
    /// byte offset of the damaged record (the chunk holding it, for a message)
    pub offset: u64,
    /// what the reader met
    pub reason: String,
}

fn widen(range: &mut Option<[f64; 2]>, v: f64) {
    *range = Some(match *range {
        Some([lo, hi]) => [lo.min(v), hi.max(v)],
        None => [v, v],
    });
}

/// What one pass over a recording has gathered.
#[derive(Default)]
struct Gathered {
    topics: Vec<Topic>,
    attachments: Vec<AttachmentInfo>,
    run: BTreeMap<String, String>,
    end: BTreeMap<String, String>,
    t_range: Option<[f64; 2]>,
    e_range: Option<[f64; 2]>,
    ratio_range: Option<[f64; 2]>,
    outputs: u64,
}

impl Gathered {
    /// Take one item of the recording at `path`.
    fn item(&mut self, item: Item<'_>, path: &Path) -> Result<(), RecordError> {
        match item {
            Item::Channel {
                topic,
                schema,
                encoding,
                metadata,
            } => self.topics.push(Topic {
                topic: topic.to_string(),
                schema: schema.to_string(),
                encoding: encoding.to_string(),
                messages: 0,
                metadata: metadata.clone(),
            }),
            Item::Message { topic, log_time, data } => return self.message(topic, log_time, data, path),
            Item::Attachment { name, media_type, data } => self.attachments.push(AttachmentInfo {
                name: name.to_string(),
                media_type: media_type.to_string(),
                bytes: data.len(),
            }),
            Item::Metadata { name, metadata } if name == META_RUN => self.run = metadata.clone(),
            Item::Metadata { name, metadata } if name == META_END => self.end = metadata.clone(),
            Item::Metadata { .. } => {}
        }
        Ok(())
    }

    /// Count one message on `topic`, widen the time range, and decode it (the diagnostics of a
    /// `/stats` message widen the E ranges); one that does not decode is the error.
    fn message(&mut self, topic: &str, log_time: u64, data: &[u8], path: &Path) -> Result<(), RecordError> {
        let mut index = 0;
        if let Some(t) = self.topics.iter_mut().find(|t| t.topic == topic) {
            index = t.messages;
            t.messages += 1;
        }
        widen(&mut self.t_range, sim_time(log_time));
        let checked = match topic {
            TOPIC_GRID => decode_grid(data).map(drop),
            TOPIC_IMAGE => decode_image(data).map(drop),
            TOPIC_STATS => decode_stats(data).map(|s| {
                self.outputs += 1;
                widen(&mut self.e_range, s.e);
                if let Some(r) = s.e_over_ec {
                    widen(&mut self.ratio_range, r);
                }
            }),
            _ => Ok(()),
        };
        checked.map_err(|e| e.at(path, index, log_time))
    }

    /// The inspection of a read that ended with `ending`.
    fn inspection(self, ending: Ending) -> Inspection {
        let (finished, unfinished_reason, corrupt) = match ending {
            Ending::Finished => (true, None, None),
            Ending::Unfinished { reason } => (false, Some(reason), None),
            Ending::Corrupt { offset, reason } => (false, None, Some(Corruption { offset, reason })),
            Ending::Stopped => unreachable!("the visitor stops only on a bad message, handled above"),
        };
        let (run, end) = (self.run, self.end);
        Inspection {
            finished,
            unfinished_reason,
            corrupt,
            thinning: !run.is_empty(),
            status: match end.get("status") {
                Some(s) => s.clone(),
                None if run.is_empty() => "unknown".to_string(),
                None => "unfinished".to_string(),
            },
            reason: end.get("reason").cloned(),
            scene: run.get("name").cloned(),
            run,
            end,
            topics: self.topics,
            attachments: self.attachments,
            outputs: self.outputs,
            t_range: self.t_range,
            e_range: self.e_range,
            e_over_ec_range: self.ratio_range,
        }
    }
}

/// Inspect the recording at `path` in one streaming pass, every message on the three topics
/// decoded and validated: one that is not what its topic promises is [`RecordError::Decode`].
pub fn inspect(path: &Path) -> Result<Inspection, RecordError> {
    let mut gathered = Gathered::default();
    let mut bad = None;
    let ending = read(path, |item| match gathered.item(item, path) {
        Ok(()) => ControlFlow::Continue(()),
        Err(e) => {
            bad = Some(e);
            ControlFlow::Break(())
        }
    })?;
    if let Some(e) = bad {
        return Err(e);
    }
    Ok(gathered.inspection(ending))
}
