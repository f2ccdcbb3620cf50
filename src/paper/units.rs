//! The factors that draw the paper's figures and maps in physical units (MODEL 1): a field E is
//! the voltage V = E h sqrt(mu / (eps_r eps_0)), a dimensionless nominal stress s the stress
//! S = s mu. The factors come from the film's mu, eps_r and h (`crate::io::units::VoltageScale`
//! computes them); here they are plain numbers, so that the figures stay free of parsing.

use serde::Serialize;

/// Kilovolts per unit field and kilopascals per unit stress.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PhysicalUnits {
    /// h sqrt(mu / (eps_r eps_0)) in kV
    pub kv_per_e: f64,
    /// mu in kPa
    pub kpa_per_s: f64,
}

impl PhysicalUnits {
    /// The voltage of the field `e`, in kV.
    pub fn kv(&self, e: f64) -> f64 {
        e * self.kv_per_e
    }

    /// The nominal stress of the dimensionless load `s`, in kPa.
    pub fn kpa(&self, s: f64) -> f64 {
        s * self.kpa_per_s
    }
}

/// The field `e` in kV under `units`, else as it is.
pub fn field_in(units: Option<PhysicalUnits>, e: f64) -> f64 {
    units.map_or(e, |u| u.kv(e))
}

/// The load `s` in kPa under `units`, else as it is.
pub fn load_in(units: Option<PhysicalUnits>, s: f64) -> f64 {
    units.map_or(s, |u| u.kpa(s))
}
