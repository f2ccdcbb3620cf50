//! Recordings rendered to an animated GIF or to numbered PNG frames, streaming: one output in
//! memory at a time.
//!
//! Each frame shows lambda3 through the recording's colormap (range from the `/lambda3` channel
//! metadata, so colours mean the same value in every frame), X1 to the right and X2 up, a colour
//! bar with its range, and the simulated time, E/E_c and E of that output from `/stats`. The
//! palette is the same for every frame: the [`LEVELS`] colormap levels and 16 greys for the text
//! (antialiased in the bundled font), the GIF's one global palette.
//!
//! The GIF is written to a temporary file beside it and moved into place when complete, each PNG
//! frame is written whole: a failed rendering leaves no GIF (and an older one as it was), never a
//! part of one that looks complete.

use std::borrow::Cow;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::messages::{decode_grid, decode_stats, GridField, Stats};
use super::reader::{read_skipping, Ending, Item, Provenance};
use super::{RecordError, META_RANGE, TOPIC_GRID, TOPIC_IMAGE, TOPIC_STATS};
use crate::engine::memory::Limit;
use crate::io::atomic::{create_parent, write_atomic, Staged};
use crate::io::colormap::{Colormap, LEVELS};
use crate::io::plot::{register_font, FAMILY};

/// Greys after the colormap levels, white (first) to black.
const GREYS: usize = 256 - LEVELS;
/// Outer margin, pixels.
const MARGIN: usize = 10;
/// Height of the header line above the field, pixels.
const HEADER: usize = 34;
/// Height of the band below the field (the colour bar's title), pixels.
const FOOTER: usize = 24;
/// Font size of the header, pixels.
const HEADER_FONT: u32 = 18;
/// Font size of the colour bar labels, pixels.
const LABEL_FONT: u32 = 15;
/// Gap between field and colour bar, colour bar width, gap to its labels, label column width.
const BAR: [usize; 4] = [12, 16, 6, 52];
/// Narrowest frame (room for the header line), pixels.
const MIN_WIDTH: usize = 370;
/// Lowest field picture (one-dimensional scenes get their one row stretched), pixels.
const MIN_FIELD_HEIGHT: usize = 48;
/// Default target size of the field's longer side, pixels.
const TARGET: usize = 384;
/// Bytes a frame holds per pixel while it is drawn and encoded: the RGB text layer (3), the
/// palette indices (1), and the encoder's filtered and compressed copies (at most 3).
const BYTES_PER_PIXEL: usize = 7;
/// The largest side of a GIF frame, pixels.
const GIF_MAX: usize = u16::MAX as usize;

/// Where a rendering goes.
#[derive(Clone, Debug, PartialEq)]
pub enum RenderTarget {
    /// one animated GIF
    Gif(PathBuf),
    /// PNG frames, the path a printf-style pattern with one `%d` (or `%0Nd`) for the frame number
    Png(String),
}

impl RenderTarget {
    /// The target of an `--out` value: a pattern with `%d`/`%0Nd` is PNG frames (it must end in
    /// `.png`), else a `.gif` file; anything else is an error naming the value.
    pub fn parse(out: &str) -> Result<Self, String> {
        let lower = out.to_ascii_lowercase();
        if out.contains('%') {
            if frame_path(out, 0).is_none() {
                return Err(format!(
                    "--out '{out}': a frame pattern needs exactly one %d or %0Nd (e.g. frames/%04d.png)"
                ));
            }
            if !lower.ends_with(".png") {
                return Err(format!("--out '{out}': frame patterns write PNG: end it in .png"));
            }
            Ok(RenderTarget::Png(out.to_string()))
        } else if lower.ends_with(".gif") {
            Ok(RenderTarget::Gif(PathBuf::from(out)))
        } else {
            Err(format!(
                "--out '{out}': expected a .gif file or a PNG frame pattern such as frames/%04d.png"
            ))
        }
    }
}

/// The path of frame `i` of a `%d`/`%0Nd` pattern (None if the pattern has no or several).
pub fn frame_path(pattern: &str, i: usize) -> Option<String> {
    let start = pattern.find('%')?;
    let rest = &pattern[start + 1..];
    let digits = rest.chars().take_while(char::is_ascii_digit).count();
    if !rest[digits..].starts_with('d') || rest[digits + 1..].contains('%') {
        return None;
    }
    let spec = &rest[..digits];
    let width: usize = if spec.is_empty() { 0 } else { spec.parse().ok()? };
    let number = if spec.starts_with('0') {
        format!("{i:0width$}")
    } else {
        format!("{i:width$}")
    };
    Some(format!("{}{number}{}", &pattern[..start], &rest[digits + 1..]))
}

/// How to render.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderOptions {
    /// every K-th output (the last output is always rendered too); K >= 1
    pub every: usize,
    /// pixels per grid point (None: the field's longer side about 384 pixels)
    pub scale: Option<usize>,
    /// frames per second of the GIF
    pub fps: f64,
    /// the memory a frame may take (checked before the first is drawn)
    pub memory: Limit,
}

/// What a rendering wrote.
#[derive(Clone, Debug, PartialEq)]
pub struct Rendered {
    /// frames written
    pub frames: usize,
    /// outputs in the recording (messages on /lambda3)
    pub outputs: usize,
    /// frame size, pixels
    pub size: [usize; 2],
    /// files written (the GIF, or every PNG)
    pub files: Vec<PathBuf>,
    /// whether the recording was finished
    pub ending: Ending,
}

/// Pixel geometry of a frame.
#[derive(Debug)]
struct Layout {
    n: [usize; 2],
    /// pixels per point along X1, X2
    cell: [usize; 2],
    width: usize,
    height: usize,
    /// left edge of the colour bar
    bar_x: usize,
}

impl Layout {
    /// The frame of a field of `n` points at `scale` pixels a point; `None` if a size overflows.
    fn new(n: [usize; 2], scale: Option<usize>) -> Option<Self> {
        let [nx, ny] = n;
        let s = scale.unwrap_or_else(|| TARGET.div_ceil(nx.max(ny).max(1)).max(1));
        let sy = if ny.checked_mul(s)? >= MIN_FIELD_HEIGHT {
            s
        } else {
            MIN_FIELD_HEIGHT.div_ceil(ny.max(1))
        };
        let bar_x = nx.checked_mul(s)?.checked_add(MARGIN + BAR[0])?;
        let width = bar_x.checked_add(BAR[1] + BAR[2] + BAR[3] + MARGIN)?.max(MIN_WIDTH);
        Some(Self {
            n,
            cell: [s, sy],
            width,
            height: ny.checked_mul(sy)?.checked_add(HEADER + FOOTER)?,
            bar_x,
        })
    }

    /// This frame's layout if `target` can hold it and a frame fits in `memory`; else why not.
    fn checked(
        n: [usize; 2],
        scale: Option<usize>,
        target: &RenderTarget,
        memory: &Limit,
    ) -> Result<Self, RecordError> {
        let too_large = |layout: Option<&Layout>, why: String| {
            let size = layout.map_or([usize::MAX; 2], |l| [l.width, l.height]);
            RecordError::FrameTooLarge { size, why }
        };
        let Some(layout) = Layout::new(n, scale) else {
            return Err(too_large(None, "overflows the pixel count".to_string()));
        };
        if matches!(target, RenderTarget::Gif(_)) && layout.width.max(layout.height) > GIF_MAX {
            return Err(too_large(
                Some(&layout),
                format!("is more than a GIF's {GIF_MAX} a side"),
            ));
        }
        let bytes = layout
            .width
            .checked_mul(layout.height)
            .and_then(|p| p.checked_mul(BYTES_PER_PIXEL))
            .and_then(|b| u64::try_from(b).ok());
        memory
            .check(bytes)
            .map_err(|e| too_large(Some(&layout), e.to_string()))?;
        Ok(layout)
    }

    fn field_height(&self) -> usize {
        self.n[1] * self.cell[1]
    }
}

/// The 256-colour palette, `[r, g, b, ...]`: colormap levels then greys.
fn palette(map: &Colormap) -> Vec<u8> {
    let mut p: Vec<u8> = map.levels().iter().flatten().copied().collect();
    for i in 0..GREYS {
        let v = (255 - i * 255 / (GREYS - 1)) as u8;
        p.extend_from_slice(&[v, v, v]);
    }
    p
}

/// Draw one frame as palette indices into `out` (`width * height`).
fn draw(
    layout: &Layout,
    map: &Colormap,
    field: &GridField,
    stats: Option<&Stats>,
    rgb: &mut Vec<u8>,
    out: &mut Vec<u8>,
) -> Result<(), String> {
    let (w, h) = (layout.width, layout.height);
    // text on white, in RGB, then reduced to the greys
    rgb.clear();
    rgb.resize(w * h * 3, 255);
    {
        let root = BitMapBackend::with_buffer(rgb, (w as u32, h as u32)).into_drawing_area();
        let header = match stats {
            Some(s) => {
                let ratio = s.e_over_ec.map_or(String::new(), |r| format!("   E/E_c = {r:.3}"));
                format!("t = {:.2}{ratio}   E = {:.4}", s.t, s.e)
            }
            None => "t = ?".to_string(),
        };
        let text = |size| TextStyle::from((FAMILY, size).into_font()).color(&BLACK);
        root.draw_text(&header, &text(HEADER_FONT), (MARGIN as i32, 8))
            .map_err(|e| e.to_string())?;
        let fh = layout.field_height();
        let label_x = (layout.bar_x + BAR[1] + BAR[2]) as i32;
        let labels = [
            (map.hi, HEADER as i32, VPos::Top),
            (0.5 * (map.lo + map.hi), (HEADER + fh / 2) as i32, VPos::Center),
            (map.lo, (HEADER + fh) as i32, VPos::Bottom),
        ];
        for (v, y, vpos) in labels {
            let style = text(LABEL_FONT).pos(Pos::new(HPos::Left, vpos));
            root.draw_text(&format!("{v:.2}"), &style, (label_x, y))
                .map_err(|e| e.to_string())?;
        }
        let style = text(LABEL_FONT).pos(Pos::new(HPos::Center, VPos::Top));
        let title_at = ((layout.bar_x + BAR[1] / 2) as i32, (HEADER + fh + 4) as i32);
        root.draw_text("λ3", &style, title_at).map_err(|e| e.to_string())?;
        root.present().map_err(|e| e.to_string())?;
    }
    out.clear();
    out.extend(rgb.chunks_exact(3).map(|p| {
        let grey = (p[0] as usize + p[1] as usize + p[2] as usize) / 3;
        (LEVELS + ((255 - grey) * (GREYS - 1) + 127) / 255) as u8
    }));
    // the field, X2 up
    let [nx, ny] = layout.n;
    let [cx, cy] = layout.cell;
    for j in 0..ny {
        let row = &field.values[j * nx..(j + 1) * nx];
        let top = HEADER + (ny - 1 - j) * cy;
        for y in top..top + cy {
            let line = &mut out[y * w + MARGIN..y * w + MARGIN + nx * cx];
            for (px, &v) in line.chunks_exact_mut(cx).zip(row) {
                px.fill(map.level(v as f64));
            }
        }
    }
    // the colour bar, high values on top
    let fh = layout.field_height();
    for y in 0..fh {
        let level = ((fh - 1 - y) * (LEVELS - 1) / (fh - 1).max(1)) as u8;
        let start = (HEADER + y) * w + layout.bar_x;
        out[start..start + BAR[1]].fill(level);
    }
    Ok(())
}

/// The GIF (into its temporary file, moved into place by [`Renderer::close`]) or the PNG frames
/// (each written whole) being written.
enum Sink {
    Gif(gif::Encoder<BufWriter<File>>, Staged),
    Png(String),
}

struct Renderer<'a> {
    target: &'a RenderTarget,
    options: &'a RenderOptions,
    map: Option<Colormap>,
    layout: Option<Layout>,
    sink: Option<Sink>,
    rgb: Vec<u8>,
    indices: Vec<u8>,
    files: Vec<PathBuf>,
    frames: usize,
}

impl Renderer<'_> {
    fn out_path(&self) -> PathBuf {
        match self.target {
            RenderTarget::Gif(p) => p.clone(),
            RenderTarget::Png(pattern) => PathBuf::from(pattern),
        }
    }

    fn fail(&self, message: impl Into<String>) -> RecordError {
        RecordError::Render {
            path: self.out_path(),
            message: message.into(),
        }
    }

    /// The colormap of the `/lambda3` channel's `metadata` (its [`META_RANGE`]): none there is
    /// none here, a range that is not finite and increasing is an error.
    fn colours(&mut self, metadata: &BTreeMap<String, String>) -> Result<(), RecordError> {
        let bound = |k: &str| metadata.get(k).and_then(|v| v.parse::<f64>().ok());
        match (bound(META_RANGE[0]), bound(META_RANGE[1])) {
            (Some(lo), Some(hi)) if lo.is_finite() && hi.is_finite() && lo < hi => {
                self.map = Some(Colormap::new(lo, hi));
                Ok(())
            }
            (Some(lo), Some(hi)) => Err(self.fail(format!(
                "{TOPIC_GRID} has the colormap range {lo} .. {hi} in its channel metadata: \
                 not finite and increasing"
            ))),
            _ => Ok(()),
        }
    }

    fn create_parent(&self, path: &Path) -> Result<(), RecordError> {
        create_parent(path).map_err(|e| self.fail(e.to_string()))
    }

    fn frame(&mut self, field: &GridField, stats: Option<&Stats>) -> Result<(), RecordError> {
        let map = self
            .map
            .clone()
            .ok_or_else(|| self.fail(format!("{TOPIC_GRID} has no colormap range in its channel metadata")))?;
        if self.layout.is_none() {
            let o = self.options;
            self.layout = Some(Layout::checked(field.n, o.scale, self.target, &o.memory)?);
        }
        let layout = self.layout.as_ref().expect("set above");
        if field.n != layout.n {
            return Err(self.fail(format!("grid changed from {:?} to {:?}", layout.n, field.n)));
        }
        let [w, h] = [layout.width, layout.height];
        draw(layout, &map, field, stats, &mut self.rgb, &mut self.indices).map_err(|e| self.fail(e))?;
        if self.sink.is_none() {
            self.sink = Some(match self.target {
                RenderTarget::Gif(path) => {
                    self.create_parent(path)?;
                    let (staged, file) = Staged::create(path).map_err(|e| self.fail(e.to_string()))?;
                    let mut enc = gif::Encoder::new(BufWriter::new(file), w as u16, h as u16, &palette(&map))
                        .map_err(|e| self.fail(e.to_string()))?;
                    enc.set_repeat(gif::Repeat::Infinite)
                        .map_err(|e| self.fail(e.to_string()))?;
                    self.files.push(path.clone());
                    Sink::Gif(enc, staged)
                }
                RenderTarget::Png(pattern) => Sink::Png(pattern.clone()),
            });
        }
        let delay = (100.0 / self.options.fps).round().clamp(1.0, u16::MAX as f64) as u16;
        match self.sink.as_mut().expect("set above") {
            Sink::Gif(enc, _) => {
                let frame = gif::Frame {
                    width: w as u16,
                    height: h as u16,
                    delay,
                    buffer: Cow::Borrowed(&self.indices),
                    ..gif::Frame::default()
                };
                enc.write_frame(&frame).map_err(|e| RecordError::Render {
                    path: self.out_path(),
                    message: e.to_string(),
                })?;
            }
            Sink::Png(pattern) => {
                let path = PathBuf::from(frame_path(pattern, self.frames).expect("checked by RenderTarget::parse"));
                self.create_parent(&path)?;
                write_png(&path, w, h, &palette(&map), &self.indices).map_err(|e| self.fail(e))?;
                self.files.push(path);
            }
        }
        self.frames += 1;
        Ok(())
    }

    fn close(&mut self) -> Result<(), RecordError> {
        if let Some(Sink::Gif(enc, staged)) = self.sink.take() {
            let out = enc.into_inner().map_err(|e| self.fail(e.to_string()))?;
            let file = out.into_inner().map_err(|e| self.fail(e.error().to_string()))?;
            staged.commit(file).map_err(|e| self.fail(e.to_string()))?;
        }
        Ok(())
    }
}

/// An indexed PNG with `palette`, encoded in memory and written whole ([`write_atomic`]).
fn write_png(path: &Path, w: usize, h: usize, palette: &[u8], indices: &[u8]) -> Result<(), String> {
    let mut bytes = Vec::new();
    let mut enc = png::Encoder::new(&mut bytes, w as u32, h as u32);
    enc.set_color(png::ColorType::Indexed);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_palette(palette.to_vec());
    let mut writer = enc.write_header().map_err(|e| e.to_string())?;
    writer.write_image_data(indices).map_err(|e| e.to_string())?;
    writer.finish().map_err(|e| e.to_string())?;
    write_atomic(path, &bytes).map_err(|e| e.to_string())
}

/// What a rendering has read of its recording so far.
struct Reading<'a> {
    /// the recording
    path: &'a Path,
    /// render every this many outputs
    every: usize,
    /// the latest `/stats` message, with its log time
    stats: Option<(u64, Stats)>,
    /// the latest output not rendered yet, kept for the end
    pending: Option<(GridField, Option<Stats>)>,
    /// `/lambda3` messages read
    outputs: usize,
    /// `/stats` messages read
    stats_read: u64,
}

impl Reading<'_> {
    /// Take one item of the recording: the colormap range from the `/lambda3` channel, the
    /// diagnostics of each output from `/stats`, and each K-th field drawn by `r`.
    fn item(&mut self, r: &mut Renderer<'_>, item: Item<'_>) -> Result<(), RecordError> {
        match item {
            Item::Channel { topic, metadata, .. } if topic == TOPIC_GRID => r.colours(metadata),
            Item::Message { topic, log_time, data } if topic == TOPIC_STATS => {
                let k = self.stats_read;
                self.stats_read += 1;
                decode_stats(data)
                    .map(|s| self.stats = Some((log_time, s)))
                    .map_err(|e| e.at(self.path, k, log_time))
            }
            Item::Message { topic, log_time, data } if topic == TOPIC_GRID => {
                let k = self.outputs;
                self.outputs += 1;
                let field = decode_grid(data).map_err(|e| e.at(self.path, k as u64, log_time))?;
                let s = self.stats.as_ref().filter(|(t, _)| *t == log_time).map(|(_, s)| *s);
                if k.is_multiple_of(self.every) {
                    self.pending = None;
                    r.frame(&field, s.as_ref())
                } else {
                    self.pending = Some((field, s));
                    Ok(())
                }
            }
            _ => Ok(()),
        }
    }
}

/// Render the recording at `path` to `target`: outputs 0, K, 2K, ... and the last one.
pub fn render(path: &Path, target: &RenderTarget, options: &RenderOptions) -> Result<Rendered, RecordError> {
    register_font().map_err(|e| RecordError::Render {
        path: PathBuf::from(path),
        message: e.to_string(),
    })?;
    let mut r = Renderer {
        target,
        options,
        map: None,
        layout: None,
        sink: None,
        rgb: Vec::new(),
        indices: Vec::new(),
        files: Vec::new(),
        frames: 0,
    };
    let mut reading = Reading {
        path,
        every: options.every.max(1),
        stats: None,
        pending: None,
        outputs: 0,
        stats_read: 0,
    };
    let mut error = None;
    let mut provenance = Provenance::default();
    let ending = read_skipping(path, &[TOPIC_IMAGE], |item| {
        match provenance.see(&item, path).and_then(|()| reading.item(&mut r, item)) {
            Ok(()) => ControlFlow::Continue(()),
            Err(e) => {
                error = Some(e);
                ControlFlow::Break(())
            }
        }
    })?;
    if let Some(e) = error {
        return Err(e);
    }
    if let Some((field, s)) = reading.pending {
        r.frame(&field, s.as_ref())?;
    }
    r.close()?;
    let outputs = reading.outputs;
    if r.frames == 0 {
        // the frames may be in the damaged part
        ending.check(path, outputs as u64)?;
        return Err(RecordError::Missing {
            path: path.to_path_buf(),
            what: format!("messages on {TOPIC_GRID}"),
        });
    }
    let layout = r.layout.as_ref().expect("a frame was drawn");
    Ok(Rendered {
        frames: r.frames,
        outputs,
        size: [layout.width, layout.height],
        files: r.files,
        ending,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_patterns() {
        assert_eq!(frame_path("frames/%04d.png", 7).unwrap(), "frames/0007.png");
        assert_eq!(frame_path("f%d.png", 12).unwrap(), "f12.png");
        assert_eq!(frame_path("f%3d.png", 5).unwrap(), "f  5.png");
        assert!(frame_path("f%s.png", 1).is_none());
        assert!(frame_path("f%d-%d.png", 1).is_none());
        assert!(matches!(RenderTarget::parse("a.gif"), Ok(RenderTarget::Gif(_))));
        assert!(matches!(RenderTarget::parse("f/%04d.png"), Ok(RenderTarget::Png(_))));
        assert!(RenderTarget::parse("f/%04d.jpg").unwrap_err().contains("PNG"));
        assert!(RenderTarget::parse("a.mp4").unwrap_err().contains("a.mp4"));
    }

    #[test]
    fn layout_fits_the_header_and_stretches_one_row() {
        let l = Layout::new([32, 32], Some(1)).unwrap();
        assert_eq!(l.width, MIN_WIDTH);
        let l = Layout::new([128, 128], None).unwrap();
        assert_eq!(l.cell, [3, 3]);
        let l = Layout::new([256, 1], None).unwrap();
        assert_eq!(l.cell, [2, MIN_FIELD_HEIGHT]);
        assert!(Layout::new([usize::MAX, 2], Some(2)).is_none());
    }

    #[test]
    fn frames_over_the_format_or_the_memory_are_refused_before_drawing() {
        let gif = RenderTarget::Gif(PathBuf::from("x.gif"));
        let png = RenderTarget::Png("f/%d.png".to_string());
        let memory = Limit {
            bytes: 1 << 30,
            source: "test",
        };
        assert!(Layout::checked([1024, 1024], Some(8), &gif, &memory).is_ok());
        let e = Layout::checked([1024, 1024], Some(64), &gif, &memory)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("a frame of 65642x65594 pixels is more than a GIF's 65535 a side"),
            "{e}"
        );
        let e = Layout::checked([1024, 1024], Some(64), &png, &memory)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("needs about 28.1 GiB (estimate), more than the 1.00 GiB available (test)"),
            "{e}"
        );
        assert!(e.ends_with("lower --scale"), "{e}");
    }

    #[test]
    fn palette_is_the_colormap_then_greys() {
        let map = Colormap::new(0.0, 1.0);
        let p = palette(&map);
        assert_eq!(p.len(), 768);
        assert_eq!(&p[..3], &map.levels()[0]);
        assert_eq!(&p[3 * LEVELS..3 * LEVELS + 3], &[255, 255, 255]);
        assert_eq!(&p[765..], &[0, 0, 0]);
    }
}
