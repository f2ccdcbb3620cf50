//! `thinning fit FAMILY --data FILE.csv --closure equibiaxial|fixed-lambda1`: calibrate a material
//! to measured homogeneous loading branches (several loads at once); text or `--json`, and with
//! `--plot` the data beside the fitted branches.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::PathBuf;

use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
use clap::Args;
use serde::Serialize;
use thinning::io::plot::render;
use thinning::io::units::{parse_length, VoltageScale};
use thinning::model::Mechanism;
use thinning::number::Num;
use thinning::report::fit_data::read_table;
use thinning::report::fit_figure::fitted_branches;
use thinning::study::fit::{fit, Data, Failure, Family, Fit, Loading, Units};

use super::error::CliError;
use super::film::ClosureKind;
use super::parse::{plot_target, PlotTarget};
use super::paths::{self, Named, Overwrite};

/// Samples per fitted branch in the plot.
const PLOT_POINTS: usize = 600;

/// The families that can be fitted, as the command line names them, each with its parameters.
fn family_parser() -> impl TypedValueParser<Value = Family> {
    let names = Family::all().map(|f| PossibleValue::new(f.name()).help(f.help()));
    PossibleValuesParser::new(names).map(|name| Family::named(&name).expect("a listed family"))
}

/// The help of FAMILY: `The material family to fit: gent (jm), ...`.
fn family_help() -> String {
    let families: Vec<String> = Family::all()
        .map(|f| {
            let names: Vec<&str> = f.parameters().iter().map(|p| p.name).collect();
            format!("{} ({})", f.name(), names.join(", "))
        })
        .collect();
    format!("The material family to fit: {}", families.join(", "))
}

/// Arguments of `thinning fit`.
#[derive(Debug, Args)]
pub(crate) struct FitArgs {
    #[arg(value_parser = family_parser(), help = family_help())]
    family: Family,
    /// The measured points (CSV): dead_load,lambda,e (equibiaxial) or traction,lambda2,e
    /// (fixed-lambda1), dimensionless; or physical: lambda (lambda2),voltage_kv and optionally
    /// dead_load_kpa (traction_kpa), with --eps-r and --thickness, fitting mu too.
    #[arg(long, value_name = "FILE.csv")]
    data: PathBuf,
    /// How the in-plane stretches followed the loading stretch.
    #[arg(long, value_enum)]
    closure: ClosureKind,
    /// The fixed in-plane stretch of the fixed-lambda1 closure.
    #[arg(
        long,
        value_name = "L1",
        allow_hyphen_values = true,
        required_if_eq("closure", "fixed-lambda1")
    )]
    lambda1: Option<f64>,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
    /// Plot the data, the fitted branches, the E_c curve and the predicted failures (.png or .svg).
    #[arg(long, value_name = "FILE.png|FILE.svg", value_parser = plot_target)]
    plot: Option<PlotTarget>,
    /// Relative permittivity of the elastomer (physical data), e.g. 4.7.
    #[arg(long = "eps-r", value_name = "EPS_R", allow_hyphen_values = true)]
    eps_r: Option<f64>,
    /// Undeformed thickness with unit (physical data), e.g. 0.5mm.
    #[arg(long, value_name = "H", value_parser = parse_length, allow_hyphen_values = true)]
    thickness: Option<f64>,
    #[command(flatten)]
    overwrite: Overwrite,
}

/// One parameter in the JSON report.
#[derive(Serialize)]
struct ParameterReport {
    value: f64,
    stderr: f64,
}

/// One predicted failure in the JSON report.
#[derive(Serialize)]
struct FailureReport {
    #[serde(flatten)]
    failure: Failure,
    #[serde(skip_serializing_if = "Option::is_none")]
    voltage_kv: Option<f64>,
}

/// The JSON report: `material` reads back as `--material`, and `mu` (physical data only) as a
/// scene's `[units] mu`, e.g. `"40.04 kPa"`; the parameters' mu is in kPa too.
#[derive(Serialize)]
struct Report {
    family: &'static str,
    closure: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    lambda1: Option<f64>,
    material: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    mu: Option<String>,
    parameters: BTreeMap<&'static str, ParameterReport>,
    rms_residual: f64,
    residual_unit: &'static str,
    points: usize,
    iterations: usize,
    failures: Vec<FailureReport>,
}

/// Run `thinning fit`.
pub(crate) fn run(args: &FitArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let loading = match (args.closure, args.lambda1) {
        (ClosureKind::Equibiaxial, Some(_)) => {
            return Err(CliError::Usage(
                "--lambda1 does not apply to --closure equibiaxial".to_string(),
            ))
        }
        (ClosureKind::Equibiaxial, None) => Loading::Equibiaxial,
        (ClosureKind::FixedLambda1, Some(lambda1)) => Loading::FixedLambda1 { lambda1 },
        (ClosureKind::FixedLambda1, None) => {
            return Err(CliError::Usage("--closure fixed-lambda1 needs --lambda1".to_string()))
        }
    };
    if let Some(plot) = &args.plot {
        let plot = [Named::new("--plot", &plot.path)];
        paths::check_outputs(&plot, &[Named::new("the data", &args.data)], args.overwrite)?;
    }
    let table = read_table(&args.data, loading)?;
    let units = units(args, table.physical)?;
    let data = table.to_data(units)?;
    let fitted = fit(args.family, &data).map_err(|e| table.located(e))?;
    let failures = fitted.failures(&data).map_err(|e| table.located(e))?;
    let report = report(args, &fitted, &data, &failures);
    if args.json {
        writeln!(out, "{}", serde_json::to_string_pretty(&report)?)?;
    } else {
        describe(&report, &fitted, &data, out)?;
    }
    if let Some(target) = &args.plot {
        let figure = fitted_branches(&fitted, &data, PLOT_POINTS)?;
        render(&figure, &target.path, target.format)?;
        if !args.json {
            writeln!(out, "wrote plot {}", target.path.display())?;
        }
    }
    Ok(())
}

/// The units of the data: physical data (voltage_kv) need --eps-r and --thickness, which
/// dimensionless data refuse.
fn units(args: &FitArgs, physical: bool) -> Result<Units, CliError> {
    match (physical, args.eps_r, args.thickness) {
        (true, Some(eps_r), Some(h)) => Ok(Units::Physical {
            kv_scale: VoltageScale::new(1.0, eps_r, h)?.kilovolts("the voltage of E = 1 at mu = 1 Pa", 1.0)?,
        }),
        (true, eps_r, h) => {
            let missing: Vec<&str> = [(eps_r.is_none(), "--eps-r"), (h.is_none(), "--thickness")]
                .into_iter()
                .filter_map(|(m, flag)| m.then_some(flag))
                .collect();
            Err(CliError::Usage(format!(
                "physical data (voltage_kv) need --eps-r and --thickness: missing {}",
                missing.join(", ")
            )))
        }
        (false, None, None) => Ok(Units::Dimensionless),
        (false, _, _) => Err(CliError::Usage(
            "--eps-r and --thickness apply to physical data (a voltage_kv column) only".to_string(),
        )),
    }
}

fn report(args: &FitArgs, fitted: &Fit, data: &Data, failures: &[Failure]) -> Report {
    let physical = fitted.mu_pa.is_some();
    Report {
        family: fitted.family.name(),
        closure: match args.closure {
            ClosureKind::Equibiaxial => "equibiaxial",
            ClosureKind::FixedLambda1 => "fixed-lambda1",
        },
        lambda1: args.lambda1,
        material: fitted.material.to_string(),
        mu: fitted.mu_pa.map(|mu| format!("{} kPa", Num(mu * 1e-3))),
        parameters: fitted
            .parameters
            .iter()
            .map(|p| {
                // mu is reported in kPa, as --mu takes it
                let unit = if p.name == "mu" { 1e-3 } else { 1.0 };
                (
                    p.name,
                    ParameterReport {
                        value: p.value * unit,
                        stderr: p.stderr * unit,
                    },
                )
            })
            .collect(),
        rms_residual: fitted.rms_residual,
        residual_unit: if physical { "kV" } else { "e" },
        points: fitted.points,
        iterations: fitted.iterations,
        failures: failures
            .iter()
            .map(|&failure| FailureReport {
                failure,
                voltage_kv: physical.then(|| fitted.in_data_units(data, failure.e)),
            })
            .collect(),
    }
}

/// `value ± stderr` to two significant digits of the error; an error below a millionth of the
/// value (exact data) in exponent form, the value then to twelve digits.
fn with_error(value: f64, stderr: f64) -> String {
    if stderr > 1e-6 * value.abs() {
        let decimals = (1.0 - stderr.log10().floor()).clamp(0.0, 15.0) as usize;
        format!("{value:.decimals$} ± {stderr:.decimals$}")
    } else {
        let decimals = (11.0 - value.abs().log10().floor()).clamp(0.0, 15.0) as usize;
        format!("{value:.decimals$} ± {stderr:.1e}")
    }
}

fn describe(report: &Report, fitted: &Fit, data: &Data, out: &mut dyn Write) -> Result<(), CliError> {
    let loads = data.loads().len();
    let closure = match report.lambda1 {
        Some(l1) => format!("fixed-lambda1 closure, lambda1 = {}", Num(l1)),
        None => "equibiaxial closure".to_string(),
    };
    writeln!(
        out,
        "{} fitted to {} points ({loads} load(s), {closure}) in {} iterations",
        report.family, report.points, report.iterations
    )?;
    let width = fitted.parameters.iter().map(|p| p.name.len()).max().unwrap_or(0);
    for p in &fitted.parameters {
        let (scale, unit) = if p.name == "mu" { (1e-3, " kPa") } else { (1.0, "") };
        writeln!(
            out,
            "  {:width$} = {}{unit}",
            p.name,
            with_error(p.value * scale, p.stderr * scale)
        )?;
    }
    writeln!(
        out,
        "rms residual: {:.3e} ({})",
        report.rms_residual, report.residual_unit
    )?;
    write!(out, "material: {}", report.material)?;
    match fitted.mu_pa {
        Some(mu) => writeln!(out, " with --mu {}kPa", Num(mu * 1e-3))?,
        None => writeln!(out)?,
    }
    writeln!(
        out,
        "predicted failure (first of the crossing with E_c and the Hessian peak):"
    )?;
    let (load_name, var) = match data.loading() {
        Loading::Equibiaxial => ("s", "lambda"),
        Loading::FixedLambda1 { .. } => ("s2", "lambda2"),
    };
    for f in &report.failures {
        let load = match fitted.mu_pa {
            Some(_) => format!(
                "{} kPa ({load_name} = {:.4})",
                Num(f.failure.load * 1e-3),
                Num(f.failure.s)
            ),
            None => format!("{load_name} = {}", Num(f.failure.load)),
        };
        let mechanism = match f.failure.mechanism {
            Mechanism::CatastrophicThinning => "catastrophic thinning",
            Mechanism::SnapThrough => "snap-through",
        };
        write!(
            out,
            "  {load}: {mechanism} at {var} = {:.4}, E = {:.4}",
            f.failure.lambda, f.failure.e
        )?;
        match f.voltage_kv {
            Some(v) => writeln!(out, ", V = {v:.3} kV")?,
            None => writeln!(out)?,
        }
    }
    Ok(())
}
