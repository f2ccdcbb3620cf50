//! A recording read into memory (`record::export::load`, what the Python module's `Recording`
//! reads): the grids and stats the reader yields message by message, the fields of the outputs
//! asked for, the end record; an unfinished recording up to its last whole chunk, a corrupt one
//! refused.

use std::path::{Path, PathBuf};

use crate::common::{ok, scratch};
use crate::export::recorded;
use thinning::record::export::{load, load_within};
use thinning::record::messages::{decode_grid, decode_stats};
use thinning::record::reader::{summarised_count, Ending};
use thinning::record::{inspect, RecordError, TOPIC_GRID};

/// A 20 x 12 run to t = 3, an output every 0.25 (13 outputs), recorded to `dir`/run.mcap.
fn recording(dir: &Path) -> PathBuf {
    recording_of(dir, "[20,12]", "3.0")
}

/// A run on a grid of `n` points to `t_end`, an output every 0.25, recorded to `dir`/run.mcap.
fn recording_of(dir: &Path, n: &str, t_end: &str) -> PathBuf {
    let rec = dir.join("run.mcap");
    let (n, t_end) = (format!("grid.n={n}"), format!("time.t_end={t_end}"));
    ok(&[
        "run",
        "--quiet",
        "--mcap",
        rec.to_str().unwrap(),
        "--set",
        &n,
        "--set",
        &t_end,
    ]);
    rec
}

/// The `/lambda3` values and `/stats` t of every output, as mcap's own reader (a different
/// implementation from ours: whole file in memory, chunks one at a time) yields them.
fn by_mcap(bytes: &[u8]) -> (Vec<f32>, Vec<f64>) {
    let (mut values, mut t) = (Vec::new(), Vec::new());
    for message in mcap::MessageStream::new(bytes).unwrap() {
        let message = message.unwrap();
        match message.channel.topic.as_str() {
            "/lambda3" => values.extend(decode_grid(&message.data).unwrap().values),
            "/stats" => t.push(decode_stats(&message.data).unwrap().t),
            _ => {}
        }
    }
    (values, t)
}

#[test]
fn a_loaded_recording_holds_its_messages_and_the_fields_asked_for() {
    let dir = scratch("loaded-whole");
    let rec = recording(&dir);
    let (grids, stats) = recorded(&rec);
    assert_eq!(grids.len(), 13);
    let all = load(&rec, 0..usize::MAX).unwrap();
    assert_eq!(all.t, stats.iter().map(|s| s.t).collect::<Vec<_>>());
    assert_eq!(all.e, stats.iter().map(|s| s.e).collect::<Vec<_>>());
    assert_eq!(
        (all.n, all.kept.clone(), all.ending.clone()),
        ([20, 12], 0..13, Ending::Finished)
    );
    let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    let concatenated: Vec<f32> = grids.iter().flat_map(|g| g.values.iter().copied()).collect();
    assert_eq!(bits(&all.lambda3), bits(&concatenated));
    let end = all.end.as_ref().expect("a finished run's end record");
    assert_eq!((end["status"].as_str(), end["t_final"].as_str()), ("completed", "3"));

    let some = load(&rec, 4..6).unwrap();
    assert_eq!((some.kept, some.t.len()), (4..6, 13));
    assert_eq!(bits(&some.lambda3), bits(&concatenated[4 * 240..6 * 240]));
    let none = load(&rec, 0..0).unwrap();
    assert!(none.lambda3.is_empty() && none.t == all.t && none.end == all.end);
    // asked past the end: what there is
    assert_eq!(load(&rec, 12..20).unwrap().kept, 12..13);
}

#[test]
fn an_unfinished_recording_loads_to_its_last_whole_chunk_and_a_corrupt_one_is_refused() {
    let dir = scratch("loaded-cut");
    let rec = recording(&dir);
    let data = std::fs::read(&rec).unwrap();
    let whole = load(&rec, 0..usize::MAX).unwrap();

    let cut = dir.join("cut.mcap");
    std::fs::write(&cut, &data[..data.len() / 2]).unwrap();
    let part = load(&cut, 0..usize::MAX).unwrap();
    let k = part.t.len();
    assert!(0 < k && k < 13, "{k} outputs");
    assert!(matches!(part.ending, Ending::Unfinished { .. }) && part.end.is_none());
    assert_eq!(part.lambda3, whole.lambda3[..k * 240]);

    let mut damaged = data.clone();
    let middle = damaged.len() / 2;
    damaged[middle..middle + 64].fill(0);
    let bad = dir.join("bad.mcap");
    std::fs::write(&bad, &damaged).unwrap();
    match load(&bad, 0..usize::MAX) {
        Err(RecordError::Corrupt { path, .. }) => assert_eq!(path, bad),
        other => panic!("a corrupt recording loaded: {other:?}"),
    }
}

#[test]
fn a_recording_read_in_many_batches_equals_mcaps_own_reading_and_its_damage_is_placed() {
    let dir = scratch("loaded-batches");
    // 61 outputs of 128^2: 61 chunks of 112 KiB decompressed, read in batches of 0.5 to 2 MiB
    let rec = recording_of(&dir, "[128,128]", "15.0");
    let bytes = std::fs::read(&rec).unwrap();
    let (values, t) = by_mcap(&bytes);
    let all = load(&rec, 0..usize::MAX).unwrap();
    assert_eq!((all.t.len(), &all.t), (61, &t));
    let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&all.lambda3), bits(&values));
    // the summary's count, by which the loader makes room for the fields, is the outputs';
    // a file without its summary has none
    assert_eq!(summarised_count(&rec, TOPIC_GRID), Some(61));
    let cut = dir.join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() - 100]).unwrap();
    assert_eq!(summarised_count(&cut, TOPIC_GRID), None);

    // chunk 2k holds output k's stats and grid, chunk 2k + 1 its image: zeros in chunk 80's
    // compressed data stop the read there, after 40 outputs
    let summary = mcap::Summary::read(&bytes)
        .unwrap()
        .expect("a finished file has a summary");
    let damage = |k: usize| {
        let chunk = &summary.chunk_indexes[k];
        let mut damaged = bytes.clone();
        let inside = chunk.chunk_start_offset as usize + 200.min(chunk.compressed_size as usize / 2);
        damaged[inside..inside + 16].fill(0);
        let bad = dir.join(format!("bad-{k}.mcap"));
        std::fs::write(&bad, &damaged).unwrap();
        (bad, chunk.chunk_start_offset)
    };
    let (bad, offset) = damage(80);
    match load(&bad, 0..usize::MAX) {
        Err(RecordError::Corrupt {
            offset: at, outputs, ..
        }) => assert_eq!((at, outputs), (offset, 40)),
        other => panic!("a corrupt recording loaded: {other:?}"),
    }
    // the fields' reader leaves the images' chunks compressed: damage in one is not its concern,
    // while inspect, which reads every message, places it
    let (bad, offset) = damage(81);
    let fields = load(&bad, 0..usize::MAX).unwrap();
    assert_eq!(bits(&fields.lambda3), bits(&values));
    let seen = inspect(&bad).unwrap();
    assert_eq!(seen.corrupt.map(|c| c.offset), Some(offset));
    assert_eq!(seen.outputs, 41);
}

#[test]
fn fields_are_kept_whole_within_the_budget_and_not_at_all_past_it() {
    let dir = scratch("loaded-budget");
    let rec = recording(&dir);
    let whole = load(&rec, 0..usize::MAX).unwrap();
    // 13 outputs of 240 values
    let fits = load_within(&rec, 13 * 240).unwrap();
    assert_eq!((fits.kept.clone(), fits.lambda3.len()), (0..13, 13 * 240));
    assert_eq!(fits.lambda3, whole.lambda3);
    let over = load_within(&rec, 13 * 240 - 1).unwrap();
    assert_eq!((over.kept, over.lambda3.len(), over.t), (0..0, 0, whole.t));
}
