//! Recordings exported for numpy (`.npz`) and for ParaView (`.vti` files and a `.pvd` series),
//! streaming: one output of the recording in memory at a time.
//!
//! Each output is the `/lambda3` grid of the recording (f32 as recorded, `[ny, nx]` row-major:
//! row j is X2 = j dy, X1 contiguous, see [`super::messages`]) with the time t and the field E
//! of the `/stats` message of the same log time. An unfinished recording is exported up to its
//! last complete chunk, a corrupt one up to the damage (the caller reports the [`Ending`]).
//!
//! - npz ([`npz`]): arrays `t`, `e` (`<f8`, one per output), `lambda3` (`<f4`, shape
//!   `[outputs, ny, nx]`, so `lambda3[k]` is output k with rows along X2) and `scene` (the scene
//!   TOML with its overrides, a 0-d `<UN` array: `str(archive["scene"])` is the text). When the
//!   scene has `[units]` ([`units_of`]), also `v_kv` (the voltage of each e, kV) and `t_s` (each
//!   t in s, with a relaxation time), `<f8` one per output, and 0-d `<f8` `mu_pa`,
//!   `thickness_m`, `eps_r` (and `relaxation_time_s`). The
//!   recording is read twice, first to count the outputs (the `.npy` header gives the shape
//!   before the data), then to copy the fields; the archive is written to a temporary file beside
//!   its place and moved there whole.
//! - vti ([`vti`]): `DIR/NAME_00000.vti`, ... one VTK ImageData per output (point data
//!   `lambda3`, `Spacing` the grid spacing in film thicknesses, field data `TimeValue` = t and
//!   `E`, and with units `V_kV` and `t_s`), then `DIR/NAME.pvd` listing them with timestep = t;
//!   each file written whole.

use std::collections::BTreeMap;
use std::io::Write as _;
use std::ops::{ControlFlow, Range};
use std::path::{Path, PathBuf};

use super::messages::{decode_grid_into, decode_stats, GridField, Stats, FIELD, GRID_ORIGIN};
use super::reader::{read_skipping, scene_source, summarised_count, Ending, Item, Provenance};
use super::{RecordError, META_END, TOPIC_GRID, TOPIC_IMAGE, TOPIC_STATS};
use crate::engine::memory::Limit;
use crate::io::atomic::{create_dirs, create_parent, write_atomic, Staged};
use crate::io::npy::{Dtype, Npz};
use crate::io::units::Units;
use crate::io::vtk::{collection, image_data, Image};
use crate::scene::Scene;

/// One output of a recording.
#[derive(Clone, Copy, Debug)]
struct Frame<'a> {
    /// the output's number, from 0
    index: usize,
    /// its `/stats` message (t, E and the other diagnostics)
    stats: &'a Stats,
    /// its `/lambda3` grid's points along X1, X2
    n: [usize; 2],
    /// and spacings along X1, X2
    cell_size: [f64; 2],
    /// and values, `[ny, nx]` row-major
    values: &'a [f32],
}

/// What an export read and wrote.
#[derive(Clone, Debug, PartialEq)]
pub struct Exported {
    /// outputs exported
    pub outputs: usize,
    /// grid points along X1, X2
    pub n: [usize; 2],
    /// grid spacing along X1, X2, film thicknesses
    pub spacing: [f64; 2],
    /// first and last t
    pub t_range: [f64; 2],
    /// files written, the `.pvd` last
    pub files: Vec<PathBuf>,
    /// how the read of the recording ended
    pub ending: Ending,
}

/// The outputs read so far, the grid they share, how the run ended if the recording says, and
/// the values of the outputs the visitor kept, one after another.
#[derive(Default)]
struct Outputs {
    count: usize,
    kept: Vec<f32>,
    grid: Option<([usize; 2], [f64; 2])>,
    t_range: Option<[f64; 2]>,
    end: Option<BTreeMap<String, String>>,
}

impl Outputs {
    /// Check that `field`, the output after the `count` read so far, at `log_time`, has the first
    /// output's size and spacing (noting them at the first).
    fn same_grid(&mut self, field: &GridField, path: &Path, log_time: u64) -> Result<(), RecordError> {
        let grid = (field.n, field.cell_size);
        let (n, cell) = *self.grid.get_or_insert(grid);
        if (n, cell) == grid {
            return Ok(());
        }
        let k = self.count;
        Err(RecordError::Decode {
            path: path.to_path_buf(),
            topic: TOPIC_GRID,
            index: k as u64,
            log_time,
            message: format!(
                "a grid of {:?} points of {:?} after {k} outputs of {n:?} points of {cell:?}",
                field.n, field.cell_size
            ),
        })
    }
}

/// The most values [`frames`] reserves room for (more, and the values grow as they come, as
/// without a count): a count from a summary section that is wrong costs no more address space
/// than this (and no memory, as the room is never touched).
const RESERVE_LIMIT: usize = 1 << 28;

/// Call `visit` with each output of the recording at `path` (at most `limit`), in order: each
/// `/lambda3` message with the `/stats` message of its log time; an output `visit` returns true
/// for has its values kept in [`Outputs::kept`] (decoded there in place). A grid whose size or spacing
/// differs from the first one's is [`RecordError::Decode`], a grid without its stats
/// [`RecordError::Missing`], an MCAP that is not a thinning recording
/// [`RecordError::NotThinning`]. Room for `reserve` outputs' values (if at most
/// [`RESERVE_LIMIT`]) is made in [`Outputs::kept`] at the first output, so that keeping them
/// never moves it.
fn frames(
    path: &Path,
    limit: usize,
    reserve: usize,
    mut visit: impl FnMut(Frame<'_>) -> Result<bool, RecordError>,
) -> Result<(Outputs, Ending), RecordError> {
    let mut outputs = Outputs::default();
    let mut stats: Option<(u64, Stats)> = None;
    let mut stats_read = 0;
    let mut provenance = Provenance::default();
    let mut error = None;
    let mut field = GridField::default();
    // the values at the front of field.values that are kept
    let mut kept = 0;
    let ending = read_skipping(path, &[TOPIC_IMAGE], |item| {
        let step = provenance.see(&item, path).and_then(|()| match item {
            Item::Message { topic, log_time, data } if topic == TOPIC_STATS => {
                stats_read += 1;
                decode_stats(data)
                    .map(|s| stats = Some((log_time, s)))
                    .map_err(|e| e.at(path, stats_read - 1, log_time))
            }
            Item::Message { topic, log_time, data } if topic == TOPIC_GRID => {
                let k = outputs.count;
                decode_grid_into(data.clone(), &mut field, kept).map_err(|e| e.at(path, k as u64, log_time))?;
                // a room the allocator refuses (no overcommit) is left to growth as it goes
                let values = reserve.saturating_mul(field.values.len());
                if k == 0 && values <= RESERVE_LIMIT {
                    let _ = field.values.try_reserve_exact(values);
                }
                outputs.same_grid(&field, path, log_time)?;
                let s = match &stats {
                    Some((t, s)) if *t == log_time => s,
                    _ => {
                        return Err(RecordError::Missing {
                            path: path.to_path_buf(),
                            what: format!("{TOPIC_STATS} message for output {k} (log time {log_time} ns)"),
                        })
                    }
                };
                let [lo, hi] = outputs.t_range.get_or_insert([s.t, s.t]);
                (*lo, *hi) = (lo.min(s.t), hi.max(s.t));
                outputs.count += 1;
                let frame = Frame {
                    index: k,
                    stats: s,
                    n: field.n,
                    cell_size: field.cell_size,
                    values: &field.values[kept..],
                };
                if visit(frame)? {
                    kept = field.values.len();
                }
                Ok(())
            }
            Item::Metadata { name, metadata } if name == META_END => {
                outputs.end = Some(metadata.clone());
                Ok(())
            }
            _ => Ok(()),
        });
        match step {
            Ok(()) if outputs.count < limit => ControlFlow::Continue(()),
            Ok(()) => ControlFlow::Break(()),
            Err(e) => {
                error = Some(e);
                ControlFlow::Break(())
            }
        }
    })?;
    field.values.truncate(kept);
    outputs.kept = field.values;
    match error {
        Some(e) => Err(e),
        None => Ok((outputs, ending)),
    }
}

/// What was exported of `outputs` to `files`, or why there is nothing to export: the damage
/// that came first (a corrupt recording), else [`RecordError::Missing`].
fn exported(path: &Path, outputs: &Outputs, ending: Ending, files: Vec<PathBuf>) -> Result<Exported, RecordError> {
    match (outputs.grid, outputs.t_range) {
        (Some((n, spacing)), Some(t_range)) => Ok(Exported {
            outputs: outputs.count,
            n,
            spacing,
            t_range,
            files,
            ending,
        }),
        _ => {
            ending.check(path, 0)?;
            Err(RecordError::Missing {
                path: path.to_path_buf(),
                what: format!("messages on {TOPIC_GRID}"),
            })
        }
    }
}

/// The `[units]` of a recording's scene `scene` (its text, overrides applied), none without.
/// The scene is validated as a run of it is, within any memory (it ran); one that does not
/// validate (written for another version, say) has none.
pub fn units_of(scene: &str) -> Option<Units> {
    let any = Limit {
        bytes: u64::MAX,
        source: "the memory of the machine that recorded the run",
    };
    Scene::parse_within(scene, &[], any).ok()?.problem.units
}

/// The physical arrays of an npz of outputs at times `t` and fields `e` in `units`.
fn physical_arrays<W: std::io::Write + std::io::Seek>(
    archive: &mut Npz<W>,
    units: &Units,
    t: &[f64],
    e: &[f64],
) -> std::io::Result<()> {
    if let Some(tau) = units.relaxation_time_s {
        archive.f64s("t_s", &t.iter().map(|&t| t * tau).collect::<Vec<_>>())?;
    }
    archive.f64s("v_kv", &e.iter().map(|&e| units.kilovolts(e)).collect::<Vec<_>>())?;
    archive.f64("mu_pa", units.mu_pa)?;
    archive.f64("thickness_m", units.thickness_m)?;
    archive.f64("eps_r", units.eps_r)?;
    units
        .relaxation_time_s
        .map_or(Ok(()), |tau| archive.f64("relaxation_time_s", tau))
}

/// Export the recording at `path` to the numpy archive `out` (replaced if it exists; its
/// directory is created).
pub fn npz(path: &Path, out: &Path) -> Result<Exported, RecordError> {
    let scene = scene_source(path)?;
    let (mut t, mut e) = (Vec::new(), Vec::new());
    let (outputs, ending) = frames(path, usize::MAX, 0, |f| {
        t.push(f.stats.t);
        e.push(f.stats.e);
        Ok(false)
    })?;
    let done = exported(path, &outputs, ending, vec![out.to_path_buf()])?;
    let ([nx, ny], count) = (done.n, done.outputs);
    let io = |source| RecordError::Io {
        path: out.to_path_buf(),
        source,
    };
    create_parent(out).map_err(io)?;
    let (staged, file) = Staged::create(out).map_err(io)?;
    let mut archive = Npz::new(std::io::BufWriter::new(file));
    archive.f64s("t", &t).map_err(io)?;
    archive.f64s("e", &e).map_err(io)?;
    archive.text("scene", &scene).map_err(io)?;
    if let Some(units) = units_of(&scene) {
        physical_arrays(&mut archive, &units, &t, &e).map_err(io)?;
    }
    let data = archive.array(FIELD, Dtype::F32, &[count, ny, nx]).map_err(io)?;
    let (again, _) = frames(path, count, 0, |f| {
        f.values
            .iter()
            .try_for_each(|v| data.write_all(&v.to_le_bytes()))
            .map_err(io)
            .map(|()| false)
    })?;
    if again.count != count {
        return Err(RecordError::Changed {
            path: path.to_path_buf(),
            first: count,
            second: again.count,
        });
    }
    let file = archive
        .finish()
        .and_then(|w| w.into_inner().map_err(|e| e.into_error()))
        .map_err(io)?;
    staged.commit(file).map_err(io)?;
    Ok(done)
}

/// A recording's outputs in memory, as [`npz`] exports them.
#[derive(Clone, Debug, PartialEq)]
pub struct Loaded {
    /// t of each output read
    pub t: Vec<f64>,
    /// E of each output read
    pub e: Vec<f64>,
    /// grid points along X1, X2 (none without an output)
    pub n: [usize; 2],
    /// the fields of the outputs kept, one after the other, each `[ny, nx]` row-major
    pub lambda3: Vec<f32>,
    /// the outputs whose fields are in `lambda3` (those asked for that the recording has)
    pub kept: Range<usize>,
    /// the record of how the run ended (`None`: the recording is unfinished)
    pub end: Option<BTreeMap<String, String>>,
    /// how the read ended: finished, or unfinished up to the last whole chunk
    pub ending: Ending,
}

/// Read the recording at `path`, keeping the fields of the outputs in `keep` (`0..0`: none,
/// `0..usize::MAX`: all). A corrupt recording is an error, as is an MCAP file that
/// is not a thinning recording; an unfinished one reads up to its last whole chunk.
pub fn load(path: &Path, keep: Range<usize>) -> Result<Loaded, RecordError> {
    load_kept(path, keep, usize::MAX)
}

/// Read the recording at `path` as [`load`] does, keeping every output's field if they total at
/// most `max_values` values, none otherwise (`kept` is then empty).
pub fn load_within(path: &Path, max_values: usize) -> Result<Loaded, RecordError> {
    load_kept(path, 0..usize::MAX, max_values)
}

fn load_kept(path: &Path, mut keep: Range<usize>, max_values: usize) -> Result<Loaded, RecordError> {
    let (mut t, mut e) = (Vec::new(), Vec::new());
    let (mut values, mut over) = (0, false);
    // room for the kept outputs the summary section counts, if the file has one
    let summarised = summarised_count(path, TOPIC_GRID).map_or(0, |n| usize::try_from(n).unwrap_or(usize::MAX));
    let reserve = summarised.min(keep.end).saturating_sub(keep.start);
    let (mut outputs, ending) = frames(path, usize::MAX, reserve, |f| {
        t.push(f.stats.t);
        e.push(f.stats.e);
        let kept = keep.contains(&f.index) && !over;
        values += if kept { f.values.len() } else { 0 };
        over |= values > max_values;
        Ok(kept && !over)
    })?;
    ending.check(path, outputs.count as u64)?;
    if over {
        (keep, outputs.kept) = (0..0, Vec::new());
    }
    Ok(Loaded {
        t,
        e,
        n: outputs.grid.map_or([0, 0], |(n, _)| n),
        lambda3: outputs.kept,
        kept: keep.start.min(outputs.count)..keep.end.min(outputs.count),
        end: outputs.end,
        ending,
    })
}

/// The name of output `index`'s file in a series `name`: `NAME_00000.vti` (five digits, more
/// past 99999).
pub fn vti_name(name: &str, index: usize) -> String {
    format!("{name}_{index:05}.vti")
}

/// Export the recording at `path` to `dir` (created if missing): `dir/NAME_00000.vti`, ... one
/// per output, then `dir/NAME.pvd`. Existing files of those names are replaced; others are left.
pub fn vti(path: &Path, dir: &Path, name: &str) -> Result<Exported, RecordError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| RecordError::Io { path, source }
    };
    create_dirs(dir).map_err(io(dir))?;
    // a recording without its scene (cut short before it) still exports, without units
    let units = scene_source(path).ok().and_then(|scene| units_of(&scene));
    let mut series = Vec::new();
    let mut files = Vec::new();
    let mut text = String::new();
    let (outputs, ending) = frames(path, usize::MAX, 0, |f| {
        let file = vti_name(name, f.index);
        let mut scalars = vec![("E", f.stats.e)];
        if let Some(units) = &units {
            scalars.push(("V_kV", units.kilovolts(f.stats.e)));
            scalars.extend(units.seconds(f.stats.t).map(|t| ("t_s", t)));
        }
        let image = Image {
            n: f.n,
            spacing: f.cell_size,
            origin: GRID_ORIGIN,
            name: FIELD,
            values: f.values,
            time: f.stats.t,
            scalars: &scalars,
        };
        image_data(&image, &mut text);
        let target = dir.join(&file);
        write_atomic(&target, text.as_bytes()).map_err(io(&target))?;
        files.push(target);
        series.push((f.stats.t, file));
        Ok(false)
    })?;
    // nothing is listed when there is nothing to export
    let mut done = exported(path, &outputs, ending, files)?;
    let pvd = dir.join(format!("{name}.pvd"));
    write_atomic(&pvd, collection(&series).as_bytes()).map_err(io(&pvd))?;
    done.files.push(pvd);
    Ok(done)
}
