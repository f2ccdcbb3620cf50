//! Recordings: what the solver produced is what the file holds (round trip through our reader),
//! a truncated file reads up to its last complete chunk, the scene reproduces itself, and the
//! command line's `--mcap`, `--overwrite`, `--from-mcap`, `inspect` and `render` do what they say.

mod fuzz;

use std::collections::BTreeMap;
use std::ops::ControlFlow;
use std::path::Path;

use crate::common::{fails, names_in, ok, scene_text, scratch, small_recording};
use foxglove::schemas::RawImage;
use foxglove::Decode;
use serde_json::Value;
use thinning::record::messages::{decode_grid, decode_stats, log_time, sim_time, Stats, EPOCH_NS};
use thinning::record::reader::scene_source;
use thinning::record::{
    colour_range, inspect, read, Colormap, Ending, Item, Recorder, META_RANGE, META_RUN, SCENE_ATTACHMENT,
    SCENE_MEDIA_TYPE, TOPIC_GRID, TOPIC_IMAGE, TOPIC_STATS,
};
use thinning::run::{run, Status, Summary};
use thinning::scene::Scene;

fn parse(name: &str, sets: &[&str]) -> Scene {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Scene::parse(&scene_text(name), &sets).unwrap()
}

/// Run `scene` recording to `path`; return the summary and the solver's fields at each output.
fn record(scene: &Scene, path: &Path) -> (Summary, Vec<Vec<f64>>) {
    let mut rec = Recorder::create(path, scene, true).unwrap();
    let mut fields = Vec::new();
    let summary = run(&scene.problem, &mut |f| {
        fields.push(f.lambda3.iter().copied().collect());
        rec.observe(f)
    })
    .unwrap();
    let written = rec.finish(Ok(&summary)).unwrap();
    assert_eq!(written as usize, fields.len());
    (summary, fields)
}

/// Everything our reader sees in a recording.
#[derive(Default)]
struct Contents {
    channels: BTreeMap<String, (String, String, BTreeMap<String, String>)>,
    messages: Vec<(String, u64, Vec<u8>)>,
    attachments: Vec<(String, String, Vec<u8>)>,
    metadata: Vec<(String, BTreeMap<String, String>)>,
}

fn contents(path: &Path) -> (Contents, Ending) {
    let mut c = Contents::default();
    let ending = read(path, |item| {
        match item {
            Item::Channel {
                topic,
                schema,
                encoding,
                metadata,
            } => {
                c.channels.insert(
                    topic.to_string(),
                    (schema.to_string(), encoding.to_string(), metadata.clone()),
                );
            }
            Item::Message { topic, log_time, data } => c.messages.push((topic.to_string(), log_time, data.to_vec())),
            Item::Attachment { name, media_type, data } => {
                c.attachments
                    .push((name.to_string(), media_type.to_string(), data.to_vec()))
            }
            Item::Metadata { name, metadata } => c.metadata.push((name.to_string(), metadata.clone())),
        }
        ControlFlow::Continue(())
    })
    .unwrap();
    (c, ending)
}

impl Contents {
    fn on(&self, topic: &str) -> Vec<(u64, &[u8])> {
        self.messages
            .iter()
            .filter(|m| m.0 == topic)
            .map(|m| (m.1, m.2.as_slice()))
            .collect()
    }
}

/// The field read back equals the solver's at every output within float32 rounding, and in
/// exactly the order of the outputs.
fn assert_fields_match(c: &Contents, fields: &[Vec<f64>], n: [usize; 2], spacing: [f64; 2]) {
    let grids = c.on(TOPIC_GRID);
    assert_eq!(grids.len(), fields.len());
    for (k, ((_, data), want)) in grids.iter().zip(fields).enumerate() {
        let g = decode_grid(data).unwrap();
        assert_eq!(g.n, n);
        assert_eq!(g.cell_size, spacing);
        assert_eq!(g.values.len(), want.len());
        for (i, (&got, &w)) in g.values.iter().zip(want).enumerate() {
            assert_eq!(got, w as f32, "output {k}, point {i}");
            assert!(
                (got as f64 - w).abs() <= f32::EPSILON as f64 * w.abs(),
                "output {k}, point {i}"
            );
        }
    }
}

fn stats_series(c: &Contents) -> Vec<Stats> {
    c.on(TOPIC_STATS)
        .iter()
        .map(|(_, d)| decode_stats(d).unwrap())
        .collect()
}

fn assert_stats_match(stats: &[Stats], s: &Summary) {
    let e_c = s.e_c;
    assert_eq!(stats.len(), s.series.len());
    for (k, st) in stats.iter().enumerate() {
        assert_eq!(*st, s.series[k].diagnostics, "output {k}");
        assert_eq!(st.e_over_ec, e_c.map(|c| st.e / c), "e_over_ec at {k}");
    }
}

#[test]
fn round_trip_of_a_completed_run() {
    let dir = scratch("record-round-trip");
    let path = dir.join("spots.mcap");
    let scene = parse(
        "creasing-spots",
        &[
            "grid.n=[32,24]",
            "grid.length=[8.0,6.0]",
            "time.t_end=20.0",
            "output.every=1.0",
        ],
    );
    let (summary, fields) = record(&scene, &path);
    assert_eq!(summary.status, Status::Completed);
    assert_eq!(fields.len(), 21);
    let (c, ending) = contents(&path);
    assert_eq!(ending, Ending::Finished);

    // the three topics with their schemas and encodings
    let ch = |t: &str| c.channels.get(t).unwrap_or_else(|| panic!("no channel {t}"));
    assert_eq!(
        (ch(TOPIC_GRID).0.as_str(), ch(TOPIC_GRID).1.as_str()),
        ("foxglove.Grid", "protobuf")
    );
    assert_eq!(
        (ch(TOPIC_IMAGE).0.as_str(), ch(TOPIC_IMAGE).1.as_str()),
        ("foxglove.RawImage", "protobuf")
    );
    assert_eq!(ch(TOPIC_STATS).1, "json");
    assert_eq!(c.channels.len(), 3);

    // one message per output time on every topic, at log_time = epoch + t, never 0
    for topic in [TOPIC_GRID, TOPIC_IMAGE, TOPIC_STATS] {
        let times: Vec<u64> = c.on(topic).iter().map(|m| m.0).collect();
        let want: Vec<u64> = summary.series.iter().map(|o| log_time(o.diagnostics.t)).collect();
        assert_eq!(times, want, "{topic}");
        assert!(times.iter().all(|&t| t >= EPOCH_NS));
        assert!(times.windows(2).all(|w| w[1] > w[0]), "{topic}: times not increasing");
    }
    assert_eq!(sim_time(c.on(TOPIC_GRID).last().unwrap().0), 20.0);

    assert_fields_match(&c, &fields, [32, 24], scene.problem.grid.spacing());
    assert_stats_match(&stats_series(&c), &summary);

    // the image is the field through the recorded colormap, X2 up (top row = last grid row)
    let meta = &ch(TOPIC_IMAGE).2;
    let bound = |k: &str| meta[k].parse::<f64>().unwrap();
    let (lo, hi) = colour_range(&scene.problem).unwrap();
    assert_eq!((bound(META_RANGE[0]), bound(META_RANGE[1])), (lo, hi));
    assert_eq!(ch(TOPIC_GRID).2[META_RANGE[1]], meta[META_RANGE[1]]);
    let map = Colormap::new(lo, hi);
    let images = c.on(TOPIC_IMAGE);
    for (k, (_, data)) in images.iter().enumerate() {
        let img = RawImage::decode(*data).unwrap();
        assert_eq!(
            (img.width, img.height, img.step, img.encoding.as_str()),
            (32, 24, 96, "rgb8")
        );
        let f = &fields[k];
        for (x, y) in [(0, 0), (31, 0), (5, 23), (17, 11)] {
            let px = &img.data[(y * 32 + x) * 3..(y * 32 + x) * 3 + 3];
            assert_eq!(
                px,
                map.rgb(f[(23 - y) * 32 + x] as f32 as f64),
                "output {k} pixel ({x}, {y})"
            );
        }
    }

    // the scene attached reproduces the problem; the metadata names version, seed, grid, scheme, E_c
    assert_eq!(c.attachments.len(), 1);
    let (name, media, data) = &c.attachments[0];
    assert_eq!((name.as_str(), media.as_str()), (SCENE_ATTACHMENT, SCENE_MEDIA_TYPE));
    let source = String::from_utf8(data.clone()).unwrap();
    assert_eq!(source, scene.source);
    assert_eq!(Scene::parse(&source, &[]).unwrap().problem, scene.problem);
    assert_eq!(scene_source(&path).unwrap(), scene.source);
    let run_meta = &c.metadata.iter().find(|m| m.0 == META_RUN).unwrap().1;
    assert_eq!(run_meta["version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(run_meta["seed"], "1");
    assert_eq!(run_meta["grid"], "32x24");
    assert_eq!(run_meta["scheme"], "euler");
    let e_c: f64 = run_meta["e_c"].parse().unwrap();
    assert_eq!(Some(e_c), scene.problem.film.threshold());

    // inspect agrees and knows how the run ended
    let i = inspect(&path).unwrap();
    assert!(i.finished);
    assert_eq!(i.status, "completed");
    assert_eq!(i.scene.as_deref(), Some("creasing-spots"));
    assert_eq!(i.outputs, 21);
    assert!(i.topics.iter().all(|t| t.messages == 21));
    assert_eq!(i.t_range, Some([0.0, 20.0]));
    let e: Vec<f64> = summary.series.iter().map(|o| o.diagnostics.e).collect();
    assert_eq!(i.e_range, Some([e[0], e[20]]));
}

/// Foxglove starts its timeline at the earliest chunk index's message_start_time: no chunk may
/// start before the first output (a chunk of schemas and channels alone is indexed at 0, 1970),
/// and the summary's statistics start at the first output.
#[test]
fn the_timeline_starts_at_the_first_output() {
    let dir = scratch("record-timeline");
    let path = dir.join("spots.mcap");
    let scene = parse(
        "creasing-spots",
        &["grid.n=[16,16]", "time.t_end=4.0", "output.every=1.0"],
    );
    let (summary, _) = record(&scene, &path);
    let (c, ending) = contents(&path);
    assert_eq!(ending, Ending::Finished);
    let first = c.messages.iter().map(|m| m.1).min().unwrap();
    assert_eq!(first, log_time(summary.series[0].diagnostics.t));
    assert!(first > 0);
    let bytes = std::fs::read(&path).unwrap();
    let s = mcap::Summary::read(&bytes)
        .unwrap()
        .expect("a finished file has a summary");
    let starts: Vec<u64> = s.chunk_indexes.iter().map(|i| i.message_start_time).collect();
    assert!(
        starts.iter().all(|&t| t >= first && t > 0),
        "chunks start at {starts:?}, the first output at {first}"
    );
    // two chunks per output, each holding only its output's messages: the stats and the grid,
    // then the image (which a reader of the fields leaves compressed)
    let times: Vec<u64> = summary.series.iter().map(|o| log_time(o.diagnostics.t)).collect();
    let want: Vec<u64> = times.iter().flat_map(|&t| [t, t]).collect();
    assert_eq!(starts, want);
    let ends: Vec<u64> = s.chunk_indexes.iter().map(|i| i.message_end_time).collect();
    assert_eq!(ends, want);
    for (k, chunk) in s.chunk_indexes.iter().enumerate() {
        let mut topics: Vec<&str> = chunk
            .message_index_offsets
            .keys()
            .map(|id| s.channels[id].topic.as_str())
            .collect();
        topics.sort_unstable();
        let want = if k % 2 == 0 {
            vec![TOPIC_GRID, TOPIC_STATS]
        } else {
            vec![TOPIC_IMAGE]
        };
        assert_eq!(topics, want, "chunk {k}");
    }
    let stats = s.stats.expect("the summary has statistics");
    assert_eq!(stats.message_start_time, first);
    assert_eq!(stats.message_end_time, *want.last().unwrap());
    assert_eq!(stats.chunk_count as usize, want.len());
}

#[test]
fn round_trip_of_a_runaway_keeps_the_final_state_between_outputs() {
    let dir = scratch("record-runaway");
    let path = dir.join("runaway.mcap");
    let scene = parse("creasing-no-minimiser", &["grid.n=[32,32]", "grid.length=[4.0,4.0]"]);
    let (summary, fields) = record(&scene, &path);
    assert_eq!(summary.status, Status::Runaway);
    let t: Vec<f64> = summary.series.iter().map(|o| o.diagnostics.t).collect();
    let last = t[t.len() - 1];
    assert!(
        (last / scene.problem.every - (last / scene.problem.every).round()).abs() > 1e-9,
        "the runaway landed on an output time ({last}): the test needs one between outputs"
    );
    let (c, ending) = contents(&path);
    assert_eq!(ending, Ending::Finished);
    assert_fields_match(&c, &fields, [32, 32], scene.problem.grid.spacing());
    assert_stats_match(&stats_series(&c), &summary);
    let i = inspect(&path).unwrap();
    assert_eq!(i.status, "runaway");
    assert!(i.reason.unwrap().contains("lambda3"));
}

#[test]
fn a_truncated_recording_reads_up_to_its_last_complete_chunk() {
    let dir = scratch("record-truncated");
    let path = dir.join("full.mcap");
    let scene = parse(
        "creasing-spots",
        &["grid.n=[32,32]", "time.t_end=10.0", "output.every=0.5"],
    );
    let (summary, fields) = record(&scene, &path);
    let bytes = std::fs::read(&path).unwrap();
    let (full, _) = contents(&path);
    let mut seen = Vec::new();
    for frac in [0.1, 0.35, 0.5, 0.77, 0.95] {
        let cut = dir.join(format!("cut-{frac}.mcap"));
        std::fs::write(&cut, &bytes[..(bytes.len() as f64 * frac) as usize]).unwrap();
        let (c, ending) = contents(&cut);
        assert!(matches!(ending, Ending::Unfinished { .. }), "{frac}: {ending:?}");
        let k = c.on(TOPIC_GRID).len();
        // whole outputs only, a prefix of the full file's: each output's stats with its grid;
        // the last one's image, in a chunk of its own after them, may be cut off
        assert_eq!(c.on(TOPIC_STATS).len(), k, "{frac}");
        let images = c.on(TOPIC_IMAGE).len();
        assert!(images == k || images + 1 == k, "{frac}: {images} images of {k} outputs");
        assert_eq!(c.messages[..], full.messages[..c.messages.len()], "{frac}");
        assert_fields_match(&c, &fields[..k], [32, 32], scene.problem.grid.spacing());
        let i = inspect(&cut).unwrap();
        assert!(!i.finished);
        assert_eq!(i.outputs as usize, k);
        // the end record follows the last output: a cut after it knows how the run ended
        let want = if k < summary.series.len() {
            "unfinished"
        } else {
            "completed"
        };
        assert_eq!(i.status, want, "{frac}");
        seen.push(k);
    }
    assert!(seen.windows(2).all(|w| w[1] >= w[0]), "{seen:?}");
    // a killed writer leaves its last chunk with the placeholder header (length, sizes and CRC
    // all ones) and only part of its zstd data: read up to the chunk before, as a clean cut
    let mut torn_cuts = 0;
    for frac in [0.35, 0.5, 0.77] {
        let at = (bytes.len() as f64 * frac) as usize;
        let Some(start) = chunk_containing(&bytes, at) else {
            continue;
        };
        let mut torn = bytes[..at].to_vec();
        torn[start + 1..start + 9].fill(0xff);
        let header = start + 9;
        torn[header + 16..header + 28].fill(0xff);
        let name = u32::from_le_bytes(torn[header + 28..header + 32].try_into().unwrap()) as usize;
        torn[header + 32 + name..header + 40 + name].fill(0xff);
        let path = dir.join(format!("torn-{frac}.mcap"));
        std::fs::write(&path, &torn).unwrap();
        let clean = dir.join(format!("clean-{frac}.mcap"));
        std::fs::write(&clean, &bytes[..start]).unwrap();
        let ((c, ending), (want, _)) = (contents(&path), contents(&clean));
        assert!(
            matches!(ending, Ending::Unfinished { .. }),
            "torn at {frac}: {ending:?}"
        );
        assert_eq!(c.messages, want.messages, "torn at {frac}");
        assert_eq!(inspect(&path).unwrap().outputs, inspect(&clean).unwrap().outputs);
        torn_cuts += 1;
    }
    assert!(torn_cuts >= 2, "only {torn_cuts} cuts fell inside a chunk's data");
    // as the cut moves through the file, outputs become readable one at a time, and all of them
    // before the summary section
    let n = summary.series.len();
    let cut = dir.join("sweep.mcap");
    let mut counts = Vec::new();
    for step in 0..=400 {
        std::fs::write(&cut, &bytes[..bytes.len() * step / 400]).unwrap();
        counts.push(inspect(&cut).map_or(0, |i| i.outputs as usize));
    }
    assert!(
        counts.windows(2).all(|w| w[1] == w[0] || w[1] == w[0] + 1),
        "{counts:?}"
    );
    assert_eq!(*counts.last().unwrap(), n);
    assert!(counts.iter().filter(|&&k| k == n).count() >= 2, "{counts:?}");
}

const SMALL: [&str; 6] = [
    "--set",
    "grid.n=[32,32]",
    "--set",
    "time.t_end=12.0",
    "--set",
    "output.every=1.0",
];

fn run_args<'a>(extra: &[&'a str]) -> Vec<&'a str> {
    let mut a = vec!["run", "scenarios/creasing-spots.toml", "--quiet"];
    a.extend(SMALL);
    a.extend(extra);
    a
}

#[test]
fn outputs_are_not_overwritten_without_asking_and_directories_are_created() {
    let dir = scratch("record-overwrite");
    let rec = dir.join("new/sub/dir/spots.mcap");
    let rec_s = rec.to_str().unwrap();
    ok(&run_args(&["--mcap", rec_s]));
    let before = std::fs::read(&rec).unwrap();
    fails(2, &run_args(&["--mcap", rec_s]), &[rec_s, "exists", "--overwrite"]);
    assert_eq!(
        std::fs::read(&rec).unwrap(),
        before,
        "the existing recording was touched"
    );
    let report = ok(&run_args(&["--mcap", rec_s, "--overwrite", "--set", "time.t_end=6.0"]));
    assert!(report.contains("(7 outputs)"), "{report}");
    assert_eq!(inspect(&rec).unwrap().outputs, 7);

    // an unwritable path (its parent is a file) fails before the run, naming the path
    let blocker = dir.join("file");
    std::fs::write(&blocker, "not a directory").unwrap();
    let bad = blocker.join("x.mcap");
    let started = std::time::Instant::now();
    fails(
        2,
        &run_args(&["--mcap", bad.to_str().unwrap(), "--set", "time.t_end=1e4"]),
        &["--mcap", bad.to_str().unwrap(), "cannot be written"],
    );
    assert!(
        started.elapsed().as_secs_f64() < 20.0,
        "the run started before the error"
    );
}

#[test]
fn a_recording_reruns_itself() {
    let dir = scratch("record-from-mcap");
    let rec = dir.join("spots.mcap");
    let rec_s = rec.to_str().unwrap();
    let first: Value = serde_json::from_str(&ok(&run_args(&["--mcap", rec_s, "--json"]))).unwrap();
    let again: Value = serde_json::from_str(&ok(&["run", "--from-mcap", rec_s, "--json", "--quiet"])).unwrap();
    for key in [
        "status", "steps", "t_final", "e_final", "e_c", "e_onset", "series", "pattern",
    ] {
        assert_eq!(first[key], again[key], "{key}");
    }
    // the re-run may record itself elsewhere, never over its source
    fails(
        2,
        &["run", "--from-mcap", rec_s, "--mcap", rec_s, "--overwrite"],
        &["--mcap", "is the recording", rec_s],
    );
    let copy = dir.join("copy.mcap");
    ok(&["run", "--from-mcap", rec_s, "--mcap", copy.to_str().unwrap(), "--quiet"]);
    let (a, b) = (inspect(&rec).unwrap(), inspect(&copy).unwrap());
    assert_eq!(a.outputs, b.outputs);
    fails(
        2,
        &["run", "--from-mcap", dir.join("none.mcap").to_str().unwrap()],
        &["none.mcap"],
    );
    let toml = dir.join("scene.toml");
    std::fs::write(&toml, scene_text("creasing-spots")).unwrap();
    fails(2, &["inspect", toml.to_str().unwrap()], &["not an MCAP"]);
}

#[test]
fn inspect_reports_topics_counts_ranges_and_the_ending() {
    let dir = scratch("record-inspect");
    let rec = dir.join("spots.mcap");
    let rec_s = rec.to_str().unwrap();
    ok(&run_args(&["--mcap", rec_s]));
    let v: Value = serde_json::from_str(&ok(&["inspect", rec_s, "--json"])).unwrap();
    assert_eq!(v["finished"], true);
    assert_eq!(v["status"], "completed");
    assert_eq!(v["scene"], "creasing-spots");
    assert_eq!(v["outputs"], 13);
    assert_eq!(v["t_range"], serde_json::json!([0.0, 12.0]));
    assert_eq!(v["run"]["grid"], "32x32");
    let topics: Vec<(String, String, u64)> = v["topics"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| {
            (
                t["topic"].as_str().unwrap().to_string(),
                t["schema"].as_str().unwrap().to_string(),
                t["messages"].as_u64().unwrap(),
            )
        })
        .collect();
    assert_eq!(
        topics,
        [
            (TOPIC_GRID.to_string(), "foxglove.Grid".to_string(), 13),
            (TOPIC_IMAGE.to_string(), "foxglove.RawImage".to_string(), 13),
            (TOPIC_STATS.to_string(), "thinning.Stats".to_string(), 13),
        ]
    );
    let e = v["e_range"].as_array().unwrap();
    assert!((e[0].as_f64().unwrap() - 0.70).abs() < 1e-12);
    // creasing-spots' ramp [[0, 0.70], [10, 0.79], [50, 0.84]] at the last output, t = 12
    let e_12 = 0.79 + (0.84 - 0.79) * (12.0 - 10.0) / (50.0 - 10.0);
    assert!((e[1].as_f64().unwrap() - e_12).abs() < 1e-12);
    let text = ok(&["inspect", rec_s]);
    for needle in [
        "finished",
        "creasing-spots",
        "completed",
        "/lambda3/image",
        "application/toml",
        "13 messages",
        "failure    none",
    ] {
        assert!(text.contains(needle), "'{needle}' not in {text}");
    }
    assert_eq!(v["end"]["mechanism"], "none");
}

/// A recording's end record holds the failure verdict, and inspect prints it as the run did.
#[test]
fn inspect_reports_how_the_film_failed() {
    let dir = scratch("record-inspect-failure");
    let rec = dir.join("spots.mcap");
    let rec_s = rec.to_str().unwrap();
    let summary: Value = serde_json::from_str(&ok(&[
        "run",
        "creasing-no-minimiser",
        "--set",
        "grid.n=[48,48]",
        "--json",
        "--mcap",
        rec_s,
    ]))
    .unwrap();
    assert_eq!(summary["mechanism"], "localised-thinning");
    let v: Value = serde_json::from_str(&ok(&["inspect", rec_s, "--json"])).unwrap();
    assert_eq!(v["end"]["mechanism"], summary["mechanism"]);
    for key in ["e_failure", "t_failure"] {
        let recorded: f64 = v["end"][key].as_str().unwrap().parse().unwrap();
        assert_eq!(recorded, summary[key].as_f64().unwrap(), "{key}");
    }
    // beta = 0 above E_c: the fastest mode is the grid's cut-off
    assert_eq!(
        (&v["end"]["resolved"], &v["end"]["long_wave"]),
        (&"false".into(), &"false".into())
    );
    let e = summary["e_failure"].as_f64().unwrap();
    let text = ok(&["inspect", rec_s]);
    let line = format!("failure    localised-thinning at E = {e:.4}, t = ");
    assert!(text.contains(&line), "'{line}' not in {text}");
}

#[test]
fn render_writes_a_gif_with_the_expected_frames_and_png_frames_that_decode() {
    let dir = scratch("record-render");
    let rec = dir.join("spots.mcap");
    let rec_s = rec.to_str().unwrap();
    ok(&run_args(&["--mcap", rec_s])); // 13 outputs on 32 x 32
    let gif_path = dir.join("out/onset.gif");
    let report = ok(&[
        "render",
        rec_s,
        "--out",
        gif_path.to_str().unwrap(),
        "--every",
        "5",
        "--scale",
        "4",
        "--fps",
        "20",
    ]);
    // outputs 0, 5, 10 and the last, 12
    assert!(report.contains("4 frames"), "{report}");
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::Indexed);
    let mut d = opts.read_info(std::fs::File::open(&gif_path).unwrap()).unwrap();
    // the field is 128 px, the colour bar and its labels beside it, a header line above and the
    // bar's title below
    let (w, h) = (d.width() as usize, d.height() as usize);
    assert_eq!((w, h), (370, 34 + 128 + 24));
    assert!(report.contains(&format!("{w}x{h}")), "{report}");
    let palette = d.global_palette().unwrap().to_vec();
    assert_eq!(palette.len(), 256 * 3);
    let map = Colormap::new(0.0, 1.0);
    assert_eq!(&palette[..3], &map.levels()[0]);
    assert_eq!(&palette[239 * 3..240 * 3], &map.levels()[239]);
    let scene = parse("creasing-spots", &["grid.n=[32,32]"]);
    let (lo, hi) = colour_range(&scene.problem).unwrap();
    let map = Colormap::new(lo, hi);
    let l3 = scene.problem.film.homogeneous_lambda3(0.7).unwrap();
    let mut frames = 0;
    while let Some(f) = d.read_next_frame().unwrap() {
        assert_eq!((f.width as usize, f.height as usize), (w, h));
        assert_eq!(f.delay, 5);
        assert!(f.palette.is_none(), "a frame has its own palette");
        // the first frame: the homogeneous film, one colour up to the noise
        if frames == 0 {
            let px = f.buffer[(34 + 64) * w + 10 + 64];
            assert!((px as i32 - map.level(l3) as i32).abs() <= 1, "{px} for lambda3 = {l3}");
        }
        frames += 1;
    }
    assert_eq!(frames, 4);

    let pattern = dir.join("frames/%03d.png");
    let report = ok(&["render", rec_s, "--out", pattern.to_str().unwrap(), "--every", "4"]);
    assert!(report.contains("4 frames"), "{report}"); // 0, 4, 8, 12
    for k in 0..4 {
        let file = dir.join(format!("frames/{k:03}.png"));
        let decoder = png::Decoder::new(std::fs::File::open(&file).unwrap());
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!(info.color_type, png::ColorType::Indexed);
        assert!(
            info.width >= 370 && info.height > 100,
            "{file:?}: {}x{}",
            info.width,
            info.height
        );
    }
    assert!(!dir.join("frames/004.png").exists());
    fails(2, &["render", rec_s, "--out", "x.mp4"], &["x.mp4"]);
    fails(2, &["render", rec_s, "--out", "x.gif", "--every", "0"], &["every"]);
}

/// Every object under `v`, with the key path leading to it.
fn objects<'a>(v: &'a Value, at: String, out: &mut Vec<(String, &'a serde_json::Map<String, Value>)>) {
    match v {
        Value::Object(m) => {
            out.push((at.clone(), m));
            for (k, x) in m {
                objects(x, format!("{at}/{k}"), out);
            }
        }
        Value::Array(a) => a
            .iter()
            .enumerate()
            .for_each(|(i, x)| objects(x, format!("{at}/{i}"), out)),
        _ => {}
    }
}

/// What Foxglove reads and what it ignores: every panel has `foxglovePanelTitle`, nothing has a
/// `title` or a camera `target`, and every panel is placed in the layout tree.
fn assert_foxglove_keys(v: &Value) {
    let panels = v["configById"].as_object().expect("configById");
    assert_eq!(panels.len(), 4);
    for (id, config) in panels {
        let title = config["foxglovePanelTitle"].as_str().unwrap_or_default();
        assert!(!title.is_empty(), "{id} has no foxglovePanelTitle");
        assert!(
            v["layout"].to_string().contains(&format!("\"{id}\"")),
            "{id} is not placed"
        );
    }
    let mut all = Vec::new();
    objects(v, String::new(), &mut all);
    for (at, m) in all {
        assert!(!m.contains_key("title"), "{at} has 'title'");
        assert!(!m.contains_key("target"), "{at} has 'target'");
    }
}

/// The lambda3 range of a recording's /stats, read with our reader.
fn stats_lambda3_range(path: &Path) -> (f64, f64) {
    let (c, _) = contents(path);
    let stats = stats_series(&c);
    assert!(!stats.is_empty());
    let lo = stats.iter().map(|s| s.min_lambda3).fold(f64::INFINITY, f64::min);
    let hi = stats.iter().map(|s| s.max_lambda3).fold(f64::NEG_INFINITY, f64::max);
    (lo, hi)
}

/// Record creasing-spots on `grid` (n, length) to `path` and return `thinning layout`'s JSON of it,
/// from the file and from `--out -` (the same).
fn layout_of(path: &Path, n: &str, length: &str) -> Value {
    let (n, length) = (format!("grid.n={n}"), format!("grid.length={length}"));
    let rec = path.to_str().unwrap();
    ok(&run_args(&[
        "--set",
        &n,
        "--set",
        &length,
        "--set",
        "time.t_end=6.0",
        "--mcap",
        rec,
    ]));
    let out = path.with_extension("json");
    let report = ok(&["layout", rec, "--out", out.to_str().unwrap()]);
    assert!(report.contains(out.to_str().unwrap()), "{report}");
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let piped: Value = serde_json::from_str(&ok(&["layout", rec, "--out", "-"])).unwrap();
    assert_eq!(piped, v);
    v
}

fn assert_fitted(v: &Value, rec: &Path, length: [f64; 2]) {
    assert_foxglove_keys(v);
    let panel = &v["configById"]["3D!lambda3grid"];
    // the grid's corner is at the frame's origin and it spans one period: its centre is L / 2
    let camera = &panel["cameraState"];
    let offset: Vec<f64> = camera["targetOffset"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let want = [length[0] / 2.0, length[1] / 2.0, 0.0];
    assert!(
        offset.len() == 3 && offset.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-12),
        "targetOffset {offset:?}, grid centre {want:?}"
    );
    assert_eq!(panel["followTf"], "film");
    // framed: the top-down (orthographic) view is `distance` high, and shows the larger side with
    // a margin under 2x
    assert_eq!(camera["perspective"], false);
    let side = length[0].max(length[1]);
    let d = camera["distance"].as_f64().unwrap();
    assert!(d > side && d < 2.0 * side, "view {d} high for a side {side}");
    let topic = &panel["topics"][TOPIC_GRID];
    let (lo, hi) = stats_lambda3_range(rec);
    assert!(lo < hi);
    assert_eq!(topic["minValue"].as_f64(), Some(lo));
    assert_eq!(topic["maxValue"].as_f64(), Some(hi));
    assert_eq!(topic["colorField"], "lambda3");
}

#[test]
fn layout_is_fitted_to_the_recordings_grid_and_lambda3_range() {
    let dir = scratch("record-layout");
    // non-square: 32 x 16 points on 8 x 4
    let wide = dir.join("wide.mcap");
    let v = layout_of(&wide, "[32,16]", "[8.0,4.0]");
    let scene = parse("creasing-spots", &["grid.n=[32,16]", "grid.length=[8.0,4.0]"]);
    assert_fitted(&v, &wide, scene.problem.grid.length);
    // one-dimensional: one row, 0.5 high
    let line = dir.join("line.mcap");
    let v = layout_of(&line, "[64,1]", "[16.0,0.5]");
    assert_fitted(&v, &line, [16.0, 0.5]);
}

/// The layout in the repository is `thinning layout` of a recording of the default scene: the
/// same panels and keys, the camera on its 4 x 4 domain, its lambda3 range to round-off.
#[test]
fn the_shipped_layout_is_the_default_scenes() {
    let dir = scratch("record-layout-shipped");
    let rec = dir.join("default.mcap");
    ok(&["run", "--mcap", rec.to_str().unwrap(), "--quiet"]);
    let mut fitted: Value = serde_json::from_str(&ok(&["layout", rec.to_str().unwrap(), "--out", "-"])).unwrap();
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tools/foxglove-layout.json")).unwrap();
    let mut shipped: Value = serde_json::from_str(&text).unwrap();
    assert_foxglove_keys(&shipped);
    let range = |v: &mut Value| {
        let topic = &mut v["configById"]["3D!lambda3grid"]["topics"][TOPIC_GRID];
        let take = |t: &mut Value, key: &str| t[key].take().as_f64().unwrap();
        [take(topic, "minValue"), take(topic, "maxValue")]
    };
    let (want, got) = (range(&mut fitted), range(&mut shipped));
    for (w, g) in want.iter().zip(got) {
        assert!(
            (w - g).abs() <= 1e-9 * w.abs(),
            "lambda3 range {got:?}, fitted {want:?}"
        );
    }
    assert_eq!(shipped, fitted);
}

#[test]
fn layout_refuses_bad_input_and_keeps_files() {
    let dir = scratch("record-layout-bad");
    let rec = dir.join("spots.mcap");
    let rec_s = rec.to_str().unwrap();
    ok(&run_args(&["--mcap", rec_s, "--set", "time.t_end=2.0"]));
    let before = std::fs::read(&rec).unwrap();
    let out = dir.join("layout.json");
    let out_s = out.to_str().unwrap();

    let none = dir.join("none.mcap");
    fails(2, &["layout", none.to_str().unwrap(), "--out", out_s], &["none.mcap"]);
    let toml = dir.join("scene.toml");
    std::fs::write(&toml, scene_text("creasing-spots")).unwrap();
    fails(
        2,
        &["layout", toml.to_str().unwrap(), "--out", out_s],
        &["scene.toml", "not an MCAP"],
    );
    assert!(!out.exists());

    // the recording itself, by its name or through a symlink, even with --overwrite
    fails(
        2,
        &["layout", rec_s, "--out", rec_s, "--overwrite"],
        &[rec_s, "is the recording"],
    );
    let link = dir.join("link.json");
    std::os::unix::fs::symlink(&rec, &link).unwrap();
    fails(
        2,
        &["layout", rec_s, "--out", link.to_str().unwrap(), "--overwrite"],
        &["link.json", "is the recording"],
    );
    assert!(link.symlink_metadata().unwrap().file_type().is_symlink());
    assert_eq!(std::fs::read(&rec).unwrap(), before, "the recording was touched");

    // a directory is no output, even with --overwrite
    fails(
        2,
        &["layout", rec_s, "--out", dir.to_str().unwrap(), "--overwrite"],
        &["is a directory"],
    );
    // an existing output is kept without --overwrite, replaced with it
    std::fs::write(&out, "keep").unwrap();
    fails(2, &["layout", rec_s, "--out", out_s], &[out_s, "exists", "--overwrite"]);
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "keep");
    ok(&["layout", rec_s, "--out", out_s, "--overwrite"]);
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_foxglove_keys(&v);
    assert_eq!(
        names_in(&dir),
        ["layout.json", "link.json", "scene.toml", "spots.mcap"],
        "a temporary was left"
    );
}

/// No reading command writes over its input. `render` refuses a GIF that is the
/// recording (by its name or a symlink) and PNG frames that would replace it; `run` refuses a
/// summary or recording over the recording it re-runs or the scene file it reads. Exit 2, naming
/// the path; the input is untouched.
#[test]
fn reading_commands_refuse_to_overwrite_their_input() {
    let dir = scratch("record-own-input");
    let rec = dir.join("x.gif");
    let rec_s = rec.to_str().unwrap();
    ok(&run_args(&["--mcap", rec_s, "--set", "time.t_end=2.0"]));
    let before = std::fs::read(&rec).unwrap();

    fails(
        2,
        &["render", rec_s, "--out", rec_s],
        &["--out", rec_s, "is the recording"],
    );
    let link = dir.join("link.gif");
    std::os::unix::fs::symlink(&rec, &link).unwrap();
    fails(
        2,
        &["render", rec_s, "--out", link.to_str().unwrap()],
        &["link.gif", "is the recording"],
    );
    // PNG frames: the recording named like a frame, and a frame name linked to it
    let frames = dir.join("frames");
    std::fs::create_dir(&frames).unwrap();
    let frame = frames.join("0003.png");
    std::fs::copy(&rec, &frame).unwrap();
    let pattern = format!("{}/%04d.png", frames.display());
    fails(
        2,
        &["render", frame.to_str().unwrap(), "--out", &pattern],
        &["0003.png", "is the recording"],
    );
    std::fs::remove_file(&frame).unwrap();
    std::os::unix::fs::symlink(&rec, frames.join("0000.png")).unwrap();
    fails(
        2,
        &["render", rec_s, "--out", &pattern],
        &["0000.png", "is the recording"],
    );

    // run: the recording it re-runs, the scene it reads
    fails(
        2,
        &["run", "--from-mcap", rec_s, "--summary", link.to_str().unwrap()],
        &["--summary", "link.gif", "is the recording"],
    );
    let toml = dir.join("scene.toml");
    std::fs::write(&toml, scene_text("creasing-spots")).unwrap();
    let toml_s = toml.to_str().unwrap();
    fails(
        2,
        &["run", toml_s, "--summary", toml_s],
        &["--summary", "scene.toml", "is the scene"],
    );
    fails(
        2,
        &["run", toml_s, "--mcap", toml_s, "--overwrite"],
        &["--mcap", "scene.toml", "is the scene"],
    );
    assert_eq!(std::fs::read_to_string(&toml).unwrap(), scene_text("creasing-spots"));
    assert_eq!(std::fs::read(&rec).unwrap(), before, "the recording was touched");
    // another file is rendered
    ok(&["render", rec_s, "--out", dir.join("other.gif").to_str().unwrap()]);
}

/// Offset and length of the top-level MCAP record holding byte `at` of `bytes`.
fn record_around(bytes: &[u8], at: usize) -> (u8, usize, usize) {
    let mut k = 8; // the magic
    loop {
        let opcode = bytes[k];
        let len = u64::from_le_bytes(bytes[k + 1..k + 9].try_into().unwrap()) as usize;
        if at < k + 9 + len {
            return (opcode, k, len);
        }
        k += 9 + len;
    }
}

#[test]
fn a_bit_flip_inside_a_chunk_is_corrupt_not_unfinished() {
    let dir = scratch("record-corrupt");
    let good = small_recording(&dir, 10.0);
    let bytes = std::fs::read(&good).unwrap();
    // the chunk (opcode 6) in the middle of the file, flipped in the middle of its compressed records
    let (mut opcode, mut start, mut len) = record_around(&bytes, bytes.len() / 2);
    while opcode != 6 {
        (opcode, start, len) = record_around(&bytes, start + 9 + len);
    }
    let compression = u32::from_le_bytes(bytes[start + 37..start + 41].try_into().unwrap()) as usize;
    let records = start + 41 + compression + 8;
    let mut bad_bytes = bytes.clone();
    bad_bytes[(records + start + 9 + len) / 2] ^= 0x20;
    let bad = dir.join("bad.mcap");
    let bad_s = bad.to_str().unwrap();
    std::fs::write(&bad, &bad_bytes).unwrap();
    // the outputs before the chunk: those of the file cut where it starts
    let cut = dir.join("cut.mcap");
    std::fs::write(&cut, &bytes[..start]).unwrap();
    let before = inspect(&cut).unwrap().outputs;
    assert!(before > 0 && before < inspect(&good).unwrap().outputs, "{before}");
    let i = inspect(&bad).unwrap();
    assert_eq!(i.outputs, before);
    let c = i.corrupt.expect("the flip is found");
    assert_eq!(c.offset, start as u64, "{}", c.reason);
    // inspect prints what it read, then fails: exit 1, the offset and the outputs read
    let needles = [
        format!("is corrupt at byte {start}"),
        format!("{before} outputs were read before it"),
    ];
    let needles: Vec<&str> = needles.iter().map(String::as_str).collect();
    fails(1, &["inspect", bad_s], &needles);
    let out = crate::common::thinning(&["inspect", bad_s]);
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains(&format!("CORRUPT at byte {start}")) && !text.contains("UNFINISHED"),
        "{text}"
    );
    // render renders what was read, then fails the same way
    let gif = dir.join("bad.gif");
    fails(1, &["render", bad_s, "--out", gif.to_str().unwrap()], &needles);
    assert!(gif.exists());
    // a file that simply ends is unfinished, exit 0
    let report = ok(&["inspect", cut.to_str().unwrap()]);
    assert!(report.contains("UNFINISHED"), "{report}");
}

/// Damage before the first chunk (a flipped byte in the scene attachment, whose CRC catches it)
/// is corrupt for every reader, exit 1: not a recording without a scene or without messages.
#[test]
fn damage_before_the_first_chunk_is_corrupt() {
    let dir = scratch("record-corrupt-scene");
    let good = small_recording(&dir, 2.0);
    let bytes = std::fs::read(&good).unwrap();
    // the header (opcode 1), then the scene attachment (opcode 9)
    let (opcode, header, len) = record_around(&bytes, 8);
    assert_eq!(opcode, 1);
    let (opcode, start, len) = record_around(&bytes, header + 9 + len);
    assert_eq!(opcode, 9);
    let mut bad_bytes = bytes.clone();
    // in the scene text, just before the CRC
    bad_bytes[start + 9 + len - 4 - 10] ^= 0x20;
    let bad = dir.join("bad.mcap");
    let bad_s = bad.to_str().unwrap();
    std::fs::write(&bad, &bad_bytes).unwrap();
    let needles = [
        format!("'{bad_s}' is corrupt at byte {start}"),
        "0 outputs were read before it".to_string(),
    ];
    let needles: Vec<&str> = needles.iter().map(String::as_str).collect();
    fails(1, &["run", "--quiet", "--from-mcap", bad_s], &needles);
    let (gif, json) = (dir.join("bad.gif"), dir.join("layout.json"));
    fails(1, &["render", bad_s, "--out", gif.to_str().unwrap()], &needles);
    fails(1, &["layout", bad_s, "--out", json.to_str().unwrap()], &needles);
    assert_eq!(names_in(&dir), ["bad.mcap", "good.mcap"]);
}

#[test]
fn a_foreign_mcap_is_not_a_thinning_recording() {
    let dir = scratch("record-foreign");
    let path = dir.join("foreign.mcap");
    let mut w = mcap::Writer::new(std::io::BufWriter::new(std::fs::File::create(&path).unwrap())).unwrap();
    let channel = w.add_channel(0, "/other", "json", &BTreeMap::new()).unwrap();
    let header = mcap::records::MessageHeader {
        channel_id: channel,
        sequence: 0,
        log_time: 1,
        publish_time: 1,
    };
    w.write_to_known_channel(&header, b"{}").unwrap();
    w.finish().unwrap();
    let p = path.to_str().unwrap();
    let report = ok(&["inspect", p]);
    assert!(
        report.contains("(finished; not a thinning recording: no 'thinning' metadata)"),
        "{report}"
    );
    assert!(
        report.contains("ended      unknown: not a thinning recording"),
        "{report}"
    );
    assert!(!report.contains("unfinished"), "{report}");
    let i = inspect(&path).unwrap();
    assert!(i.finished && !i.thinning);
    assert_eq!(i.status, "unknown");
    let not_ours = "is not a thinning recording: it has no 'thinning' metadata record";
    let gif = dir.join("x.gif");
    fails(2, &["render", p, "--out", gif.to_str().unwrap()], &[p, not_ours]);
    fails(2, &["run", "--from-mcap", p], &[p, not_ours]);
    let json = dir.join("layout.json");
    fails(2, &["layout", p, "--out", json.to_str().unwrap()], &[p, not_ours]);
    assert!(!json.exists());
}

/// The start of the chunk record (opcode 0x06) that byte `at` of the MCAP file `bytes` falls in,
/// past its chunk header, if it falls in one.
fn chunk_containing(bytes: &[u8], at: usize) -> Option<usize> {
    let mut start = 8;
    while start + 9 <= bytes.len() {
        let len = u64::from_le_bytes(bytes[start + 1..start + 9].try_into().unwrap()) as usize;
        let end = start + 9 + len;
        if at < end {
            return (bytes[start] == 0x06 && at > start + 9 + 64).then_some(start);
        }
        start = end;
    }
    None
}
