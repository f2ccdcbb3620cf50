//! Dimensional quantities for output: parsing `20.5kPa`, `0.5mm`, and the voltage scale of MODEL 1,
//! V = E h sqrt(mu/eps), eps = eps_r eps_0.

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::number::Num;
use crate::paper::units::PhysicalUnits;

/// Vacuum permittivity eps_0 in F/m (CODATA 2018).
pub const VACUUM_PERMITTIVITY: f64 = 8.854_187_812_8e-12;

/// Boltzmann's constant k_B in J/K (exact in the SI since 2019).
pub const BOLTZMANN: f64 = 1.380_649e-23;

/// What a dimensional value measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dimension {
    /// a stress or a modulus, in Pa
    Stress,
    /// a length, in m
    Length,
    /// a time, in s
    Time,
    /// a voltage, in V
    Voltage,
    /// an electric field, in V/m
    Field,
    /// a temperature, in K
    Temperature,
}

impl Dimension {
    /// Its name with an article, as messages use it: "a stress".
    pub fn name(self) -> &'static str {
        match self {
            Dimension::Stress => "a stress",
            Dimension::Length => "a length",
            Dimension::Time => "a time",
            Dimension::Voltage => "a voltage",
            Dimension::Field => "a field",
            Dimension::Temperature => "a temperature",
        }
    }

    /// The units of this dimension, comma-separated, in the order of [`UNITS`].
    pub fn units(self) -> String {
        UNITS
            .iter()
            .filter(|u| u.dimension == self)
            .map(|u| u.name)
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// A unit: `value name` is `value x factor x 10^exponent` in the SI unit of its dimension.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Unit {
    /// as written after the number
    pub name: &'static str,
    /// what it measures
    pub dimension: Dimension,
    /// an integer factor (60 for min)
    factor: f64,
    /// the power of ten, applied by an exact multiplication or division (`50um` is exactly 5e-5)
    exponent: i32,
}

const fn unit(name: &'static str, dimension: Dimension, factor: f64, exponent: i32) -> Unit {
    Unit {
        name,
        dimension,
        factor,
        exponent,
    }
}

/// Every unit a quantity may carry.
pub const UNITS: &[Unit] = &[
    unit("Pa", Dimension::Stress, 1.0, 0),
    unit("kPa", Dimension::Stress, 1.0, 3),
    unit("MPa", Dimension::Stress, 1.0, 6),
    unit("m", Dimension::Length, 1.0, 0),
    unit("mm", Dimension::Length, 1.0, -3),
    unit("um", Dimension::Length, 1.0, -6),
    unit("µm", Dimension::Length, 1.0, -6),
    // the Greek mu, which looks the same as the micro sign above
    unit("\u{3bc}m", Dimension::Length, 1.0, -6),
    unit("s", Dimension::Time, 1.0, 0),
    unit("ms", Dimension::Time, 1.0, -3),
    unit("min", Dimension::Time, 60.0, 0),
    unit("V", Dimension::Voltage, 1.0, 0),
    unit("kV", Dimension::Voltage, 1.0, 3),
    unit("V/m", Dimension::Field, 1.0, 0),
    unit("kV/mm", Dimension::Field, 1.0, 6),
    unit("MV/m", Dimension::Field, 1.0, 6),
    unit("V/um", Dimension::Field, 1.0, 6),
    unit("V/µm", Dimension::Field, 1.0, 6),
    unit("V/\u{3bc}m", Dimension::Field, 1.0, 6),
    unit("K", Dimension::Temperature, 1.0, 0),
];

impl Unit {
    /// `value` of this unit in SI.
    pub fn si(&self, value: f64) -> f64 {
        let v = value * self.factor;
        if self.exponent >= 0 {
            v * 10f64.powi(self.exponent)
        } else {
            v / 10f64.powi(-self.exponent)
        }
    }
}

/// Why a text is not `<number> <unit>`.
#[derive(Debug, Clone, PartialEq)]
pub enum Unreadable {
    /// the part before the unit is not a number
    Number(String),
    /// the unit is none of [`UNITS`]
    Unit(String),
}

/// `<number><unit>` (spaces allowed between): the number and its unit. The unit starts at the
/// first letter other than an exponent `e`/`E` (no unit starts with e).
pub fn read_quantity(text: &str) -> Result<(f64, &'static Unit), Unreadable> {
    let t = text.trim();
    let split = t
        .char_indices()
        .find(|&(_, c)| c.is_alphabetic() && c != 'e' && c != 'E')
        .map_or(t.len(), |(k, _)| k);
    let (number, name) = (t[..split].trim(), t[split..].trim());
    let value: f64 = number.parse().map_err(|_| Unreadable::Number(number.to_string()))?;
    let unit = UNITS
        .iter()
        .find(|u| u.name == name)
        .ok_or_else(|| Unreadable::Unit(name.to_string()))?;
    Ok((value, unit))
}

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
    /// Some of the three inputs of a voltage scale, not all.
    #[error("{} go together for dimensional output: missing {}", names_of(names), missing.join(", "))]
    Incomplete {
        /// the inputs' names as the caller spells them (flags, keyword arguments)
        names: [&'static str; 3],
        /// those not given
        missing: Vec<&'static str>,
    },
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

/// Parse `<number><unit>` of `dimension` into SI, finite and > 0.
fn parse_quantity(
    text: &str,
    what: &'static str,
    example: &'static str,
    dimension: Dimension,
) -> Result<f64, UnitError> {
    let bad_unit = |unit: String| UnitError::BadUnit {
        what,
        text: text.to_string(),
        unit,
        allowed: dimension.units(),
    };
    let si = match read_quantity(text) {
        Ok((value, unit)) if unit.dimension == dimension => unit.si(value),
        Ok((_, unit)) => return Err(bad_unit(unit.name.to_string())),
        Err(Unreadable::Unit(unit)) => return Err(bad_unit(unit)),
        Err(Unreadable::Number(number)) => {
            return Err(UnitError::BadNumber {
                what,
                text: text.to_string(),
                number,
                example,
            })
        }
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
    parse_quantity(text, "shear modulus", "20.5kPa", Dimension::Stress)
}

/// A thickness such as `0.5mm` or `50um`, in m.
pub fn parse_length(text: &str) -> Result<f64, UnitError> {
    parse_quantity(text, "thickness", "0.5mm", Dimension::Length)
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

/// "a, b and c".
fn names_of(names: &[&'static str; 3]) -> String {
    format!("{}, {} and {}", names[0], names[1], names[2])
}

impl VoltageScale {
    /// The scale of `mu_pa`, `eps_r` and `thickness_m` if all three are given, none if none is;
    /// [`UnitError::Incomplete`] naming the missing ones by `names` (mu, eps_r, thickness in the
    /// caller's spelling) otherwise.
    pub fn from_parts(
        mu_pa: Option<f64>,
        eps_r: Option<f64>,
        thickness_m: Option<f64>,
        names: [&'static str; 3],
    ) -> Result<Option<Self>, UnitError> {
        match (mu_pa, eps_r, thickness_m) {
            (None, None, None) => Ok(None),
            (Some(mu), Some(eps_r), Some(h)) => Self::new(mu, eps_r, h).map(Some),
            (mu, eps_r, h) => Err(UnitError::Incomplete {
                names,
                missing: [mu.is_none(), eps_r.is_none(), h.is_none()]
                    .into_iter()
                    .zip(names)
                    .filter_map(|(m, name)| m.then_some(name))
                    .collect(),
            }),
        }
    }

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

    /// The factors a figure or a map is drawn with in kV and kPa: kV per unit field (an error
    /// naming the inputs where even that is not a finite, non-zero number) and kPa per unit
    /// stress.
    pub fn figure_units(&self) -> Result<PhysicalUnits, UnitError> {
        Ok(PhysicalUnits {
            kv_per_e: self.kilovolts("the voltage of E = 1", 1.0)?,
            kpa_per_s: 1e-3 * self.mu_pa,
        })
    }
}

/// The scale a scene is written in: the film's shear modulus, undeformed thickness and relative
/// permittivity, and the relaxation time eta/mu that is one unit of the flow's time, if given.
/// Model values are dimensionless (MODEL 1): E = (V/h) sqrt(eps_r eps_0/mu), lengths in h, stresses
/// in mu, times in eta/mu and the temperature k_B T/(mu h^3) (energies in mu h^3).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Units {
    /// shear modulus mu in Pa
    pub mu_pa: f64,
    /// undeformed thickness h in m
    pub thickness_m: f64,
    /// relative permittivity eps_r
    pub eps_r: f64,
    /// eta/mu in s
    pub relaxation_time_s: Option<f64>,
}

impl Units {
    /// Units from SI values, each finite and > 0, and such that a field, a voltage and an energy
    /// of the model are finite and non-zero in SI; the error names the value or the scale.
    pub fn new(mu_pa: f64, thickness_m: f64, eps_r: f64, relaxation_time_s: Option<f64>) -> Result<Self, UnitError> {
        let scale = VoltageScale::new(mu_pa, eps_r, thickness_m)?;
        scale.kilovolts("the voltage of E = 1", 1.0)?;
        if let Some(tau) = relaxation_time_s.filter(|t| !(t.is_finite() && *t > 0.0)) {
            return Err(UnitError::NotPositive {
                what: "relaxation time (s)",
                text: Num(tau).to_string(),
            });
        }
        let units = Units {
            mu_pa,
            thickness_m,
            eps_r,
            relaxation_time_s,
        };
        let energy = units.energy_j();
        if !(energy.is_finite() && energy > 0.0) {
            return Err(UnitError::NotPositive {
                what: "energy scale mu h^3 (J)",
                text: Num(energy).to_string(),
            });
        }
        Ok(units)
    }

    /// The voltage scale of these units.
    pub fn voltage(&self) -> VoltageScale {
        VoltageScale {
            mu_pa: self.mu_pa,
            eps_r: self.eps_r,
            thickness_m: self.thickness_m,
        }
    }

    /// The field of E = 1 in V/m: sqrt(mu / (eps_r eps_0)).
    pub fn field_v_per_m(&self) -> f64 {
        self.mu_pa.sqrt() / (self.eps_r * VACUUM_PERMITTIVITY).sqrt()
    }

    /// The energy of the model's unit in J: mu h^3.
    fn energy_j(&self) -> f64 {
        self.mu_pa * self.thickness_m.powi(3)
    }

    /// The model's value of `value` in `unit`; `None` for a time without a relaxation time.
    pub fn to_model(&self, value: f64, unit: &Unit) -> Option<f64> {
        let si = unit.si(value);
        Some(match unit.dimension {
            Dimension::Stress => si / self.mu_pa,
            Dimension::Length => si / self.thickness_m,
            Dimension::Time => si / self.relaxation_time_s?,
            Dimension::Voltage => si / self.voltage().volts(1.0),
            Dimension::Field => si / self.field_v_per_m(),
            Dimension::Temperature => BOLTZMANN * si / self.energy_j(),
        })
    }

    /// The voltage of the field `e` in kV.
    pub fn kilovolts(&self, e: f64) -> f64 {
        1e-3 * self.voltage().volts(e)
    }

    /// The field `e` in MV/m (a nominal field V/h for a nominal `e`).
    pub fn megavolts_per_metre(&self, e: f64) -> f64 {
        1e-6 * e * self.field_v_per_m()
    }

    /// The time `t` in s; `None` without a relaxation time.
    pub fn seconds(&self, t: f64) -> Option<f64> {
        self.relaxation_time_s.map(|tau| t * tau)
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
