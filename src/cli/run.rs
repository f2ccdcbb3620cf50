//! `thinning run [SCENE.toml]`: the main job. Parses and validates the scene (the embedded
//! creasing-spots scene without a file, or the scene attached to a recording with `--from-mcap`),
//! runs it with a progress bar on a terminal, records it to MCAP where asked, writes the summary
//! JSON where asked, and prints either a short report or, with `--json`, the summary.
//!
//! Ctrl-C (SIGINT), SIGTERM or SIGHUP stops the run within one step, with a final output there:
//! the recording is finished with every output so far, the summary says `interrupted`, the report is printed and
//! the exit code is 128 + the signal (130, 143, 129; [`exit_code`]). A second signal exits at once
//! ([`super::signals`]).
//!
//! A recording that cannot be written (a full disk) stops the run at the next output with status
//! `failed`; the report of what was computed is printed all the same, then every file that could
//! not be written and why, and the exit code is 1. A run that fails numerically (status `failed`)
//! also exits 1.

use std::io::{IsTerminal, Write};
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use thinning::engine::Grid;
use thinning::io::atomic::write_atomic;
use thinning::io::file_kind;
use thinning::io::units::Units;
use thinning::number::Num;
use thinning::record::reader::scene_source;
use thinning::record::recorded::{run_recorded, RecordedRun};
use thinning::record::Recorder;
use thinning::run::resolution::RESOLVED_POINTS;
use thinning::run::{Frame, Problem, Resolution, Status, Summary};
use thinning::scene::{built_in, Scene, DEFAULT_SCENE};

use super::paths::{self, Named, Overwrite};
use super::{signals, CliError};

/// Arguments of `thinning run`.
#[derive(Debug, Args)]
pub(crate) struct RunArgs {
    /// Scene: a TOML file, or a built-in scene by name (`thinning scenes` lists them); without it,
    /// creasing-spots
    #[arg(conflicts_with = "from_mcap")]
    scene: Option<PathBuf>,
    /// Re-run the scene attached to this recording (its output paths are not reused)
    #[arg(long = "from-mcap", value_name = "REC.mcap")]
    from_mcap: Option<PathBuf>,
    /// Override a scene key, e.g. --set grid.n=[64,64] (repeatable)
    #[arg(long = "set", value_name = "SECTION.KEY=VALUE")]
    set: Vec<String>,
    /// Write the summary JSON here (overrides output.summary)
    #[arg(long, value_name = "PATH")]
    summary: Option<PathBuf>,
    /// Record the run to this MCAP file (overrides output.mcap)
    #[arg(long, value_name = "PATH")]
    mcap: Option<PathBuf>,
    #[command(flatten)]
    overwrite: Overwrite,
    /// Print the summary JSON on stdout, and nothing else
    #[arg(long)]
    json: bool,
    /// No progress bar, and no warning that the grid does not resolve the fastest mode
    #[arg(long)]
    quiet: bool,
}

/// Ticks of the progress bar over the simulated time.
const TICKS: u64 = 1000;

fn progress(t_end: f64, quiet: bool) -> Option<ProgressBar> {
    if quiet || !std::io::stderr().is_terminal() {
        return None;
    }
    let bar = ProgressBar::new(TICKS);
    bar.set_style(
        ProgressStyle::with_template("{bar:30} t {prefix} {msg}")
            .expect("the template is valid")
            .progress_chars("=> "),
    );
    bar.set_prefix(format!("0/{}", Num(t_end)));
    Some(bar)
}

fn describe(f: &Frame<'_>) -> String {
    let steps_per_s = if f.wall_seconds > 0.0 {
        f.steps as f64 / f.wall_seconds
    } else {
        0.0
    };
    let d = &f.output.diagnostics;
    let ratio = d.e_over_ec.map_or("-".to_string(), |r| format!("{:.4}", Num(r)));
    format!(
        "E {:.4}  E/E_c {ratio}  energy {:.6}  min l3 {:.4}  {:.0} steps/s",
        Num(d.e),
        Num(d.energy),
        Num(d.min_lambda3),
        steps_per_s
    )
}

/// The exit code of a run that ended with `status` (its report printed): 0 for the physics'
/// endings, 1 for a numerical failure, and for a run stopped by a signal 128 + the signal's number.
fn exit_code(status: Status) -> u8 {
    match status {
        Status::Completed | Status::Runaway | Status::Breakdown => 0,
        Status::Failed => 1,
        Status::Interrupted => signals::exit_code().unwrap_or(1),
    }
}

/// Before anything is computed: the outputs are distinct files, none is the scene file or the
/// recording being re-run, none exists (without `--overwrite`), and each can be written (its
/// directory is created). Each is named by the flag, or the scene key, that gave it.
fn check_paths(args: &RunArgs, summary: Option<&Path>, mcap: Option<&Path>) -> Result<(), CliError> {
    let by = |flag: &Option<PathBuf>, flag_name: &'static str, key: &'static str| {
        if flag.is_some() {
            flag_name
        } else {
            key
        }
    };
    let outputs: Vec<Named<'_>> = [
        summary.map(|p| Named::new(by(&args.summary, "--summary", "output.summary"), p)),
        mcap.map(|p| Named::new(by(&args.mcap, "--mcap", "output.mcap"), p)),
    ]
    .into_iter()
    .flatten()
    .collect();
    let inputs: Vec<Named<'_>> = [
        args.from_mcap.as_deref().map(|p| Named::new("the recording", p)),
        args.scene
            .as_deref()
            .filter(|p| p.is_file())
            .map(|p| Named::new("the scene", p)),
    ]
    .into_iter()
    .flatten()
    .collect();
    paths::check_outputs(&outputs, &inputs, args.overwrite)
}

/// The scene to run: the recording's (`--from-mcap`), the file or built-in scene named, or the
/// default scene; with the `--set` overrides, within the memory limit.
fn load_scene(args: &RunArgs) -> Result<Scene, CliError> {
    let text = match (&args.scene, &args.from_mcap) {
        (_, Some(rec)) => scene_source(rec)?,
        (Some(p), None) => return parse_scene(p, &args.set),
        (None, None) => DEFAULT_SCENE.to_string(),
    };
    Ok(Scene::parse_within(&text, &args.set, super::memory::limit()?)?)
}

/// The scene `spec` (a file or a built-in scene, [`scene_text`]) with the `--set` overrides,
/// within the memory limit; a TOML syntax error in a file names the file.
pub(crate) fn parse_scene(spec: &Path, sets: &[String]) -> Result<Scene, CliError> {
    let text = scene_text(spec)?;
    let scene = Scene::parse_within(&text, sets, super::memory::limit()?);
    Ok(scene.map_err(|e| if spec.is_file() { e.in_file(spec) } else { e })?)
}

/// Run `problem` with a progress bar (unless `quiet` or off a terminal), each output handed to
/// `recorder`, which is finished however the run ends.
fn simulate(problem: &Problem, recorder: Option<Recorder>, quiet: bool) -> Result<RecordedRun, CliError> {
    let bar = progress(problem.t_end, quiet);
    // run on a worker of our own pool: jobs injected from outside a rayon pool allocate in its
    // queue (tests/alloc.rs), inside it the step loop allocates nothing
    let pool = rayon::ThreadPoolBuilder::new().build()?;
    let run = pool.install(|| {
        let observer = &mut |f: &Frame<'_>| {
            if let Some(b) = &bar {
                let t = f.output.diagnostics.t;
                b.set_position(((t / problem.t_end) * TICKS as f64) as u64);
                b.set_prefix(format!("{:.2}/{}", Num(t), Num(problem.t_end)));
                b.set_message(describe(f));
            }
            ControlFlow::Continue(())
        };
        // a signal reaches the run through `interrupted`, asked before every step
        run_recorded(problem, recorder, observer, &signals::interrupted)
    });
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    Ok(run)
}

/// Write the summary `json` to `path` where there is one; the path written, or `None` with the
/// error pushed onto `errors`.
fn write_summary<'p>(path: Option<&'p Path>, json: &str, errors: &mut Vec<CliError>) -> Option<&'p Path> {
    let p = path?;
    match write_atomic(p, json.as_bytes()) {
        Ok(()) => Some(p),
        Err(source) => {
            errors.push(CliError::Write {
                path: p.to_path_buf(),
                source,
            });
            None
        }
    }
}

/// Run `thinning run`; the exit code of how it ended ([`exit_code`]).
pub(crate) fn run(args: &RunArgs, out: &mut dyn Write) -> Result<u8, CliError> {
    // first: a signal while the scene is checked or the pool starts stops the run before its
    // first step
    signals::install().map_err(CliError::Signal)?;
    let scene = load_scene(args)?;
    // a re-run from a recording writes only where this command line says
    let from_scene = |p: &Option<PathBuf>| if args.from_mcap.is_some() { None } else { p.clone() };
    let summary_path = args.summary.clone().or(from_scene(&scene.summary));
    let mcap_path = args.mcap.clone().or(from_scene(&scene.mcap));
    check_paths(args, summary_path.as_deref(), mcap_path.as_deref())?;
    let recorder = mcap_path
        .as_deref()
        .map(|p| Recorder::create(p, &scene, args.overwrite.overwrite))
        .transpose()?;
    let RecordedRun { result, recorded } = simulate(&scene.problem, recorder, args.quiet)?;
    let mut errors = Vec::new();
    let recorded = recorded.unwrap_or_else(|e| {
        errors.push(CliError::from(e));
        None
    });
    let summary = match result {
        Ok(summary) => summary,
        Err(e) => {
            errors.insert(0, e.into());
            return Err(CliError::all(errors));
        }
    };
    if !args.quiet {
        if let Some(w) = unresolved_warning(&summary.resolution, &scene.problem.grid) {
            eprintln!("{w}");
        }
    }
    let json = serde_json::to_string_pretty(&summary)?;
    let summary_written = write_summary(summary_path.as_deref(), &json, &mut errors);
    let recording = mcap_path.as_deref().zip(recorded);
    match report(&summary, &json, args, summary_written, recording, out) {
        // a reader that stopped early (`| head`) has what it wanted; after a signal the terminal
        // may be gone (SIGHUP), and the files say how the run ended
        Err(CliError::Stdout(_)) if signals::interrupted() => {}
        Err(e) if !e.is_broken_pipe() => errors.push(e),
        _ => {}
    }
    if errors.is_empty() {
        Ok(exit_code(summary.status))
    } else {
        Err(CliError::all(errors))
    }
}

/// Print the summary JSON (`--json`) or the report of `summary`, naming the files written: the
/// summary, the recording with its outputs.
fn report(
    summary: &Summary,
    json: &str,
    args: &RunArgs,
    summary_path: Option<&Path>,
    recording: Option<(&Path, u64)>,
    out: &mut dyn Write,
) -> Result<(), CliError> {
    if args.json {
        writeln!(out, "{json}")?;
        return Ok(());
    }
    writeln!(
        out,
        "scene      {}  ({} steps, {} rejected, {:.2} s: set-up {:.3}, steps {:.3}, outputs {:.3})",
        summary.name,
        summary.steps,
        summary.rejected_steps,
        summary.wall_seconds,
        summary.setup_seconds,
        summary.step_seconds,
        summary.wall_seconds - summary.setup_seconds - summary.step_seconds
    )?;
    let reason = summary.reason.as_deref().map_or(String::new(), |r| format!(": {r}"));
    let beside = Beside(summary.units);
    writeln!(
        out,
        "status     {} at t = {:.3}{}, E = {:.4}{}{reason}",
        summary.status,
        Num(summary.t_final),
        beside.seconds(summary.t_final),
        Num(summary.e_final),
        beside.kilovolts(summary.e_final)
    )?;
    thresholds(summary, out)?;
    writeln!(
        out,
        "pattern    {:?}, anisotropy {}, wavelength {}{}",
        summary.pattern.kind,
        opt(summary.pattern.anisotropy),
        opt(summary.pattern.wavelength),
        summary.pattern.wavelength.map_or(String::new(), |l| beside.length(l))
    )?;
    let f = &summary.failure;
    writeln!(
        out,
        "failure    {}",
        failure(f.mechanism, f.e_failure.zip(f.t_failure), beside)
    )?;
    if let Some(e) = f.e_fold {
        writeln!(
            out,
            "fold       the homogeneous branch is gone or jumped at E = {:.4}",
            Num(e)
        )?;
    }
    writeln!(out, "grid       {}", resolution(&summary.resolution))?;
    if !summary.resolution.long_wave {
        writeln!(out, "long wave  {}", SHORT_WAVE)?;
    }
    if let Some(u) = &summary.units {
        writeln!(out, "units      {}", describe_units(u))?;
    }
    if let Some(p) = summary_path {
        writeln!(out, "summary    {}", p.display())?;
    }
    if let Some((p, n)) = recording {
        writeln!(out, "recording  {} ({n} outputs)", p.display())?;
    }
    Ok(())
}

/// `v` to four decimals, `-` for none, as the reports print a field.
pub(super) fn opt(v: Option<f64>) -> String {
    v.map_or("-".to_string(), |x| format!("{:.4}", Num(x)))
}

/// The report's E_c and onset lines, with kV, MV/m and s beside E and t in a scene's units.
fn thresholds(summary: &Summary, out: &mut dyn Write) -> std::io::Result<()> {
    let v_c = summary.units.zip(summary.e_c).map_or(String::new(), |(u, e)| {
        format!(
            ": V_c = {:.3} kV, nominal field {:.3} MV/m",
            Num(u.kilovolts(e)),
            Num(u.megavolts_per_metre(e))
        )
    });
    writeln!(out, "E_c        {} (model){v_c}", opt(summary.e_c))?;
    let onset = summary
        .units
        .zip(summary.e_onset.zip(summary.t_onset))
        .map_or(String::new(), |(u, (e, t))| {
            let at = u.seconds(t).map_or(String::new(), |s| format!(" at {:.3} s", Num(s)));
            format!("; {:.3} kV{at}", Num(u.kilovolts(e)))
        });
    writeln!(
        out,
        "onset      E = {} (amplitude{onset}), {} (linear growth on this grid)",
        opt(summary.e_onset),
        opt(summary.e_linear_onset)
    )?;
    Ok(())
}

/// The scene text of `spec`: the file there if there is one, else the built-in scene of that
/// name ([`thinning::scene::BUILT_IN`]). Something else at that path (a directory, a device) is
/// named for what it is.
pub(crate) fn scene_text(spec: &Path) -> Result<String, CliError> {
    if spec.is_file() {
        return std::fs::read_to_string(spec).map_err(|source| CliError::ReadScene {
            path: spec.to_path_buf(),
            source,
        });
    }
    if let Some(text) = spec.to_str().and_then(built_in) {
        return Ok(text.to_string());
    }
    let what = match std::fs::metadata(spec) {
        Ok(m) if m.is_dir() => " is a directory, not a scene file".to_string(),
        Ok(m) => format!(" is not a regular file ({})", file_kind(&m.file_type())),
        Err(_) => ": no such file".to_string(),
    };
    Err(CliError::Usage(format!(
        "scene '{}'{what}, and not a built-in scene ({})",
        spec.display(),
        super::scenes::names()
    )))
}

/// What the report says of a run whose fastest mode is shorter than the long-wave range.
const SHORT_WAVE: &str = "no: the fastest mode is shorter than 2 pi thicknesses (k h > 1), outside the \
     model's long-wave range; the failure field is the model's, the pattern after it not the 3-D \
     film's (docs/linear-theory.md)";

/// Whether the grid resolves the fastest mode, in words.
fn resolution(r: &Resolution) -> String {
    let at = r
        .resolution_field
        .map_or(String::new(), |e| format!(" at E = {:.4}", Num(e)));
    match (r.fastest_wavelength, r.points_per_wavelength) {
        (Some(w), Some(p)) => format!(
            "fastest mode{at}: wavelength {:.4}, {:.1} points per wavelength ({}; {:.2} needed)",
            Num(w),
            Num(p),
            if r.resolved { "resolved" } else { "not resolved" },
            Num(RESOLVED_POINTS),
        ),
        _ if r.resolved => format!("nothing unstable{at}: nothing to resolve"),
        _ => format!("fastest mode{at}: the grid's cut-off (film.beta = 0): not resolved"),
    }
}

/// The warning an unresolved run prints on stderr: the outcome depends on the grid, and what
/// to set.
fn unresolved_warning(r: &Resolution, grid: &Grid) -> Option<String> {
    if r.resolved {
        return None;
    }
    let what = match (r.points_per_wavelength, r.least_n(grid)) {
        (Some(p), Some(n)) => format!(
            "the fastest-growing mode has {:.1} grid points per wavelength, fewer than {:.2}; set grid.n to \
             {n} or more along the coarser axis (or a larger film.beta)",
            Num(p),
            Num(RESOLVED_POINTS)
        ),
        _ => "with film.beta = 0 every mode shorter than the neutral wavelength grows, the fastest at the \
              grid's cut-off; set film.beta > 0 and a grid.n that resolves the fastest mode (4 sqrt 2 points \
              per wavelength)"
            .to_string(),
    };
    Some(format!("warning: the outcome of this run depends on the grid: {what}"))
}

/// The failure verdict as the reports print it: the mechanism and, for an event, its (E, t),
/// with kV and s `beside` them.
pub(super) fn failure(mechanism: impl std::fmt::Display, at: Option<(f64, f64)>, beside: Beside) -> String {
    let at = at.map_or(String::new(), |(e, t)| {
        format!(
            " at E = {:.4}{}, t = {:.3}{}",
            Num(e),
            beside.kilovolts(e),
            Num(t),
            beside.seconds(t)
        )
    });
    format!("{mechanism}{at}")
}

/// A field's voltage and a time in seconds beside the model's E and t, in a scene's units;
/// nothing without them (and no seconds without a relaxation time).
#[derive(Clone, Copy, Debug)]
pub(super) struct Beside(pub(super) Option<Units>);

impl Beside {
    /// ` (26.000 kV)` for the field `e`.
    pub(super) fn kilovolts(&self, e: f64) -> String {
        self.0
            .map_or(String::new(), |u| format!(" ({:.3} kV)", Num(u.kilovolts(e))))
    }

    /// ` (185.8 µm)` or ` (2.145 mm)` for the length `l` in film thicknesses.
    pub(super) fn length(&self, l: f64) -> String {
        self.0.map_or(String::new(), |u| {
            let mm = 1e3 * l * u.thickness_m;
            if mm < 1.0 {
                format!(" ({:.1} µm)", Num(1e3 * mm))
            } else {
                format!(" ({:.3} mm)", Num(mm))
            }
        })
    }

    /// ` (30.000 s)` for the time `t`.
    pub(super) fn seconds(&self, t: f64) -> String {
        self.0
            .and_then(|u| u.seconds(t))
            .map_or(String::new(), |s| format!(" ({:.3} s)", Num(s)))
    }
}

/// `mu = 40 kPa, h = 1 mm, eps_r = 4.7, eta/mu = 0.5 s`.
pub(super) fn describe_units(u: &Units) -> String {
    let tau = u
        .relaxation_time_s
        .map_or(", no relaxation time (times dimensionless)".to_string(), |t| {
            format!(", eta/mu = {} s", Num(t))
        });
    format!(
        "mu = {} kPa, h = {} mm, eps_r = {}{tau}",
        Num(u.mu_pa * 1e-3),
        Num(u.thickness_m * 1e3),
        Num(u.eps_r)
    )
}
