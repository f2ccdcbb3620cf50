//! The `thinning` command line (binary side): clap definitions and one module per subcommand.
//! Each subcommand parses into typed values, calls the library, and writes text or JSON to the
//! given output; errors come back as [`CliError`] with their exit code.

mod bench;
mod completions;
mod converge;
mod curve;
mod error;
mod export;
mod film;
mod fit;
mod inspect;
mod landscape;
mod layout;
mod manpage;
mod map;
mod memory;
mod parse;
mod paths;
mod precursor;
mod render;
mod run;
mod scale;
mod scenes;
mod signals;
mod stress;
mod sweep;
mod table;
mod threads;
mod threshold;

use std::io::Write;
use std::process::ExitCode;

use clap::{CommandFactory, Parser, Subcommand};

pub(crate) use error::CliError;
pub(crate) use threads::cap as cap_threads;

/// The top-level examples, shown by `-h` and, with exit codes and environment, by `--help`.
macro_rules! examples {
    () => {
        "Examples:
  thinning threshold --film constrained --stretch 1.5,1
  thinning threshold --film unconstrained --closure equibiaxial --mu 20.5kPa --eps-r 4.7 --thickness 0.5mm
  thinning table
  thinning precursor --film constrained --stretch 1,1 --e 0.9 --plot spots.png
  thinning curve pullin-deadload --out fig5.csv --plot fig5.png
  thinning scenes
  thinning run creasing-stripes --mcap stripes.mcap
  thinning render stripes.mcap --out stripes.gif
  thinning export stripes.mcap --format npz --out stripes.npz
  thinning sweep prestretch.toml --out out/prestretch --jobs 2"
    };
}

/// Catastrophic thinning of dielectric elastomer films: thresholds, the paper's Table 1 and
/// figures, and a spectral simulator of the thinning
///
/// A film squeezed by the voltage across its compliant electrodes thins catastrophically once its
/// energy has no minimiser (Zurlo, Destrade, DeTommasi, Puglisi, PRL 118, 078001, 2017). The onset is
/// E_c = (2/sqrt 3) sqrt(W'(I)/mu) min(1/lambda1, 1/lambda2): by creasing for a film bonded to a
/// rigid substrate (constrained), by pull-in for a free film (unconstrained).
///
/// Conventions: fields are dimensionless, E = sqrt(eps/mu) V/h, with V the voltage and h the
/// undeformed thickness; stresses and loads (dead load s, traction s2) are nominal, in units of the
/// shear modulus mu, and every material is normalised to mu = 2 W'(3) = 1; stretches lambda1,
/// lambda2 are in plane, lambda3 through the thickness. In simulations lengths are in film
/// thicknesses and time in units of the relaxation time eta/mu; a scene with a [units] section
/// (mu, thickness, eps_r, relaxation_time) takes values in kV, MV/m, mm, kPa, s and K and reports
/// its results in kV and s too.
#[derive(Debug, Parser)]
#[command(
    name = "thinning",
    version,
    verbatim_doc_comment,
    after_help = concat!(examples!(), "\n\nOutputs, exit codes and environment: see --help."),
    after_long_help = concat!(
        examples!(),
        "

Outputs:
  A file a command would write (--out, --plot, --summary, --mcap, output.summary, output.mcap)
  that exists is refused before any work, exit 2, one line naming the flag or scene key and the
  path; with --overwrite it is replaced whole (written beside it, then renamed into place). In an
  output directory (export --format vti, manpage --out, bench work-precision --out) and for a
  frame pattern (render --out frames/%04d.png) each file the command writes is such an output (of
  a .vti series and of frames, any file the pattern names); other files there are left as they
  are. `--out -` (standard output) is never refused. A sweep's DIR is the sweep's own: `sweep`
  resumes in it, `sweep merge` and `sweep slurm` rewrite its results.csv and scripts.

Exit codes:
  0  success
  1  runtime failure: a file that cannot be written (e.g. a full disk), a root not found in range,
     a run that failed (its report printed first), a sweep or `sweep merge` with a run that
     failed (named on stderr, everything written first), `converge` not converged or with a run
     that failed (why, in its table and on stderr), a corrupt recording (inspect, render,
     layout and export print or write what they read before the damage)
  2  bad input: a value out of range, an unknown name, flags that do not go together, an output
     that exists (without --overwrite, see Outputs), two outputs that are one file, an output that
     is the command's input, an output that cannot be written (checked before a run starts), a
     grid or a frame estimated to need more memory than is available; one line on stderr names
     the value and what is allowed
  130 SIGINT (Ctrl-C), 143 SIGTERM, 129 SIGHUP (128 + the signal): `run` stopped within one step,
     its files finished and its report printed; a second signal exits at once, leaving the
     finished files in place and an unfinished recording in its partial file; `sweep` stopped
     its runs in progress, which wrote nothing, and kept the files of those that ended;
     `converge` stopped its run in progress and printed the rows of those that ended

Environment:
  RAYON_NUM_THREADS      the number of worker threads (default: all cores; `sweep`: SLURM_CPUS_PER_TASK
                         where that is set); more than 4 x the cores is capped there, with a warning
  SLURM_ARRAY_TASK_ID, SLURM_ARRAY_TASK_MIN, SLURM_ARRAY_TASK_COUNT
                         `sweep` without --shard in a Slurm array task: shard ID - MIN of COUNT
  THINNING_MEMORY_LIMIT  the memory a run, stress sweep or rendering may use, e.g. 8GiB (default:
                         MemAvailable of /proc/meminfo; 4 GiB where that cannot be read)"
    )
)]
pub(crate) struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Onset of catastrophic thinning of one film (constrained: creasing; unconstrained: pull-in)
    ///
    /// Prints the critical field E_c (dimensionless, E = sqrt(eps/mu) V/h) and the stretches at
    /// onset; for an unconstrained film also the unloaded state, the Hessian peak of the loading
    /// branch E0 (snap-through), if it has one, and which comes first. With --mu, --eps-r and
    /// --thickness, the voltage V_c = E_c h sqrt(mu / (eps_r eps_0)) in kV.
    #[command(
        verbatim_doc_comment,
        after_help = "Examples:
  thinning threshold --film constrained --stretch 1,1
  thinning threshold --film constrained --material gent:jm=97 --stretch 2,1 --kappa 1000
  thinning threshold --film unconstrained --closure equibiaxial --dead-load 0.5 --json
  thinning threshold --film unconstrained --closure fixed-lambda1 --lambda1 2 --traction 0.1
  thinning threshold --film constrained --stretch 1,1 --mu 20.5kPa --eps-r 4.7 --thickness 0.5mm"
    )]
    Threshold(threshold::ThresholdArgs),
    /// Linear theory of a homogeneous state: neutral and fastest wavenumbers, the precursor's shape
    ///
    /// At the exact homogeneous lambda3 of the field E, the growth rate of a mode exp(i k.X + sigma t)
    /// is sigma(k) = -(phi'' + 2 a1 k1^2 + 2 a2 k2^2 + 2 beta |k|^4) (docs/model.md 5.2). Prints phi'',
    /// a1, a2, the unstable direction, the neutral wavenumber k_n^2 = phi''/(-2a) of beta = 0 and
    /// the precursor's shape (J0 rings for a1 = a2, cosine stripes otherwise; none below E_c), with
    /// --beta B > 0 the fastest mode k_f^2 = -a/(2B), sigma(k_f) = -phi'' + a^2/(2B), and the SM's
    /// closed form omega (compressible neo-Hookean constrained film only, lambda3 ~ 1/(lambda1
    /// lambda2)). A constrained film's --kappa defaults to 1000; an unconstrained film is taken at
    /// the point of its loading branch where the field is E.
    #[command(
        verbatim_doc_comment,
        after_help = "Examples:
  thinning precursor --film constrained --stretch 1,1 --e 0.9 --plot spots.png
  thinning precursor --film constrained --stretch 2,1 --kappa 1000 --e 0.6 --json
  thinning precursor --film constrained --stretch 1,1 --kappa 2 --e 1.0 --beta 1e-3 --out sigma.csv
  thinning precursor --film unconstrained --closure equibiaxial --dead-load 0.5 --e 0.5"
    )]
    Precursor(precursor::PrecursorArgs),
    /// The energy landscape psi/mu = phi(lambda3) + a(lambda3) |grad lambda3|^2 of the paper's Fig. 6
    ///
    /// Over (lambda3, |grad lambda3|), the gradient along the unstable direction, one panel per
    /// field: below E_c convex with its minimum at the homogeneous state (lambda3^0, 0), above E_c
    /// falling along the gradient axis (no minimiser), while the Hessian plane grad = 0 stays convex.
    /// CSV columns e,lambda3,grad,psi. A constrained film's --kappa defaults to 1000.
    #[command(
        verbatim_doc_comment,
        after_help = "Examples:
  thinning landscape --film constrained --stretch 1,1 --kappa 1000 --e 0.6,1.0 --out fig6.csv --plot fig6.png
  thinning landscape --film unconstrained --closure equibiaxial --e 0.5,0.684 --out pullin.csv"
    )]
    Landscape(landscape::LandscapeArgs),
    /// Threshold maps: E_c over the pre-stretches (constrained), failure over dead load and material (unconstrained)
    ///
    /// Constrained: CSV columns lambda1,lambda2,e_c,direction (x2: stripes along X1 for
    /// lambda1 > lambda2; x1: stripes along X2; both: spots on the diagonal); without --kappa the
    /// incompressible (4.1). Unconstrained (equibiaxial closure): the material spec has one
    /// parameter as a range; CSV columns dead_load,PARAMETER,e_failure,mechanism,e_c,e_hessian
    /// (the field of the first failure, which failure, the crossing with E_c and the Hessian peak
    /// of E0; empty where there is none).
    #[command(
        verbatim_doc_comment,
        after_help = "Examples:
  thinning map --film constrained --lambda1 1..3 --lambda2 1..3 --out map.csv --plot map.png
  thinning map --film constrained --material gent:jm=97 --lambda1 1..4 --lambda2 1..4 --kappa 1000 --points 61 --out gent.csv
  thinning map --film unconstrained --closure equibiaxial --material wlc-gent:b=-5,jm=20..120 --dead-load 0..3 --out pullin.csv --plot pullin.png"
    )]
    Map(map::MapArgs),
    /// The paper's Table 1: experiments and other theories beside our computed values.
    Table(table::TableArgs),
    /// The data (CSV) and plots (PNG/SVG) behind the paper's Fig. 4, Fig. 5 and the SM figure
    ///
    /// The CSV is in long format, one row per sample or marker: curve (ec-normalised, e0, ec, or the
    /// markers crossing and hessian), param (which curve of the family), lambda (the loading
    /// stretch; lambda2 for pullin-fixed-lambda1) and e (the dimensionless field). `--out -` writes
    /// it to stdout; `--json` prints the same curves and markers as JSON. Whenever stdout carries
    /// data, the summary goes to stderr.
    #[command(
        verbatim_doc_comment,
        after_help = "Examples:
  thinning curve creasing-uniaxial --out fig4.csv --plot fig4.png
  thinning curve pullin-deadload --dead-load 0.5,1,2,3 --out fig5.csv --plot fig5.svg
  thinning curve pullin-fixed-lambda1 --lambda1 1.5,2,3 --points 200 --out -
  thinning curve pullin-deadload --material neo-hookean --dead-load 0 --json"
    )]
    Curve {
        #[command(subcommand)]
        which: curve::CurveCommand,
    },
    /// Calibrate a material to measured homogeneous loading branches (the SM's simultaneous fit)
    ///
    /// Fits the branches E0 of an unconstrained film, several loads at once, by Levenberg-Marquardt:
    /// FAMILY is one of those listed under Arguments, with its parameters. Prints the parameters
    /// with their standard errors (from s^2 (J^T J)^-1 at the optimum), the rms residual, the
    /// fitted material as a spec usable as --material, and each branch's predicted failure. Data
    /// (CSV, `#` lines are comments): dead_load,lambda,e (equibiaxial) or traction,lambda2,e
    /// (fixed-lambda1), dimensionless; or physical, lambda,voltage_kv with an optional
    /// dead_load_kpa (nominal stress, force over undeformed cross-section) and --eps-r,
    /// --thickness: then mu is fitted too, each load entering as s = load/mu, and residuals are in kV.
    /// Data that cannot determine a parameter are refused, naming it.
    #[command(
        verbatim_doc_comment,
        after_help = "Examples:
  thinning fit wlc-gent --data docs/fit-wlc-gent.csv --closure equibiaxial --plot fit.png
  thinning fit gent --data points.csv --closure fixed-lambda1 --lambda1 2 --json
  thinning fit wlc-gent --data vhb.csv --closure equibiaxial --eps-r 4.7 --thickness 0.5mm"
    )]
    Fit(fit::FitArgs),
    /// Simulate a scene: the gradient flow of lambda3 under a voltage protocol (default: creasing-spots)
    ///
    /// Evolves the thickness stretch lambda3(X1, X2) on a periodic grid by the gradient flow of the
    /// film energy, d lambda3/dt = -dPsi/dlambda3, while the field E(t) follows the scene's voltage
    /// protocol; lengths in film thicknesses, time in units of the relaxation time eta/mu, or a
    /// scene's [units] (kV, mm, kPa, s, K: docs/simulator.md, "Physical units"). Prints
    /// how the run ended, E_c, the onset, the pattern and how the film failed (or, with --json,
    /// the summary). Ctrl-C (or SIGTERM, SIGHUP) stops within one step and finishes the
    /// recording, exit code 130 (143, 129); a second signal exits at once. A run that fails
    /// (status failed) exits 1.
    #[command(
        verbatim_doc_comment,
        after_help = "Examples:
  thinning run
  thinning run creasing-stripes --set grid.n=[64,64] --set time.scheme=etdrk4
  thinning run my-scene.toml --mcap out/run.mcap --summary out/run.json
  thinning run --from-mcap out/run.mcap --set time.t_end=80 --mcap out/longer.mcap
  thinning scenes show pullin-snap > my-scene.toml"
    )]
    Run(run::RunArgs),
    /// Run a sweep: a scene over the cartesian product of axes of values, resumable, sharded, J runs at once
    ///
    /// A sweep file (TOML) names a scene (built-in, or a file beside the sweep file), overrides of
    /// every run ([set], as --set) and axes ([[axis]] key = "film.stretch", values = [...]); the runs
    /// are the product of the axes, the last fastest, numbered from 0, at most --max-runs (default
    /// the file's max_runs, else 100000), and every one is validated before the first starts.
    /// Each run's summary goes to DIR/runs/NNNNN.json as it ends; a run whose file exists is
    /// skipped, so a stopped sweep resumes. A sweep run whole writes DIR/results.csv: index, one
    /// column per axis key (values as TOML), status, mechanism, e_c, e_onset, e_linear_onset,
    /// e_failure, e_fold, pattern_kind, anisotropy, wavelength, resolved, steps, wall_seconds. DIR is the sweep's
    /// own: running the sweep again in it resumes it (no --overwrite); processes of one sweep
    /// share DIR (a run is claimed while it runs), a sweep of another definition is refused.
    /// --shard I/N runs the runs with index % N == I (under a Slurm array, without --shard:
    /// I = SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN, N = SLURM_ARRAY_TASK_COUNT); `sweep merge
    /// DIR` builds results.csv from the shards' runs. --jobs J runs J at once, each on a rayon
    /// pool of cores/J threads (cores: RAYON_NUM_THREADS, else SLURM_CPUS_PER_TASK, else all) and
    /// 1/J of the memory; the results do not depend on J. Exit code 1 when a run ended failed.
    /// Ctrl-C (SIGTERM, SIGHUP) stops the runs in progress, which write nothing; exit code 130
    /// (143, 129).
    #[command(
        verbatim_doc_comment,
        args_conflicts_with_subcommands = true,
        subcommand_negates_reqs = true,
        after_help = "Examples:
  thinning sweep prestretch.toml --out out/prestretch
  thinning sweep prestretch.toml --out out/prestretch --jobs 2
  thinning sweep prestretch.toml --out out/prestretch --shard 0/4
  thinning sweep merge out/prestretch
  thinning sweep slurm prestretch.toml --out /scratch/prestretch --array 8 --time 02:00:00"
    )]
    Sweep(sweep::SweepArgs),
    /// A refinement study: a scene on grids of N1, N2, ... points over its own domain, and whether its verdict converged
    ///
    /// Runs the scene (a file or a built-in scene, with the --set overrides of `run`) on each
    /// grid, coarsest first, one run at a time: grid N has [N, N ny / nx] points, grid.length and
    /// every other key are the scene's, dt too (every scheme treats the stiff terms implicitly or
    /// exactly, so no grid bounds it; an adaptive run keeps its tolerance). Prints a table, one
    /// row per grid as its run ends (progress on stderr), then the verdict; --json prints
    /// {scene, rows: [{n, grid, status, mechanism, e_onset, e_failure, wavelength, resolved,
    /// points_per_wavelength, steps, wall_seconds}], converged}. Converged: every run ended with the same status and mechanism,
    /// none failed, and the two finest grids agree in e_failure (e_onset when neither failed)
    /// within 1% and in the final wavelength within 10% (of the finest grid's value; two nulls
    /// agree, a null and a number do not). Exit code 0 when converged, 1 when not (why, on
    /// stderr) or when a run failed, 2 for bad input (a grid below 4 points, an N that gives no
    /// whole number of points along X2, a grid given twice, one grid, a bad --set). Ctrl-C
    /// (SIGTERM, SIGHUP) stops the run in progress; the rows that ended are printed; exit code
    /// 130 (143, 129).
    #[command(
        verbatim_doc_comment,
        after_help = "Examples:
  thinning converge creasing-spots --grids 64,128
  thinning converge pullin-thermal --grids 64,128,256 --json
  thinning converge my-scene.toml --set time.t_end=20 --set 'grid.n=[32,32]'"
    )]
    Converge(converge::ConvergeArgs),
    /// The built-in scenes, one a line with what each shows; `scenes show NAME` prints one's TOML.
    Scenes(scenes::ScenesArgs),
    /// Stability stress: dt 1e-6..1e2, kappa 1..1e6, stretches 0.5..6, E up to 10 E_c, beta 0..1.
    Stress(stress::StressArgs),
    /// What a recording (MCAP) holds: topics, message counts, time and E ranges, how the run ended.
    Inspect(inspect::InspectArgs),
    /// A Foxglove layout fitted to a recording: the 3D camera on its grid, /lambda3 in the run's range
    ///
    /// The 3D panel looks straight down on the centre of the /lambda3 grid and frames it; /lambda3
    /// is coloured from the least min_lambda3 to the largest max_lambda3 of the /stats messages.
    /// Import the file in Foxglove with Layouts, Import from file.
    #[command(
        verbatim_doc_comment,
        after_help = "Examples:
  thinning layout out/run.mcap --out out/run-layout.json
  thinning layout out/run.mcap --out -"
    )]
    Layout(layout::LayoutArgs),
    /// A recording as an animated GIF, or PNG frames: lambda3 with a colour bar, t and E/E_c
    ///
    /// Streams the recording one output at a time (an unfinished recording is rendered up to its
    /// last complete chunk); colours follow the recording's lambda3 range, the same in every frame.
    #[command(
        verbatim_doc_comment,
        after_help = "Examples:
  thinning render out/run.mcap --out out/run.gif
  thinning render out/run.mcap --out out/run.gif --every 2 --scale 2 --fps 8
  thinning render out/run.mcap --out frames/%04d.png --every 1000"
    )]
    Render(render::RenderArgs),
    /// A recording for numpy (.npz) or ParaView (.vti files and a .pvd series)
    ///
    /// npz: arrays t and e (float64, one per output), lambda3 (float32 as recorded, shape
    /// [outputs, ny, nx]: lambda3[k][j, i] is output k at X1 = i dx, X2 = j dy) and scene (the
    /// scene TOML, a 0-d unicode array: str(np.load(f)["scene"])). vti: DIR/NAME_00000.vti, ...
    /// one VTK ImageData per output (point data lambda3 in ASCII, Spacing the grid spacing in
    /// film thicknesses, field data TimeValue = t and E), then DIR/NAME.pvd with each file at its
    /// t, which ParaView opens as an animation; NAME is the recording's file name without .mcap.
    /// Streams one output at a time; an unfinished recording is exported up to its last complete
    /// chunk. Each file is written whole; one that exists is replaced only with --overwrite.
    #[command(
        verbatim_doc_comment,
        after_help = "Examples:
  thinning export out/run.mcap --format npz --out out/run.npz
  thinning export out/run.mcap --format vti --out out/run-vti
  python3 -c \"import numpy as np; print(np.load('out/run.npz')['lambda3'].shape)\""
    )]
    Export(export::ExportArgs),
    /// Benchmarks on this machine: `bench fft` (transform pairs), `bench work-precision` (wall time against error).
    Bench {
        #[command(subcommand)]
        which: bench::BenchCommand,
    },
    /// Shell completions on stdout (bash, zsh, fish, powershell, elvish)
    ///
    /// For example, bash: `thinning completions bash > ~/.local/share/bash-completion/completions/thinning`;
    /// zsh: `thinning completions zsh > ~/.zfunc/_thinning` (with ~/.zfunc in fpath); fish:
    /// `thinning completions fish > ~/.config/fish/completions/thinning.fish`.
    #[command(verbatim_doc_comment)]
    Completions(completions::CompletionsArgs),
    /// The manual page (roff) on stdout, or with `--out DIR` one page per command in DIR
    ///
    /// `thinning manpage | man -l -` reads it; `--out DIR` writes thinning.1, thinning-run.1, ...
    /// (each to a temporary file in DIR, then renamed into place; pages that exist need
    /// --overwrite).
    #[command(verbatim_doc_comment)]
    Manpage(manpage::ManpageArgs),
}

/// The command line's definition, [`Cli`]'s with every option that takes a value taking a
/// negative number as its value (`--points -3`, `--kappa -1`), so that the value's own check
/// refuses it naming the flag (exit code 2) instead of clap calling `-3` an unknown argument.
/// Ranges and lists (`-1..2`, `-1,2`) are no numbers to clap: their options allow hyphen values
/// themselves.
pub(crate) fn command() -> clap::Command {
    negative_values(Cli::command())
}

fn negative_values(cmd: clap::Command) -> clap::Command {
    cmd.mut_args(|arg| {
        if arg.get_action().takes_values() && !arg.is_positional() {
            arg.allow_negative_numbers(true)
        } else {
            arg
        }
    })
    .mut_subcommands(negative_values)
}

/// Run the parsed command line, writing results to `out`; the exit code of a command that did
/// its work (0, or for `run` one that says how the run ended).
pub(crate) fn run(cli: Cli, out: &mut dyn Write) -> Result<u8, CliError> {
    match cli.command {
        Command::Run(args) => return run::run(&args, out),
        Command::Sweep(args) => return sweep::run(&args, out),
        Command::Converge(args) => return converge::run(&args, out),
        Command::Threshold(args) => threshold::run(&args, out),
        Command::Precursor(args) => precursor::run(&args, out),
        Command::Landscape(args) => landscape::run(&args, out),
        Command::Map(args) => map::run(&args, out),
        Command::Table(args) => table::run(&args, out),
        Command::Curve { which } => curve::run(&which, out),
        Command::Fit(args) => fit::run(&args, out),
        Command::Stress(args) => stress::run(&args, out),
        Command::Inspect(args) => inspect::run(&args, out),
        Command::Layout(args) => layout::run(&args, out),
        Command::Render(args) => render::run(&args, out),
        Command::Export(args) => export::run(&args, out),
        Command::Bench { which } => bench::run(&which, out),
        Command::Scenes(args) => scenes::run(&args, out),
        Command::Completions(args) => completions::run(&args, out),
        Command::Manpage(args) => manpage::run(&args, out),
    }?;
    Ok(0)
}

/// Report a command-line parse error: help and version go out in full; a usage error becomes one
/// line on stderr (clap's message without its usage block) with clap's exit code, 2.
pub(crate) fn report_parse_error(err: clap::Error) -> ExitCode {
    use clap::error::ErrorKind;
    let code = u8::try_from(err.exit_code()).unwrap_or(2);
    if matches!(
        err.kind(),
        ErrorKind::DisplayHelp | ErrorKind::DisplayVersion | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
    ) {
        // nothing sensible is left to do if even this cannot be printed
        let _ = err.print();
        return ExitCode::from(code);
    }
    let rendered = err.render().to_string();
    let line = rendered
        .lines()
        .map(str::trim)
        .take_while(|l| !l.starts_with("Usage:") && !l.starts_with("For more information"))
        .filter(|l| !l.is_empty() && !l.starts_with("tip:"))
        .collect::<Vec<_>>()
        .join(" ");
    let _ = writeln!(std::io::stderr(), "{line} (see --help)");
    ExitCode::from(code)
}

#[cfg(test)]
mod tests {
    use clap::error::ErrorKind;

    /// Every option that takes a value, of every subcommand, takes `-1` as its value: clap never
    /// calls it an unknown argument (the value's own check, if any, names the flag).
    #[test]
    fn every_option_takes_a_negative_number() {
        fn walk(cmd: &clap::Command, path: &[&str], refused: &mut Vec<String>) {
            for arg in cmd
                .get_arguments()
                .filter(|a| a.get_action().takes_values() && !a.is_positional())
            {
                let Some(long) = arg.get_long() else { continue };
                let flag = format!("--{long}");
                let args = [&["thinning"], path, &[flag.as_str(), "-1"]].concat();
                if let Err(e) = super::command().try_get_matches_from(&args) {
                    if e.kind() == ErrorKind::UnknownArgument {
                        refused.push(args.join(" "));
                    }
                }
            }
            for sub in cmd.get_subcommands() {
                walk(sub, &[path, &[sub.get_name()]].concat(), refused);
            }
        }
        let mut refused = Vec::new();
        walk(&super::command(), &[], &mut refused);
        assert!(refused.is_empty(), "-1 taken for an unknown argument: {refused:#?}");
    }
}
