//! What one output time becomes on the three topics, and back.
//!
//! - `/lambda3`: [`foxglove::schemas::Grid`] with one `FLOAT32` field `lambda3` (little-endian),
//!   `column_count` = nx, rows = ny, `cell_size` = the grid spacings (in film thicknesses), data in
//!   the field's own order: row `j` is X2 = j dy, X1 contiguous, the origin corner at (0, 0) in
//!   frame [`FRAME_ID`] with the identity pose.
//! - `/lambda3/image`: [`foxglove::schemas::RawImage`], `rgb8`, nx x ny pixels, lambda3 through the
//!   run's [`Colormap`]. Image rows run top to bottom, so the picture is flipped: its top row is the
//!   last grid row (X2 up, X1 to the right, as in the 3D panel seen from above).
//! - `/stats`: [`Stats`] as JSON with the JSON Schema [`STATS_SCHEMA`].
//!
//! Every message of an output carries the same timestamp, [`log_time`] of the simulated time.

use std::path::Path;

use foxglove::bytes::Bytes;
use foxglove::schemas::packed_element_field::NumericType;
use foxglove::schemas::{Grid, PackedElementField, Pose, Quaternion, RawImage, Timestamp, Vector2, Vector3};
use foxglove::{Decode, Encode};

use crate::diagnostics::Diagnostics;

use super::RecordError;
use crate::io::colormap::Colormap;
use crate::number::Num;

/// The Foxglove frame every message is in.
pub const FRAME_ID: &str = "film";
/// Position in [`FRAME_ID`] of the `/lambda3` grid's origin corner, the pose of every Grid
/// message (identity orientation): the grid covers [`grid_rectangle`].
pub const GRID_ORIGIN: [f64; 2] = [0.0, 0.0];
/// Name of the float field of `/lambda3`.
pub const FIELD: &str = "lambda3";
/// Name of the `/stats` schema.
pub const STATS_SCHEMA_NAME: &str = "thinning.Stats";
/// JSON Schema of `/stats` (every field required; null where the model has no value).
pub const STATS_SCHEMA: &str = r#"{
  "$schema": "https://json-schema.org/draft/2020-12/schema",
  "title": "thinning.Stats",
  "description": "Diagnostics of one output time of a thinning run (units: time eta/mu, E = sqrt(eps/mu) V/h, energies over mu)",
  "type": "object",
  "properties": {
    "t": { "type": "number", "description": "simulated time" },
    "e": { "type": "number", "description": "E(t)" },
    "e_over_ec": { "type": ["number", "null"], "description": "E / E_c of the film (null without E_c)" },
    "energy": { "type": "number", "description": "mean free-energy density psi" },
    "energy_homogeneous": { "type": ["number", "null"], "description": "psi of the homogeneous state at E (null beyond a snap-through)" },
    "amplitude": { "type": "number", "description": "RMS of lambda3 - mean" },
    "min_lambda3": { "type": "number", "description": "min of lambda3 over the grid" },
    "max_lambda3": { "type": "number", "description": "max of lambda3 over the grid" }
  },
  "required": ["t", "e", "e_over_ec", "energy", "energy_homogeneous", "amplitude", "min_lambda3", "max_lambda3"],
  "additionalProperties": false
}"#;

/// Unix time of simulated t = 0: 2026-01-01T00:00:00Z, in nanoseconds. Foxglove reads `log_time`
/// as Unix time, so its timeline shows simulated time as seconds after this instant.
pub const EPOCH_NS: u64 = 1_767_225_600 * 1_000_000_000;
/// The epoch as text, for the recording's metadata.
pub const EPOCH: &str = "2026-01-01T00:00:00Z";
/// Largest simulated time a timestamp can hold (Foxglove timestamps are u32 seconds).
pub const T_MAX: f64 = (u32::MAX as u64 - EPOCH_NS / 1_000_000_000) as f64;

/// `log_time` of simulated time `t` >= 0: [`EPOCH_NS`] + t in nanoseconds (never 0).
pub fn log_time(t: f64) -> u64 {
    EPOCH_NS + (t.max(0.0) * 1e9).round() as u64
}

/// Simulated time of a `log_time`.
pub fn sim_time(log_time: u64) -> f64 {
    log_time.saturating_sub(EPOCH_NS) as f64 * 1e-9
}

fn timestamp(log_time: u64) -> Timestamp {
    Timestamp::new((log_time / 1_000_000_000) as u32, (log_time % 1_000_000_000) as u32)
}

/// The `/stats` message: the run's [`Diagnostics`] of the output, as serde names them (pinned
/// field names, [`STATS_SCHEMA`]).
pub type Stats = Diagnostics;

/// The `/lambda3` grid as read back.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GridField {
    /// points along X1, X2
    pub n: [usize; 2],
    /// spacings along X1, X2
    pub cell_size: [f64; 2],
    /// lambda3, `[ny, nx]` row-major
    pub values: Vec<f32>,
}

/// Encode the `/lambda3` message of `values` (`[ny, nx]`) into `out` (cleared first).
///
/// The field is written straight into `out` (no intermediate copy of the payload): the message
/// is encoded without its `data`, then `data`, its last field (tag 9), is appended as protobuf
/// writes it, so the bytes are those of encoding the whole message.
pub fn encode_grid(n: [usize; 2], spacing: [f64; 2], values: &[f32], log_time: u64, out: &mut Vec<u8>) {
    let grid = Grid {
        timestamp: Some(timestamp(log_time)),
        frame_id: FRAME_ID.to_string(),
        pose: Some(Pose {
            position: Some(Vector3 {
                x: GRID_ORIGIN[0],
                y: GRID_ORIGIN[1],
                z: 0.0,
            }),
            orientation: Some(Quaternion {
                x: 0.0,
                y: 0.0,
                z: 0.0,
                w: 1.0,
            }),
        }),
        column_count: n[0] as u32,
        cell_size: Some(Vector2 {
            x: spacing[0],
            y: spacing[1],
        }),
        row_stride: (n[0] * 4) as u32,
        cell_stride: 4,
        fields: vec![PackedElementField {
            name: FIELD.to_string(),
            offset: 0,
            r#type: NumericType::Float32 as i32,
        }],
        data: Bytes::new(),
    };
    out.clear();
    // a Vec grows as needed: encoding into it cannot run out of space
    grid.encode(out).expect("encoding into a Vec never fails");
    append_bytes_field(GRID_DATA_TAG, values.len() * 4, out);
    for v in values {
        out.extend_from_slice(&v.to_le_bytes());
    }
}

/// The rectangle of [`FRAME_ID`] a `/lambda3` grid of `n` = [nx, ny] cells of `cell_size` =
/// [dx, dy] covers, as (centre, size). A `foxglove.Grid` puts the corner of cell (0, 0) at its
/// pose's position ([`GRID_ORIGIN`]), columns along x and rows along y, so the grid spans
/// [0, nx dx] x [0, ny dy] from there: one period of the film, [0, L1] x [0, L2]. A 1D scene
/// (ny = 1) is one row, dy = L2 high.
pub fn grid_rectangle(n: [usize; 2], cell_size: [f64; 2]) -> ([f64; 2], [f64; 2]) {
    let size = [n[0] as f64 * cell_size[0], n[1] as f64 * cell_size[1]];
    let centre = [GRID_ORIGIN[0] + size[0] / 2.0, GRID_ORIGIN[1] + size[1] / 2.0];
    (centre, size)
}

/// Encode the `/lambda3/image` message of `values` (`[ny, nx]`) into `out` (cleared first),
/// the pixels written straight into `out` as in [`encode_grid`]. `data` (tag 6) then follows
/// `frame_id` (tag 7): protobuf fields may come in any order, and every reader decodes the same
/// message.
pub fn encode_image(n: [usize; 2], values: &[f32], map: &Colormap, log_time: u64, out: &mut Vec<u8>) {
    let [nx, ny] = n;
    let image = RawImage {
        timestamp: Some(timestamp(log_time)),
        frame_id: FRAME_ID.to_string(),
        width: nx as u32,
        height: ny as u32,
        encoding: "rgb8".to_string(),
        step: (nx * 3) as u32,
        data: Bytes::new(),
    };
    out.clear();
    image.encode(out).expect("encoding into a Vec never fails");
    append_bytes_field(IMAGE_DATA_TAG, nx * ny * 3, out);
    for row in values.chunks_exact(nx).rev() {
        for &v in row {
            out.extend_from_slice(&map.rgb(v as f64));
        }
    }
}

/// Protobuf field numbers of `data` in `foxglove.Grid` and `foxglove.RawImage`.
const GRID_DATA_TAG: u64 = 9;
const IMAGE_DATA_TAG: u64 = 6;

/// Append the key and length of a length-delimited protobuf field (its bytes follow).
fn append_bytes_field(tag: u64, len: usize, out: &mut Vec<u8>) {
    const LENGTH_DELIMITED: u64 = 2;
    for mut v in [(tag << 3) | LENGTH_DELIMITED, len as u64] {
        while v >= 0x80 {
            out.push((v as u8 & 0x7f) | 0x80);
            v >>= 7;
        }
        out.push(v as u8);
    }
}

/// What is wrong with one message on `topic`, found where it is decoded. [`BadMessage::at`]
/// adds the file and the output it was read from.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("bad message on {topic}: {message}")]
pub struct BadMessage {
    /// the topic
    pub topic: &'static str,
    /// which field is wrong, what it holds and what is allowed
    pub message: String,
}

impl BadMessage {
    fn new(topic: &'static str, message: impl Into<String>) -> Self {
        Self {
            topic,
            message: message.into(),
        }
    }

    /// The error of this message read as output `index` (messages on its topic before it), at
    /// `log_time`, from the recording `path`.
    pub fn at(self, path: &Path, index: u64, log_time: u64) -> RecordError {
        RecordError::Decode {
            path: path.to_path_buf(),
            topic: self.topic,
            index,
            log_time,
            message: self.message,
        }
    }
}

/// Decode a `/lambda3` message, every field it is read by validated: exactly one field, `lambda3`
/// `FLOAT32` at offset 0; `cell_stride` 4 and `row_stride` 4 `column_count`; at least one column
/// and one row, `data` a whole number of rows; `cell_size` present, positive and finite, and
/// the grid's extent finite. The values themselves are not checked (NaN is a value a field can
/// hold; renderings show it as the lowest colour).
pub fn decode_grid(data: &[u8]) -> Result<GridField, BadMessage> {
    let mut field = GridField::default();
    decode_grid_into(Bytes::copy_from_slice(data), &mut field, 0)?;
    Ok(field)
}

/// Decode a `/lambda3` message as [`decode_grid`] does, into `field`, its values after the first
/// `start` of `field.values` (which are kept: a reader keeping several grids decodes each in
/// place after the last; a recording's grids are all one size, so the buffer is reused); the
/// message's `data` is read in place.
pub fn decode_grid_into(data: Bytes, field: &mut GridField, start: usize) -> Result<(), BadMessage> {
    let bad = |message: String| BadMessage::new(super::TOPIC_GRID, message);
    let grid = Grid::decode(data).map_err(|e| bad(format!("not a foxglove.Grid: {e}")))?;
    check_grid_fields(&grid.fields).map_err(bad)?;
    field.n = grid_shape(&grid).map_err(bad)?;
    field.cell_size = grid_cell_size(&grid, field.n).map_err(bad)?;
    // the values written over zeros: a loop over two slices of known length, which the compiler
    // turns into wide loads and stores (an extend from the bytes' iterator goes value by value)
    field.values.resize(start + grid.data.len() / 4, 0.0);
    for (v, b) in field.values[start..].iter_mut().zip(grid.data.chunks_exact(4)) {
        *v = f32::from_le_bytes(b.try_into().expect("4 bytes"));
    }
    Ok(())
}

/// The fields of a `/lambda3` grid: exactly one, [`FIELD`], `FLOAT32` at offset 0.
fn check_grid_fields(fields: &[PackedElementField]) -> Result<(), String> {
    let float32 = NumericType::Float32 as i32;
    match fields {
        [f] if f.name == FIELD && f.r#type == float32 && f.offset == 0 => Ok(()),
        _ => {
            let found: Vec<String> = fields
                .iter()
                .map(|f| format!("'{}' of type {} at offset {}", f.name, f.r#type, f.offset))
                .collect();
            Err(format!(
                "fields [{}]: expected exactly one, '{FIELD}' of type {float32} (FLOAT32) at offset 0",
                found.join(", ")
            ))
        }
    }
}

/// [nx, ny] of a `/lambda3` grid whose cells are one `f32` each, checked against its strides and
/// its data length.
fn grid_shape(grid: &Grid) -> Result<[usize; 2], String> {
    let nx = grid.column_count as usize;
    let len = grid.data.len();
    if nx == 0 {
        return Err(format!(
            "column_count 0 with {len} bytes of data: a grid has at least one column"
        ));
    }
    if grid.cell_stride != 4 {
        return Err(format!(
            "cell_stride {}: a cell of one FLOAT32 is 4 bytes",
            grid.cell_stride
        ));
    }
    let row = nx
        .checked_mul(4)
        .ok_or_else(|| format!("column_count {nx}: too many columns"))?;
    if grid.row_stride as usize != row {
        return Err(format!(
            "row_stride {}: a row of {nx} columns of 4 bytes is {row}",
            grid.row_stride
        ));
    }
    if len == 0 || !len.is_multiple_of(row) {
        return Err(format!(
            "{len} bytes of data: not a whole number (at least one) of rows of {row} bytes (column_count {nx})"
        ));
    }
    Ok([nx, len / row])
}

/// The cell size of a `/lambda3` grid of `n` cells: present, positive and finite, its extent finite.
fn grid_cell_size(grid: &Grid, n: [usize; 2]) -> Result<[f64; 2], String> {
    let cell = grid.cell_size.as_ref().ok_or("no cell_size")?;
    for (axis, v) in [("x", cell.x), ("y", cell.y)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(format!("cell_size.{axis} = {}: must be positive and finite", Num(v)));
        }
    }
    let cell_size = [cell.x, cell.y];
    let (_, size) = grid_rectangle(n, cell_size);
    if !size.iter().all(|s| s.is_finite()) {
        return Err(format!(
            "cell_size {} x {} over {} x {} cells spans {} x {}: not finite",
            Num(cell.x),
            Num(cell.y),
            n[0],
            n[1],
            Num(size[0]),
            Num(size[1])
        ));
    }
    Ok(cell_size)
}

/// The `/lambda3/image` as read back.
#[derive(Clone, Debug, PartialEq)]
pub struct ImageField {
    /// width and height, pixels
    pub size: [usize; 2],
    /// `rgb8` pixels, rows top to bottom, `3 width` bytes a row
    pub rgb: Vec<u8>,
}

/// Decode a `/lambda3/image` message, validated: `rgb8`, at least one pixel, `step` 3 `width`,
/// `data` exactly `height` rows.
pub fn decode_image(data: &[u8]) -> Result<ImageField, BadMessage> {
    let bad = |message: String| BadMessage::new(super::TOPIC_IMAGE, message);
    let image = RawImage::decode(data).map_err(|e| bad(format!("not a foxglove.RawImage: {e}")))?;
    if image.encoding != "rgb8" {
        return Err(bad(format!("encoding '{}': expected 'rgb8'", image.encoding)));
    }
    let (w, h) = (image.width as usize, image.height as usize);
    if w == 0 || h == 0 {
        return Err(bad(format!("{w} x {h} pixels: an image has at least one")));
    }
    let row = w.checked_mul(3).ok_or_else(|| bad(format!("width {w}: too wide")))?;
    if image.step as usize != row {
        return Err(bad(format!(
            "step {}: a row of {w} rgb8 pixels is {row} bytes",
            image.step
        )));
    }
    if row.checked_mul(h) != Some(image.data.len()) {
        return Err(bad(format!(
            "{} bytes of data: {h} rows of {row} bytes expected",
            image.data.len()
        )));
    }
    Ok(ImageField {
        size: [w, h],
        rgb: image.data.to_vec(),
    })
}

/// Decode a `/stats` message: [`STATS_SCHEMA`], every number finite.
pub fn decode_stats(data: &[u8]) -> Result<Stats, BadMessage> {
    let bad = |message: String| BadMessage::new(super::TOPIC_STATS, message);
    let s: Stats = serde_json::from_slice(data).map_err(|e| bad(e.to_string()))?;
    let required = [
        ("t", s.t),
        ("e", s.e),
        ("energy", s.energy),
        ("amplitude", s.amplitude),
        ("min_lambda3", s.min_lambda3),
        ("max_lambda3", s.max_lambda3),
    ];
    let optional = [("e_over_ec", s.e_over_ec), ("energy_homogeneous", s.energy_homogeneous)];
    let present = optional.into_iter().filter_map(|(name, v)| v.map(|v| (name, v)));
    match required.into_iter().chain(present).find(|(_, v)| !v.is_finite()) {
        Some((name, v)) => Err(bad(format!("{name} = {v}: not a finite number"))),
        None => Ok(s),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_time_is_offset_by_the_epoch() {
        assert_eq!(log_time(0.0), 1_767_225_600_000_000_000);
        assert_eq!(log_time(1.5) - log_time(0.0), 1_500_000_000);
        assert_eq!(sim_time(log_time(12.25)), 12.25);
    }

    #[test]
    fn grid_round_trip() {
        let values: Vec<f32> = (0..12).map(|i| 0.5 + i as f32 / 100.0).collect();
        let mut buf = Vec::new();
        encode_grid([4, 3], [0.25, 0.5], &values, log_time(2.0), &mut buf);
        let back = decode_grid(&buf).unwrap();
        assert_eq!(back.n, [4, 3]);
        assert_eq!(back.cell_size, [0.25, 0.5]);
        assert_eq!(back.values, values);
        let pose = Grid::decode(buf.as_slice()).unwrap().pose.unwrap().position.unwrap();
        assert_eq!([pose.x, pose.y], GRID_ORIGIN);
        // 4 columns of 0.25 by 3 rows of 0.5: [0, 1] x [0, 1.5]
        assert_eq!(grid_rectangle(back.n, back.cell_size), ([0.5, 0.75], [1.0, 1.5]));
    }

    #[test]
    fn appended_payloads_decode_as_the_whole_message() {
        // 1200 payload bytes: a two-byte length
        let values: Vec<f32> = (0..300).map(|i| 0.5 + i as f32 / 1000.0).collect();
        let map = Colormap::new(0.0, 1.0);
        let mut buf = Vec::new();
        let mut whole = Vec::new();
        // the grid's data is its highest tag: the bytes are prost's own
        encode_grid([30, 10], [0.25, 0.5], &values, log_time(2.0), &mut buf);
        Grid::decode(buf.as_slice()).unwrap().encode(&mut whole).unwrap();
        assert_eq!(buf, whole);
        // the image's data (tag 6) comes after frame_id (tag 7): same message, other field order
        encode_image([30, 10], &values, &map, log_time(2.0), &mut buf);
        let image = RawImage::decode(buf.as_slice()).unwrap();
        let pixels: Vec<u8> = values
            .chunks_exact(30)
            .rev()
            .flatten()
            .flat_map(|&v| map.rgb(v as f64))
            .collect();
        assert_eq!(image.data.as_ref(), pixels.as_slice());
        assert_eq!(
            (image.width, image.height, image.step, image.frame_id.as_str()),
            (30, 10, 90, FRAME_ID)
        );
        assert_eq!(image.encoding, "rgb8");
    }

    #[test]
    fn image_is_flipped_to_put_x2_up() {
        // rows 0 (low) and 1 (high): the top image row is the high one
        let values = [0.0f32, 0.0, 1.0, 1.0];
        let map = Colormap::new(0.0, 1.0);
        let mut buf = Vec::new();
        encode_image([2, 2], &values, &map, log_time(0.0), &mut buf);
        let image = RawImage::decode(buf.as_slice()).unwrap();
        assert_eq!((image.width, image.height, image.step), (2, 2, 6));
        assert_eq!(&image.data[..3], &map.rgb(1.0));
        assert_eq!(&image.data[6..9], &map.rgb(0.0));
    }

    #[test]
    fn stats_schema_is_json_naming_every_field() {
        let schema: serde_json::Value = serde_json::from_str(STATS_SCHEMA).unwrap();
        let stats = Stats {
            t: 1.0,
            e: 0.8,
            e_over_ec: None,
            energy: 0.1,
            energy_homogeneous: Some(0.2),
            amplitude: 1e-4,
            min_lambda3: 0.7,
            max_lambda3: 0.9,
        };
        let value = serde_json::to_value(stats).unwrap();
        let keys: Vec<&str> = value.as_object().unwrap().keys().map(String::as_str).collect();
        let mut required: Vec<&str> = schema["required"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_str().unwrap())
            .collect();
        required.sort_unstable();
        let mut keys_sorted = keys.clone();
        keys_sorted.sort_unstable();
        assert_eq!(keys_sorted, required);
        assert_eq!(decode_stats(&serde_json::to_vec(&stats).unwrap()).unwrap(), stats);
    }
}
