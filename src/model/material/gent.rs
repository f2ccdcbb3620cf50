//! Gent: W = -(Jm/2) ln(1 - (I-3)/Jm), domain I - 3 < Jm.

use super::calibration::{Calibrated, Calibration, Lower, Scale, Starts};
use super::{Material, MaterialInfo};
use crate::model::{ModelError, Result};

/// The table's entry.
pub(super) const INFO: MaterialInfo = MaterialInfo {
    name: "gent",
    title: "Gent",
    parameters: &[JM.name],
    make: |values| new(values[0]),
    calibration: Some(Calibration {
        parameters: &[JM],
        determination_order: &[0],
        help: "jm",
    }),
};

/// The locking parameter of Gent and WLC-Gent, as the fit searches it: above the data's largest
/// I - 3 (far from the lock every Gent-type material is neo-Hookean).
pub(super) const JM: Calibrated = Calibrated {
    name: "jm",
    lower: Lower::Lock,
    starts: Starts::Decades {
        a: -2.0,
        b: 5.0,
        count: 43,
    },
    scale: Scale::Relative,
    hint: "add points at larger stretch, nearer the lock",
};

/// Gent with locking parameter `jm` > 0.
pub(super) fn new(jm: f64) -> Result<Material> {
    check_jm(jm)?;
    Ok(Material::Gent { jm })
}

/// A locking parameter must be finite and > 0.
pub(super) fn check_jm(jm: f64) -> Result<()> {
    if jm.is_finite() && jm > 0.0 {
        Ok(())
    } else {
        Err(ModelError::InvalidParameter {
            name: "jm",
            value: jm,
            allowed: "jm must be finite and > 0",
        })
    }
}

/// [W, W', W'', W'''] at `x` = I - 3.
#[inline(always)]
pub(super) fn derivatives(jm: f64, x: f64) -> [f64; 4] {
    let r = 1.0 / (jm - x);
    [
        -0.5 * jm * (1.0 - x / jm).ln(),
        0.5 * jm * r,
        0.5 * jm * r * r,
        jm * r * r * r,
    ]
}

/// dW'/dJm at `x` = I - 3: W' = (Jm/2)/(Jm - x), so dW'/dJm = -x / (2 (Jm - x)^2).
pub(super) fn w1_gradient(jm: f64, x: f64) -> Vec<f64> {
    vec![-0.5 * x / ((jm - x) * (jm - x))]
}
