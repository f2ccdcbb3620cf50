//! `thinning converge SCENE [--grids N1,N2,...] [--set K=V]... [--json]`: a refinement study
//! ([`thinning::study::converge`]): the scene on each grid, coarsest first, one run at a time on
//! every core (a sweep's runs, [`execute`]); a table row per grid as its run ends, a line on
//! stderr as each starts and ends, then the verdict of the rule. Exit code 0 when converged, 1
//! when not or when a run failed (said in the table and on stderr), 2 for bad input, 128 + the
//! signal that stopped it (the rows of the runs that ended printed first).

use std::io::Write;
use std::ops::ControlFlow;
use std::path::PathBuf;

use clap::Args;
use thinning::engine::StepSize;
use thinning::number::Num;
use thinning::run::{Problem, RunError, Status, Summary};
use thinning::study::converge::{comparisons, disagreements, ConvergeError, Convergence, Row, Study};
use thinning::study::sweep::execute;

use super::run::opt;
use super::{signals, CliError};

/// Arguments of `thinning converge`.
#[derive(Debug, Args)]
pub(crate) struct ConvergeArgs {
    /// Scene: a TOML file, or a built-in scene by name (`thinning scenes` lists them)
    scene: PathBuf,
    /// The grids, by their points along X1 (X2 keeps the scene's aspect, grid.length is kept);
    /// at least two; default: the scene's N and 2N
    #[arg(long, value_name = "N1,N2,...", value_parser = grid_list, allow_hyphen_values = true)]
    grids: Option<Grids>,
    /// Override a scene key, as `thinning run --set`, e.g. --set time.t_end=20 (repeatable)
    #[arg(long = "set", value_name = "SECTION.KEY=VALUE")]
    set: Vec<String>,
    /// Print the study's JSON on stdout, and nothing else
    #[arg(long)]
    json: bool,
}

/// The grids of `--grids`, as given.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Grids(Vec<usize>);

/// A `--grids` value: whole numbers `N1,N2,...` (the study checks each against the scene).
fn grid_list(v: &str) -> Result<Grids, String> {
    let whole = |item: &str| {
        item.trim()
            .parse::<usize>()
            .map_err(|_| format!("'{item}' is not a number of points (expected whole numbers N1,N2,...)"))
    };
    v.split(',').map(whole).collect::<Result<_, _>>().map(Grids)
}

/// A study that cannot be made of the scene and the grids, naming where the grids came from.
fn grids_error(args: &ConvergeArgs, scene_n: usize, e: ConvergeError) -> CliError {
    let by = match &args.grids {
        Some(Grids(ns)) => format!(
            "--grids {}",
            ns.iter().map(ToString::to_string).collect::<Vec<_>>().join(",")
        ),
        None => format!("the default grids {scene_n},{}", 2 * scene_n),
    };
    CliError::Usage(format!("{by}: {e}"))
}

/// The columns of the table, in order, with their widths.
const COLUMNS: [(&str, usize); 9] = [
    ("grid", 12),
    ("status", 12),
    ("mechanism", 20),
    ("e_onset", 12),
    ("e_failure", 12),
    ("wavelength", 12),
    ("resolved", 14),
    ("steps", 9),
    ("wall s", 0),
];

/// The column of the failure voltage in kV, after `e_failure`, in the table of a scene with units.
const FAILURE_KV: (&str, usize) = ("V_failure kV", 14);

/// Where [`FAILURE_KV`] goes among [`COLUMNS`]: after `e_failure`.
fn failure_kv_at() -> usize {
    1 + COLUMNS
        .iter()
        .position(|c| c.0 == "e_failure")
        .expect("a column of the table")
}

/// The table's columns: [`COLUMNS`], with [`FAILURE_KV`] where the scene has units.
fn columns(units: bool) -> Vec<(&'static str, usize)> {
    let mut columns = COLUMNS.to_vec();
    if units {
        columns.insert(failure_kv_at(), FAILURE_KV);
    }
    columns
}

/// One line of the table: each cell padded to its column's width.
fn line(cells: &[String], columns: &[(&str, usize)]) -> String {
    let padded = cells.iter().zip(columns).map(|(c, &(_, w))| format!("{c:<w$}"));
    padded.collect::<String>().trim_end().to_string()
}

/// The table's line of `row` (with its failure voltage in kV where it has physical values).
fn row_line(row: &Row) -> String {
    let mut cells = vec![
        format!("{} x {}", row.grid[0], row.grid[1]),
        row.status.to_string(),
        row.mechanism.to_string(),
        opt(row.e_onset),
        opt(row.e_failure),
        opt(row.wavelength),
        resolved(row),
        row.steps.to_string(),
        format!("{:.2}", Num(row.wall_seconds)),
    ];
    if let Some(physical) = &row.physical {
        cells.insert(failure_kv_at(), opt(physical.v_failure_kv));
    }
    line(&cells, &columns(row.physical.is_some()))
}

/// Whether the row's grid resolves the fastest mode, with its points per wavelength.
fn resolved(row: &Row) -> String {
    let verdict = if row.resolved { "yes" } else { "no" };
    match row.points_per_wavelength {
        Some(p) => format!("{verdict} ({:.1})", Num(p)),
        None if row.resolved => verdict.to_string(),
        None => format!("{verdict} (cut-off)"),
    }
}

/// The line before the table: the scene, its grids, its domain and its steps.
fn header(study: &Study, problem: &Problem) -> String {
    let [lx, ly] = problem.grid.length;
    let steps = match problem.step {
        StepSize::Fixed(dt) => format!("dt {}", Num(dt)),
        StepSize::Adaptive { tolerance, .. } => format!("tolerance {}", Num(tolerance)),
    };
    format!(
        "converge   {}: {} grids over {} x {} thicknesses, {} {steps} on every grid",
        study.sweep.scene,
        study.grids.len(),
        Num(lx),
        Num(ly),
        problem.scheme.name
    )
}

/// What the runs came to, in the order they ended.
#[derive(Default)]
struct Ended {
    rows: Vec<Row>,
    errors: Vec<CliError>,
}

impl Ended {
    /// Take the run on `grid` that ended with `result`: its row (printed where `table`), or its
    /// error; a run stopped by a signal leaves neither. Said on stderr.
    fn take<W: Write + ?Sized>(
        &mut self,
        grid: [usize; 2],
        result: Result<Summary, RunError>,
        table: Option<&mut W>,
    ) -> Result<(), CliError> {
        let summary = match result {
            Ok(s) if s.status == Status::Interrupted => return Ok(()),
            Ok(s) => s,
            Err(source) => {
                eprintln!("ended      grid {} x {}: error", grid[0], grid[1]);
                self.errors.push(CliError::GridRun { n: grid[0], source });
                return Ok(());
            }
        };
        let reason = summary.reason.as_deref().map_or(String::new(), |r| format!(": {r}"));
        let seconds = format!("{:.2}", Num(summary.wall_seconds));
        eprintln!(
            "ended      grid {} x {}: {} in {seconds} s{reason}",
            grid[0], grid[1], summary.status
        );
        let row = Row::new(grid, &summary);
        if let Some(out) = table {
            writeln!(out, "{}", row_line(&row))?;
        }
        self.rows.push(row);
        Ok(())
    }
}

/// Run the study's `problems` one after another on every core, each row printed to `out` as it
/// ends unless `json`; what they came to.
fn run_grids(study: &Study, problems: &[Problem], json: bool, out: &mut dyn Write) -> Result<Ended, CliError> {
    let runs: Vec<usize> = (0..problems.len()).collect();
    let start = |run: usize| {
        let [nx, ny] = study.grids[run];
        eprintln!("running    grid {nx} x {ny} ({} of {})", run + 1, runs.len());
        Some((problems[run].clone(), ()))
    };
    let mut ended = Ended::default();
    let mut written = Ok(());
    // one run at a time, on a pool of rayon's count of threads (RAYON_NUM_THREADS, else the cores)
    execute(
        &runs,
        (1, rayon::current_num_threads()),
        &signals::interrupted,
        &start,
        &mut |run, result, ()| {
            let table = (!json).then_some(&mut *out);
            written = ended.take(study.grids[run], result, table);
            if written.is_ok() {
                ControlFlow::Continue(())
            } else {
                ControlFlow::Break(())
            }
        },
    )?;
    written?;
    Ok(ended)
}

/// Run `thinning converge`; the exit code (0 converged, 1 not, 128 + a signal that stopped it).
pub(crate) fn run(args: &ConvergeArgs, out: &mut dyn Write) -> Result<u8, CliError> {
    signals::install().map_err(CliError::Signal)?;
    let scene = super::run::parse_scene(&args.scene, &args.set)?;
    let scene_n = scene.problem.grid.n[0];
    let ns = args.grids.as_ref().map_or(&[][..], |g| &g.0);
    let study = Study::new(&scene, ns).map_err(|e| grids_error(args, scene_n, e))?;
    let problems = study
        .problems(super::memory::limit()?)
        .map_err(|e| grids_error(args, scene_n, e))?;
    if !args.json {
        writeln!(out, "{}", header(&study, &scene.problem))?;
        let columns = columns(scene.problem.units.is_some());
        let names: Vec<String> = columns.iter().map(|(name, _)| name.to_string()).collect();
        writeln!(out, "{}", line(&names, &columns))?;
    }
    let ended = run_grids(&study, &problems, args.json, out)?;
    let convergence = Convergence::new(&study.sweep.scene, ended.rows, study.grids.len());
    if args.json {
        writeln!(out, "{}", serde_json::to_string_pretty(&convergence)?)?;
    }
    let code = verdict(&convergence, study.grids.len(), args.json, out)?;
    if ended.errors.is_empty() {
        Ok(code)
    } else {
        Err(CliError::all(ended.errors))
    }
}

/// Say whether `convergence` (of `grids` grids) converged, and why not: in the table (unless
/// `json`) and, when not, on stderr; the exit code.
fn verdict(convergence: &Convergence, grids: usize, json: bool, out: &mut dyn Write) -> Result<u8, CliError> {
    let rows = &convergence.rows;
    if let Some(code) = signals::exit_code() {
        if !json {
            writeln!(out, "stopped    by a signal: {} of {grids} grids ended", rows.len())?;
        }
        return Ok(code);
    }
    let said: Vec<String> = if convergence.converged {
        let agreed = comparisons(rows)
            .into_iter()
            .map(|c| format!("{c}, within {}%", Num(100.0 * c.tolerance)));
        let first = &rows[0];
        std::iter::once(format!("every grid {}, {}", first.status, first.mechanism))
            .chain(agreed)
            .collect()
    } else {
        let missing = (rows.len() < grids).then(|| format!("{} of {grids} grids ended", rows.len()));
        let why = disagreements(rows).into_iter().map(|d| d.to_string());
        missing.into_iter().chain(why).collect()
    };
    let (code, answer) = if convergence.converged { (0, "yes") } else { (1, "no") };
    if !json {
        // the first reason beside the answer, each other on a line of its own below it
        writeln!(out, "converged  {answer}: {}", said.join(&format!("\n{:11}", "")))?;
    }
    if code != 0 {
        eprintln!("not converged: {}", said.join("; "));
    }
    Ok(code)
}
