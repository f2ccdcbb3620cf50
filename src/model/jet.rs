//! Second-order forward-mode jets: a value with its first and second derivative in one variable.
//!
//! The film densities of MODEL 3 are compositions of the strain energy W with algebraic functions
//! of lambda3 (or of the in-plane loading stretch). Carrying (f, f', f'') through those
//! compositions gives their derivatives exactly (to round-off), with no hand-expanded chain rules
//! to get wrong; the property tests check every one against a central finite difference.

use std::ops::{Add, Div, Mul, Neg, Sub};

/// `f(x)` with `f'(x)` and `f''(x)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Jet {
    /// f
    pub v: f64,
    /// df/dx
    pub d: f64,
    /// d^2 f/dx^2
    pub dd: f64,
}

impl Jet {
    /// The independent variable x itself: (x, 1, 0).
    pub fn var(x: f64) -> Self {
        Self { v: x, d: 1.0, dd: 0.0 }
    }

    /// A constant: (c, 0, 0).
    pub fn constant(c: f64) -> Self {
        Self { v: c, d: 0.0, dd: 0.0 }
    }

    /// Compose with a scalar function given its value and first two derivatives at `self.v`:
    /// (g o f)' = g' f', (g o f)'' = g'' f'^2 + g' f''.
    pub fn compose(self, g: f64, g1: f64, g2: f64) -> Self {
        Self {
            v: g,
            d: g1 * self.d,
            dd: g2 * self.d * self.d + g1 * self.dd,
        }
    }

    /// `self^p` for a real exponent (self.v > 0).
    pub fn powf(self, p: f64) -> Self {
        let x = self.v;
        let xp = x.powf(p);
        self.compose(xp, p * xp / x, p * (p - 1.0) * xp / (x * x))
    }

    /// `cbrt(self)`, without a general power: (x^(1/3), x^(1/3)/(3x), -2 x^(1/3)/(9x^2)).
    pub fn cbrt(self) -> Self {
        let x = self.v;
        let c = x.cbrt();
        let r = 1.0 / x;
        self.compose(c, c * r / 3.0, -2.0 * c * r * r / 9.0)
    }

    /// `1/sqrt(self)`: (x^(-1/2), -x^(-1/2)/(2x), 3 x^(-1/2)/(4x^2)).
    pub fn rsqrt(self) -> Self {
        let x = self.v;
        let s = 1.0 / x.sqrt();
        let r = 1.0 / x;
        self.compose(s, -0.5 * s * r, 0.75 * s * r * r)
    }

    /// `self^2`.
    pub fn square(self) -> Self {
        self * self
    }

    /// `sqrt(self)` (self.v > 0).
    pub fn sqrt(self) -> Self {
        self.powf(0.5)
    }

    /// `1/self`.
    pub fn recip(self) -> Self {
        let r = 1.0 / self.v;
        self.compose(r, -r * r, 2.0 * r * r * r)
    }

    /// `c * self`.
    pub fn scale(self, c: f64) -> Self {
        Self {
            v: c * self.v,
            d: c * self.d,
            dd: c * self.dd,
        }
    }
}

impl Add for Jet {
    type Output = Jet;
    fn add(self, o: Jet) -> Jet {
        Jet {
            v: self.v + o.v,
            d: self.d + o.d,
            dd: self.dd + o.dd,
        }
    }
}

impl Sub for Jet {
    type Output = Jet;
    fn sub(self, o: Jet) -> Jet {
        Jet {
            v: self.v - o.v,
            d: self.d - o.d,
            dd: self.dd - o.dd,
        }
    }
}

impl Neg for Jet {
    type Output = Jet;
    fn neg(self) -> Jet {
        self.scale(-1.0)
    }
}

impl Mul for Jet {
    type Output = Jet;
    fn mul(self, o: Jet) -> Jet {
        Jet {
            v: self.v * o.v,
            d: self.d * o.v + self.v * o.d,
            dd: self.dd * o.v + 2.0 * self.d * o.d + self.v * o.dd,
        }
    }
}

impl Div for Jet {
    type Output = Jet;
    #[allow(clippy::suspicious_arithmetic_impl)]
    fn div(self, o: Jet) -> Jet {
        self * o.recip()
    }
}

impl Add<f64> for Jet {
    type Output = Jet;
    fn add(self, c: f64) -> Jet {
        Jet { v: self.v + c, ..self }
    }
}

impl Sub<f64> for Jet {
    type Output = Jet;
    fn sub(self, c: f64) -> Jet {
        Jet { v: self.v - c, ..self }
    }
}

impl Mul<f64> for Jet {
    type Output = Jet;
    fn mul(self, c: f64) -> Jet {
        self.scale(c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// f(x) = x^3 / (1 + x^2)^(1/2) against its closed-form derivatives.
    #[test]
    fn jet_matches_closed_form_derivatives() {
        let x0 = 0.7;
        let x = Jet::var(x0);
        let f = x * x * x / (x.square() + 1.0).sqrt();
        let s = 1.0 + x0 * x0;
        let exact_d = 3.0 * x0 * x0 / s.sqrt() - x0.powi(4) / s.powf(1.5);
        // second derivative: d/dx [3x^2 s^-1/2 - x^4 s^-3/2]
        let exact_dd = 6.0 * x0 / s.sqrt() - 3.0 * x0.powi(3) / s.powf(1.5) - 4.0 * x0.powi(3) / s.powf(1.5)
            + 3.0 * x0.powi(5) / s.powf(2.5);
        assert!((f.v - x0.powi(3) / s.sqrt()).abs() < 1e-15);
        assert!((f.d - exact_d).abs() < 1e-14, "{} vs {}", f.d, exact_d);
        assert!((f.dd - exact_dd).abs() < 1e-14, "{} vs {}", f.dd, exact_dd);
    }

    #[test]
    fn cbrt_and_rsqrt_match_powf() {
        for x0 in [0.05, 0.8, 3.0] {
            let x = Jet::var(x0) * Jet::var(x0) + 0.5;
            for (a, b) in [(x.cbrt(), x.powf(1.0 / 3.0)), (x.rsqrt(), x.powf(-0.5))] {
                assert!((a.v - b.v).abs() < 1e-15 * b.v.abs());
                assert!((a.d - b.d).abs() < 1e-14 * b.d.abs().max(1.0));
                assert!((a.dd - b.dd).abs() < 1e-14 * b.dd.abs().max(1.0));
            }
        }
    }
}
