//! `thinning map`: E_c (4.1) of a constrained film and its unstable direction over a grid of
//! pre-stretches (lambda1, lambda2); for an unconstrained equibiaxial film, the failure field and
//! mechanism ([`thinning::model::UnconstrainedOnset`]) over (dead load, material parameter).

use std::io::Write;

use clap::Args;
use thinning::io::csv::{write_failure_map, write_threshold_map};
use thinning::io::plot::theory::{render_failure_map, render_map};
use thinning::model::material::syntaxes;
use thinning::model::{Direction, Material, Mechanism};
use thinning::number::Num;
use thinning::paper::theory::{direction_name, FailureMap, ThresholdMap};
use thinning::paper::units::field_in;

use super::error::CliError;
use super::film::{refuse, ClosureKind, FilmKind};
use super::parse::{csv_target, material_family, plot_target, span, CsvTarget, PlotTarget, Span};
use super::paths::{self, Overwrite};
use super::scale::ScaleArgs;

/// Arguments of `thinning map`.
#[derive(Debug, Args)]
pub(crate) struct MapArgs {
    /// Film: constrained (E_c over the pre-stretches) or unconstrained (failure over dead load and material).
    #[arg(long, value_enum)]
    film: FilmKind,
    #[arg(long, value_name = "SPEC", default_value = "neo-hookean",
          help = format!("Material: {}; unconstrained: one parameter a range, e.g. gent:jm=20..200", syntaxes(" or ")))]
    material: String,
    /// Range of the pre-stretch lambda1 (constrained).
    #[arg(long, value_name = "A..B", value_parser = span, allow_hyphen_values = true, required_if_eq("film", "constrained"))]
    lambda1: Option<Span>,
    /// Range of the pre-stretch lambda2 (constrained).
    #[arg(long, value_name = "C..D", value_parser = span, allow_hyphen_values = true, required_if_eq("film", "constrained"))]
    lambda2: Option<Span>,
    /// In-plane closure of an unconstrained film (equibiaxial only).
    #[arg(long, value_enum)]
    closure: Option<ClosureKind>,
    /// Range of the equibiaxial dead load s (unconstrained).
    #[arg(long, value_name = "A..B", value_parser = span, allow_hyphen_values = true,
          required_if_eq("film", "unconstrained"))]
    dead_load: Option<Span>,
    /// Samples per axis.
    #[arg(long, value_name = "N", default_value_t = 41, value_parser = clap::value_parser!(u32).range(2..=1000))]
    points: u32,
    /// Bulk modulus over mu of a constrained film (omit for the incompressible formula (4.1)).
    #[arg(long, value_name = "K", allow_hyphen_values = true)]
    kappa: Option<f64>,
    /// CSV file to write (lambda1,lambda2,e_c,direction); `-` writes it to stdout (the summary to stderr).
    #[arg(long, value_name = "FILE.csv", value_parser = csv_target)]
    out: CsvTarget,
    /// Also plot to this file (.png or .svg): the E_c heatmap with the regions of stripes and spots.
    #[arg(long, value_name = "FILE.png|FILE.svg", value_parser = plot_target)]
    plot: Option<PlotTarget>,
    #[command(flatten)]
    scale: ScaleArgs,
    #[command(flatten)]
    overwrite: Overwrite,
}

/// Run `thinning map`.
pub(crate) fn run(args: &MapArgs, out: &mut dyn Write) -> Result<(), CliError> {
    match args.film {
        FilmKind::Constrained => constrained(args, out),
        FilmKind::Unconstrained => unconstrained(args, out),
    }
}

fn constrained(args: &MapArgs, out: &mut dyn Write) -> Result<(), CliError> {
    refuse("--closure", args.closure.is_some(), "--film constrained")?;
    refuse("--dead-load", args.dead_load.is_some(), "--film constrained")?;
    let material: Material = args
        .material
        .parse()
        .map_err(|e| CliError::Usage(format!("--material: {e}")))?;
    let (Some(Span(a, b)), Some(Span(c, d))) = (args.lambda1, args.lambda2) else {
        return Err(CliError::Usage(
            "--film constrained needs --lambda1 A..B and --lambda2 C..D".to_string(),
        ));
    };
    let at = format!(
        "--material {material} --lambda1 {}..{} --lambda2 {}..{}",
        Num(a),
        Num(b),
        Num(c),
        Num(d)
    );
    let units = args.scale.units()?;
    let (map, notes) = paths::csv_and_plot(
        &args.out,
        out,
        args.plot.as_ref(),
        args.overwrite,
        || {
            ThresholdMap::constrained(&material, (a, b), (c, d), args.points as usize, args.kappa)
                .map(|m| m.in_units(units))
                .map_err(|e| CliError::model_at(&at, e))
        },
        |m, csv| write_threshold_map(m, csv),
        |m, t| render_map(m, &t.path, t.format),
    )?;
    let out = &mut *paths::summary_to(&args.out, out);
    writeln!(out, "{}", map.title)?;
    let (lo, hi) = map.points.iter().fold((&map.points[0], &map.points[0]), |(lo, hi), p| {
        (if p.e_c < lo.e_c { p } else { lo }, if p.e_c > hi.e_c { p } else { hi })
    });
    let (v, unit) = if units.is_some() { ("V_c", " kV") } else { ("E_c", "") };
    for (what, p) in [("lowest", lo), ("highest", hi)] {
        writeln!(
            out,
            "  {what} {v} = {:.6}{unit} at lambda1 = {}, lambda2 = {} (direction {})",
            field_in(units, p.e_c),
            Num(p.lambda1),
            Num(p.lambda2),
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

fn unconstrained(args: &MapArgs, out: &mut dyn Write) -> Result<(), CliError> {
    const CONTEXT: &str = "--film unconstrained";
    refuse("--lambda1", args.lambda1.is_some(), CONTEXT)?;
    refuse("--lambda2", args.lambda2.is_some(), CONTEXT)?;
    refuse(
        "--kappa",
        args.kappa.is_some(),
        "--film unconstrained (it is incompressible)",
    )?;
    if args.closure == Some(ClosureKind::FixedLambda1) {
        return Err(CliError::Usage(
            "thinning map maps the equibiaxial closure only (--closure equibiaxial)".to_string(),
        ));
    }
    let family = material_family(&args.material).map_err(|e| {
        CliError::Usage(format!(
            "--material {}: {e}; an unconstrained map needs one parameter as a range, e.g. gent:jm=20..200",
            args.material
        ))
    })?;
    let Some(Span(s0, s1)) = args.dead_load else {
        return Err(CliError::Usage(
            "--film unconstrained needs --dead-load A..B".to_string(),
        ));
    };
    let at = format!("--material {} --dead-load {}..{}", args.material, Num(s0), Num(s1));
    let title = format!("Failure of an unconstrained equibiaxial film, {}", args.material);
    let units = args.scale.units()?;
    let (map, notes) = paths::csv_and_plot(
        &args.out,
        out,
        args.plot.as_ref(),
        args.overwrite,
        || {
            FailureMap::equibiaxial(
                title,
                family.parameter.clone(),
                |v| family.at(v),
                (s0, s1),
                (family.range.0, family.range.1),
                args.points as usize,
            )
            .map(|m| m.in_units(units))
            .map_err(|e| CliError::model_at(&at, e))
        },
        |m, csv| write_failure_map(m, csv),
        |m, t| render_failure_map(m, &t.path, t.format),
    )?;
    let out = &mut *paths::summary_to(&args.out, out);
    writeln!(out, "{}", map.title)?;
    let count = |m: Mechanism| {
        map.points
            .iter()
            .filter(|p| p.onset.is_some_and(|o| o.mechanism == m))
            .count()
    };
    writeln!(
        out,
        "  catastrophic thinning first: {} points; snap-through first: {} points; no onset: {} points",
        count(Mechanism::CatastrophicThinning),
        count(Mechanism::SnapThrough),
        map.points.iter().filter(|p| p.onset.is_none()).count()
    )?;
    for n in notes {
        writeln!(out, "{n}")?;
    }
    Ok(())
}
