//! Dimensional quantities for output: parsing `20.5kPa`, `0.5mm`, and the voltage scale of MODEL 1,
//! V = E h sqrt(mu/eps), eps = eps_r eps_0.

use thiserror::Error;

use crate::number::Num;

/// Vacuum permittivity eps_0 in F/m (CODATA 2018).
pub const VACUUM_PERMITTIVITY: f64 = 8.854_187_812_8e-12;

/// Pressure units accepted for the shear modulus, with their power of ten to Pa.
pub const PRESSURE_UNITS: &[(&str, i32)] = &[("Pa", 0), ("kPa", 3), ("MPa", 6)];

/// Length units accepted for the film thickness, with their power of ten to m.
pub const LENGTH_UNITS: &[(&str, i32)] = &[("m", 0), ("mm", -3), ("um", -6), ("µm", -6)];

/// A quantity that could not be read; each variant names the text and what is allowed.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum UnitError {
    /// The number in front of the unit is missing or not a number.
    #[error("{what} '{text}': '{number}' is not a number (expected e.g. {example})")]
    BadNumber {
        what: &'static str,
        text: String,
        number: String,
        example: &'static str,
    },
    /// No unit, or a unit not in the list.
    #[error("{what} '{text}': unit '{unit}' is not allowed (allowed: {allowed})")]
    BadUnit {
        what: &'static str,
        text: String,
        unit: String,
        allowed: String,
    },
    /// A quantity that must be finite and > 0.
    #[error("{what} '{text}' must be finite and > 0")]
    NotPositive { what: &'static str, text: String },
    /// A voltage that overflows (or underflows to zero) with these inputs.
    #[error(
        "{quantity} = {} V is not a finite, non-zero voltage: --mu {} Pa, --eps-r {} and --thickness {} m \
         overflow (or underflow) together",
        Num(*volts),
        Num(scale.mu_pa),
        Num(scale.eps_r),
        Num(scale.thickness_m)
    )]
    Unrepresentable {
        /// which voltage, e.g. "V_c"
        quantity: &'static str,
        /// what it came to
        volts: f64,
        /// the scale
        scale: VoltageScale,
    },
}

/// Parse `<number><unit>` (spaces allowed between) into SI with the power of ten of `unit` from
/// `units` (multiplying or dividing by an exact power of ten, so `50um` is exactly `5e-5`).
/// The unit starts at the first letter other than an exponent `e`/`E` (no unit here starts with e).
fn parse_quantity(
    text: &str,
    what: &'static str,
    example: &'static str,
    units: &[(&str, i32)],
) -> Result<f64, UnitError> {
    let t = text.trim();
    let split = t
        .char_indices()
        .find(|&(_, c)| c.is_alphabetic() && c != 'e' && c != 'E')
        .map_or(t.len(), |(k, _)| k);
    let (number, unit) = (t[..split].trim(), t[split..].trim());
    let value: f64 = number.parse().map_err(|_| UnitError::BadNumber {
        what,
        text: text.to_string(),
        number: number.to_string(),
        example,
    })?;
    let exponent = units
        .iter()
        .find(|(name, _)| *name == unit)
        .map(|(_, k)| *k)
        .ok_or_else(|| UnitError::BadUnit {
            what,
            text: text.to_string(),
            unit: unit.to_string(),
            allowed: units.iter().map(|(n, _)| *n).collect::<Vec<_>>().join(", "),
        })?;
    let si = if exponent >= 0 {
        value * 10f64.powi(exponent)
    } else {
        value / 10f64.powi(-exponent)
    };
    if si.is_finite() && si > 0.0 {
        Ok(si)
    } else {
        Err(UnitError::NotPositive {
            what,
            text: text.to_string(),
        })
    }
}

/// A shear modulus such as `20.5kPa`, in Pa.
pub fn parse_pressure(text: &str) -> Result<f64, UnitError> {
    parse_quantity(text, "shear modulus", "20.5kPa", PRESSURE_UNITS)
}

/// A thickness such as `0.5mm` or `50um`, in m.
pub fn parse_length(text: &str) -> Result<f64, UnitError> {
    parse_quantity(text, "thickness", "0.5mm", LENGTH_UNITS)
}

/// The scale that turns the dimensionless field E of MODEL 1 into a voltage.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VoltageScale {
    /// shear modulus mu in Pa
    pub mu_pa: f64,
    /// relative permittivity eps_r
    pub eps_r: f64,
    /// undeformed thickness h in m
    pub thickness_m: f64,
}

impl VoltageScale {
    /// A scale from SI values; `eps_r` must be finite and > 0 (the others come parsed and checked).
    pub fn new(mu_pa: f64, eps_r: f64, thickness_m: f64) -> Result<Self, UnitError> {
        for (what, v) in [
            ("shear modulus (Pa)", mu_pa),
            ("relative permittivity --eps-r", eps_r),
            ("thickness (m)", thickness_m),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(UnitError::NotPositive {
                    what,
                    text: Num(v).to_string(),
                });
            }
        }
        Ok(Self {
            mu_pa,
            eps_r,
            thickness_m,
        })
    }

    /// V = E h sqrt(mu / (eps_r eps_0)) in volts (MODEL 1), the roots taken apart so that no
    /// intermediate overflows where the voltage does not.
    pub fn volts(&self, e: f64) -> f64 {
        e * self.thickness_m * self.mu_pa.sqrt() / (self.eps_r * VACUUM_PERMITTIVITY).sqrt()
    }

    /// The voltage `quantity` (e.g. "V_c") of the field `e` > 0 in kV; an error naming the inputs
    /// where it is not a finite, non-zero number.
    pub fn kilovolts(&self, quantity: &'static str, e: f64) -> Result<f64, UnitError> {
        let volts = self.volts(e);
        if volts.is_finite() && volts > 0.0 {
            Ok(1e-3 * volts)
        } else {
            Err(UnitError::Unrepresentable {
                quantity,
                volts,
                scale: *self,
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_every_unit() {
        assert_eq!(parse_pressure("20.5kPa").unwrap(), 20.5e3);
        assert_eq!(parse_pressure("1.5 MPa").unwrap(), 1.5e6);
        assert_eq!(parse_pressure("300Pa").unwrap(), 300.0);
        assert_eq!(parse_pressure("2e3Pa").unwrap(), 2e3);
        assert_eq!(parse_length("0.5mm").unwrap(), 0.5e-3);
        assert_eq!(parse_length("50um").unwrap(), 50e-6);
        assert_eq!(parse_length("50µm").unwrap(), 50e-6);
        assert_eq!(parse_length("0.001m").unwrap(), 1e-3);
    }

    #[test]
    fn refuses_bad_quantities() {
        assert!(matches!(parse_pressure("20.5"), Err(UnitError::BadUnit { .. })));
        assert!(matches!(parse_pressure("20.5psi"), Err(UnitError::BadUnit { .. })));
        assert!(matches!(parse_pressure("kPa"), Err(UnitError::BadNumber { .. })));
        assert!(matches!(parse_length("-1mm"), Err(UnitError::NotPositive { .. })));
        assert!(matches!(parse_length("0mm"), Err(UnitError::NotPositive { .. })));
        assert!(matches!(parse_length("1 km"), Err(UnitError::BadUnit { .. })));
    }

    /// V = E h sqrt(mu/eps) by hand: sqrt(20.5e3 / (4.7 * 8.8541878128e-12)) = 2.2194923e7 V/m.
    #[test]
    fn voltage_scale_by_hand() {
        let s = VoltageScale::new(20.5e3, 4.7, 0.5e-3).unwrap();
        let field = (20.5e3f64 / (4.7 * 8.8541878128e-12)).sqrt();
        assert!((field - 2.219_492_3e7).abs() < 1.0);
        assert!((s.volts(1.0) - 0.5e-3 * field).abs() < 1e-9);
        assert!((s.kilovolts("V", 2.0).unwrap() - 2.0 * 0.5e-3 * field * 1e-3).abs() < 1e-12);
    }

    #[test]
    fn a_voltage_that_overflows_is_an_error_naming_the_inputs() {
        let s = VoltageScale::new(1e306, 3.0, 1e300).unwrap();
        let e = s.kilovolts("V_c", 0.8).unwrap_err().to_string();
        assert!(e.starts_with("V_c = inf V is not a finite, non-zero voltage"), "{e}");
        assert!(e.contains("--mu 1e306 Pa, --eps-r 3 and --thickness 1e300 m"), "{e}");
        let tiny = VoltageScale::new(1e-300, 3.0, 1e-300).unwrap();
        assert!(tiny.kilovolts("V_c", 0.8).is_err());
    }
}
