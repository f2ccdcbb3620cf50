//! `thinning map`: E_c (4.1) of a constrained film and its unstable direction over a grid of
//! pre-stretches (lambda1, lambda2).

use std::io::Write;
use std::path::PathBuf;

use clap::Args;
use thinning::io::linear::{direction_name, ThresholdMap};
use thinning::io::plot::linear::render_map;
use thinning::model::{Direction, Material};

use super::error::CliError;
use super::film::FilmKind;
use super::parse::{plot_target, span, PlotTarget, Span};
use super::paths;

/// Arguments of `thinning map`.
#[derive(Debug, Args)]
pub struct MapArgs {
    /// Film: constrained (the map of creasing thresholds over the pre-stretches).
    #[arg(long, value_enum)]
    film: FilmKind,
    /// Material: neo-hookean, arruda-boyce:n=N, gent:jm=JM or wlc-gent:b=B,jm=JM.
    #[arg(long, value_name = "SPEC", default_value = "neo-hookean")]
    material: Material,
    /// Range of the pre-stretch lambda1.
    #[arg(long, value_name = "A..B", value_parser = span)]
    lambda1: Span,
    /// Range of the pre-stretch lambda2.
    #[arg(long, value_name = "C..D", value_parser = span)]
    lambda2: Span,
    /// Samples per axis.
    #[arg(long, value_name = "N", default_value_t = 41, value_parser = clap::value_parser!(u32).range(2..=1000))]
    points: u32,
    /// Bulk modulus over mu (omit for the incompressible formula (4.1)).
    #[arg(long, value_name = "K", allow_hyphen_values = true)]
    kappa: Option<f64>,
    /// CSV file to write (lambda1,lambda2,e_c,direction).
    #[arg(long, value_name = "FILE.csv")]
    out: PathBuf,
    /// Also plot to this file (.png or .svg): the E_c heatmap with the regions of stripes and spots.
    #[arg(long, value_name = "FILE.png|FILE.svg", value_parser = plot_target)]
    plot: Option<PlotTarget>,
}

/// Run `thinning map`.
pub fn run(args: &MapArgs, out: &mut dyn Write) -> Result<(), CliError> {
    if args.film != FilmKind::Constrained {
        return Err(CliError::Usage(
            "thinning map takes --film constrained (an unconstrained film's threshold is one number per load: see thinning threshold and thinning curve)".to_string(),
        ));
    }
    let (Span(a, b), Span(c, d)) = (args.lambda1, args.lambda2);
    let at = format!("--material {} --lambda1 {a}..{b} --lambda2 {c}..{d}", args.material);
    let (map, notes) = paths::csv_and_plot(
        &args.out,
        args.plot.as_ref(),
        || {
            ThresholdMap::constrained(&args.material, (a, b), (c, d), args.points as usize, args.kappa)
                .map_err(|e| CliError::model_at(&at, e))
        },
        |m, csv| m.write_csv(csv),
        |m, t| render_map(m, &t.path, t.format),
    )?;
    writeln!(out, "{}", map.title)?;
    let (lo, hi) = map.points.iter().fold((&map.points[0], &map.points[0]), |(lo, hi), p| {
        (if p.e_c < lo.e_c { p } else { lo }, if p.e_c > hi.e_c { p } else { hi })
    });
    for (what, p) in [("lowest", lo), ("highest", hi)] {
        writeln!(
            out,
            "  {what} E_c = {:.6} at lambda1 = {}, lambda2 = {} (direction {})",
            p.e_c,
            p.lambda1,
            p.lambda2,
            direction_name(p.direction)
        )?;
    }
    for d in [Direction::X2, Direction::X1, Direction::Both] {
        let count = map.points.iter().filter(|p| p.direction == d).count();
        writeln!(out, "  direction {}: {count} points", direction_name(d))?;
    }
    for n in notes {
        writeln!(out, "{n}")?;
    }
    Ok(())
}
