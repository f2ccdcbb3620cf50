//! The linear theory's figures (docs/model.md 5.2), computed from the model and kept as plain
//! structs, so that writing them (`crate::io::csv`) and plotting them never touch the physics:
//! - [`PrecursorFigure`]: the precursor w(X1, X2) and the dispersion relation sigma(k) of one field
//!   (the paper's Figs. 2 and 3b), CSV `k,sigma`;
//! - [`Landscape`]: psi/mu = phi(lambda3) + a(lambda3) |grad lambda3|^2 along the unstable direction
//!   over (lambda3, |grad lambda3|), one panel per field (Fig. 6), CSV `e,lambda3,grad,psi`;
//! - [`ThresholdMap`]: E_c (4.1) of a constrained film and its unstable direction over a
//!   (lambda1, lambda2) grid, CSV `lambda1,lambda2,e_c,direction`;
//! - [`FailureMap`]: the failure field and mechanism of an unconstrained equibiaxial film over
//!   (dead load, material parameter), CSV `dead_load,PARAMETER,e_failure,mechanism,e_c,e_hessian`.
//!
//! A map given [`PhysicalUnits`] keeps its dimensionless points and is written and drawn with its
//! fields in kV and its dead loads in kPa ([`field_in`](super::units::field_in),
//! [`load_in`](super::units::load_in)).

use super::figures::linspace;
use super::units::PhysicalUnits;
use crate::model::stability::{energy_along, Linearisation};
use crate::model::{
    constrained_onset, Branch, Closure, Direction, Film, Material, Mechanism, ModelError, Precursor, Result,
    UnconstrainedOnset,
};

/// The name of a direction in CSV and JSON.
pub fn direction_name(d: Direction) -> &'static str {
    match d {
        Direction::X1 => "x1",
        Direction::X2 => "x2",
        Direction::Both => "both",
    }
}

/// The precursor of one field and what its plot shows.
#[derive(Clone, Debug, PartialEq)]
pub struct PrecursorFigure {
    /// title, naming the film
    pub title: String,
    /// the linear theory at the field
    pub precursor: Precursor,
    /// the regularisation beta (0 for the paper's model)
    pub beta: f64,
}

/// Wavelengths of the precursor across the field panel.
pub const PRECURSOR_WAVELENGTHS: f64 = 4.0;

impl PrecursorFigure {
    /// The wavenumber the field panel shows and what it is: the fastest mode with beta > 0
    /// where it grows, else the neutral one of beta = 0 (the SM's precursor); none below E_c.
    pub fn shown_wavenumber(&self) -> Option<(f64, &'static str)> {
        let p = &self.precursor;
        let fastest = p
            .fastest
            .and_then(|f| f.fastest_wavenumber.zip(f.fastest_growth_rate))
            .filter(|&(_, s)| s > 0.0);
        match fastest {
            Some((k, _)) => Some((k, "fastest")),
            None => p.neutral_wavenumber.map(|k| (k, "neutral, β = 0")),
        }
    }

    /// The wavenumber range of the dispersion panel: for a stable direction (a >= 0) to where
    /// the gradient term is twice phi''; above E_c past the growing band: twice k_n with beta = 0,
    /// 1.3 times the band's upper edge with beta > 0 (twice k_f if the band has not opened).
    pub fn k_max(&self) -> f64 {
        let lin = self.precursor.linearisation();
        let (a, phi2, beta) = (lin.unstable_coefficient(), lin.phi2, self.beta);
        let k = match (lin.fastest(beta), lin.neutral_wavenumber()) {
            _ if a >= 0.0 => (phi2.abs() / a.max(1e-12)).sqrt(),
            (Some(f), _) => {
                // sigma = 0 at 2 beta q^2 + 2 a q + phi'' = 0, q = k^2: the larger root
                let disc = a * a - 2.0 * beta * phi2;
                if disc > 0.0 {
                    1.3 * ((-a + disc.sqrt()) / (2.0 * beta)).sqrt()
                } else {
                    2.0 * f.wavenumber
                }
            }
            (None, Some(k_n)) => 2.0 * k_n,
            (None, None) => 1.0,
        };
        k.max(1e-3)
    }

    /// sigma(k) along the unstable direction at `points` wavenumbers from 0 to [`Self::k_max`].
    pub fn dispersion(&self, points: usize) -> Vec<(f64, f64)> {
        let lin = self.precursor.linearisation();
        linspace(0.0, self.k_max(), points)
            .into_iter()
            .map(|k| (k, lin.sigma_along(self.beta, k)))
            .collect()
    }
}

/// One field of the energy landscape.
#[derive(Clone, Debug, PartialEq)]
pub struct LandscapePanel {
    /// the field E
    pub e: f64,
    /// the homogeneous state lambda3^0(E)
    pub lambda3_0: f64,
    /// the unstable direction at E, along which the gradient is taken (it can change with E:
    /// a fixed-lambda1 film's in-plane stretches move along its branch)
    pub direction: Direction,
    /// psi/mu at (`lambda3[i]`, `grad[j]`), index j * lambda3.len() + i
    pub psi: Vec<f64>,
}

/// psi/mu over (lambda3, |grad lambda3|) for several fields (Fig. 6).
#[derive(Clone, Debug, PartialEq)]
pub struct Landscape {
    /// title, naming the film
    pub title: String,
    /// the film's E_c
    pub e_c: f64,
    /// the lambda3 axis
    pub lambda3: Vec<f64>,
    /// the |grad lambda3| axis, from 0 (the Hessian plane)
    pub grad: Vec<f64>,
    /// one panel per field
    pub panels: Vec<LandscapePanel>,
}

impl Landscape {
    /// The landscape of `film` at `fields` on `points` x `points` samples. The lambda3 axis spans
    /// each field's homogeneous state widened by its sqrt(2 / phi'') each side (phi rises by
    /// about 1 over it; below, by half the state at most), the fields' ranges joined;
    /// the gradient axis runs from 0 to 1 / sqrt(max |a|) (the gradient term reaches about 1).
    pub fn new(title: String, film: &Film, fields: &[f64], points: usize) -> Result<Self> {
        if fields.is_empty() {
            return Err(ModelError::InvalidParameter {
                name: "number of fields",
                value: 0.0,
                allowed: "a landscape needs at least one",
            });
        }
        let lins = fields
            .iter()
            .map(|&e| Linearisation::at(film, e))
            .collect::<Result<Vec<_>>>()?;
        let (mut lo, mut hi, mut a_max) = (f64::INFINITY, f64::NEG_INFINITY, 0.0f64);
        for l in &lins {
            // each field's own range: the hull of ranges inside the material's domain (an
            // interval in lambda3) lies inside it too, where one field's width about another's
            // state might not
            let width = (2.0 / l.phi2.abs()).sqrt();
            lo = lo.min((l.lambda3 - width).max(0.5 * l.lambda3));
            hi = hi.max(l.lambda3 + width);
            a_max = a_max.max(l.unstable_coefficient().abs());
        }
        let lambda3 = linspace(lo, hi, points);
        let grad = linspace(0.0, 1.0 / a_max.max(1e-6).sqrt(), points);
        let panels = lins
            .iter()
            .map(|l| {
                let mut psi = Vec::with_capacity(lambda3.len() * grad.len());
                for &g in &grad {
                    for &x in &lambda3 {
                        psi.push(energy_along(film, l.direction, l.e, x, g)?);
                    }
                }
                Ok(LandscapePanel {
                    e: l.e,
                    lambda3_0: l.lambda3,
                    direction: l.direction,
                    psi,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Self {
            title,
            e_c: film.onset_field()?,
            lambda3,
            grad,
            panels,
        })
    }
}

/// E_c and the unstable direction of a constrained film at one pre-stretch.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MapPoint {
    /// pre-stretch along X1
    pub lambda1: f64,
    /// pre-stretch along X2
    pub lambda2: f64,
    /// the creasing threshold
    pub e_c: f64,
    /// which wavevectors go unstable
    pub direction: Direction,
}

/// E_c over a (lambda1, lambda2) grid of a constrained film.
#[derive(Clone, Debug, PartialEq)]
pub struct ThresholdMap {
    /// title, naming the material
    pub title: String,
    /// the lambda1 axis
    pub lambda1: Vec<f64>,
    /// the lambda2 axis
    pub lambda2: Vec<f64>,
    /// the points, index j * lambda1.len() + i for (`lambda1[i]`, `lambda2[j]`)
    pub points: Vec<MapPoint>,
    /// the units E_c is written and drawn in (kV); none: dimensionless
    pub units: Option<PhysicalUnits>,
}

impl ThresholdMap {
    /// [`constrained_onset`] on `points` x `points` pre-stretches spanning `lambda1` and `lambda2`
    /// (incompressible (4.1) without `kappa`).
    pub fn constrained(
        material: &Material,
        lambda1: (f64, f64),
        lambda2: (f64, f64),
        points: usize,
        kappa: Option<f64>,
    ) -> Result<Self> {
        let (l1, l2) = (
            linspace(lambda1.0, lambda1.1, points),
            linspace(lambda2.0, lambda2.1, points),
        );
        let mut out = Vec::with_capacity(l1.len() * l2.len());
        for &b in &l2 {
            for &a in &l1 {
                let o = constrained_onset(material, a, b, kappa)?;
                out.push(MapPoint {
                    lambda1: a,
                    lambda2: b,
                    e_c: o.e_c,
                    direction: o.unstable_direction,
                });
            }
        }
        let compressibility = kappa.map_or("incompressible".to_string(), |k| format!("κ = {k}"));
        Ok(Self {
            title: format!("Creasing threshold E_c, constrained film, {material}, {compressibility}"),
            lambda1: l1,
            lambda2: l2,
            points: out,
            units: None,
        })
    }

    /// The map written and drawn in `units` (E_c in kV), or dimensionless with none.
    pub fn in_units(self, units: Option<PhysicalUnits>) -> Self {
        Self { units, ..self }
    }
}

/// The failure of an unconstrained film at one dead load and material parameter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FailurePoint {
    /// the equibiaxial dead load s
    pub dead_load: f64,
    /// the material parameter
    pub parameter: f64,
    /// the onset along the branch; none where the model finds none (e.g. a lock comes first)
    pub onset: Option<UnconstrainedOnset>,
}

impl FailurePoint {
    /// The field of the first failure: the Hessian peak for snap-through, else E_c.
    pub fn e_failure(&self) -> Option<f64> {
        self.onset.map(|o| match o.mechanism {
            Mechanism::SnapThrough => o.e_hessian.unwrap_or(o.e_c),
            Mechanism::CatastrophicThinning => o.e_c,
        })
    }
}

/// The failure field and mechanism of an unconstrained equibiaxial film over (dead load,
/// material parameter).
#[derive(Clone, Debug, PartialEq)]
pub struct FailureMap {
    /// title, naming the material family
    pub title: String,
    /// the material parameter's name, e.g. `jm`
    pub parameter: String,
    /// the dead-load axis
    pub dead_load: Vec<f64>,
    /// the parameter axis
    pub parameters: Vec<f64>,
    /// index j * dead_load.len() + i for (`dead_load[i]`, `parameters[j]`)
    pub points: Vec<FailurePoint>,
    /// the units fields and dead loads are written and drawn in (kV, kPa); none: dimensionless
    pub units: Option<PhysicalUnits>,
}

impl FailureMap {
    /// [`Branch::onset`] of the equibiaxial closure on `points` x `points` samples of the dead
    /// loads and of the parameter of `family` (which gives the material at a parameter value).
    pub fn equibiaxial(
        title: String,
        parameter: String,
        family: impl Fn(f64) -> Result<Material>,
        dead_load: (f64, f64),
        range: (f64, f64),
        points: usize,
    ) -> Result<Self> {
        let (loads, params) = (
            linspace(dead_load.0, dead_load.1, points),
            linspace(range.0, range.1, points),
        );
        let mut out = Vec::with_capacity(loads.len() * params.len());
        for &v in &params {
            let material = family(v)?;
            for &s in &loads {
                let onset = match Branch::new(material, Closure::Equibiaxial { dead_load: s })?.onset() {
                    Ok(o) => Some(o),
                    Err(
                        ModelError::NoRoot { .. }
                        | ModelError::DomainTooNarrow { .. }
                        | ModelError::OutsideDomain { .. },
                    ) => None,
                    Err(e) => return Err(e),
                };
                out.push(FailurePoint {
                    dead_load: s,
                    parameter: v,
                    onset,
                });
            }
        }
        Ok(Self {
            title,
            parameter,
            dead_load: loads,
            parameters: params,
            points: out,
            units: None,
        })
    }

    /// The map written and drawn in `units` (fields in kV, dead loads in kPa), or dimensionless
    /// with none.
    pub fn in_units(self, units: Option<PhysicalUnits>) -> Self {
        Self { units, ..self }
    }
}
