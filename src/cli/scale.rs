//! `--mu --eps-r --thickness`: the material's scale that turns the model's dimensionless fields
//! and loads into kV and kPa (MODEL 1), one definition for every command that takes it.

use clap::Args;
use thinning::io::units::{parse_length, parse_pressure, UnitError, VoltageScale};
use thinning::paper::units::PhysicalUnits;

use super::error::CliError;

/// The shear modulus, permittivity and thickness of a film: all three or none.
#[derive(Debug, Args)]
pub(crate) struct ScaleArgs {
    /// Shear modulus with unit (Pa, kPa, MPa), e.g. 20.5kPa; with --eps-r and --thickness: fields in kV, loads in kPa.
    #[arg(long, value_name = "MU", value_parser = parse_pressure, allow_hyphen_values = true)]
    mu: Option<f64>,
    /// Relative permittivity of the elastomer, e.g. 4.7.
    #[arg(long = "eps-r", value_name = "EPS_R", allow_hyphen_values = true)]
    eps_r: Option<f64>,
    /// Undeformed thickness with unit (m, mm, um, µm), e.g. 0.5mm.
    #[arg(long, value_name = "H", value_parser = parse_length, allow_hyphen_values = true)]
    thickness: Option<f64>,
}

impl ScaleArgs {
    /// The voltage scale, if --mu, --eps-r and --thickness are all given; an error naming the
    /// missing ones if only some are.
    pub(crate) fn scale(&self) -> Result<Option<VoltageScale>, CliError> {
        let names = ["--mu", "--eps-r", "--thickness"];
        VoltageScale::from_parts(self.mu, self.eps_r, self.thickness, names).map_err(|e| match e {
            UnitError::Incomplete { .. } => CliError::Usage(e.to_string()),
            e => e.into(),
        })
    }

    /// The factors a figure or a map is drawn with in kV and kPa, if the scale is given
    /// ([`VoltageScale::figure_units`]).
    pub(crate) fn units(&self) -> Result<Option<PhysicalUnits>, CliError> {
        Ok(self.scale()?.map(|s| s.figure_units()).transpose()?)
    }
}
