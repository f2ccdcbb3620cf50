//! Errors of the command line and their exit codes: 2 for bad input (including an output that
//! exists without `--overwrite`, outputs that are one file or an input, an output that cannot be
//! written (found before the work starts) and a recording that cannot be opened), 1 for runtime
//! failures.

use std::path::PathBuf;

use thinning::io::plot::PlotError;
use thinning::io::units::UnitError;
use thinning::model::ModelError;
use thinning::record::RecordError;
use thinning::report::fit_data::FitDataError;
use thinning::report::linear::LinearError;
use thinning::report::sweep_run::SweepRunError;
use thiserror::Error;

/// Anything a subcommand can fail with.
#[derive(Debug, Error)]
pub(crate) enum CliError {
    /// The model refused the input (or found no root for it).
    #[error("{0}")]
    Model(#[from] ModelError),
    /// The model refused the input given by `at` (e.g. a stretch past a lock), or found no root for it.
    #[error("{at}: {source}")]
    ModelAt {
        /// the flags that led there, e.g. `--stretch 3,3`
        at: String,
        /// what the model said
        source: ModelError,
    },
    /// Flags that do not go together.
    #[error("{0}")]
    Usage(String),
    /// A dimensional quantity that cannot be used.
    #[error("{0}")]
    Unit(#[from] UnitError),
    /// An output file could not be written.
    #[error("cannot write '{}': {source}", path.display())]
    Write {
        /// the file
        path: PathBuf,
        /// why
        source: std::io::Error,
    },
    /// Standard output could not be written.
    #[error("cannot write to standard output: {0}")]
    Stdout(#[from] std::io::Error),
    /// A plot could not be made.
    #[error(transparent)]
    Plot(#[from] PlotError),
    /// A scene that cannot be read.
    #[error("cannot read scene '{}': {source}", path.display())]
    ReadScene {
        /// the file
        path: PathBuf,
        /// why
        source: std::io::Error,
    },
    /// A sweep file that cannot be read.
    #[error("cannot read sweep '{}': {source}", path.display())]
    ReadSweep {
        /// the file
        path: PathBuf,
        /// why
        source: std::io::Error,
    },
    /// A sweep that is not valid, or a run of it that is not.
    #[error(transparent)]
    Sweep(#[from] thinning::study::sweep::SweepError),
    /// A sweep's directory whose runs cannot be read as the sweep's.
    #[error(transparent)]
    SweepDir(#[from] thinning::report::sweep_dir::SweepDirError),
    /// A sweep's results table that cannot be read.
    #[error(transparent)]
    Results(#[from] thinning::report::results::ResultsError),
    /// A phase map that cannot be made of the results.
    #[error(transparent)]
    PhaseMap(#[from] thinning::report::phase_map::PhaseMapError),
    /// A run of a sweep that failed in its middle.
    #[error("sweep run {run}: {source}")]
    RunAt {
        /// the run's index
        run: usize,
        /// what the run said
        source: thinning::run::RunError,
    },
    /// A run of a refinement study (`converge`) that failed in its middle.
    #[error("grid {n}: {source}")]
    GridRun {
        /// the grid's N
        n: usize,
        /// what the run said
        source: thinning::run::RunError,
    },
    /// A scene that is not valid.
    #[error(transparent)]
    Scene(#[from] thinning::scene::SceneError),
    /// A run that failed in its middle.
    #[error(transparent)]
    Run(#[from] thinning::run::RunError),
    /// A recording could not be written, read or rendered.
    #[error(transparent)]
    Record(#[from] thinning::record::RecordError),
    /// The signal handlers could not be installed.
    #[error("cannot handle SIGINT, SIGTERM and SIGHUP: {0}")]
    Signal(std::io::Error),
    /// A result could not be encoded as JSON.
    #[error("cannot encode JSON: {0}")]
    Json(#[from] serde_json::Error),
    /// The worker threads could not be started.
    #[error("cannot start the worker threads: {0}")]
    Threads(#[from] rayon::ThreadPoolBuildError),
    /// A benchmark could not be run.
    #[error(transparent)]
    Bench(#[from] thinning::study::fft_timing::BenchError),
    /// An output directory that cannot be created or written into (checked before long runs).
    #[error("output '{}' cannot be written: {source}", path.display())]
    OutputDir {
        /// the directory or file
        path: PathBuf,
        /// why
        source: std::io::Error,
    },
    /// An output that exists, without `--overwrite`.
    #[error("{by} '{}' exists: pass --overwrite to replace it", path.display())]
    Exists {
        /// the flag or scene key
        by: String,
        /// the path
        path: PathBuf,
    },
    /// Two outputs of one command that are the same file.
    #[error("{first} '{}' and {second} '{}' are the same file: give each output its own path", path.display(), other.display())]
    SameOutput {
        /// the flag or scene key of the first
        first: String,
        /// the flag or scene key of the second
        second: String,
        /// the first's path
        path: PathBuf,
        /// the second's path (another spelling of the same file)
        other: PathBuf,
    },
    /// An output that is a file the command reads.
    #[error("{output} '{}' is {input} '{}' this command reads: write to another file", path.display(), input_path.display())]
    OverwritesInput {
        /// the flag or scene key of the output
        output: String,
        /// its path
        path: PathBuf,
        /// what the input is (`the recording`, `the scene`)
        input: String,
        /// the input's path
        input_path: PathBuf,
    },
    /// An output that cannot be written, found before the command starts its work.
    #[error("{by} '{}' cannot be written: {source}", path.display())]
    Unwritable {
        /// the flag or scene key
        by: String,
        /// the path
        path: PathBuf,
        /// why
        source: std::io::Error,
    },
    /// A data file for `fit` that cannot be used, or a fit of it that cannot be made (the data
    /// do not determine it) or did not converge.
    #[error(transparent)]
    FitData(#[from] FitDataError),
    /// A work-precision ladder that could not be run.
    #[error(transparent)]
    Precision(#[from] thinning::study::precision::PrecisionError),
    /// Several failures of one command (a recording and a summary that could not be written),
    /// each reported on its own line ([`CliError::each`]); never empty.
    #[error("{}", .0.iter().map(ToString::to_string).collect::<Vec<_>>().join("; "))]
    All(Vec<CliError>),
}

impl From<SweepRunError> for CliError {
    /// The error of a sweep run into its directory, as the command's own.
    fn from(e: SweepRunError) -> Self {
        match e {
            SweepRunError::ReadSweep { path, source } => CliError::ReadSweep { path, source },
            SweepRunError::OutputDir { path, source } => CliError::OutputDir { path, source },
            e @ SweepRunError::OtherSweep { .. } => CliError::Usage(e.to_string()),
            SweepRunError::Write { path, source } => CliError::Write { path, source },
            SweepRunError::Json(e) => CliError::Json(e),
            SweepRunError::RunAt { run, source } => CliError::RunAt { run, source },
            SweepRunError::Sweep(e) => CliError::Sweep(e),
            SweepRunError::Dir(e) => CliError::SweepDir(e),
        }
    }
}

impl CliError {
    /// A model error with the flags that led to it.
    pub(crate) fn model_at(at: impl Into<String>, source: ModelError) -> Self {
        CliError::ModelAt { at: at.into(), source }
    }

    /// A linear-theory report's error, the model's naming the flags `at` that led there.
    pub(crate) fn linear_at(at: impl Into<String>, source: LinearError) -> Self {
        match source {
            LinearError::Model(e) | LinearError::LongWave(e) => CliError::model_at(at, e),
            LinearError::Unit(e) => e.into(),
        }
    }

    /// `errors` as one error: the only one, or [`CliError::All`]. `errors` must not be empty.
    pub(crate) fn all(mut errors: Vec<CliError>) -> Self {
        assert!(!errors.is_empty(), "CliError::all of no errors");
        if errors.len() == 1 {
            errors.remove(0)
        } else {
            CliError::All(errors)
        }
    }

    /// The failures to report, one a line: those of [`CliError::All`], else this one.
    pub(crate) fn each(&self) -> Vec<&CliError> {
        match self {
            CliError::All(errors) => errors.iter().flat_map(CliError::each).collect(),
            e => vec![e],
        }
    }

    /// Standard output was closed by its reader (`thinning ... | head`): the reader has what it
    /// wanted, so this is no failure (as in ripgrep).
    pub(crate) fn is_broken_pipe(&self) -> bool {
        matches!(self, CliError::Stdout(e) if e.kind() == std::io::ErrorKind::BrokenPipe)
    }

    /// 1 for runtime failures (files, no root found), 2 for bad input; of several, the largest.
    pub(crate) fn exit_code(&self) -> u8 {
        match self {
            CliError::All(errors) => errors.iter().map(CliError::exit_code).max().unwrap_or(1),
            CliError::Model(ModelError::NoRoot { .. })
            | CliError::ModelAt {
                source: ModelError::NoRoot { .. },
                ..
            } => 1,
            CliError::FitData(FitDataError::Fit { source, .. }) if source.is_runtime() => 1,
            CliError::Model(_)
            | CliError::ModelAt { .. }
            | CliError::FitData(_)
            | CliError::Usage(_)
            | CliError::Unit(_)
            | CliError::ReadScene { .. }
            | CliError::ReadSweep { .. }
            | CliError::Scene(_)
            | CliError::Sweep(_)
            | CliError::PhaseMap(_)
            | CliError::Results(
                thinning::report::results::ResultsError::Missing { .. }
                | thinning::report::results::ResultsError::Malformed { .. },
            )
            | CliError::SweepDir(
                thinning::report::sweep_dir::SweepDirError::NotARun { .. }
                | thinning::report::sweep_dir::SweepDirError::OtherRun { .. },
            )
            | CliError::OutputDir { .. }
            | CliError::Exists { .. }
            | CliError::SameOutput { .. }
            | CliError::OverwritesInput { .. }
            | CliError::Unwritable { .. }
            | CliError::Precision(thinning::study::precision::PrecisionError::ReferenceIncomplete { .. })
            | CliError::Record(
                RecordError::Exists { .. }
                | RecordError::Open { .. }
                | RecordError::NotAFile { .. }
                | RecordError::NotMcap { .. }
                | RecordError::Missing { .. }
                | RecordError::TimeRange { .. }
                | RecordError::FrameTooLarge { .. }
                | RecordError::NotThinning { .. }
                | RecordError::Range(_),
            ) => 2,
            CliError::Write { .. }
            | CliError::Stdout(_)
            | CliError::Plot(_)
            | CliError::Json(_)
            | CliError::Threads(_)
            | CliError::Run(_)
            | CliError::RunAt { .. }
            | CliError::GridRun { .. }
            | CliError::SweepDir(
                thinning::report::sweep_dir::SweepDirError::Read { .. }
                | thinning::report::sweep_dir::SweepDirError::Lock { .. },
            )
            | CliError::Results(thinning::report::results::ResultsError::Read { .. })
            | CliError::Precision(thinning::study::precision::PrecisionError::Run(_))
            | CliError::Record(_)
            | CliError::Signal(_) => 1,
            CliError::Bench(e) => match e {
                thinning::study::fft_timing::BenchError::Empty { .. } => 2,
                thinning::study::fft_timing::BenchError::Pool { .. } => 1,
            },
        }
    }
}
