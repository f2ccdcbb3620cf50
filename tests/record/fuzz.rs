//! Bad recordings are errors, never panics: crafted messages (a Grid with columns but no data,
//! wrong strides, zero or non-finite cell sizes, wrong fields; /stats that are not the schema;
//! images of the wrong size) and random byte flips and truncations of a real recording, read by
//! `read`, `inspect`, `fit` (the layout) and `render`. A crafted bad message is an error naming
//! the file, the topic and the output. Fixed seeds, a few hundred cases: seconds in CI.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::ops::ControlFlow;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

use foxglove::bytes::Bytes;
use foxglove::schemas::packed_element_field::NumericType;
use foxglove::schemas::{Grid, PackedElementField, RawImage, Vector2};
use foxglove::{Decode, Encode};
use mcap::records::MessageHeader;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestRunner};
use thinning::engine::memory::Limit;
use thinning::record::messages::{encode_grid, encode_image, log_time, Stats};
use thinning::record::reader::scene_source;
use thinning::record::{
    fit, inspect, read, render, Colormap, RecordError, RenderOptions, RenderTarget, META_RANGE, TOPIC_GRID,
    TOPIC_IMAGE, TOPIC_STATS,
};

use crate::common::{fails, names_in, scratch};

/// Points of the crafted recordings' grid, and their outputs.
const N: [usize; 2] = [8, 8];
const OUTPUTS: usize = 3;

fn config(cases: u32, seed: u64) -> Config {
    Config {
        cases,
        rng_seed: RngSeed::Fixed(seed),
        failure_persistence: None,
        ..Config::default()
    }
}

fn stats(k: usize) -> Stats {
    Stats {
        t: k as f64,
        e: 0.7 + 0.01 * k as f64,
        e_over_ec: Some(0.9),
        energy: 0.1,
        energy_homogeneous: Some(0.1),
        amplitude: 1e-4,
        min_lambda3: 0.6,
        max_lambda3: 0.62,
    }
}

fn values() -> Vec<f32> {
    (0..N[0] * N[1]).map(|i| 0.6 + i as f32 * 1e-4).collect()
}

fn valid_grid(k: usize) -> Vec<u8> {
    let mut buf = Vec::new();
    encode_grid(N, [0.5, 0.5], &values(), log_time(k as f64), &mut buf);
    buf
}

fn valid_image(k: usize) -> Vec<u8> {
    let mut buf = Vec::new();
    encode_image(N, &values(), &Colormap::new(0.5, 0.7), log_time(k as f64), &mut buf);
    buf
}

/// The messages of output `k` on /stats, /lambda3, /lambda3/image.
type Output = [Vec<u8>; 3];

fn valid_outputs() -> Vec<Output> {
    (0..OUTPUTS)
        .map(|k| [serde_json::to_vec(&stats(k)).unwrap(), valid_grid(k), valid_image(k)])
        .collect()
}

/// A finished recording of `outputs` in our three channels (colormap range 0.5 .. 0.7).
fn write_recording(path: &Path, outputs: &[Output]) {
    let mut w = mcap::Writer::new(BufWriter::new(File::create(path).unwrap())).unwrap();
    let mut range = BTreeMap::new();
    range.insert(META_RANGE[0].to_string(), "0.5".to_string());
    range.insert(META_RANGE[1].to_string(), "0.7".to_string());
    w.write_metadata(&mcap::records::Metadata {
        name: thinning::record::META_RUN.to_string(),
        metadata: BTreeMap::new(),
    })
    .unwrap();
    let stats_schema = w.add_schema("thinning.Stats", "jsonschema", b"{}").unwrap();
    let grid_schema = w.add_schema("foxglove.Grid", "protobuf", &[]).unwrap();
    let image_schema = w.add_schema("foxglove.RawImage", "protobuf", &[]).unwrap();
    let channels = [
        w.add_channel(stats_schema, TOPIC_STATS, "json", &BTreeMap::new())
            .unwrap(),
        w.add_channel(grid_schema, TOPIC_GRID, "protobuf", &range).unwrap(),
        w.add_channel(image_schema, TOPIC_IMAGE, "protobuf", &range).unwrap(),
    ];
    for (k, output) in outputs.iter().enumerate() {
        for (&channel_id, data) in channels.iter().zip(output) {
            let time = log_time(k as f64);
            let header = MessageHeader {
                channel_id,
                sequence: k as u32,
                log_time: time,
                publish_time: time,
            };
            w.write_to_known_channel(&header, data).unwrap();
        }
    }
    w.finish().unwrap();
}

/// What each reading call returned, or the panic it raised.
#[derive(Debug)]
struct Reads {
    read: Result<(), String>,
    inspect: Result<(), String>,
    fit: Result<(), String>,
    render: Result<(), String>,
    scene: Result<(), String>,
}

fn caught<T>(f: impl FnOnce() -> Result<T, RecordError>) -> Result<Result<(), String>, String> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => Ok(r.map(drop).map_err(|e| e.to_string())),
        Err(p) => Err(p
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| p.downcast_ref::<String>().cloned())
            .unwrap_or_default()),
    }
}

/// Every reading of `path`; a panic is a test failure naming the call.
fn read_all(path: &Path, out: &Path) -> Result<Reads, TestCaseError> {
    let panicked = |call: &str, m: String| TestCaseError::fail(format!("{call} panicked: {m}"));
    let target = RenderTarget::Gif(out.to_path_buf());
    let options = RenderOptions {
        every: 1,
        scale: Some(1),
        fps: 10.0,
        memory: Limit::FALLBACK,
    };
    Ok(Reads {
        read: caught(|| read(path, |_| ControlFlow::Continue(()))).map_err(|m| panicked("read", m))?,
        inspect: caught(|| inspect(path)).map_err(|m| panicked("inspect", m))?,
        fit: caught(|| fit(path)).map_err(|m| panicked("fit", m))?,
        render: caught(|| render(path, &target, &options)).map_err(|m| panicked("render", m))?,
        scene: caught(|| scene_source(path)).map_err(|m| panicked("scene_source", m))?,
    })
}

/// `r` is an error naming the file, `topic` and output `k`.
fn names_the_output(r: &Result<(), String>, path: &Path, topic: &str, k: usize) -> Result<(), TestCaseError> {
    let e = r.as_ref().err().ok_or_else(|| TestCaseError::fail("read as good"))?;
    let want = [
        path.display().to_string(),
        format!("bad message on {topic} at output {k} "),
    ];
    for w in want {
        prop_assert!(e.contains(&w), "'{w}' not in: {e}");
    }
    Ok(())
}

/// The crafted recordings' /lambda3 grid at output `k`, through `change`.
fn crafted_grid(k: usize, change: impl FnOnce(&mut Grid)) -> Vec<u8> {
    let mut grid = Grid::decode(valid_grid(k).as_slice()).unwrap();
    change(&mut grid);
    let mut buf = Vec::new();
    grid.encode(&mut buf).unwrap();
    buf
}

/// A Grid with columns and no data once made `render` divide by zero
/// in the frame layout (zero rows); it is an error naming the file, /lambda3 and the output.
#[test]
fn a_grid_with_columns_and_no_data_is_an_error_not_a_panic() {
    let dir = scratch("record-fuzz-empty-grid");
    let path = dir.join("empty.mcap");
    let mut outputs = valid_outputs();
    // the first output: the frame layout is fitted to the first grid rendered
    outputs[0][1] = crafted_grid(0, |g| g.data = Bytes::new());
    write_recording(&path, &outputs);
    let reads = read_all(&path, &dir.join("out.gif")).unwrap();
    assert_eq!(reads.read, Ok(()));
    for r in [&reads.render, &reads.inspect, &reads.fit] {
        names_the_output(r, &path, TOPIC_GRID, 0).unwrap();
        assert!(r.as_ref().unwrap_err().contains("0 bytes of data"), "{r:?}");
    }
    let p = path.to_str().unwrap();
    let gif = dir.join("cli.gif");
    let needles = [p, "/lambda3", "output 0", "0 bytes of data"];
    fails(1, &["render", p, "--out", gif.to_str().unwrap()], &needles);
    fails(1, &["inspect", p], &needles);
    let json = dir.join("layout.json");
    fails(1, &["layout", p, "--out", json.to_str().unwrap()], &needles);
}

/// A rendering that fails after some frames (a bad grid at the last output) leaves no GIF, and
/// an older GIF as it was; nothing else in the directory.
#[test]
fn a_failed_render_leaves_no_gif_and_keeps_an_older_one() {
    let dir = scratch("record-fuzz-failed-render");
    let path = dir.join("bad-last.mcap");
    let mut outputs = valid_outputs();
    outputs[OUTPUTS - 1][1] = crafted_grid(OUTPUTS - 1, |g| g.data = Bytes::new());
    write_recording(&path, &outputs);
    let (p, gif) = (path.to_str().unwrap(), dir.join("out.gif"));
    let needles = [p, "/lambda3", "0 bytes of data"];
    fails(1, &["render", p, "--out", gif.to_str().unwrap()], &needles);
    assert!(!gif.exists(), "a failed render left a GIF");
    std::fs::write(&gif, b"older").unwrap();
    fails(
        1,
        &["render", p, "--out", gif.to_str().unwrap(), "--overwrite"],
        &needles,
    );
    assert_eq!(std::fs::read(&gif).unwrap(), b"older");
    assert_eq!(names_in(&dir), ["bad-last.mcap", "out.gif"]);
}

/// One change to a valid /lambda3 message that makes it no grid of ours.
#[derive(Clone, Debug)]
enum GridChange {
    Columns(u32),
    DataLength(usize),
    NoCellSize,
    CellSize(usize, f64),
    RowStride(u32),
    CellStride(u32),
    Fields(Vec<(String, u32, i32)>),
    Garbage(Vec<u8>),
}

fn grid_change() -> impl Strategy<Value = GridChange> {
    let row = 4 * N[0];
    let field = (
        prop::sample::select(vec!["lambda3".to_string(), "x".to_string(), String::new()]),
        0u32..9,
        0i32..10,
    );
    let cell = prop::sample::select(vec![
        0.0,
        -0.0,
        -0.5,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::MAX,
    ]);
    prop_oneof![
        (0u32..100)
            .prop_filter("the right count", |&c| c != N[0] as u32)
            .prop_map(GridChange::Columns),
        (0usize..600)
            .prop_filter("whole rows", move |&l| l == 0 || l % row != 0)
            .prop_map(GridChange::DataLength),
        Just(GridChange::NoCellSize),
        (0usize..2, cell).prop_map(|(axis, v)| GridChange::CellSize(axis, v)),
        (0u32..100)
            .prop_filter("the right stride", move |&s| s != row as u32)
            .prop_map(GridChange::RowStride),
        (0u32..20)
            .prop_filter("the right stride", |&s| s != 4)
            .prop_map(GridChange::CellStride),
        prop::collection::vec(field, 0..3)
            .prop_filter("the right field", |f| {
                !matches!(f.as_slice(), [(name, 0, t)] if name == "lambda3" && *t == NumericType::Float32 as i32)
            })
            .prop_map(GridChange::Fields),
        prop::collection::vec(any::<u8>(), 0..64).prop_map(GridChange::Garbage),
    ]
}

fn apply(change: &GridChange, k: usize) -> Vec<u8> {
    if let GridChange::Garbage(bytes) = change {
        // not a protobuf message at all (or, by chance, one of other fields)
        return bytes.clone();
    }
    crafted_grid(k, |g| match change {
        GridChange::Columns(c) => g.column_count = *c,
        GridChange::DataLength(l) => {
            let mut d = g.data.to_vec();
            d.resize(*l, 0x3f);
            g.data = Bytes::from(d);
        }
        GridChange::NoCellSize => g.cell_size = None,
        GridChange::CellSize(axis, v) => {
            let c = g.cell_size.get_or_insert(Vector2 { x: 0.5, y: 0.5 });
            if *axis == 0 {
                c.x = *v
            } else {
                c.y = *v
            }
        }
        GridChange::RowStride(s) => g.row_stride = *s,
        GridChange::CellStride(s) => g.cell_stride = *s,
        GridChange::Fields(f) => {
            g.fields = f
                .iter()
                .map(|(name, offset, r#type)| PackedElementField {
                    name: name.clone(),
                    offset: *offset,
                    r#type: *r#type,
                })
                .collect()
        }
        GridChange::Garbage(_) => unreachable!("handled above"),
    })
}

/// Every crafted bad grid is refused by every reader that decodes it, naming the output; the
/// valid recording it was made from reads whole.
#[test]
fn crafted_grids_are_errors_naming_the_output() {
    let dir = scratch("record-fuzz-grids");
    let (path, out) = (dir.join("crafted.mcap"), dir.join("out.gif"));
    write_recording(&path, &valid_outputs());
    let good = read_all(&path, &out).unwrap();
    assert!(
        [&good.read, &good.inspect, &good.fit, &good.render]
            .iter()
            .all(|r| r.is_ok()),
        "{good:?}"
    );
    let mut runner = TestRunner::new(config(300, 0x5eed_0005));
    runner
        .run(&(grid_change(), 0..OUTPUTS), |(change, k)| {
            let mut outputs = valid_outputs();
            outputs[k][1] = apply(&change, k);
            write_recording(&path, &outputs);
            let reads = read_all(&path, &out)?;
            prop_assert!(reads.read.is_ok() && reads.scene.is_err(), "{reads:?}");
            // garbage may by chance decode as a grid without data: refused all the same
            names_the_output(&reads.render, &path, TOPIC_GRID, k)?;
            names_the_output(&reads.inspect, &path, TOPIC_GRID, k)?;
            if k == 0 {
                names_the_output(&reads.fit, &path, TOPIC_GRID, 0)?;
            } else {
                prop_assert!(reads.fit.is_ok(), "{reads:?}");
            }
            Ok(())
        })
        .unwrap();
}

/// /stats that are not the schema (missing or extra fields, null where a number is required,
/// numbers out of range, not JSON) are refused naming the output; images of the wrong size or
/// encoding are refused by `inspect` (the only reader that decodes them).
#[test]
fn crafted_stats_and_images_are_errors_naming_the_output() {
    let dir = scratch("record-fuzz-stats");
    let (path, out) = (dir.join("crafted.mcap"), dir.join("out.gif"));
    let bad_stats = prop::sample::select(vec![
        "{}".to_string(),
        "null".to_string(),
        String::new(),
        r#"{"t": 1e400}"#.to_string(),
    ]);
    // every field of a good message in turn: removed, null, a string, out of range
    let stats_field = (0usize..8, 0usize..4).prop_map(|(field, how)| {
        let mut v = serde_json::to_value(stats(0)).unwrap();
        let key = v.as_object().unwrap().keys().nth(field).unwrap().clone();
        let text = match how {
            0 => {
                v.as_object_mut().unwrap().remove(&key);
                v.to_string()
            }
            1 => {
                v[&key] = serde_json::Value::String("0.5".into());
                v.to_string()
            }
            2 => v
                .to_string()
                .replacen(&format!("\"{key}\":"), &format!("\"{key}\":1e999,\"x\":"), 1),
            _ => {
                v[&key] = serde_json::Value::Null;
                v.to_string()
            }
        };
        (key, how, text)
    });
    let mut runner = TestRunner::new(config(150, 0x5eed_0006));
    runner
        .run(
            &(bad_stats, stats_field, any::<bool>(), 0..OUTPUTS),
            |(fixed, (key, how, by_field), use_fixed, k)| {
                // the two optional fields may be null (or left out)
                let optional = key == "e_over_ec" || key == "energy_homogeneous";
                if !use_fixed && optional && (how == 0 || how == 3) {
                    return Ok(());
                }
                let mut outputs = valid_outputs();
                outputs[k][0] = if use_fixed { fixed } else { by_field }.into_bytes();
                write_recording(&path, &outputs);
                let reads = read_all(&path, &out)?;
                prop_assert!(reads.read.is_ok(), "{reads:?}");
                for r in [&reads.inspect, &reads.fit, &reads.render] {
                    names_the_output(r, &path, TOPIC_STATS, k)?;
                }
                Ok(())
            },
        )
        .unwrap();

    let image_change = (0usize..5, 0u32..40);
    let mut runner = TestRunner::new(config(100, 0x5eed_0007));
    runner
        .run(&(image_change, 0..OUTPUTS), |((what, v), k)| {
            let mut image = RawImage::decode(valid_image(k).as_slice()).unwrap();
            match what {
                0 if v != 3 * N[0] as u32 => image.step = v,
                1 if v as usize != N[1] => image.height = v,
                2 if v as usize != N[0] => image.width = v,
                3 => image.encoding = ["mono8", "rgba8", ""][v as usize % 3].to_string(),
                4 => image.data = Bytes::from(image.data[..v as usize].to_vec()),
                _ => return Ok(()),
            }
            let mut outputs = valid_outputs();
            outputs[k][2].clear();
            image.encode(&mut outputs[k][2]).unwrap();
            write_recording(&path, &outputs);
            let reads = read_all(&path, &out)?;
            names_the_output(&reads.inspect, &path, TOPIC_IMAGE, k)?;
            prop_assert!(reads.fit.is_ok() && reads.render.is_ok(), "{reads:?}");
            Ok(())
        })
        .unwrap();
}

/// A recording from the library (`run --set grid.n=[8,8] --set time.t_end=1`), byte-flipped and
/// truncated at random: every reader returns Ok or an error, never panics, and never reads more
/// outputs than the file has.
#[test]
fn flipped_and_truncated_recordings_never_panic() {
    let dir = scratch("record-fuzz-bytes");
    let source = dir.join("small.mcap");
    let scene = super::parse(
        "creasing-spots",
        &["grid.n=[8,8]", "time.t_end=1.0", "output.every=0.25"],
    );
    let (summary, _) = super::record(&scene, &source);
    let bytes = std::fs::read(&source).unwrap();
    let len = bytes.len();
    let (path, out): (PathBuf, PathBuf) = (dir.join("mutated.mcap"), dir.join("out.gif"));
    let flips = prop::collection::vec((0..len, 1u8..=255), 1..4);
    let mut runner = TestRunner::new(config(300, 0x5eed_0008));
    runner
        .run(&(flips, 0..len + 1, any::<bool>()), |(flips, cut, truncate)| {
            let mut b = bytes.clone();
            for (at, x) in flips {
                b[at] ^= x;
            }
            if truncate {
                b.truncate(cut);
            }
            std::fs::write(&path, &b).unwrap();
            read_all(&path, &out)?;
            if let Ok(i) = inspect(&path) {
                prop_assert!(i.outputs as usize <= summary.series.len(), "{i:?}");
            }
            Ok(())
        })
        .unwrap();
}
