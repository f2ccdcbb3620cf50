//! Worm-like-chain Gent, with the factor 1/2 the paper leaves out (without it WLC-Gent at B = 0
//! is twice Gent and its mu half the shear modulus; docs/model.md, correction 2a):
//! W = (1/2) (1+B)/(1+2B) Jm ln( B/(1+B) (I-3)/(Jm-(I-3)) + Jm/(Jm-(I-3)) ).

use super::calibration::{Calibrated, Calibration, Lower, Scale, Starts};
use super::gent::{check_jm, JM};
use super::{Material, MaterialInfo};
use crate::model::{ModelError, Result};

/// The table's entry.
pub(super) const INFO: MaterialInfo = MaterialInfo {
    name: "wlc-gent",
    title: "WLC-Gent",
    parameters: &[B.name, JM.name],
    make: |values| new(values[0], values[1]),
    calibration: Some(Calibration {
        parameters: &[B, JM],
        // the Gent locking parameter before the WLC correction B, which only modifies it
        determination_order: &[1, 0],
        help: "b and jm",
    }),
};

/// Values of B searched for a start (the singular B = -1 and B = -1/2 left out).
const B_STARTS: &[f64] = &[
    -50.0, -20.0, -10.0, -7.0, -5.0, -3.0, -2.0, -1.5, -1.2, -0.9, -0.75, -0.6, -0.4, -0.2, -0.1, 0.0, 0.1, 0.2, 0.5,
    1.0, 2.0, 5.0, 10.0, 20.0, 50.0,
];

/// B as the fit searches it.
const B: Calibrated = Calibrated {
    name: "b",
    lower: Lower::Unbounded,
    starts: Starts::Values(B_STARTS),
    scale: Scale::OnePlusAbs,
    hint: "far from the lock W' depends on b and jm only through (1 + b) jm: add points nearer the lock, or fit gent",
};

/// WLC-Gent with parameters `b` (not -1 or -1/2) and `jm` > 0.
pub(super) fn new(b: f64, jm: f64) -> Result<Material> {
    check_jm(jm)?;
    if !b.is_finite() || b == -1.0 || b == -0.5 {
        return Err(ModelError::InvalidParameter {
            name: "b",
            value: b,
            allowed: "wlc-gent needs a finite b other than -1 and -0.5",
        });
    }
    Ok(Material::WlcGent { b, jm })
}

/// The largest admissible I - 3.
#[inline]
pub(super) fn lock_excess(b: f64, jm: f64) -> f64 {
    let bb = b / (1.0 + b);
    // second log argument b x + Jm > 0 restricts x only when bb < 0
    if bb < 0.0 {
        jm.min(-jm / bb)
    } else {
        jm
    }
}

/// [W, W', W'', W'''] at `x` = I - 3.
#[inline(always)]
pub(super) fn derivatives(b: f64, jm: f64, x: f64) -> [f64; 4] {
    // W = c [ln(bb x + Jm) - ln(Jm - x)], c = (1/2)(1+B) Jm/(1+2B), bb = B/(1+B)
    let c = 0.5 * (1.0 + b) * jm / (1.0 + 2.0 * b);
    let bb = b / (1.0 + b);
    let p = 1.0 / (bb * x + jm);
    let q = 1.0 / (jm - x);
    [
        c * ((bb * x + jm) * q).ln(),
        c * (bb * p + q),
        c * (-bb * bb * p * p + q * q),
        c * (2.0 * bb.powi(3) * p.powi(3) + 2.0 * q.powi(3)),
    ]
}

/// [dW'/dB, dW'/dJm] at `x` = I - 3: W' = c (bb p + q), c = (1+B) Jm / (2 (1+2B)), bb = B/(1+B),
/// p = 1/(bb x + Jm), q = 1/(Jm - x): dW'/dB = c_B (bb p + q) + c Jm p^2/(1+B)^2 with
/// c_B = -Jm/(2 (1+2B)^2), dW'/dJm = (c/Jm)(bb p + q) - c (bb p^2 + q^2).
pub(super) fn w1_gradient(b: f64, jm: f64, x: f64) -> Vec<f64> {
    let c = 0.5 * (1.0 + b) * jm / (1.0 + 2.0 * b);
    let bb = b / (1.0 + b);
    let p = 1.0 / (bb * x + jm);
    let q = 1.0 / (jm - x);
    let c_b = -0.5 * jm / ((1.0 + 2.0 * b) * (1.0 + 2.0 * b));
    vec![
        c_b * (bb * p + q) + c * jm * p * p / ((1.0 + b) * (1.0 + b)),
        (c / jm) * (bb * p + q) - c * (bb * p * p + q * q),
    ]
}
