//! `thinning export`: the npz and the vti series, read back without the writers (the zip
//! container, the `.npy` headers and the VTK XML parsed here), hold the recording's outputs
//! bit for bit with their t and E, rows along X2; bad input is refused naming the file.

use std::collections::BTreeMap;
use std::io::Read;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

use crate::common::{fails, names_in, ok, scratch};
use thinning::record::messages::{decode_grid, decode_stats, GridField, Stats};
use thinning::record::reader::scene_source;
use thinning::record::{inspect, read, Item, TOPIC_GRID, TOPIC_STATS};
use thinning::run::initial_field;
use thinning::scene::Scene;

/// A 24 x 16 grid over 6 x 2 thicknesses (dx = 0.25, dy = 0.125), no noise, one cosine mode
/// along X1 only: the first output varies along each row and is the same in every row.
const RUN: [&str; 14] = [
    "--set",
    "grid.n=[24,16]",
    "--set",
    "grid.length=[6.0,2.0]",
    "--set",
    "initial.noise=0",
    "--set",
    "initial.modes=[[1,0,0.01]]",
    "--set",
    "fluctuations.temperature=0",
    "--set",
    "time.t_end=2.0",
    "--set",
    "output.every=0.5",
];
const N: [usize; 2] = [24, 16];
const SPACING: [f64; 2] = [0.25, 0.125];
const OUTPUTS: usize = 5;

/// `dir`/run.mcap of [`RUN`].
fn recording(dir: &Path) -> PathBuf {
    let rec = dir.join("run.mcap");
    let mut args = vec!["run", "--quiet", "--mcap", rec.to_str().unwrap()];
    args.extend(RUN);
    ok(&args);
    rec
}

/// Run `thinning export REC --format FORMAT --out OUT`, expect success, return stdout.
fn export(rec: &Path, format: &str, out: &Path) -> String {
    ok(&[
        "export",
        rec.to_str().unwrap(),
        "--format",
        format,
        "--out",
        out.to_str().unwrap(),
    ])
}

/// The grids and stats of a recording, through the library's reader.
pub(crate) fn recorded(path: &Path) -> (Vec<GridField>, Vec<Stats>) {
    let (mut grids, mut stats) = (Vec::new(), Vec::new());
    read(path, |item| {
        match item {
            Item::Message { topic, data, .. } if topic == TOPIC_GRID => grids.push(decode_grid(data).unwrap()),
            Item::Message { topic, data, .. } if topic == TOPIC_STATS => stats.push(decode_stats(data).unwrap()),
            _ => {}
        }
        ControlFlow::Continue(())
    })
    .unwrap();
    (grids, stats)
}

/// An `.npy` file parsed: its descr, its shape and its data.
pub(crate) struct Npy {
    pub(crate) descr: String,
    pub(crate) shape: Vec<usize>,
    pub(crate) data: Vec<u8>,
}

/// Parse an `.npy` (version 1.0): magic, header length, the dict's three keys, data at a
/// multiple of 64 bytes.
fn parse_npy(bytes: &[u8]) -> Npy {
    assert_eq!(&bytes[..8], b"\x93NUMPY\x01\x00");
    let len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    assert_eq!((10 + len) % 64, 0, "data not aligned to 64 bytes");
    let dict = std::str::from_utf8(&bytes[10..10 + len]).unwrap();
    assert!(dict.ends_with('\n'), "{dict:?}");
    let after = |key: &str| &dict[dict.find(key).unwrap_or_else(|| panic!("{key} in {dict}")) + key.len()..];
    let descr = after("'descr': '").split('\'').next().unwrap().to_string();
    assert!(after("'fortran_order': ").starts_with("False"), "{dict}");
    let shape = after("'shape': (").split(')').next().unwrap();
    let shape = shape
        .split(',')
        .map(str::trim)
        .filter(|d| !d.is_empty())
        .map(|d| d.parse().unwrap())
        .collect();
    Npy {
        descr,
        shape,
        data: bytes[10 + len..].to_vec(),
    }
}

/// The entries of the zip at `path`, each stored (not compressed), parsed as `.npy`.
pub(crate) fn npz_entries(path: &Path) -> BTreeMap<String, Npy> {
    let mut zip = zip::ZipArchive::new(std::fs::File::open(path).unwrap()).unwrap();
    let mut entries = BTreeMap::new();
    for i in 0..zip.len() {
        let mut entry = zip.by_index(i).unwrap();
        assert_eq!(entry.compression(), zip::CompressionMethod::Stored, "{}", entry.name());
        let mut bytes = Vec::new();
        entry.read_to_end(&mut bytes).unwrap();
        entries.insert(entry.name().to_string(), parse_npy(&bytes));
    }
    entries
}

pub(crate) fn f64s(data: &[u8]) -> Vec<f64> {
    data.chunks_exact(8)
        .map(|b| f64::from_le_bytes(b.try_into().unwrap()))
        .collect()
}

fn f32s(data: &[u8]) -> Vec<f32> {
    data.chunks_exact(4)
        .map(|b| f32::from_le_bytes(b.try_into().unwrap()))
        .collect()
}

fn bits(values: &[f32]) -> Vec<u32> {
    values.iter().map(|v| v.to_bits()).collect()
}

#[test]
fn the_npz_holds_the_outputs_bit_for_bit_with_rows_along_x2() {
    let dir = scratch("export-npz");
    let rec = recording(&dir);
    let npz = dir.join("out/run.npz");
    let report = export(&rec, "npz", &npz);
    assert!(
        report.contains("exported   5 outputs of 24 x 16 points, t = 0 .. 2"),
        "{report}"
    );
    let (grids, stats) = recorded(&rec);
    assert_eq!((grids.len(), stats.len()), (OUTPUTS, OUTPUTS));
    let entries = npz_entries(&npz);
    let names: Vec<&str> = entries.keys().map(String::as_str).collect();
    assert_eq!(names, ["e.npy", "lambda3.npy", "scene.npy", "t.npy"]);

    let t: Vec<f64> = stats.iter().map(|s| s.t).collect();
    let e: Vec<f64> = stats.iter().map(|s| s.e).collect();
    assert_eq!(t, [0.0, 0.5, 1.0, 1.5, 2.0]);
    for (name, want) in [("t.npy", t), ("e.npy", e)] {
        let a = &entries[name];
        assert_eq!(
            (a.descr.as_str(), a.shape.as_slice()),
            ("<f8", &[OUTPUTS][..]),
            "{name}"
        );
        assert_eq!(f64s(&a.data), want, "{name}");
    }

    let l3 = &entries["lambda3.npy"];
    assert_eq!(l3.descr, "<f4");
    assert_eq!(l3.shape, [OUTPUTS, N[1], N[0]]);
    let values = f32s(&l3.data);
    assert_eq!(values.len(), OUTPUTS * N[0] * N[1]);
    for (k, (frame, grid)) in values.chunks_exact(N[0] * N[1]).zip(&grids).enumerate() {
        assert_eq!(grid.n, N);
        assert_eq!(bits(frame), bits(&grid.values), "output {k}");
    }

    let scene = &entries["scene.npy"];
    assert!(scene.shape.is_empty(), "a 0-d array: {:?}", scene.shape);
    let chars: Vec<u32> = scene
        .data
        .chunks_exact(4)
        .map(|b| u32::from_le_bytes(b.try_into().unwrap()))
        .collect();
    assert_eq!(scene.descr, format!("<U{}", chars.len()));
    let text: String = chars.iter().map(|&c| char::from_u32(c).unwrap()).collect();
    assert_eq!(text, scene_source(&rec).unwrap());

    // the first output is the initial field lambda3^0 + 0.01 cos(2 pi X1 / L1), here with rows
    // along X2: lambda3[0][j][i] at X1 = i dx, X2 = j dy
    let problem = Scene::parse(&text, &[]).unwrap().problem;
    assert_eq!(problem.grid.spacing(), SPACING);
    let u0: Vec<f32> = initial_field(&problem).unwrap().iter().map(|&v| v as f32).collect();
    let first = &values[..N[0] * N[1]];
    assert_eq!(bits(first), bits(&u0));
    let row = &first[..N[0]];
    assert!(
        first.chunks_exact(N[0]).all(|r| r == row),
        "rows differ: X2 is not the row index"
    );
    assert!((row[0] - row[N[0] / 2]).abs() > 0.019, "{} {}", row[0], row[N[0] / 2]);
}

/// The attribute `name` of the first element `tag` under `node`.
fn attribute<'a>(node: roxmltree::Node<'a, 'a>, tag: &str, name: &str) -> &'a str {
    let element = node
        .descendants()
        .find(|n| n.has_tag_name(tag))
        .unwrap_or_else(|| panic!("no {tag}"));
    element.attribute(name).unwrap_or_else(|| panic!("no {tag} {name}"))
}

/// The text of the `DataArray` named `name`.
pub(crate) fn array<'a>(doc: &'a roxmltree::Document<'a>, name: &str) -> (roxmltree::Node<'a, 'a>, &'a str) {
    let node = doc
        .descendants()
        .find(|n| n.has_tag_name("DataArray") && n.attribute("Name") == Some(name))
        .unwrap_or_else(|| panic!("no DataArray {name}"));
    (node, node.text().unwrap_or(""))
}

#[test]
fn the_vti_series_holds_every_output_at_its_time() {
    let dir = scratch("export-vti");
    let rec = recording(&dir);
    let out = dir.join("vti");
    let report = export(&rec, "vti", &out);
    assert!(report.contains("(5 files run_00000.vti ...)"), "{report}");
    let (grids, stats) = recorded(&rec);
    let files: Vec<String> = (0..OUTPUTS).map(|k| format!("run_{k:05}.vti")).collect();
    let mut want = files.clone();
    want.push("run.pvd".to_string());
    want.sort();
    assert_eq!(names_in(&out), want);

    for (k, file) in files.iter().enumerate() {
        let text = std::fs::read_to_string(out.join(file)).unwrap();
        let doc = roxmltree::Document::parse(&text).unwrap();
        let root = doc.root_element();
        assert_eq!(
            (root.tag_name().name(), root.attribute("type")),
            ("VTKFile", Some("ImageData"))
        );
        assert_eq!(attribute(root, "ImageData", "WholeExtent"), "0 23 0 15 0 0");
        assert_eq!(attribute(root, "Piece", "Extent"), "0 23 0 15 0 0");
        let spacing: Vec<f64> = attribute(root, "ImageData", "Spacing")
            .split_whitespace()
            .map(|v| v.parse().unwrap())
            .collect();
        assert_eq!(spacing, [SPACING[0], SPACING[1], 1.0]);
        assert_eq!(attribute(root, "ImageData", "Origin"), "0 0 0");
        let (node, values) = array(&doc, "lambda3");
        assert_eq!(node.parent().unwrap().tag_name().name(), "PointData");
        assert_eq!(
            (node.attribute("type"), node.attribute("format")),
            (Some("Float32"), Some("ascii"))
        );
        let values: Vec<f32> = values.split_whitespace().map(|v| v.parse().unwrap()).collect();
        assert_eq!(values.len(), N[0] * N[1]);
        assert_eq!(bits(&values), bits(&grids[k].values), "{file}");
        let scalar = |name| array(&doc, name).1.trim().parse::<f64>().unwrap();
        assert_eq!((scalar("TimeValue"), scalar("E")), (stats[k].t, stats[k].e), "{file}");
    }

    let pvd = std::fs::read_to_string(out.join("run.pvd")).unwrap();
    let doc = roxmltree::Document::parse(&pvd).unwrap();
    assert_eq!(doc.root_element().attribute("type"), Some("Collection"));
    let series: Vec<(f64, &str)> = doc
        .descendants()
        .filter(|n| n.has_tag_name("DataSet"))
        .map(|n| {
            (
                n.attribute("timestep").unwrap().parse().unwrap(),
                n.attribute("file").unwrap(),
            )
        })
        .collect();
    let want: Vec<(f64, &str)> = stats
        .iter()
        .map(|s| s.t)
        .zip(files.iter().map(String::as_str))
        .collect();
    assert_eq!(series, want);
}

#[test]
fn unfinished_recordings_export_their_complete_outputs_and_outputs_are_replaced() {
    let dir = scratch("export-unfinished");
    let rec = recording(&dir);
    let bytes = std::fs::read(&rec).unwrap();
    // the shortest cut that holds two outputs
    let cut = dir.join("cut.mcap");
    let k = 2;
    let size = (1..200)
        .map(|s| bytes.len() * s / 200)
        .find(|&size| {
            std::fs::write(&cut, &bytes[..size]).unwrap();
            inspect(&cut).is_ok_and(|i| i.outputs as usize == k)
        })
        .unwrap();
    std::fs::write(&cut, &bytes[..size]).unwrap();
    let npz = dir.join("run.npz");
    export(&rec, "npz", &npz);
    assert_eq!(npz_entries(&npz)["t.npy"].shape, [OUTPUTS]);
    // the cut file over the same output: replaced with --overwrite, k outputs
    let (cut_s, npz_s) = (cut.to_str().unwrap(), npz.to_str().unwrap());
    let report = ok(&["export", cut_s, "--format", "npz", "--out", npz_s, "--overwrite"]);
    assert!(report.contains("UNFINISHED"), "{report}");
    let entries = npz_entries(&npz);
    assert_eq!(entries["lambda3.npy"].shape, [k, N[1], N[0]]);
    let (grids, _) = recorded(&cut);
    let all: Vec<f32> = grids.iter().flat_map(|g| g.values.iter().copied()).collect();
    assert_eq!(bits(&f32s(&entries["lambda3.npy"].data)), bits(&all));
    assert_eq!(names_in(&dir), ["cut.mcap", "run.mcap", "run.npz"]);
}

#[test]
fn bad_input_is_refused_naming_the_file() {
    let dir = scratch("export-bad");
    let rec = recording(&dir);
    let rec_s = rec.to_str().unwrap();
    let npz = dir.join("x.npz");
    let npz_s = npz.to_str().unwrap();
    let missing = dir.join("none.mcap");
    let missing_s = missing.to_str().unwrap();
    fails(
        2,
        &["export", missing_s, "--format", "npz", "--out", npz_s],
        &["cannot read recording", missing_s],
    );
    let text = dir.join("text.mcap");
    std::fs::write(&text, "not a recording").unwrap();
    let text_s = text.to_str().unwrap();
    let vti_s = dir.join("v");
    fails(
        2,
        &["export", text_s, "--format", "vti", "--out", vti_s.to_str().unwrap()],
        &[text_s, "is not an MCAP recording"],
    );

    // a recording cut before its first output is complete has none
    let bytes = std::fs::read(&rec).unwrap();
    let empty = dir.join("empty.mcap");
    let empty_s = empty.to_str().unwrap();
    let size = (1..400)
        .map(|s| bytes.len() * s / 400)
        .take_while(|&size| {
            std::fs::write(&empty, &bytes[..size]).unwrap();
            inspect(&empty).map_or(true, |i| i.outputs == 0)
        })
        .last()
        .unwrap();
    std::fs::write(&empty, &bytes[..size]).unwrap();
    assert_eq!(inspect(&empty).unwrap().outputs, 0);
    let vti = dir.join("v");
    for (format, out) in [("npz", &npz), ("vti", &vti)] {
        let args = ["export", empty_s, "--format", format, "--out", out.to_str().unwrap()];
        fails(2, &args, &[empty_s, "has no messages on /lambda3"]);
    }
    // the directory is made (and checked writable) before the recording is read
    assert!(names_in(&vti).is_empty());

    fails(
        2,
        &["export", rec_s, "--format", "npz", "--out", "x.txt"],
        &["x.txt", "end it in .npz"],
    );
    fails(2, &["export", rec_s, "--format", "xml", "--out", npz_s], &["xml"]);
    // the output is the recording
    let named_npz = dir.join("rec.npz");
    std::fs::copy(&rec, &named_npz).unwrap();
    let named_s = named_npz.to_str().unwrap();
    fails(
        2,
        &["export", named_s, "--format", "npz", "--out", named_s],
        &[named_s, "is the recording"],
    );
    // a regular file where the vti directory should be
    fails(
        2,
        &["export", rec_s, "--format", "vti", "--out", named_s],
        &[named_s, "is not a directory"],
    );
    assert_eq!(std::fs::read(&named_npz).unwrap(), bytes, "the recording was touched");
    assert_eq!(names_in(&dir), ["empty.mcap", "rec.npz", "run.mcap", "text.mcap", "v"]);
}
