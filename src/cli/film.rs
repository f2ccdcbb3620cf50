//! The flags that name one film, shared by `threshold`, `precursor` and `landscape`: which film,
//! its material, a constrained film's pre-stretch and bulk modulus, an unconstrained film's
//! closure and loads; and the checks that the flags given go with the film.

use clap::{Args, ValueEnum};
use thinning::model::material::syntaxes;
use thinning::model::{Closure, Film, Material};
use thinning::number::Num;

use super::error::CliError;
use super::parse::{pair, Pair};

/// Which film.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub(crate) enum FilmKind {
    /// one side bonded to a rigid substrate: creasing (MODEL 3a)
    Constrained,
    /// free film under edge loads: pull-in (MODEL 3b)
    Unconstrained,
}

/// How the in-plane stretches of an unconstrained film follow its thickness.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub(crate) enum ClosureKind {
    /// lambda1 = lambda2, equal dead loads s on both edges
    Equibiaxial,
    /// lambda1 fixed (--lambda1), traction s2 along X2
    #[value(name = "fixed-lambda1")]
    FixedLambda1,
}

/// The flags of one film.
#[derive(Debug, Args)]
pub(crate) struct FilmArgs {
    /// Film: constrained (creasing) or unconstrained (pull-in).
    #[arg(long, value_enum)]
    pub(crate) film: FilmKind,
    #[arg(long, value_name = "SPEC", default_value = "neo-hookean", help = format!("Material: {}", syntaxes(" or ")))]
    pub(crate) material: Material,
    /// In-plane pre-stretches of a constrained film.
    #[arg(long, value_name = "L1,L2", value_parser = pair, allow_hyphen_values = true,
          required_if_eq("film", "constrained"))]
    pub(crate) stretch: Option<Pair>,
    /// Bulk modulus over mu of a constrained film (threshold: omit for the incompressible formula; precursor, landscape: default 1000).
    #[arg(long, value_name = "K", allow_hyphen_values = true)]
    pub(crate) kappa: Option<f64>,
    /// In-plane closure of an unconstrained film.
    #[arg(long, value_enum, required_if_eq("film", "unconstrained"))]
    pub(crate) closure: Option<ClosureKind>,
    /// Equibiaxial dead load s (nominal stress over mu) [default: 0].
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    pub(crate) dead_load: Option<f64>,
    /// The fixed in-plane stretch of the fixed-lambda1 closure.
    #[arg(
        long,
        value_name = "L1",
        allow_hyphen_values = true,
        required_if_eq("closure", "fixed-lambda1")
    )]
    pub(crate) lambda1: Option<f64>,
    /// Traction s2 along X2 (over mu) of the fixed-lambda1 closure [default: 0].
    #[arg(long, value_name = "S2", allow_hyphen_values = true)]
    pub(crate) traction: Option<f64>,
}

/// Refuse `flag` if it was given but does not apply.
pub(crate) fn refuse(flag: &str, given: bool, context: &str) -> Result<(), CliError> {
    if given {
        Err(CliError::Usage(format!("{flag} does not apply to {context}")))
    } else {
        Ok(())
    }
}

impl FilmArgs {
    /// The pre-stretch of a constrained film, refusing the unconstrained film's flags.
    pub(crate) fn stretch(&self) -> Result<Pair, CliError> {
        const CONTEXT: &str = "--film constrained";
        refuse("--closure", self.closure.is_some(), CONTEXT)?;
        refuse("--dead-load", self.dead_load.is_some(), CONTEXT)?;
        refuse("--lambda1", self.lambda1.is_some(), CONTEXT)?;
        refuse("--traction", self.traction.is_some(), CONTEXT)?;
        self.stretch
            .ok_or_else(|| CliError::Usage("--film constrained needs --stretch L1,L2".to_string()))
    }

    /// The closure of an unconstrained film and the flags that gave it (for messages), refusing
    /// the constrained film's flags and those of the other closure.
    pub(crate) fn closure(&self) -> Result<(ClosureKind, Closure, String), CliError> {
        refuse(
            "--stretch",
            self.stretch.is_some(),
            "--film unconstrained (use --closure)",
        )?;
        refuse(
            "--kappa",
            self.kappa.is_some(),
            "--film unconstrained (it is incompressible)",
        )?;
        let kind = self
            .closure
            .ok_or_else(|| CliError::Usage("--film unconstrained needs --closure".to_string()))?;
        let (closure, at) = match kind {
            ClosureKind::Equibiaxial => {
                refuse("--lambda1", self.lambda1.is_some(), "--closure equibiaxial")?;
                refuse(
                    "--traction",
                    self.traction.is_some(),
                    "--closure equibiaxial (use --dead-load)",
                )?;
                let s = self.dead_load.unwrap_or(0.0);
                (
                    Closure::Equibiaxial { dead_load: s },
                    format!("--closure equibiaxial --dead-load {}", Num(s)),
                )
            }
            ClosureKind::FixedLambda1 => {
                refuse(
                    "--dead-load",
                    self.dead_load.is_some(),
                    "--closure fixed-lambda1 (use --traction)",
                )?;
                let lambda1 = self
                    .lambda1
                    .ok_or_else(|| CliError::Usage("--closure fixed-lambda1 needs --lambda1".to_string()))?;
                let s2 = self.traction.unwrap_or(0.0);
                (
                    Closure::FixedLambda1 { lambda1, traction: s2 },
                    format!(
                        "--closure fixed-lambda1 --lambda1 {} --traction {}",
                        Num(lambda1),
                        Num(s2)
                    ),
                )
            }
        };
        Ok((kind, closure, format!("--material {} {at}", self.material)))
    }

    /// The film, a constrained one with bulk modulus `kappa` (the flag's, else `default_kappa`),
    /// and the flags that gave it (for messages).
    pub(crate) fn film(&self, default_kappa: f64) -> Result<(Film, String), CliError> {
        match self.film {
            FilmKind::Constrained => {
                let Pair(l1, l2) = self.stretch()?;
                let kappa = self.kappa.unwrap_or(default_kappa);
                let at = format!(
                    "--material {} --stretch {},{} --kappa {}",
                    self.material,
                    Num(l1),
                    Num(l2),
                    Num(kappa)
                );
                let film =
                    Film::constrained(self.material, l1, l2, kappa).map_err(|e| CliError::model_at(at.clone(), e))?;
                Ok((film, at))
            }
            FilmKind::Unconstrained => {
                let (_, closure, at) = self.closure()?;
                let film =
                    Film::unconstrained(self.material, closure).map_err(|e| CliError::model_at(at.clone(), e))?;
                Ok((film, at))
            }
        }
    }
}
