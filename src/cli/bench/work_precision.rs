//! `thinning bench work-precision SCENE`: the ladder of [`thinning::study::precision`] (every
//! scheme over a ladder of dt, adaptive schemes over tolerances, against a finer reference), as a
//! table on stdout, `work-precision.csv` and a log-log plot (`.png`, `.svg`) of wall time against
//! error; progress on stderr.

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};

use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use thinning::engine::{lookup, scheme::names, StepSize, SCHEMES};
use thinning::io::atomic::write_atomic;
use thinning::number::Num;
use thinning::report::work_precision::{plot as plot_ladder, write_csv};
use thinning::run::Problem;
use thinning::scene::{too_many, Scene};
use thinning::study::precision::{run_ladder, wall_at_error, Ladder, Point, Progress, Reference, WallAt};

use crate::cli::paths::{self, Named, Overwrite};
use crate::cli::run::parse_scene;
use crate::cli::CliError;

/// Rungs of the default ladder: halvings from the largest output.every / 2^m at most
/// DEFAULT_LARGEST x the scene's time.dt. Steps that divide the output cadence are never shortened
/// to land on an output, so every rung runs at its own dt.
const DEFAULT_RUNGS: usize = 6;
/// Largest default rung, in units of the scene's time.dt.
const DEFAULT_LARGEST: f64 = 8.0;

/// Tolerances of the default ladder for adaptive schemes.
const DEFAULT_TOLERANCES: [f64; 5] = [1e-3, 1e-4, 1e-5, 1e-6, 1e-7];

/// Arguments of `thinning bench work-precision`.
#[derive(Debug, Args)]
pub(crate) struct WorkPrecisionArgs {
    /// Scene: a TOML file, or a built-in scene (`thinning scenes` lists them); its time.scheme and
    /// time.dt are replaced by the ladder's
    scene: String,
    /// Override a scene key, e.g. --set grid.n=[64,64] --set time.t_end=40 (repeatable)
    #[arg(long = "set", value_name = "SECTION.KEY=VALUE")]
    set: Vec<String>,
    /// Schemes, comma-separated; default: every scheme of the solver (a wrong name lists them)
    #[arg(long, value_delimiter = ',')]
    schemes: Vec<String>,
    /// Fixed steps, comma-separated; default: six halvings from the largest output.every / 2^m
    /// that is at most 8 x the scene's time.dt
    #[arg(
        long = "dt",
        value_delimiter = ',',
        allow_hyphen_values = true,
        value_name = "DT,..."
    )]
    dt: Vec<f64>,
    /// Tolerances of the adaptive schemes (those with an error estimate), comma-separated; default:
    /// 1e-3 .. 1e-7 by decades
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, value_name = "TOL,...")]
    tolerances: Vec<f64>,
    /// Scheme of the reference run
    #[arg(long = "reference-scheme", default_value = "etdrk4")]
    reference_scheme: String,
    /// Step of the reference run; default: the smallest ladder dt / 2 (its own error is estimated
    /// against twice its step and stated in the output)
    #[arg(long = "reference-dt", value_name = "DT")]
    reference_dt: Option<f64>,
    /// Skip the check of the reference against the same scheme at twice its step
    #[arg(long = "no-check")]
    no_check: bool,
    /// Stop a scheme's ladder once its error is below this (0: run every rung); default: the
    /// target / 100, two decades of order below the target are enough to bracket it
    #[arg(long = "stop-below", value_name = "ERROR")]
    stop_below: Option<f64>,
    /// Runs per rung; its wall time is the least of them (for a shared machine)
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..=100))]
    repeat: u64,
    /// The error at which wall times are compared (table footer, guide line in the plot)
    #[arg(long, default_value_t = 1e-6, value_name = "ERROR")]
    target: f64,
    /// Directory for work-precision.csv, .png and .svg (created)
    #[arg(long, default_value = ".", value_name = "DIR")]
    out: PathBuf,
    /// No progress on stderr
    #[arg(long)]
    quiet: bool,
    #[command(flatten)]
    overwrite: Overwrite,
}

fn known_scheme(flag: &str, name: &str) -> Result<(), CliError> {
    lookup(name)
        .map(|_| ())
        .map_err(|e| CliError::Usage(format!("{flag}: {e}")))
}

fn positive_values(flag: &str, values: &[f64]) -> Result<(), CliError> {
    match values.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
        Some(v) => Err(CliError::Usage(format!(
            "{flag}: must be finite and > 0 (got {})",
            Num(*v)
        ))),
        None => Ok(()),
    }
}

/// Refuse, naming `flag`, a step whose run would take more than the scene's time.max_steps.
fn within_max_steps(flag: &str, dts: &[f64], problem: &Problem) -> Result<(), CliError> {
    match dts
        .iter()
        .find_map(|dt| too_many("steps", problem.t_end, *dt, problem.max_steps))
    {
        Some(why) => Err(CliError::Usage(format!(
            "{flag}: {why} (raise it with --set time.max_steps=N)"
        ))),
        None => Ok(()),
    }
}

/// The ladder the flags ask for (validated: bad input is exit code 2, naming the value).
fn ladder(args: &WorkPrecisionArgs, scene: &Scene) -> Result<Ladder, CliError> {
    let mut schemes: Vec<String> = Vec::new();
    for s in &args.schemes {
        let s = s.trim();
        known_scheme("--schemes", s)?;
        if !schemes.iter().any(|x| x == s) {
            schemes.push(s.to_string());
        }
    }
    if schemes.is_empty() {
        schemes = SCHEMES.iter().map(|s| s.name.to_string()).collect();
    }
    known_scheme("--reference-scheme", &args.reference_scheme)?;
    let problem = &scene.problem;
    let (base, initial) = match problem.step {
        StepSize::Fixed(dt) => (dt, 1e-3 * problem.t_end),
        StepSize::Adaptive { initial, .. } => (1e-3 * problem.t_end, initial),
    };
    let dts: Vec<f64> = if args.dt.is_empty() {
        let mut largest = problem.every;
        while largest > DEFAULT_LARGEST * base {
            largest /= 2.0;
        }
        (0..DEFAULT_RUNGS).map(|k| largest / f64::from(1u32 << k)).collect()
    } else {
        positive_values("--dt", &args.dt)?;
        args.dt.clone()
    };
    let adaptive = schemes.iter().any(|s| lookup(s).is_ok_and(|s| s.adaptive));
    let tolerances = if args.tolerances.is_empty() {
        if adaptive {
            DEFAULT_TOLERANCES.to_vec()
        } else {
            Vec::new()
        }
    } else {
        positive_values("--tolerances", &args.tolerances)?;
        if !adaptive {
            return Err(CliError::Usage(format!(
                "--tolerances: no adaptive scheme in --schemes (with an error estimate: {})",
                names(|s| s.adaptive)
            )));
        }
        args.tolerances.clone()
    };
    let smallest = dts.iter().copied().fold(f64::INFINITY, f64::min);
    let reference_dt = match args.reference_dt {
        Some(dt) => {
            positive_values("--reference-dt", &[dt])?;
            dt
        }
        None => smallest / 2.0,
    };
    within_max_steps("--dt", &dts, problem)?;
    within_max_steps("--reference-dt", &[reference_dt], problem)?;
    positive_values("--target", &[args.target])?;
    let stop_below = args.stop_below.unwrap_or(args.target / 100.0);
    if !(stop_below.is_finite() && stop_below >= 0.0) {
        return Err(CliError::Usage(format!(
            "--stop-below: must be finite and >= 0 (got {})",
            Num(stop_below)
        )));
    }
    Ok(Ladder {
        schemes,
        dts,
        tolerances,
        adaptive_initial: initial,
        reference_scheme: args.reference_scheme.clone(),
        reference_dt,
        check_reference: !args.no_check,
        stop_below: (stop_below > 0.0).then_some(stop_below),
        repeat: args.repeat as usize,
    })
}

/// Ticks of the progress bar per run.
const RUN_TICKS: u64 = 1000;

/// "dt 0.05" or "tol 1e-6".
fn step_label(p: &Point) -> String {
    match (p.dt, p.tolerance) {
        (Some(dt), _) => format!("dt {}", Num(dt)),
        (_, Some(tol)) => format!("tol {tol:.0e}"),
        _ => "-".to_string(),
    }
}

fn sci(v: Option<f64>) -> String {
    v.map_or("-".to_string(), |x| format!("{x:.3e}"))
}

/// One line per finished run, for stderr.
fn done_line(index: usize, runs: usize, label: &str, wall: f64, point: Option<&Point>) -> String {
    let detail = point.map_or(String::new(), |p| {
        format!(
            ", {} steps, error {}, onset error {}",
            p.steps,
            sci(p.error),
            sci(p.onset_error)
        )
    });
    format!("[{}/{runs}] {label}: {wall:.2} s{detail}", index + 1)
}

/// The scene of the ladder, with its fluctuations off: the error of a scheme is that of the
/// deterministic flow (runs at different dt draw different noise, so a noisy run has no error
/// against a reference); the scene's temperature, 0 if it had none.
fn scene(args: &WorkPrecisionArgs) -> Result<(Scene, f64), CliError> {
    let mut scene = parse_scene(Path::new(&args.scene), &args.set)?;
    let temperature = std::mem::take(&mut scene.problem.fluctuations.temperature);
    if temperature > 0.0 && !args.quiet {
        eprintln!(
            "note: fluctuations.temperature = {} is set to 0: the schemes are measured on the \
             deterministic flow",
            Num(temperature)
        );
    }
    Ok((scene, temperature))
}

/// Say on stderr which steps of the ladder do not divide the output cadence `every`.
fn note_cadence(ladder: &Ladder, every: f64) {
    let off: Vec<String> = std::iter::once(ladder.reference_dt)
        .chain(ladder.dts.iter().copied())
        .filter(|dt| {
            let r = every / dt;
            (r - r.round()).abs() > 1e-9 * r
        })
        .map(|dt| dt.to_string())
        .collect();
    if !off.is_empty() {
        eprintln!(
            "note: dt {} does not divide output.every = {every}: steps are shortened to land on outputs, \
             which blurs the measured order",
            off.join(", ")
        );
    }
}

/// How the ladder's progress is shown on stderr: a bar on a terminal, else a line per ended
/// run, nothing with `--quiet`.
struct Shown {
    bar: Option<ProgressBar>,
    lines: bool,
    /// the ladder's --stop-below, for the lines of skipped rungs
    stop_below: f64,
}

impl Shown {
    fn new(quiet: bool, stop_below: Option<f64>) -> Self {
        let bar = (!quiet && std::io::stderr().is_terminal()).then(|| {
            let b = ProgressBar::new(RUN_TICKS);
            b.set_style(
                ProgressStyle::with_template("{bar:30} {prefix} {msg}")
                    .expect("the template is valid")
                    .progress_chars("=> "),
            );
            b
        });
        let lines = !quiet && bar.is_none();
        Self {
            bar,
            lines,
            stop_below: stop_below.unwrap_or(0.0),
        }
    }

    /// A line above the bar, or on its own.
    fn line(&self, line: String) {
        if let Some(b) = &self.bar {
            b.println(line);
        } else if self.lines {
            eprintln!("{line}");
        }
    }

    fn show(&self, p: &Progress<'_>) {
        match p {
            Progress::Output {
                index,
                runs,
                label,
                t,
                t_end,
            } => {
                if let Some(b) = &self.bar {
                    b.set_length(*runs as u64 * RUN_TICKS);
                    b.set_position(*index as u64 * RUN_TICKS + ((t / t_end) * RUN_TICKS as f64) as u64);
                    b.set_prefix(format!("run {}/{runs}", index + 1));
                    b.set_message(format!("{label}  t {t:.2}/{t_end}"));
                }
            }
            Progress::Done {
                index,
                runs,
                label,
                wall_seconds,
                point,
            } => self.line(done_line(*index, *runs, label, *wall_seconds, *point)),
            Progress::Skipped { label, rungs } => self.line(format!(
                "{label}: error below --stop-below {:e}, its last {rungs} rung(s) skipped",
                self.stop_below
            )),
        }
    }
}

/// Run `thinning bench work-precision`.
pub(super) fn run(args: &WorkPrecisionArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let (scene, temperature) = scene(args)?;
    let ladder = ladder(args, &scene)?;
    if !args.quiet {
        note_cadence(&ladder, scene.problem.every);
    }
    let csv_path = args.out.join("work-precision.csv");
    let png_path = args.out.join("work-precision.png");
    let svg_path = args.out.join("work-precision.svg");
    // the directory is created and each file checked before the (long) ladder runs
    let files = [&csv_path, &png_path, &svg_path].map(|f| Named::new("--out", f));
    paths::check_outputs(&files, &[], args.overwrite)?;
    let problem = &scene.problem;
    let shown = Shown::new(args.quiet, ladder.stop_below);
    // run on a worker of our own pool, as `thinning run` does (the step loop allocates nothing there)
    let pool = rayon::ThreadPoolBuilder::new().build()?;
    let threads = pool.current_num_threads();
    let result = pool.install(|| run_ladder(problem, &ladder, &mut |p| shown.show(p)));
    if let Some(b) = shown.bar {
        b.finish_and_clear();
    }
    let (reference, points) = result?;
    let header = Header::new(problem, &ladder, threads, temperature);
    let mut csv = Vec::new();
    write_csv(&points, &reference, &header.csv_lines(), &mut csv)?;
    write_atomic(&csv_path, &csv).map_err(|source| CliError::Write {
        path: csv_path.clone(),
        source,
    })?;
    let [nx, ny] = problem.grid.n;
    let title = format!(
        "{} {nx}x{ny}, t_end {}: wall time against error (reference {} dt {})",
        problem.name,
        Num(problem.t_end),
        reference.scheme,
        Num(reference.dt)
    );
    plot_ladder(&points, &title, Some(args.target), &png_path)?;
    plot_ladder(&points, &title, Some(args.target), &svg_path)?;
    print_table(&points, &reference, &ladder, args.target, &header, out)?;
    writeln!(
        out,
        "wrote {}, {}, {}",
        csv_path.display(),
        png_path.display(),
        svg_path.display()
    )?;
    Ok(())
}

/// What the CSV's comment lines and the table's header say about the measurement.
struct Header {
    /// the scene, its grid and the pool
    scene: String,
    /// the ladder's rungs and how it is cut short
    ladder: String,
}

impl Header {
    /// The header of a ladder run on `problem` with `threads` threads, fluctuations off (the
    /// scene's `temperature`, 0 for none).
    fn new(problem: &Problem, ladder: &Ladder, threads: usize, temperature: f64) -> Self {
        let [nx, ny] = problem.grid.n;
        let [lx, ly] = problem.grid.length;
        let fluctuations = if temperature > 0.0 {
            format!(", fluctuations off (the scene's temperature {})", Num(temperature))
        } else {
            String::new()
        };
        Header {
            scene: format!(
                "scene {}, grid {nx}x{ny}, length {}x{}, t_end {}, outputs every {}, {threads} threads{fluctuations}",
                problem.name,
                Num(lx),
                Num(ly),
                Num(problem.t_end),
                Num(problem.every),
            ),
            ladder: format!(
                "ladder: dt {:?}, tolerances {:?}; a scheme's ladder stops once its error is below {}; \
                 wall time the least of {} run(s) per rung",
                ladder.dts,
                ladder.tolerances,
                ladder
                    .stop_below
                    .map_or("- (never)".to_string(), |e| Num(e).to_string()),
                ladder.repeat
            ),
        }
    }

    /// What the errors and wall times mean (the CSV's second comment line).
    const DEFINITIONS: &'static str = "error_l2: ||lambda3 - lambda3_ref||_2 / ||lambda3_ref||_2 at t_end; \
         e_onset: first crossing of the amplitude threshold, interpolated in log amplitude between outputs; \
         wall_seconds: the run's own";

    /// The CSV's comment lines.
    fn csv_lines(&self) -> Vec<String> {
        vec![
            format!("thinning bench work-precision: {}", self.scene),
            Self::DEFINITIONS.to_string(),
            self.ladder.clone(),
        ]
    }
}

fn print_table(
    points: &[Point],
    reference: &Reference,
    ladder: &Ladder,
    target: f64,
    header: &Header,
    out: &mut dyn Write,
) -> Result<(), CliError> {
    writeln!(out, "# {}", header.scene)?;
    writeln!(out, "# {}", header.ladder)?;
    writeln!(
        out,
        "# reference {} dt {} ({} s), e_onset {}; vs dt {}: {} (reference error about {})",
        reference.scheme,
        Num(reference.dt),
        format_args!("{:.2}", reference.wall_seconds),
        reference.e_onset.map_or("-".to_string(), |e| format!("{e:.6}")),
        Num(2.0 * reference.dt),
        sci(reference.check),
        sci(reference.estimated_error()),
    )?;
    writeln!(
        out,
        "{:<8} {:<14} {:>8} {:>6} {:>9} {:>10} {:>9} {:>10}",
        "scheme", "dt/tol", "steps", "rej", "wall s", "error", "e_onset", "onset err"
    )?;
    for p in points {
        writeln!(
            out,
            "{:<8} {:<14} {:>8} {:>6} {:>9.3} {:>10} {:>9} {:>10}",
            p.scheme,
            step_label(p),
            p.steps,
            p.rejected_steps,
            p.wall_seconds,
            sci(p.error),
            p.e_onset.map_or("-".to_string(), |e| format!("{e:.5}")),
            sci(p.onset_error)
        )?;
    }
    // wall time at the target error, per line, against fixed-step euler
    let euler = wall_at_error(points, "euler", false, target);
    let mut at = Vec::new();
    for s in &ladder.schemes {
        for adaptive in [false, true] {
            if adaptive && !points.iter().any(|p| p.scheme == *s && p.tolerance.is_some()) {
                continue;
            }
            let name = if adaptive { format!("{s} (tol)") } else { s.clone() };
            let w = wall_at_error(points, s, adaptive, target);
            let time = match w {
                Some(WallAt::Interpolated(w)) => format!("{w:.3} s"),
                Some(WallAt::AtMost(w)) => format!("<= {w:.3} s (its cheapest rung is below the target)"),
                None => "not reached".to_string(),
            };
            // a bound on this scheme's time is a bound on the speed-up; a bound on euler's is not
            let vs = match (w, euler) {
                (Some(w), Some(WallAt::Interpolated(e))) if s != "euler" || adaptive => {
                    let ratio = e / w.seconds();
                    match w {
                        WallAt::Interpolated(_) => format!(", {ratio:.1}x faster than euler"),
                        WallAt::AtMost(_) => format!(", >= {ratio:.1}x faster than euler"),
                    }
                }
                _ => String::new(),
            };
            at.push(format!("{name} {time}{vs}"));
        }
    }
    writeln!(
        out,
        "# wall time at error {target:.0e} (log-log between the two rungs that bracket it, never extrapolated):"
    )?;
    for a in at {
        writeln!(out, "#   {a}")?;
    }
    Ok(())
}
