//! Five-term Arruda-Boyce (paper, SM eq. for W; MODEL 2), normalised by c0:
//! W = c0 sum_k a_k (I^k - 3^k), k = 1..5, with the 8-chain model's n links.

use super::calibration::{Calibrated, Calibration, Lower, Scale, Starts};
use super::{Material, MaterialInfo};
use crate::model::{ModelError, Result};

/// The table's entry.
pub(super) const INFO: MaterialInfo = MaterialInfo {
    name: "arruda-boyce",
    title: "five-term Arruda-Boyce",
    parameters: &[N.name],
    make: |values| new(values[0]),
    calibration: Some(Calibration {
        parameters: &[N],
        determination_order: &[0],
        help: "n (real, > 1)",
    }),
};

/// n as the fit searches it.
const N: Calibrated = Calibrated {
    name: "n",
    // the 8-chain model's chains lock at stretch sqrt(n): n <= 1 would lock the reference state
    lower: Lower::Fixed(1.0),
    starts: Starts::Decades {
        a: -2.0,
        b: 4.0,
        count: 37,
    },
    scale: Scale::Relative,
    hint: "add points at larger stretch, where the chains stiffen",
};

/// Arruda-Boyce with `n` links; `n` must be finite and > 0.
pub(super) fn new(n: f64) -> Result<Material> {
    if !(n.is_finite() && n > 0.0) {
        return Err(ModelError::InvalidParameter {
            name: "n",
            value: n,
            allowed: "arruda-boyce needs a finite n > 0",
        });
    }
    let inv_c0 =
        1.0 + 3.0 / (5.0 * n) + 99.0 / (175.0 * n * n) + 513.0 / (875.0 * n.powi(3)) + 42039.0 / (67375.0 * n.powi(4));
    Ok(Material::ArrudaBoyce { n, c0: 1.0 / inv_c0 })
}

/// Coefficients of I^k - 3^k, k = 1..5, of the Arruda-Boyce series before normalisation.
fn coefficients(n: f64) -> [f64; 5] {
    [
        0.5,
        1.0 / (20.0 * n),
        11.0 / (1050.0 * n * n),
        19.0 / (7000.0 * n.powi(3)),
        519.0 / (673750.0 * n.powi(4)),
    ]
}

/// [W, W', W'', W'''] at the invariant `i`.
#[inline(always)]
pub(super) fn derivatives(n: f64, c0: f64, i: f64) -> [f64; 4] {
    let c = coefficients(n);
    let mut w = 0.0;
    let mut w1 = 0.0;
    let mut w2 = 0.0;
    let mut w3 = 0.0;
    for (k, ck) in c.iter().enumerate() {
        let p = (k + 1) as i32;
        let kf = p as f64;
        w += ck * (i.powi(p) - 3f64.powi(p));
        w1 += ck * kf * i.powi(p - 1);
        if p >= 2 {
            w2 += ck * kf * (kf - 1.0) * i.powi(p - 2);
        }
        if p >= 3 {
            w3 += ck * kf * (kf - 1.0) * (kf - 2.0) * i.powi(p - 3);
        }
    }
    [c0 * w, c0 * w1, c0 * w2, c0 * w3]
}

/// dW'/dn at the invariant `i`: W' = c0 S, S = sum_k k a_k n^(1-k) I^(k-1), 1/c0 = D(n), so
/// dW'/dn = c0 dS/dn - c0^2 D'(n) S.
pub(super) fn w1_gradient(n: f64, c0: f64, i: f64) -> Vec<f64> {
    let c = coefficients(n);
    let (mut s, mut ds) = (0.0, 0.0);
    for (k, ck) in c.iter().enumerate() {
        // ck k I^(k-1) with ck proportional to n^(-k) (k counted from 0)
        let term = ck * (k + 1) as f64 * i.powi(k as i32);
        s += term;
        ds -= k as f64 * term / n;
    }
    let dd = -3.0 / (5.0 * n * n)
        - 2.0 * 99.0 / (175.0 * n.powi(3))
        - 3.0 * 513.0 / (875.0 * n.powi(4))
        - 4.0 * 42039.0 / (67375.0 * n.powi(5));
    vec![c0 * ds - c0 * c0 * dd * s]
}
