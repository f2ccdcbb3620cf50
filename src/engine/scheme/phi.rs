//! phi-functions of exponential integrators for z = -Lambda dt <= 0.
//!
//! phi1(z) = (e^z - 1)/z and phi2(z) = (e^z - 1 - z)/z^2 cancel catastrophically near z = 0:
//! there a Taylor series is used (|z| < 1/2, 16 terms, error below 1e-17). The ETDRK4
//! coefficients use the contour integrals of Kassam & Trefethen (2005): the mean of the
//! formula over M = 32 points on the upper half of the unit circle around z, real part.

use rustfft::num_complex::Complex64;

/// Below this |z| the series are used.
const SERIES_BELOW: f64 = 0.5;
/// Terms of the series.
const TERMS: usize = 16;
/// Points on the half circle (Kassam & Trefethen use 32 for real problems).
const CONTOUR_POINTS: usize = 32;

/// sum_{k>=0} z^k / (k + p)!
fn series(z: f64, p: usize) -> f64 {
    // term_k = z^k/(k+p)!, term_0 = 1/p!
    let mut term = 1.0 / (1..=p).map(|i| i as f64).product::<f64>();
    let mut sum = term;
    for k in 1..TERMS {
        term *= z / (k + p) as f64;
        sum += term;
    }
    sum
}

/// phi1(z) = (e^z - 1)/z.
pub fn phi1(z: f64) -> f64 {
    if z.abs() < SERIES_BELOW {
        series(z, 1)
    } else {
        z.exp_m1() / z
    }
}

/// phi2(z) = (e^z - 1 - z)/z^2.
pub fn phi2(z: f64) -> f64 {
    if z.abs() < SERIES_BELOW {
        series(z, 2)
    } else {
        (z.exp_m1() - z) / (z * z)
    }
}

/// Mean over the contour of Re f(z + r_j), r_j = exp(i pi (j - 1/2)/M).
pub fn contour_mean(z: f64, f: impl Fn(Complex64) -> Complex64) -> f64 {
    let m = CONTOUR_POINTS as f64;
    (1..=CONTOUR_POINTS)
        .map(|j| {
            let r = Complex64::from_polar(1.0, std::f64::consts::PI * (j as f64 - 0.5) / m);
            f(z + r).re
        })
        .sum::<f64>()
        / m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phi_functions_agree_across_the_series_switch_and_with_the_contour() {
        for z in [-1e-8, -0.1, -0.49, -0.51, -2.0, -40.0] {
            let p1 = contour_mean(z, |w| (w.exp() - 1.0) / w);
            let p2 = contour_mean(z, |w| (w.exp() - 1.0 - w) / (w * w));
            assert!((phi1(z) - p1).abs() < 1e-14, "phi1({z}) {} vs {p1}", phi1(z));
            assert!((phi2(z) - p2).abs() < 1e-14, "phi2({z}) {} vs {p2}", phi2(z));
        }
        assert!((phi1(-1e-300) - 1.0).abs() < 1e-15);
        assert!((phi2(0.0) - 0.5).abs() < 1e-15);
    }
}
