//! Neo-Hookean: W = (I - 3)/2, no parameters, no lock.

use super::{Material, MaterialInfo};
use crate::model::Result;

/// The table's entry.
pub(super) const INFO: MaterialInfo = MaterialInfo {
    name: "neo-hookean",
    title: "neo-Hookean",
    parameters: &[],
    make,
    calibration: None,
};

fn make(_: &[f64]) -> Result<Material> {
    Ok(Material::NeoHookean)
}

/// [W, W', W'', W'''] at `x` = I - 3.
#[inline(always)]
pub(super) fn derivatives(x: f64) -> [f64; 4] {
    [0.5 * x, 0.5, 0.0, 0.0]
}
