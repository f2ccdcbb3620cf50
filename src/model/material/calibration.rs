//! How a material's parameters are calibrated to measured loading branches (`thinning fit`):
//! each parameter's admissible range during the fit, where the search for a start looks, the
//! scale its standard error is judged against, and what to do when the data cannot fix it.
//! Plain data, declared in each material's file beside its closed forms.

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
    /// linear in mu at fixed W')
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

/// One calibrated parameter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Calibrated {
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

/// How a material family is calibrated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Calibration {
    /// the material parameters, in the order of the spec string
    pub parameters: &'static [Calibrated],
    /// the order in which the data must fix them (indices into `parameters`)
    pub determination_order: &'static [usize],
    /// the parameters in a help text, e.g. `b and jm`
    pub help: &'static str,
}
