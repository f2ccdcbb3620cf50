//! The families `thinning fit` calibrates: the materials of the model's table
//! ([`crate::model::material::MATERIALS`]) that say how they are calibrated, each parameter's
//! range, starts, scale and hint kept beside the material's closed forms; and the shear modulus,
//! fitted beside them with physical data.

use crate::model::material::calibration::{Calibrated, Calibration, Lower, Scale, Starts};
use crate::model::material::{MaterialInfo, MATERIALS};
use crate::model::{Material, Result};

/// The shear modulus, fitted with physical data (in Pa).
pub const MU: Calibrated = Calibrated {
    name: "mu",
    lower: Lower::Fixed(0.0),
    starts: Starts::ClosedForm,
    scale: Scale::Relative,
    hint: "give more points, or points at higher voltage",
};

/// A material family that can be fitted.
#[derive(Clone, Copy, Debug)]
pub struct Family {
    info: &'static MaterialInfo,
    calibration: &'static Calibration,
}

impl PartialEq for Family {
    fn eq(&self, other: &Self) -> bool {
        self.info.name == other.info.name
    }
}

impl Eq for Family {}

impl Family {
    /// Every family, in the order of the model's table.
    pub fn all() -> impl Iterator<Item = Family> {
        MATERIALS.into_iter().filter_map(|info| {
            info.calibration
                .as_ref()
                .map(|calibration| Family { info, calibration })
        })
    }

    /// The family of spec name `name`, if it can be fitted.
    pub fn named(name: &str) -> Option<Family> {
        Family::all().find(|f| f.name() == name)
    }

    /// The family's name, as in a material spec.
    pub fn name(self) -> &'static str {
        self.info.name
    }

    /// The family in prose and its parameters, e.g. `WLC-Gent: b and jm`.
    pub fn help(self) -> String {
        format!("{}: {}", self.info.title, self.calibration.help)
    }

    /// The material parameters, in the order of the spec string.
    pub fn parameters(self) -> &'static [Calibrated] {
        self.calibration.parameters
    }

    /// The order in which the data must fix the parameters (indices into
    /// [`Family::parameters`]): the Gent locking parameter before the WLC correction B, which
    /// only modifies it.
    pub fn determination_order(self) -> &'static [usize] {
        self.calibration.determination_order
    }

    /// The material with these parameter values (in the order of [`Family::parameters`], the
    /// table's own), their count checked ([`MaterialInfo::build`]).
    pub fn material(self, values: &[f64]) -> Result<Material> {
        self.info.build(values)
    }
}
