//! `thinning landscape`: the energy density psi/mu = phi(lambda3) + a(lambda3) |grad lambda3|^2
//! along the unstable direction over (lambda3, |grad lambda3|), one field each (the paper's Fig. 6).

use std::io::Write;

use clap::Args;
use thinning::io::csv::write_landscape;
use thinning::io::plot::theory::render_landscape;
use thinning::number::Num;
use thinning::paper::theory::{direction_name, Landscape};
use thinning::report::linear::DEFAULT_KAPPA;

use super::error::CliError;
use super::film::FilmArgs;
use super::parse::{csv_target, list, plot_target, CsvTarget, List, PlotTarget};
use super::paths::{self, Overwrite};

/// Arguments of `thinning landscape`.
#[derive(Debug, Args)]
pub(crate) struct LandscapeArgs {
    #[command(flatten)]
    film: FilmArgs,
    /// The fields E, one panel each.
    #[arg(long, value_name = "E1,E2,...", value_parser = list, allow_hyphen_values = true)]
    e: List,
    /// CSV file to write (e,lambda3,grad,psi); `-` writes it to stdout (the summary to stderr).
    #[arg(long, value_name = "FILE.csv", value_parser = csv_target)]
    out: CsvTarget,
    /// Also plot to this file (.png or .svg): one shaded contour panel per field.
    #[arg(long, value_name = "FILE.png|FILE.svg", value_parser = plot_target)]
    plot: Option<PlotTarget>,
    /// Samples per axis.
    #[arg(long, value_name = "N", default_value_t = 81, value_parser = clap::value_parser!(u32).range(2..=2000))]
    points: u32,
    #[command(flatten)]
    overwrite: Overwrite,
}

/// Run `thinning landscape`.
pub(crate) fn run(args: &LandscapeArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let (film, at) = args.film.film(DEFAULT_KAPPA)?;
    let fields = &args.e.0;
    if let Some(e) = fields.iter().find(|e| !(e.is_finite() && **e >= 0.0)) {
        return Err(CliError::Usage(format!(
            "--e {} is not allowed: every field must be finite and >= 0",
            Num(*e)
        )));
    }
    let listed: Vec<String> = fields.iter().map(|e| Num(*e).to_string()).collect();
    let at_fields = format!("{at} --e {}", listed.join(","));
    let title = format!("Energy landscape ψ/μ = φ(λ3) + a(λ3) |∇λ3|², {at} (Fig. 6)");
    let (landscape, notes) = paths::csv_and_plot(
        &args.out,
        out,
        args.plot.as_ref(),
        args.overwrite,
        || Landscape::new(title, &film, fields, args.points as usize).map_err(|e| CliError::model_at(&at_fields, e)),
        |l, csv| write_landscape(l, csv),
        |l, t| render_landscape(l, &t.path, t.format),
    )?;
    let out = &mut *paths::summary_to(&args.out, out);
    writeln!(out, "{at}: E_c = {:.6}", landscape.e_c)?;
    let (n, g_max) = (landscape.lambda3.len(), landscape.grad[landscape.grad.len() - 1]);
    for p in &landscape.panels {
        let i = nearest(&landscape.lambda3, p.lambda3_0);
        let (flat, steep) = (p.psi[i], p.psi[p.psi.len() - n + i]);
        writeln!(
            out,
            "  E = {}: lambda3^0 = {:.6}, gradient along {}; at lambda3 = {:.6}, psi = {flat:.6} at grad = 0 and {steep:.6} at grad = {g_max:.4} ({})",
            p.e,
            p.lambda3_0,
            direction_name(p.direction),
            landscape.lambda3[i],
            if steep < flat { "falls: no minimiser" } else { "rises" }
        )?;
    }
    for n in notes {
        writeln!(out, "{n}")?;
    }
    Ok(())
}

/// The index of the sample of `axis` nearest to `x`.
fn nearest(axis: &[f64], x: f64) -> usize {
    (0..axis.len())
        .min_by(|&i, &j| (axis[i] - x).abs().total_cmp(&(axis[j] - x).abs()))
        .unwrap_or(0)
}
