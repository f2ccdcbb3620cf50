//! `thinning threshold`: the onset of catastrophic thinning of one film (MODEL 4).

use std::io::Write;

use clap::Args;
use thinning::io::units::VoltageScale;
use thinning::model::{Closure, Direction};
use thinning::number::Num;
use thinning::report::linear::{constrained_threshold, unconstrained_threshold};

use super::error::CliError;
use super::film::{ClosureKind, FilmArgs, FilmKind};
use super::parse::Pair;
use super::scale::ScaleArgs;

/// Arguments of `thinning threshold`.
#[derive(Debug, Args)]
#[command(mut_arg("mu", |a| a.help("Shear modulus with unit (Pa, kPa, MPa), e.g. 20.5kPa; with --eps-r and --thickness adds V_c in kV")))]
pub(crate) struct ThresholdArgs {
    #[command(flatten)]
    film: FilmArgs,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    scale: ScaleArgs,
}

/// Run `thinning threshold`.
pub(crate) fn run(args: &ThresholdArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let scale = args.scale.scale()?;
    match args.film.film {
        FilmKind::Constrained => constrained(args, scale, out),
        FilmKind::Unconstrained => unconstrained(args, scale, out),
    }
}

fn constrained(args: &ThresholdArgs, scale: Option<VoltageScale>, out: &mut dyn Write) -> Result<(), CliError> {
    let Pair(l1, l2) = args.film.stretch()?;
    let at = match args.film.kappa {
        Some(k) => format!("--stretch {},{} --kappa {}", Num(l1), Num(l2), Num(k)),
        None => format!("--stretch {},{}", Num(l1), Num(l2)),
    };
    let report = constrained_threshold(&args.film.material, (l1, l2), args.film.kappa, scale)
        .map_err(|e| CliError::linear_at(at, e))?;
    let onset = report.onset;
    if args.json {
        writeln!(out, "{}", serde_json::to_string_pretty(&report)?)?;
        return Ok(());
    }
    let compressibility = match args.film.kappa {
        Some(k) => format!("compressible, kappa = {}", Num(k)),
        None => "incompressible".to_string(),
    };
    writeln!(
        out,
        "constrained film ({compressibility}), {}, lambda1 = {l1}, lambda2 = {l2}",
        report.material
    )?;
    writeln!(
        out,
        "catastrophic thinning (creasing): E_c = {:.6} (lambda3 = {:.6})",
        onset.e_c, onset.lambda3
    )?;
    writeln!(out, "unstable direction: {}", direction(onset.unstable_direction))?;
    if let (Some(s), Some(v)) = (scale, report.v_c_kv) {
        writeln!(out, "V_c = {:.4} kV ({})", Num(v), describe(&s))?;
    }
    Ok(())
}

fn unconstrained(args: &ThresholdArgs, scale: Option<VoltageScale>, out: &mut dyn Write) -> Result<(), CliError> {
    let (kind, closure, at) = args.film.closure()?;
    let report = unconstrained_threshold(args.film.material, closure, scale).map_err(|e| CliError::linear_at(at, e))?;
    let onset = report.onset;
    if args.json {
        writeln!(out, "{}", serde_json::to_string_pretty(&report)?)?;
        return Ok(());
    }
    let load = match closure {
        Closure::Equibiaxial { dead_load } => format!("equibiaxial, dead load s = {}", Num(dead_load)),
        Closure::FixedLambda1 { lambda1, traction } => {
            format!("fixed lambda1 = {}, traction s2 = {}", Num(lambda1), Num(traction))
        }
    };
    let var = if kind == ClosureKind::Equibiaxial {
        "lambda"
    } else {
        "lambda2"
    };
    writeln!(out, "unconstrained film, {}, {load}", report.material)?;
    writeln!(out, "unloaded state: {var} = {:.6}", onset.lambda_unloaded)?;
    writeln!(
        out,
        "catastrophic thinning: E_c = {:.6} at {var} = {:.6} (lambda1 = {:.6}, lambda2 = {:.6}, lambda3 = {:.6})",
        onset.e_c, onset.lambda_at_onset, onset.lambda1, onset.lambda2, onset.lambda3
    )?;
    match (onset.e_hessian, onset.lambda_hessian) {
        (Some(e), Some(l)) => writeln!(out, "Hessian peak of E0 (snap-through): E = {e:.6} at {var} = {l:.6}")?,
        _ => writeln!(
            out,
            "Hessian: E0 has no peak, the Hessian criterion predicts no failure"
        )?,
    }
    writeln!(
        out,
        "first failure: {}; unstable direction: {}",
        onset.mechanism.name(),
        direction(onset.unstable_direction)
    )?;
    if let (Some(s), Some(v)) = (scale, report.v_c_kv) {
        write!(out, "V_c = {:.4} kV", Num(v))?;
        if let Some(v) = report.v_hessian_kv {
            write!(out, ", V_hessian = {:.4} kV", Num(v))?;
        }
        writeln!(out, " ({})", describe(&s))?;
    }
    Ok(())
}

fn direction(d: Direction) -> &'static str {
    match d {
        Direction::X1 => "x1 (wavevectors along X1: stripes along X2)",
        Direction::X2 => "x2 (wavevectors along X2: stripes along X1)",
        Direction::Both => "both (isotropic ring of wavevectors: circular spots)",
    }
}

fn describe(s: &VoltageScale) -> String {
    // twelve significant digits: the unit conversion's rounding stays out of sight
    let short = |v: f64| Num(format!("{v:.11e}").parse().unwrap_or(v)).to_string();
    format!(
        "mu = {} kPa, eps_r = {}, h = {} mm",
        short(s.mu_pa / 1e3),
        short(s.eps_r),
        short(s.thickness_m * 1e3)
    )
}
