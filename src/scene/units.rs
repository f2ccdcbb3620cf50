//! A scene's `[units]` and its values with units: `dt = "0.01 s"`, `length = ["10 mm", "10 mm"]`,
//! `points = [["0 s", "20 kV"], ...]`, each turned into the model's dimensionless number once, at
//! validation ([`Units::to_model`]). A plain number keeps its dimensionless meaning.

use std::cell::RefCell;
use std::fmt;

use serde::de::{self, Visitor};
use serde::{Deserialize, Deserializer};

use crate::io::toml::TomlError;
use crate::io::units::{read_quantity, Dimension, Units, Unreadable};

use super::{invalid, SceneError};

/// A value of a dimensional key: a plain (dimensionless) number, or a number with a unit.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum Dimensional {
    /// the model's value
    Number(f64),
    /// `<number> <unit>`, as written
    Text(String),
}

impl Default for Dimensional {
    fn default() -> Self {
        Dimensional::Number(0.0)
    }
}

impl<'de> Deserialize<'de> for Dimensional {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Either;
        impl Visitor<'_> for Either {
            type Value = Dimensional;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number, or a string of a number and a unit such as \"0.01 s\"")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Dimensional, E> {
                Ok(Dimensional::Number(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Dimensional, E> {
                Ok(Dimensional::Number(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Dimensional, E> {
                Ok(Dimensional::Number(v as f64))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Dimensional, E> {
                Ok(Dimensional::Text(v.to_string()))
            }
        }
        deserializer.deserialize_any(Either)
    }
}

/// `e`, a type error of a scene, with what the key takes where a unit is the likely slip: a string
/// at a key of a plain number (only the keys of [`Dimensional`] take units), or a plain number at
/// a `[units]` entry that needs one.
pub(super) fn hint(e: TomlError) -> TomlError {
    let why = if e.message.starts_with("invalid type: string") && e.message.ends_with("expected f64") {
        format!(": {} is dimensionless and takes a plain number, without a unit", e.key)
    } else if e.key.starts_with("units.") && e.message.ends_with("expected a string") {
        format!(": {} takes a number with a unit, e.g. \"40 kPa\" or \"1 mm\"", e.key)
    } else {
        return e;
    };
    TomlError {
        message: format!("{}{why}", e.message),
        ..e
    }
}

/// `[units]` as written: `mu`, `thickness`, `eps_r` together, `relaxation_time` optional.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct UnitsSection {
    /// shear modulus with a unit, e.g. "40 kPa"
    mu: Option<String>,
    /// undeformed thickness with a unit, e.g. "1 mm"
    thickness: Option<String>,
    /// relative permittivity
    eps_r: Option<f64>,
    /// eta/mu with a unit, e.g. "0.5 s"
    relaxation_time: Option<String>,
}

/// `text`, which must be a quantity of `dimension`, in SI; the error names `key`.
fn si_of(key: &str, text: &str, dimension: Dimension) -> Result<f64, SceneError> {
    let (value, unit) = read(key, text, &[dimension])?;
    let si = unit.si(value);
    if si.is_finite() && si > 0.0 {
        Ok(si)
    } else {
        Err(invalid(key, format!("'{text}' must be finite and > 0")))
    }
}

/// `text` read as `<number> <unit>` with a unit of one of `dimensions`; the error names `key`,
/// what the text is and what the key needs.
fn read(key: &str, text: &str, dimensions: &[Dimension]) -> Result<(f64, &'static crate::io::units::Unit), SceneError> {
    let needs = dimensions.iter().map(|d| d.name()).collect::<Vec<_>>().join(" or ");
    let allowed = dimensions.iter().map(|d| d.units()).collect::<Vec<_>>().join(", ");
    match read_quantity(text) {
        Ok((value, unit)) if dimensions.contains(&unit.dimension) => Ok((value, unit)),
        Ok((_, unit)) => Err(invalid(
            key,
            format!("'{text}' is {}; {key} needs {needs} ({allowed})", unit.dimension.name()),
        )),
        Err(Unreadable::Unit(u)) if u.is_empty() => Err(invalid(
            key,
            format!("'{text}' has no unit; {key} needs {needs} ({allowed}), or a plain number"),
        )),
        Err(Unreadable::Unit(u)) => Err(invalid(
            key,
            format!("'{text}': unknown unit '{u}'; {key} needs {needs} ({allowed})"),
        )),
        Err(Unreadable::Number(n)) => Err(invalid(
            key,
            format!(
                "'{text}': '{n}' is not a number (expected e.g. \"{}\")",
                example(dimensions[0])
            ),
        )),
    }
}

/// A value of `dimension` as a scene would write it.
fn example(dimension: Dimension) -> &'static str {
    match dimension {
        Dimension::Stress => "5 kPa",
        Dimension::Length => "10 mm",
        Dimension::Time => "0.01 s",
        Dimension::Voltage => "12 kV",
        Dimension::Field => "30 MV/m",
        Dimension::Temperature => "300 K",
    }
}

impl UnitsSection {
    /// The units, if the section gives them: mu, thickness and eps_r all or none.
    pub(super) fn validate(&self) -> Result<Option<Units>, SceneError> {
        let (mu, thickness, eps_r) = match (&self.mu, &self.thickness, self.eps_r) {
            (None, None, None) if self.relaxation_time.is_none() => return Ok(None),
            (Some(mu), Some(h), Some(eps_r)) => (mu, h, eps_r),
            _ => {
                let missing: Vec<&str> = [
                    (self.mu.is_none(), "mu"),
                    (self.thickness.is_none(), "thickness"),
                    (self.eps_r.is_none(), "eps_r"),
                ]
                .into_iter()
                .filter_map(|(m, k)| m.then_some(k))
                .collect();
                return Err(invalid(
                    "units",
                    format!("mu, thickness and eps_r go together: missing {}", missing.join(", ")),
                ));
            }
        };
        let mu_pa = si_of("units.mu", mu, Dimension::Stress)?;
        let thickness_m = si_of("units.thickness", thickness, Dimension::Length)?;
        if !(eps_r.is_finite() && eps_r > 0.0) {
            return Err(invalid(
                "units.eps_r",
                format!("must be finite and > 0 (got {})", crate::number::Num(eps_r)),
            ));
        }
        let tau = self
            .relaxation_time
            .as_deref()
            .map(|t| si_of("units.relaxation_time", t, Dimension::Time))
            .transpose()?;
        Units::new(mu_pa, thickness_m, eps_r, tau).map(Some).map_err(|_| {
            invalid(
                "units",
                format!(
                    "mu = '{mu}', thickness = '{thickness}' and eps_r = {} make a voltage or an energy \
                     (mu h^3) of the model that is not a finite, non-zero number in SI",
                    crate::number::Num(eps_r)
                ),
            )
        })
    }
}

/// How a scene's dimensional values become the model's: through its units, if it has them. It
/// keeps what was written at each key it converted, for the errors about the converted values.
#[derive(Debug)]
pub(super) struct Convert {
    units: Option<Units>,
    written: RefCell<Vec<(String, String)>>,
}

impl Convert {
    /// A converter through `units`.
    pub(super) fn new(units: Option<Units>) -> Self {
        Convert {
            units,
            written: RefCell::new(Vec::new()),
        }
    }

    /// The units it converts through.
    pub(super) fn units(&self) -> Option<Units> {
        self.units
    }

    /// `error`, which may be about a value converted from a unit, with what was written there:
    /// `must be finite and > 0 (got -0.02)` is then followed by `; written "-0.01 s"`.
    pub(super) fn as_written(&self, error: SceneError) -> SceneError {
        match error {
            SceneError::Invalid { key, message } => {
                let texts: Vec<String> = self
                    .written
                    .borrow()
                    .iter()
                    .filter(|(k, _)| *k == key)
                    .map(|(_, t)| format!("'{t}'"))
                    .collect();
                let message = if texts.is_empty() || message.contains(texts[0].as_str()) {
                    message
                } else {
                    format!("{message}; written {}", texts.join(", "))
                };
                SceneError::Invalid { key, message }
            }
            other => other,
        }
    }

    /// The model's value of `value` at `key`, which measures one of `dimensions`.
    pub(super) fn value(&self, key: &str, value: &Dimensional, dimensions: &[Dimension]) -> Result<f64, SceneError> {
        let text = match value {
            Dimensional::Number(v) => return Ok(*v),
            Dimensional::Text(text) => text,
        };
        let (number, unit) = read(key, text, dimensions)?;
        self.written.borrow_mut().push((key.to_string(), text.clone()));
        let Some(units) = &self.units else {
            return Err(invalid(
                key,
                format!("'{text}' has a unit: a scene with units needs a [units] section with mu, thickness and eps_r"),
            ));
        };
        units.to_model(number, unit).ok_or_else(|| {
            invalid(
                key,
                format!(
                    "'{text}' is a time: [units] needs relaxation_time (eta/mu, e.g. \"0.5 s\") to turn it into the flow's time"
                ),
            )
        })
    }

    /// [`Convert::value`] of an optional value.
    pub(super) fn option(
        &self,
        key: &str,
        value: &Option<Dimensional>,
        dimension: Dimension,
    ) -> Result<Option<f64>, SceneError> {
        value.as_ref().map(|v| self.value(key, v, &[dimension])).transpose()
    }
}
