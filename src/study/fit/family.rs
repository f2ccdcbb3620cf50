//! The families `thinning fit` calibrates, as one table: each parameter's name (as in the
//! material's spec string), its admissible range, where the search for a start looks, the scale
//! its standard error is judged against, and what to do when the data cannot fix it.

use crate::model::{Material, Result};

/// Where a parameter may go during a fit; the free variable q of the minimisation maps onto it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Lower {
    /// any real value: theta = q
    Unbounded,
    /// above a fixed bound: theta = bound + exp(q)
    Fixed(f64),
    /// above the largest I - 3 of the data: theta = max(I - 3) + exp(q), so that every point
    /// stays inside the lock of a Gent-type material
    Lock,
}

/// Where the search for a start looks (natural values, or offsets above the lower bound).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Starts {
    /// `count` offsets above the lower bound, 10^a .. 10^b geometrically
    Decades { a: f64, b: f64, count: usize },
    /// these values
    Values(&'static [f64]),
    /// solved in closed form for each start of the other parameters (the shear modulus: V^2 is
    /// linear in mu at fixed W', see [`super::fit`])
    ClosedForm,
}

/// The scale a standard error is judged against: beyond it the data do not determine the parameter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Scale {
    /// the value itself (a positive parameter known to less than 100% is undetermined)
    Relative,
    /// 1 + |value| (B of WLC-Gent enters W through 1 + B and 1 + 2B)
    OnePlusAbs,
}

impl Scale {
    /// The scale at `value`.
    pub fn at(self, value: f64) -> f64 {
        match self {
            Scale::Relative => value.abs(),
            Scale::OnePlusAbs => 1.0 + value.abs(),
        }
    }

    /// How the scale reads in a message.
    pub fn describe(self, name: &str) -> String {
        match self {
            Scale::Relative => format!("{name} itself"),
            Scale::OnePlusAbs => format!("1 + |{name}|"),
        }
    }
}

/// One fitted parameter of the table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParameterSpec {
    /// its name, as in the spec string (`jm`, `n`, `b`) or `mu`
    pub name: &'static str,
    /// its admissible range
    pub lower: Lower,
    /// where the start is searched
    pub starts: Starts,
    /// the scale of its standard error
    pub scale: Scale,
    /// what to do when the data cannot fix it
    pub hint: &'static str,
}

/// Offsets of jm above the data's largest I - 3.
const LOCK_STARTS: Starts = Starts::Decades {
    a: -2.0,
    b: 5.0,
    count: 43,
};

/// Values of B searched for a WLC-Gent start (the singular B = -1 and B = -1/2 left out).
const B_STARTS: &[f64] = &[
    -50.0, -20.0, -10.0, -7.0, -5.0, -3.0, -2.0, -1.5, -1.2, -0.9, -0.75, -0.6, -0.4, -0.2, -0.1, 0.0, 0.1, 0.2, 0.5,
    1.0, 2.0, 5.0, 10.0, 20.0, 50.0,
];

/// Far from the lock every Gent-type material is neo-Hookean.
const NEAR_THE_LOCK: &str = "add points at larger stretch, nearer the lock";

/// The locking parameter of Gent and WLC-Gent.
const JM: ParameterSpec = ParameterSpec {
    name: "jm",
    lower: Lower::Lock,
    starts: LOCK_STARTS,
    scale: Scale::Relative,
    hint: NEAR_THE_LOCK,
};

/// The shear modulus, fitted with physical data (in Pa).
pub const MU: ParameterSpec = ParameterSpec {
    name: "mu",
    lower: Lower::Fixed(0.0),
    starts: Starts::ClosedForm,
    scale: Scale::Relative,
    hint: "give more points, or points at higher voltage",
};

/// A material family that can be fitted.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Family {
    /// Gent, jm
    Gent,
    /// five-term Arruda-Boyce, n (real)
    ArrudaBoyce,
    /// WLC-Gent, b and jm
    WlcGent,
}

impl Family {
    /// Every family, in the order of the command line's list.
    pub const ALL: [Family; 3] = [Family::Gent, Family::ArrudaBoyce, Family::WlcGent];

    /// The family's name, as in a material spec.
    pub fn name(self) -> &'static str {
        match self {
            Family::Gent => "gent",
            Family::ArrudaBoyce => "arruda-boyce",
            Family::WlcGent => "wlc-gent",
        }
    }

    /// The material parameters, in the order of the spec string.
    pub fn parameters(self) -> &'static [ParameterSpec] {
        const N: ParameterSpec = ParameterSpec {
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
        const B: ParameterSpec = ParameterSpec {
            name: "b",
            lower: Lower::Unbounded,
            starts: Starts::Values(B_STARTS),
            scale: Scale::OnePlusAbs,
            hint: "far from the lock W' depends on b and jm only through (1 + b) jm: add points nearer the lock, or fit gent",
        };
        match self {
            Family::Gent => &[JM],
            Family::ArrudaBoyce => &[N],
            Family::WlcGent => &[B, JM],
        }
    }

    /// The order in which the data must fix the parameters (indices into
    /// [`Family::parameters`]): the Gent locking parameter before the WLC correction B, which
    /// only modifies it.
    pub fn determination_order(self) -> &'static [usize] {
        match self {
            Family::Gent | Family::ArrudaBoyce => &[0],
            Family::WlcGent => &[1, 0],
        }
    }

    /// The material with these parameter values (in the order of [`Family::parameters`]).
    pub fn material(self, values: &[f64]) -> Result<Material> {
        match (self, values) {
            (Family::Gent, &[jm]) => Material::gent(jm),
            (Family::ArrudaBoyce, &[n]) => Material::arruda_boyce(n),
            (Family::WlcGent, &[b, jm]) => Material::wlc_gent(b, jm),
            _ => panic!("{} takes {} parameters", self.name(), self.parameters().len()),
        }
    }
}
