//! `thinning precursor`: the linear theory of one homogeneous state (docs/model.md 5.2): the
//! neutral and fastest wavenumbers, the precursor's shape and the SM's closed form beside them.

use std::f64::consts::TAU;
use std::io::Write;
use std::path::PathBuf;

use clap::Args;
use thinning::io::csv::write_dispersion;
use thinning::io::plot::theory::render_precursor;
use thinning::model::long_wave::CONSTRAINED_FIELD_CAP;
use thinning::number::Num;
use thinning::paper::theory::{direction_name, PrecursorFigure};
use thinning::report::linear::{precursor_report, LinearError, PrecursorReport, DEFAULT_KAPPA};

use super::error::CliError;
use super::film::FilmArgs;
use super::parse::{plot_target, PlotTarget};
use super::paths::{self, Named, Overwrite};

/// Arguments of `thinning precursor`.
#[derive(Debug, Args)]
pub(crate) struct PrecursorArgs {
    #[command(flatten)]
    film: FilmArgs,
    /// The field E (dimensionless, E = sqrt(eps/mu) V/h) of the homogeneous state.
    #[arg(long, value_name = "E", allow_hyphen_values = true)]
    e: f64,
    /// Regularisation beta >= 0 of (3.1): with beta > 0 also the fastest-growing mode.
    #[arg(long, value_name = "B", allow_hyphen_values = true)]
    beta: Option<f64>,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
    /// Plot the precursor field beside sigma(k) to this file (.png or .svg).
    #[arg(long, value_name = "FILE.png|FILE.svg", value_parser = plot_target)]
    plot: Option<PlotTarget>,
    /// Write sigma(k) along the unstable direction as CSV (k,sigma) to this file.
    #[arg(long, value_name = "FILE.csv")]
    out: Option<PathBuf>,
    /// Samples of sigma(k) in --out.
    #[arg(long, value_name = "N", default_value_t = 400, value_parser = clap::value_parser!(u32).range(2..=1_000_000))]
    points: u32,
    #[command(flatten)]
    overwrite: Overwrite,
}

/// Run `thinning precursor`.
pub(crate) fn run(args: &PrecursorArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let beta = args.beta.unwrap_or(0.0);
    if !(beta.is_finite() && beta >= 0.0) {
        return Err(CliError::Usage(format!(
            "--beta {} is not allowed: beta must be finite and >= 0",
            Num(beta)
        )));
    }
    if !args.e.is_finite() || args.e < 0.0 {
        return Err(CliError::Usage(format!(
            "--e {} is not allowed: the field must be finite and >= 0",
            Num(args.e)
        )));
    }
    let (film, at) = args.film.film(DEFAULT_KAPPA)?;
    let files: Vec<Named<'_>> = [
        args.out.as_deref().map(|p| Named::new("--out", p)),
        args.plot.as_ref().map(|p| Named::new("--plot", &p.path)),
    ]
    .into_iter()
    .flatten()
    .collect();
    paths::check_outputs(&files, &[], args.overwrite)?;
    let report = precursor_report(&film, args.e, args.beta).map_err(|e| match e {
        LinearError::LongWave(e) => CliError::model_at(format!("{at} --beta {}", Num(beta)), e),
        e => CliError::linear_at(format!("{at} --e {}", Num(args.e)), e),
    })?;
    let precursor = report.precursor;
    let figure = PrecursorFigure {
        title: format!("Failure precursor, {} film, {at}, E = {}", report.film, Num(args.e)),
        precursor,
        beta,
    };
    let mut notes = Vec::new();
    if let Some(path) = &args.out {
        let rows = paths::write_csv(path, |csv| {
            write_dispersion(&figure.dispersion(args.points as usize), csv)
        })?;
        writeln!(notes, "wrote {rows} rows to {}", path.display())?;
    }
    if let Some(target) = &args.plot {
        render_precursor(&figure, &target.path, target.format)?;
        writeln!(notes, "wrote plot {}", target.path.display())?;
    }
    if args.json {
        writeln!(out, "{}", serde_json::to_string_pretty(&report)?)?;
        // stderr is the last resort for messages: if even it fails, there is nowhere to say so
        let _ = std::io::stderr().write_all(&notes);
        return Ok(());
    }
    describe(&report, &at, out)?;
    out.write_all(&notes)?;
    Ok(())
}

fn describe(r: &PrecursorReport, at: &str, out: &mut dyn Write) -> Result<(), CliError> {
    let p = &r.precursor;
    let opt = |v: Option<f64>| v.map_or("none".to_string(), |v| format!("{v:.6}"));
    writeln!(out, "{} film, {at}, beta = {}", r.film, r.beta)?;
    let threshold = match p.e_c {
        Some(e_c) => format!("E_c = {e_c:.6}, E/E_c = {:.4}", p.e / e_c),
        None => "no E_c found".to_string(),
    };
    writeln!(out, "E = {} ({threshold}): lambda3 = {:.6}", p.e, p.lambda3)?;
    writeln!(
        out,
        "phi'' = {:.6}, a1 = {:.6e}, a2 = {:.6e}; unstable direction {}",
        p.phi2,
        p.a1,
        p.a2,
        direction_name(p.direction)
    )?;
    match (p.neutral_wavenumber, p.neutral_wavelength, p.shape) {
        (Some(k), Some(l), Some(shape)) => writeln!(
            out,
            "neutral wavenumber k_n = {k:.6} (wavelength {l:.6} thicknesses), shape {}",
            serde_json::to_value(shape)?.as_str().unwrap_or_default()
        )?,
        _ => writeln!(
            out,
            "no gradient coefficient is negative here: every mode decays, no precursor"
        )?,
    }
    if let Some(f) = p.fastest {
        let decays = match f.fastest_growth_rate {
            Some(rate) if rate < 0.0 => " (negative: beta stabilises every mode, no precursor grows)",
            _ => "",
        };
        writeln!(
            out,
            "fastest mode (beta = {}): k_f = {}, growth rate {}{decays}",
            r.beta,
            opt(f.fastest_wavenumber),
            opt(f.fastest_growth_rate)
        )?;
    }
    writeln!(out, "paper's omega (SM closed form): {}", opt(p.paper_omega))?;
    describe_long_wave(r, out)
}

/// The long-wave onset in a line, and a line when the precursor itself is shorter than 2 pi
/// thicknesses (its fastest wavelength for beta > 0, its neutral one for beta = 0).
fn describe_long_wave(r: &PrecursorReport, out: &mut dyn Write) -> Result<(), CliError> {
    let p = &r.precursor;
    let range = "long-wave range (k h <= 1, wavelengths of 2 pi thicknesses and more)";
    match r.long_wave_onset {
        Some(e) => writeln!(out, "{range}: a mode in it first grows at E = {e:.6}")?,
        None if r.film == "constrained" => writeln!(
            out,
            "{range}: no mode in it grows at any E up to {}",
            Num(CONSTRAINED_FIELD_CAP)
        )?,
        None => writeln!(out, "{range}: no mode in it grows on the homogeneous branch")?,
    }
    let (what, wavelength) = if r.beta > 0.0 {
        ("fastest", p.linearisation().fastest_wavelength(r.beta))
    } else {
        ("neutral", p.neutral_wavelength)
    };
    if let Some(l) = wavelength.filter(|&l| l < TAU) {
        writeln!(
            out,
            "outside the long-wave range: the {what} wavelength {l:.6} is below 2 pi thicknesses, where the \
             thin-film energy no longer stands for the 3-D film"
        )?;
    }
    Ok(())
}
