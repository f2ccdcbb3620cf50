//! `thinning curve`: the data and plots behind Fig. 4, Fig. 5 and the supplementary figure, as CSV
//! (to a file, or stdout with `--out -`), JSON (`--json`, the [`Figure`] itself) and PNG/SVG.

use std::io::{BufWriter, Write};

use clap::{Args, Subcommand};
use thinning::io::csv::write_figure;
use thinning::io::plot::render;
use thinning::model::Material;
use thinning::paper::figures::{
    creasing_uniaxial, creasing_uniaxial_warnings, pullin_deadload, pullin_fixed_lambda1, CurveKind, Figure, MarkerKind,
};

use super::error::CliError;
use super::parse::{csv_target, list, material_set, plot_target, CsvTarget, List, MaterialSet, PlotTarget};
use super::paths::{self, Named, Overwrite};
use super::scale::ScaleArgs;

/// Where the curve goes, and how finely it is sampled.
#[derive(Debug, Args)]
pub(crate) struct CurveOutput {
    /// CSV file to write (long format: curve,param,lambda,e); `-` writes it to stdout
    #[arg(long, value_name = "FILE.csv", value_parser = csv_target, required_unless_present = "json")]
    out: Option<CsvTarget>,
    /// Print the curves' points and markers as JSON on stdout (with or without --out FILE.csv)
    #[arg(long)]
    json: bool,
    /// Also plot to this file (.png or .svg).
    #[arg(long, value_name = "FILE.png|FILE.svg", value_parser = plot_target)]
    plot: Option<PlotTarget>,
    /// Samples per curve.
    #[arg(long, value_name = "N", default_value_t = 1000, value_parser = clap::value_parser!(u32).range(2..=1_000_000))]
    points: u32,
    #[command(flatten)]
    overwrite: Overwrite,
}

/// Which figure.
#[derive(Debug, Subcommand)]
pub(crate) enum CurveCommand {
    /// Fig. 4: E_c / sqrt(2/3) of a constrained film under uniaxial pre-stretch lambda = 1..6.
    #[command(name = "creasing-uniaxial")]
    CreasingUniaxial {
        /// Material spec; one parameter may be an integer range A..B (one curve each).
        #[arg(long, value_name = "SPEC", default_value = "arruda-boyce:n=2..7", value_parser = material_set)]
        material: MaterialSet,
        #[command(flatten)]
        output: CurveOutput,
    },
    /// Fig. 5: equibiaxial branches E0 under dead loads, the E_c curve, crossings, Hessian peaks.
    #[command(name = "pullin-deadload")]
    PullinDeadload {
        /// Material spec.
        #[arg(long, value_name = "SPEC", default_value = "wlc-gent:b=-5,jm=65")]
        material: Material,
        /// Dead loads s (nominal stress over mu), one branch each.
        #[arg(long, value_name = "S,...", default_value = "0.5,1,2,3", value_parser = list, allow_hyphen_values = true)]
        dead_load: List,
        #[command(flatten)]
        scale: ScaleArgs,
        #[command(flatten)]
        output: CurveOutput,
    },
    /// Supplementary figure: E0(lambda2) and E_c(lambda2) at fixed lambda1, and their crossings.
    #[command(name = "pullin-fixed-lambda1")]
    PullinFixedLambda1 {
        /// Material spec.
        #[arg(long, value_name = "SPEC", default_value = "neo-hookean")]
        material: Material,
        /// Fixed stretches lambda1, one branch each.
        #[arg(long, value_name = "L1,...", default_value = "1.5,2,3", value_parser = list, allow_hyphen_values = true)]
        lambda1: List,
        /// Traction s2 along X2 (over mu).
        #[arg(long, value_name = "S2", default_value_t = 0.0, allow_hyphen_values = true)]
        traction: f64,
        #[command(flatten)]
        scale: ScaleArgs,
        #[command(flatten)]
        output: CurveOutput,
    },
}

/// Run `thinning curve ...`: compute the figure, write its CSV (to a file or stdout) and its
/// JSON where asked, plot it if asked, summarise. Whenever stdout carries the CSV or the JSON, the
/// summary goes to stderr, so that stdout holds the data and nothing else.
pub(crate) fn run(which: &CurveCommand, out: &mut dyn Write) -> Result<(), CliError> {
    let (figure, output) = figure(which)?;
    if let CurveCommand::CreasingUniaxial { material, .. } = which {
        for w in creasing_uniaxial_warnings(&material.0) {
            // stderr is the last resort for messages: if even it fails, there is nowhere to say so
            let _ = writeln!(std::io::stderr(), "warning: {w}");
        }
    }
    let csv_on_stdout = output.out == Some(CsvTarget::Stdout);
    if csv_on_stdout && output.json {
        return Err(CliError::Usage(
            "--out - and --json would both write to stdout: give --out a file".to_string(),
        ));
    }
    let files: Vec<Named<'_>> = [
        match &output.out {
            Some(CsvTarget::File(csv)) => Some(Named::new("--out", csv)),
            _ => None,
        },
        output.plot.as_ref().map(|plot| Named::new("--plot", &plot.path)),
    ]
    .into_iter()
    .flatten()
    .collect();
    paths::check_outputs(&files, &[], output.overwrite)?;
    let mut report = Vec::new();
    summarise(&figure, &mut report)?;
    match &output.out {
        Some(CsvTarget::Stdout) => {
            let rows = write_figure(&figure, BufWriter::new(&mut *out))?;
            writeln!(report, "wrote {rows} rows to stdout")?;
        }
        Some(CsvTarget::File(path)) => {
            let rows = paths::write_csv(path, |csv| write_figure(&figure, csv))?;
            writeln!(report, "wrote {rows} rows to {}", path.display())?;
        }
        None => {}
    }
    if output.json {
        writeln!(out, "{}", serde_json::to_string_pretty(&figure)?)?;
    }
    if let Some(target) = &output.plot {
        render(&figure, &target.path, target.format)?;
        writeln!(report, "wrote plot {}", target.path.display())?;
    }
    if csv_on_stdout || output.json {
        // stderr is the last resort for messages: if even it fails, there is nowhere to say so
        let _ = std::io::stderr().write_all(&report);
    } else {
        out.write_all(&report)?;
    }
    Ok(())
}

/// The figure asked for, and where it goes.
fn figure(which: &CurveCommand) -> Result<(Figure, &CurveOutput), CliError> {
    Ok(match which {
        CurveCommand::CreasingUniaxial { material, output } => {
            (creasing_uniaxial(&material.0, output.points as usize)?, output)
        }
        CurveCommand::PullinDeadload {
            material,
            dead_load,
            scale,
            output,
        } => (
            pullin_deadload(*material, &dead_load.0, output.points as usize, scale.units()?)?,
            output,
        ),
        CurveCommand::PullinFixedLambda1 {
            material,
            lambda1,
            traction,
            scale,
            output,
        } => (
            pullin_fixed_lambda1(*material, &lambda1.0, *traction, output.points as usize, scale.units()?)?,
            output,
        ),
    })
}

/// One line per marker, or per curve's minimum where a figure has no markers; fields in kV
/// and branches by their loads in kPa where the figure is in physical units.
fn summarise(figure: &Figure, out: &mut dyn Write) -> Result<(), CliError> {
    writeln!(out, "{}", figure.title)?;
    let x = figure.x_name;
    let (v, unit) = if figure.units.is_some() {
        ("V", " kV")
    } else {
        ("E", "")
    };
    if figure.markers.is_empty() {
        for c in &figure.curves {
            let quantity = match c.kind {
                CurveKind::EcNormalised => "E_c/sqrt(2/3)",
                CurveKind::E0 => "E0",
                CurveKind::Ec => "E_c",
                CurveKind::Data => "data",
            };
            if let Some(&(l, e)) = c.points.iter().min_by(|a, b| a.1.total_cmp(&b.1)) {
                let branch = figure.branch_name(&c.param);
                writeln!(out, "  {branch}: lowest {quantity} = {e:.4}{unit} at {x} = {l:.3}")?;
            }
        }
    }
    for m in &figure.markers {
        let what = match m.kind {
            MarkerKind::Crossing => "crossing E0 = E_c",
            MarkerKind::Hessian => "Hessian peak of E0",
        };
        writeln!(
            out,
            "  {}: {what} at {x} = {:.6}, {v} = {:.6}{unit}",
            figure.branch_name(&m.param),
            m.lambda,
            m.e
        )?;
    }
    Ok(())
}
