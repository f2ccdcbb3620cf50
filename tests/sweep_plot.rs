//! `thinning sweep plot`: a sweep directory written by hand (sweep.toml and results.csv with
//! known values), its phase maps read back from the SVG: one cell per run in its category's or
//! its value's colour, cells tiling a non-uniform axis, the legend naming the categories, and
//! bad keys and columns refused with exit code 2.

use std::path::{Path, PathBuf};

use crate::common::{fails, ok, scratch};
use thinning::io::colormap::viridis;

/// The sweep: one axis of six pre-stretches on a 3 x 2 grid, lambda1 non-uniform (1, 1.25, 2).
const SWEEP: &str = r#"
scene = "creasing-spots"
scene_text = "name = \"creasing-spots\"\n"
[set]
"grid.n" = [16, 16]
[[axis]]
key = "film.stretch"
values = [[1.0, 1.0], [1.25, 1.0], [2.0, 1.0], [1.0, 1.5], [1.25, 1.5], [2.0, 1.5]]
[[axis]]
key = "film.beta"
values = [5e-6]
"#;

/// The runs' pattern kinds and (e_c, e_onset); run 4 has no onset.
const KINDS: [&str; 6] = ["spots", "stripes", "stripes", "stripes", "none", "stripes"];
const ONSETS: [(f64, &str); 6] = [
    (0.8, "0.84"),
    (0.64, "0.672"),
    (0.4, "0.48"),
    (0.533, "0.544"),
    (0.533, ""),
    (0.4, "0.44"),
];

/// A sweep directory with [`SWEEP`] and its results table.
pub(crate) fn sweep_dir(name: &str) -> PathBuf {
    let dir = scratch(name);
    std::fs::write(dir.join("sweep.toml"), SWEEP).unwrap();
    let mut csv = String::from(
        "index,film.stretch,film.beta,status,mechanism,e_c,e_onset,e_linear_onset,e_failure,e_fold,pattern_kind,anisotropy,wavelength,resolved,steps,wall_seconds\n",
    );
    let stretches = [
        "[1.0, 1.0]",
        "[1.25, 1.0]",
        "[2.0, 1.0]",
        "[1.0, 1.5]",
        "[1.25, 1.5]",
        "[2.0, 1.5]",
    ];
    for run in 0..6 {
        let (e_c, onset) = ONSETS[run];
        let status = if onset.is_empty() { "completed" } else { "runaway" };
        csv.push_str(&format!(
            "{run},\"{}\",5e-06,{status},none,{e_c},{onset},,,,{},1,0.3,true,100,0.5\n",
            stretches[run], KINDS[run]
        ));
    }
    std::fs::write(dir.join("results.csv"), csv).unwrap();
    dir
}

/// A filled rectangle of an SVG: (x, y, width, height, fill).
#[derive(Debug, PartialEq)]
struct Rect {
    x: i64,
    y: i64,
    w: i64,
    h: i64,
    fill: String,
}

/// The value of attribute `name` in the tag `tag`.
fn attribute<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let start = tag.find(&format!(" {name}=\""))? + name.len() + 3;
    tag[start..].split('"').next()
}

/// The filled rectangles of an SVG in document order, but for the white background.
fn rects(svg: &str) -> Vec<Rect> {
    svg.split("<rect")
        .skip(1)
        .filter_map(|t| {
            let tag = &t[..t.find('>')?];
            let int = |n| attribute(tag, n)?.parse::<f64>().ok().map(|v| v.round() as i64);
            Some(Rect {
                x: int("x")?,
                y: int("y")?,
                w: int("width")?,
                h: int("height")?,
                fill: attribute(tag, "fill")?.to_string(),
            })
        })
        .filter(|r| r.fill != "none" && r.fill != "#FFFFFF")
        .collect()
}

/// The texts of an SVG.
fn texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| Some(t[t.find('>')? + 1..t.find("</text>")?].trim().to_string()))
        .collect()
}

fn hex([r, g, b]: [f64; 3]) -> String {
    let c = |v: f64| (v * 255.0).round() as u8;
    format!("#{:02X}{:02X}{:02X}", c(r), c(g), c(b))
}

/// Plot `dir` with `args` to `name`.svg; the SVG.
fn plot(dir: &Path, name: &str, args: &[&str]) -> String {
    let out = dir.join(format!("{name}.svg"));
    let mut all = vec!["sweep", "plot", dir.to_str().unwrap()];
    all.extend(args);
    all.extend(["--out", out.to_str().unwrap()]);
    let said = ok(&all);
    assert!(said.contains("6 runs"), "{said}");
    std::fs::read_to_string(out).unwrap()
}

#[test]
fn a_categorical_map_has_one_cell_per_run_in_its_category_colour() {
    let dir = sweep_dir("sweep-plot-categories");
    let svg = plot(&dir, "kinds", &["--x", "film.stretch[0]", "--y", "film.stretch[1]"]);
    // categories alphabetical: none, spots, stripes take the palette's first three colours
    let palette = ["#1F77B4", "#FF7F0E", "#2CA02C"];
    let colour = |kind: &str| palette[["none", "spots", "stripes"].iter().position(|k| *k == kind).unwrap()];
    let rects = rects(&svg);
    let cells = &rects[..6];
    for (run, cell) in cells.iter().enumerate() {
        assert_eq!(cell.fill, colour(KINDS[run]), "run {run}: {cell:?}");
    }
    // then one swatch per category, and nothing else
    let swatches: Vec<&str> = rects[6..].iter().map(|r| r.fill.as_str()).collect();
    assert_eq!(swatches, palette);
    let texts = texts(&svg);
    for name in [
        "none",
        "spots",
        "stripes",
        "pattern_kind",
        "film.stretch[0]",
        "film.stretch[1]",
    ] {
        assert!(texts.iter().any(|t| t == name), "no text '{name}' in {texts:?}");
    }
    assert!(texts.iter().any(|t| t == "creasing-spots: pattern_kind"), "{texts:?}");

    // lambda1 = 1, 1.25, 2: edges 0.875, 1.125, 1.625, 2.375, widths 1 : 2 : 3, the cells abutting
    let (a, b, c) = (&cells[0], &cells[1], &cells[2]);
    assert!(
        (b.w - 2 * a.w).abs() <= 2 && (c.w - 3 * a.w).abs() <= 2,
        "{a:?} {b:?} {c:?}"
    );
    assert!(
        (a.x + a.w - b.x).abs() <= 1 && (b.x + b.w - c.x).abs() <= 1,
        "{a:?} {b:?} {c:?}"
    );
    // lambda2 = 1 and 1.5: runs 0 and 3 one above the other, as wide, as high
    let d = &cells[3];
    assert_eq!((d.x, d.w), (a.x, a.w));
    assert!((d.y + d.h - a.y).abs() <= 1 && (d.h - a.h).abs() <= 1, "{a:?} {d:?}");
}

#[test]
fn the_index_picks_the_component() {
    let dir = sweep_dir("sweep-plot-component");
    let svg = plot(&dir, "swapped", &["--x", "film.stretch[1]", "--y", "film.stretch[0]"]);
    let rects = rects(&svg);
    let cells = &rects[..6];
    // x is lambda2 now: runs 0, 1, 2 (lambda2 = 1) share a column, run 3 is to their right
    assert!(
        cells[..3].iter().all(|c| (c.x, c.w) == (cells[0].x, cells[0].w)),
        "{cells:?}"
    );
    assert!((cells[0].x + cells[0].w - cells[3].x).abs() <= 1, "{cells:?}");
    assert!((cells[3].w - cells[0].w).abs() <= 1, "{cells:?}");
    // and y is lambda1: run 2 (lambda1 = 2) is three times as high as run 0 (lambda1 = 1)
    assert!((cells[2].h - 3 * cells[0].h).abs() <= 2, "{cells:?}");
}

#[test]
fn a_numeric_map_spans_viridis_and_marks_runs_without_a_value() {
    let dir = sweep_dir("sweep-plot-ratio");
    let svg = plot(
        &dir,
        "ratio",
        &[
            "--x",
            "film.stretch[0]",
            "--y",
            "film.stretch[1]",
            "--color",
            "e_onset/e_c",
        ],
    );
    let cells = &rects(&svg)[..6];
    // e_onset/e_c = 1.05, 1.05, 1.2, 1.0206, none, 1.1: run 2 is the largest, run 3 the smallest
    assert_eq!(cells[2].fill, hex(viridis(1.0)));
    assert_eq!(cells[3].fill, hex(viridis(0.0)));
    assert_eq!(cells[4].fill, "#C8C8C8");
    // 1.1 is (1.1 - 1.0206) / (1.2 - 1.0206) of the way, on the map's 240 levels
    let t = ((1.1 - 0.544 / 0.533) / (1.2 - 0.544 / 0.533) * 239.0_f64).round() / 239.0;
    assert_eq!(cells[5].fill, hex(viridis(t)));
    let texts = texts(&svg);
    assert!(texts.iter().any(|t| t == "none"), "{texts:?}");
    assert!(texts.iter().any(|t| t == "creasing-spots: e_onset/e_c"), "{texts:?}");
}

#[test]
fn a_png_is_written_too() {
    let dir = sweep_dir("sweep-plot-png");
    let out = dir.join("map.png");
    ok(&[
        "sweep",
        "plot",
        dir.to_str().unwrap(),
        "--x",
        "film.stretch[0]",
        "--y",
        "film.stretch[1]",
        "--out",
        out.to_str().unwrap(),
    ]);
    let png = std::fs::read(out).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    // IHDR: width and height, big-endian
    assert_eq!(u32::from_be_bytes(png[16..20].try_into().unwrap()), 1100);
    assert_eq!(u32::from_be_bytes(png[20..24].try_into().unwrap()), 850);
}

#[test]
fn bad_keys_and_columns_exit_2_naming_them() {
    let dir = sweep_dir("sweep-plot-errors");
    let d = dir.to_str().unwrap();
    let out = dir.join("x.svg");
    let o = out.to_str().unwrap();
    let allowed = "film.stretch[0], film.stretch[1], film.beta";
    let with = |x: &'static str, y: &'static str, colour: &'static str| {
        ["sweep", "plot", d, "--x", x, "--y", y, "--color", colour, "--out", o]
    };
    let s0 = "film.stretch[0]";
    fails(
        2,
        &with("film.stretch[2]", s0, "status"),
        &["x key 'film.stretch[2]'", allowed],
    );
    fails(2, &with(s0, "film.betta", "status"), &["y key 'film.betta'", allowed]);
    fails(
        2,
        &with("grid.n[0]", s0, "status"),
        &["x key 'grid.n[0]'", "not an axis", allowed],
    );
    fails(
        2,
        &with(s0, "film.stretch", "status"),
        &["y key 'film.stretch'", "not a number", allowed],
    );
    fails(2, &with(s0, "film.stretch[0", "status"), &["film.stretch[0", allowed]);
    fails(
        2,
        &with(s0, "film.beta", "colour"),
        &["colour column 'colour'", "pattern_kind", "e_onset/e_c"],
    );
    fails(2, &with(s0, "film.beta", "status/e_c"), &["'status/e_c'", "ratio"]);
    // x and y that do not tell the runs apart
    fails(2, &with(s0, "film.beta", "status"), &["runs 0 and 3", "both at"]);
    assert!(!out.exists());
    std::fs::remove_file(dir.join("results.csv")).unwrap();
    fails(
        2,
        &with(s0, "film.stretch[1]", "status"),
        &["results.csv", "thinning sweep merge"],
    );
}
