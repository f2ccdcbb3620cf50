//! Calibration of a material to measured homogeneous loading branches of an unconstrained film
//! (the SM's "best simultaneous fit" of WLC-Gent to the pull-in curves of Fig. 5).
//!
//! Each point is a loading stretch lambda, a load and the field measured there. The model value is
//! the branch E0 (4.2) of that load (or its fixed-lambda1 counterpart), E0^2 = a W'(I) - b with
//! (I, a, b) from [`Branch::e0_squared_terms`]; the residual is E0 - e, and Levenberg-Marquardt
//! (`lm`) minimises their sum of squares over the family's parameters, several loads at once.
//!
//! Physical data ([`Units::Physical`]) are voltages in kV at loads given as nominal stresses in
//! Pa; the shear modulus mu is fitted too. A load S enters as the dimensionless s = S/mu of the
//! branch, so the loads move with mu; the model voltage is V = h sqrt(mu/eps) E0 (MODEL 1), i.e.
//! V^2 = (h^2/eps) (mu a W' - S b1) with b1 = b/s, and the residual is V - V_measured in kV.
//!
//! Derivatives with respect to the parameters are analytic ([`Material::w1_parameter_gradient`]):
//! dE0/dp = a (dW'/dp) / (2 E0), dV/dmu = k a W' / (2 sqrt(mu) E0), k = h / sqrt(eps).
//! Bounds are kept by the parametrisation (jm = max(I - 3) + exp(q): every point inside the lock;
//! n = 1 + exp(q); mu = exp(q)) and by refusing trial points outside a material's domain.
//! At the optimum, the covariance is s^2 (J^T J)^-1 with s^2 = ||r||^2 / (m - p), from the QR of
//! the Jacobian in the natural parameters.

mod checks;
mod error;
mod family;
mod lm;

pub use error::{FitError, Off, Quantity, Stray};
pub use family::{Family, MU};

use checks::{check_bounds, check_determined, standard_errors};

use faer::Mat;
use serde::Serialize;

use crate::model::material::calibration::{Calibrated, Lower, Starts};
use crate::model::{Branch, Closure, Material, Mechanism, ModelError};

/// How the in-plane stretches follow the loading stretch during the measurement.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Loading {
    /// lambda1 = lambda2 = lambda, equal dead loads s
    Equibiaxial,
    /// lambda1 fixed, loading stretch lambda2, traction s2
    FixedLambda1 {
        /// the fixed stretch
        lambda1: f64,
    },
}

impl Loading {
    /// The closure of the branch under the dimensionless load `s`.
    pub fn closure(self, s: f64) -> Closure {
        match self {
            Loading::Equibiaxial => Closure::Equibiaxial { dead_load: s },
            Loading::FixedLambda1 { lambda1 } => Closure::FixedLambda1 { lambda1, traction: s },
        }
    }
}

/// The units of the loads and measured values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Units {
    /// loads over mu, fields E = sqrt(eps/mu) V/h: the material alone is fitted
    Dimensionless,
    /// loads in Pa (nominal stress), voltages in kV: mu is fitted too
    Physical {
        /// kV per unit field at mu = 1 Pa: h / sqrt(eps_r eps_0) / 1000, so V = kv_scale sqrt(mu) E
        kv_scale: f64,
    },
}

impl Units {
    /// The field `e` as the data give it: e itself, or the voltage in kV at the shear modulus
    /// `mu` (Pa) of physical data.
    pub fn value(self, e: f64, mu: Option<f64>) -> f64 {
        match (self, mu) {
            (Units::Physical { kv_scale }, Some(mu)) => kv_scale * mu.sqrt() * e,
            _ => e,
        }
    }
}

/// One measured point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Point {
    /// the load: dead load s (equibiaxial) or traction s2 (fixed-lambda1), over mu or in Pa
    pub load: f64,
    /// the loading stretch: lambda (equibiaxial) or lambda2 (fixed-lambda1)
    pub stretch: f64,
    /// the field e, or the voltage in kV
    pub value: f64,
}

/// A validated data set.
#[derive(Clone, Debug, PartialEq)]
pub struct Data {
    loading: Loading,
    units: Units,
    points: Vec<Point>,
}

impl Data {
    /// The data, each point checked: loads finite, stretches finite and positive, values finite
    /// and positive (E0 has an infinite slope in the parameters where it vanishes, at the
    /// unloaded stretch: the dead load carries that point).
    pub fn new(loading: Loading, units: Units, points: Vec<Point>) -> Result<Self, FitError> {
        if let Loading::FixedLambda1 { lambda1 } = loading {
            crate::model::error::positive("lambda1", lambda1)?;
        }
        for (index, p) in points.iter().enumerate() {
            let bad = |quantity, value, allowed| FitError::BadPoint {
                index,
                quantity,
                value,
                allowed,
            };
            if !p.load.is_finite() {
                return Err(bad(Quantity::Load, p.load, "a load must be finite"));
            }
            if !(p.stretch.is_finite() && p.stretch > 0.0) {
                return Err(bad(Quantity::Stretch, p.stretch, "a stretch must be finite and > 0"));
            }
            if !(p.value.is_finite() && p.value > 0.0) {
                return Err(bad(
                    Quantity::Value,
                    p.value,
                    "the field (voltage) must be finite and > 0: a point at zero field is the unloaded state, set by the load",
                ));
            }
        }
        Ok(Self { loading, units, points })
    }

    /// The loading.
    pub fn loading(&self) -> Loading {
        self.loading
    }

    /// The units.
    pub fn units(&self) -> Units {
        self.units
    }

    /// The points.
    pub fn points(&self) -> &[Point] {
        &self.points
    }

    /// The distinct loads, in the order they first appear.
    pub fn loads(&self) -> Vec<f64> {
        let mut loads: Vec<f64> = Vec::new();
        for p in &self.points {
            if !loads.contains(&p.load) {
                loads.push(p.load);
            }
        }
        loads
    }
}

/// A fitted parameter with its standard error.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Parameter {
    /// its name (`jm`, `n`, `b`, or `mu` in Pa)
    #[serde(skip)]
    pub name: &'static str,
    /// the best value
    pub value: f64,
    /// its standard error, sqrt of the diagonal of s^2 (J^T J)^-1
    pub stderr: f64,
}

/// The predicted end of one fitted branch.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Failure {
    /// the load as in the data
    pub load: f64,
    /// the dimensionless load s of the branch
    pub s: f64,
    /// whichever comes first: the crossing with E_c or the Hessian peak
    pub mechanism: Mechanism,
    /// the loading stretch there
    pub lambda: f64,
    /// the field there
    pub e: f64,
}

/// The result of a fit.
#[derive(Clone, Debug, PartialEq)]
pub struct Fit {
    /// the family fitted
    pub family: Family,
    /// the fitted material (mu = 1)
    pub material: Material,
    /// the fitted shear modulus in Pa (physical data only)
    pub mu_pa: Option<f64>,
    /// the material's parameters in spec order, then mu (physical data)
    pub parameters: Vec<Parameter>,
    /// sqrt(mean of the squared residuals), in the data's units (e, or kV)
    pub rms_residual: f64,
    /// the number of points
    pub points: usize,
    /// Levenberg-Marquardt steps taken
    pub iterations: usize,
}

impl Fit {
    /// The dimensionless load of the branch through `load` (as given in the data).
    pub fn dimensionless_load(&self, load: f64) -> f64 {
        load / self.mu_pa.unwrap_or(1.0)
    }

    /// The field `e` in the data's units: e itself, or the voltage in kV.
    pub fn in_data_units(&self, data: &Data, e: f64) -> f64 {
        data.units.value(e, self.mu_pa)
    }

    /// The fitted branch of each load of `data`, in the order of [`Data::loads`].
    pub fn branches(&self, data: &Data) -> Result<Vec<(f64, Branch)>, ModelError> {
        data.loads()
            .into_iter()
            .map(|load| {
                let closure = data.loading.closure(self.dimensionless_load(load));
                Ok((load, Branch::new(self.material, closure)?))
            })
            .collect()
    }

    /// The predicted failure of each fitted branch: the first of its crossing with the E_c curve
    /// and its Hessian peak ([`Branch::onset`]).
    pub fn failures(&self, data: &Data) -> Result<Vec<Failure>, FitError> {
        self.branches(data)?
            .into_iter()
            .map(|(load, branch)| {
                let onset = branch.onset().map_err(|source| FitError::NoFailure { load, source })?;
                let (lambda, e) = match (onset.mechanism, onset.lambda_hessian, onset.e_hessian) {
                    (Mechanism::SnapThrough, Some(l), Some(e)) => (l, e),
                    _ => (onset.lambda_at_onset, onset.e_c),
                };
                Ok(Failure {
                    load,
                    s: self.dimensionless_load(load),
                    mechanism: onset.mechanism,
                    lambda,
                    e,
                })
            })
            .collect()
    }
}

/// The fitting problem: the data, the parameters and their ranges.
struct Problem<'a> {
    family: Family,
    data: &'a Data,
    specs: Vec<Calibrated>,
    lowers: Vec<Option<f64>>,
    /// the point of the largest I - 3, which sets the lock bound
    lock_at: Option<usize>,
}

/// E0 at a point and what its derivatives need: (E0, a, W', dW'/dp) with E0^2 = a W' - b.
type OnBranch = (f64, f64, f64, Vec<f64>);

impl<'a> Problem<'a> {
    fn new(family: Family, data: &'a Data) -> Result<Self, FitError> {
        let mut specs = family.parameters().to_vec();
        if let Units::Physical { .. } = data.units {
            specs.push(MU);
        }
        // the largest I - 3 of the data (I depends on the kinematics alone, not on the material)
        let excess = data
            .points
            .iter()
            .map(|p| {
                Ok(Branch::new(Material::NeoHookean, data.loading.closure(0.0))?
                    .e0_squared_terms(p.stretch)?
                    .0
                    - 3.0)
            })
            .collect::<Result<Vec<f64>, ModelError>>()?;
        let lock = excess.iter().copied().fold(0.0, f64::max);
        let lock_at = excess.iter().position(|&x| x == lock);
        let lowers = specs
            .iter()
            .map(|s| match s.lower {
                Lower::Unbounded => None,
                Lower::Fixed(b) => Some(b),
                Lower::Lock => Some(lock),
            })
            .collect();
        Ok(Self {
            family,
            data,
            specs,
            lowers,
            lock_at,
        })
    }

    fn materials(&self) -> usize {
        self.family.parameters().len()
    }

    /// The natural parameters of the free variables q, and d theta/d q.
    fn natural(&self, q: &[f64]) -> (Vec<f64>, Vec<f64>) {
        q.iter()
            .zip(&self.lowers)
            .map(|(&q, lower)| match lower {
                None => (q, 1.0),
                Some(b) => (b + q.exp(), q.exp()),
            })
            .unzip()
    }

    /// The free variables of the natural parameters `theta` (inside their ranges).
    fn free(&self, theta: &[f64]) -> Vec<f64> {
        theta
            .iter()
            .zip(&self.lowers)
            .map(|(&t, lower)| match lower {
                None => t,
                Some(b) => (t - b).ln(),
            })
            .collect()
    }

    /// E0 at point `p` on the branch of `material` under the dimensionless load `s`, with what
    /// its derivatives need; or why the point is on no branch of it ([`Off::NoField`] for any
    /// E0^2 <= 0: [`Problem::why_off`] tells a point below its branch).
    fn on_branch(&self, material: Material, s: f64, p: &Point) -> Result<OnBranch, Off> {
        let (i, a, b) = Branch::new(material, self.data.loading.closure(s))?.e0_squared_terms(p.stretch)?;
        let d = material.derivatives(i)?;
        let grad = material.w1_parameter_gradient(i)?;
        let e2 = a * d[1] - b;
        if !(e2 > 0.0 && e2.is_finite()) {
            return Err(Off::NoField { e0_squared: e2 });
        }
        Ok((e2.sqrt(), a, d[1], grad))
    }

    /// Residuals and Jacobian in the natural parameters; `false` where they are not admissible
    /// (a material that cannot be built, a point outside its domain or below its branch).
    fn eval_natural(&self, theta: &[f64], r: &mut [f64], jac: &mut Mat<f64>) -> bool {
        let k = self.materials();
        let Ok(material) = self.family.material(&theta[..k]) else {
            return false;
        };
        let mu = theta.get(k).copied();
        for (row, p) in self.data.points.iter().enumerate() {
            let Ok((e, a, w1, grad)) = self.on_branch(material, p.load / mu.unwrap_or(1.0), p) else {
                return false;
            };
            // dE0/dp = a dW'/dp / (2 E0); in kV with V = kv sqrt(mu) E0
            let (factor, value) = match (self.data.units, mu) {
                (Units::Physical { kv_scale }, Some(mu)) => {
                    let f = kv_scale * mu.sqrt();
                    jac[(row, k)] = kv_scale * a * w1 / (2.0 * mu.sqrt() * e);
                    (f, f * e)
                }
                _ => (1.0, e),
            };
            r[row] = value - p.value;
            for (col, g) in grad.iter().enumerate() {
                jac[(row, col)] = factor * a * g / (2.0 * e);
            }
        }
        true
    }

    /// The cost at the natural parameters, if admissible.
    fn cost(&self, theta: &[f64]) -> Option<f64> {
        let m = self.data.points.len();
        let (mut r, mut jac) = (vec![0.0; m], Mat::<f64>::zeros(m, theta.len()));
        self.eval_natural(theta, &mut r, &mut jac)
            .then(|| r.iter().map(|x| x * x).sum())
    }

    /// The starting grid (natural parameters), each with its best mu (physical data; a material
    /// with none is left out).
    fn grid(&self) -> Vec<Vec<f64>> {
        let k = self.materials();
        let mut grid: Vec<Vec<f64>> = vec![Vec::new()];
        for (spec, lower) in self.specs[..k].iter().zip(&self.lowers) {
            let values: Vec<f64> = match spec.starts {
                Starts::Decades { a, b, count } => (0..count)
                    .map(|j| lower.unwrap_or(0.0) + 10f64.powf(a + (b - a) * j as f64 / (count - 1) as f64))
                    .collect(),
                Starts::Values(v) => v.to_vec(),
                Starts::ClosedForm => unreachable!("only mu is solved in closed form"),
            };
            grid = grid
                .into_iter()
                .flat_map(|g| {
                    values.iter().map(move |&v| {
                        let mut g = g.clone();
                        g.push(v);
                        g
                    })
                })
                .collect();
        }
        if self.specs.len() == k {
            return grid;
        }
        grid.into_iter()
            .filter_map(|mut theta| {
                let mu = self.best_mu(&theta)?;
                theta.push(mu);
                Some(theta)
            })
            .collect()
    }

    /// The best admissible point of the starting grid (natural parameters).
    fn start(&self) -> Result<Vec<f64>, FitError> {
        let grid = self.grid();
        let mut best: Option<(f64, &Vec<f64>)> = None;
        for theta in &grid {
            if let Some(c) = self.cost(theta) {
                if best.as_ref().is_none_or(|(b, _)| c < *b) {
                    best = Some((c, theta));
                }
            }
        }
        match best {
            Some((_, theta)) => Ok(theta.clone()),
            None => Err(self.off_branch(&grid)),
        }
    }

    /// Why no point of `grid` is admissible: the points off the branches of the material that
    /// leaves the fewest off (of those, the one nearest the others); of them, those off the
    /// branches of every material of the grid, if any and the data are dimensionless (with
    /// physical data another mu moves every branch).
    fn off_branch(&self, grid: &[Vec<f64>]) -> FitError {
        let k = self.materials();
        let mut off_count = vec![0usize; self.data.points.len()];
        let mut tried = 0usize;
        // the closest so far: its material and mu, its strays, their count and the others' cost
        let (mut closest, mut best, mut best_key) = (None, Vec::new(), (usize::MAX, f64::INFINITY));
        for theta in grid {
            let Ok(material) = self.family.material(&theta[..k]) else {
                continue;
            };
            let mu = theta.get(k).copied();
            let (mut strays, mut cost) = (Vec::new(), 0.0);
            for (index, p) in self.data.points.iter().enumerate() {
                match self.on_branch(material, p.load / mu.unwrap_or(1.0), p) {
                    Ok((e, ..)) => cost += (self.data.units.value(e, mu) - p.value).powi(2),
                    Err(why) => {
                        off_count[index] += 1;
                        strays.push(Stray { index, why });
                    }
                }
            }
            tried += 1;
            if closest.is_none() || (strays.len(), cost) < best_key {
                (closest, best_key, best) = (Some((material, mu)), (strays.len(), cost), strays);
            }
        }
        let family = self.family.name();
        let Some((material, mu)) = closest else {
            let (everywhere, strays) = (false, Vec::new());
            return FitError::OffBranch {
                family,
                tried,
                closest,
                everywhere,
                strays,
            };
        };
        let mut strays = best;
        let everywhere = self.data.units == Units::Dimensionless && strays.iter().any(|s| off_count[s.index] == tried);
        if everywhere {
            strays.retain(|s| off_count[s.index] == tried);
        }
        for s in &mut strays {
            s.why = self.why_off(material, mu, s.index, s.why.clone());
        }
        FitError::OffBranch {
            family,
            tried,
            closest,
            everywhere,
            strays,
        }
    }

    /// `why` point `index` is off the branch of `material` (and `mu`), told as [`Off::Below`]
    /// where it lies below the branch's unloaded stretch.
    fn why_off(&self, material: Material, mu: Option<f64>, index: usize, why: Off) -> Off {
        let p = &self.data.points[index];
        let closure = self.data.loading.closure(p.load / mu.unwrap_or(1.0));
        match (&why, Branch::new(material, closure).and_then(|b| b.unloaded_stretch())) {
            (Off::NoField { .. }, Ok(unloaded)) if p.stretch < unloaded => Off::Below { unloaded },
            _ => why,
        }
    }

    /// mu minimising sum (V^2/kv^2 - (mu a W' - S b1))^2 at these material parameters: linear
    /// least squares, mu = sum(y a W') / sum((a W')^2) with y = V^2/kv^2 + S b1.
    fn best_mu(&self, material: &[f64]) -> Option<f64> {
        let Units::Physical { kv_scale } = self.data.units else {
            return None;
        };
        let m = self.family.material(material).ok()?;
        let (mut num, mut den) = (0.0, 0.0);
        for p in &self.data.points {
            let (i, a, b1) = Branch::new(m, self.data.loading.closure(1.0))
                .and_then(|b| b.e0_squared_terms(p.stretch))
                .ok()?;
            let aw = a * m.w1(i).ok()?;
            let y = (p.value / kv_scale).powi(2) + p.load * b1;
            num += y * aw;
            den += aw * aw;
        }
        let mu = num / den;
        (mu.is_finite() && mu > 0.0).then_some(mu)
    }
}

impl lm::Residuals for Problem<'_> {
    fn eval(&self, q: &[f64], r: &mut [f64], jac: &mut Mat<f64>) -> bool {
        let (theta, dtheta) = self.natural(q);
        if !self.eval_natural(&theta, r, jac) {
            return false;
        }
        for (col, dt) in dtheta.iter().enumerate() {
            for row in 0..r.len() {
                jac[(row, col)] *= dt;
            }
        }
        true
    }
}

/// Fit `family` to `data`: the parameters with their standard errors, or why the data cannot
/// determine them.
pub fn fit(family: Family, data: &Data) -> Result<Fit, FitError> {
    let problem = Problem::new(family, data)?;
    let (m, p) = (data.points.len(), problem.specs.len());
    if m <= p {
        return Err(FitError::TooFewPoints {
            points: m,
            parameters: p,
        });
    }
    let start = problem.start()?;
    let scale = data.points.iter().map(|pt| pt.value * pt.value).sum::<f64>().sqrt() / (m as f64).sqrt();
    // where the minimisation ends, converged or not: a valley it cannot leave is most often a
    // parameter the data do not determine, and that is the error to report
    let (q, iterations, converged) = match lm::minimise(&problem, problem.free(&start), m, 1e-14 * scale) {
        Ok(min) => (min.q, min.iterations, Ok(())),
        Err(e) => (
            e.q,
            e.iterations,
            Err(FitError::NotConverged {
                iterations: e.iterations,
                rms: e.rms,
            }),
        ),
    };
    let (theta, _) = problem.natural(&q);
    let mut r = vec![0.0; m];
    let mut jac = Mat::<f64>::zeros(m, p);
    assert!(
        problem.eval_natural(&theta, &mut r, &mut jac),
        "every point the minimisation reaches is admissible"
    );
    let variance = r.iter().map(|x| x * x).sum::<f64>() / (m - p) as f64;
    check_determined(&problem, &theta, variance, &jac)?;
    converged?;
    let stderrs = standard_errors(&jac, variance);
    check_bounds(&problem, &theta, &stderrs)?;
    let k = problem.materials();
    let material = family.material(&theta[..k])?;
    Ok(Fit {
        family,
        material,
        mu_pa: theta.get(k).copied(),
        parameters: problem
            .specs
            .iter()
            .zip(theta.iter().zip(&stderrs))
            .map(|(spec, (&value, &stderr))| Parameter {
                name: spec.name,
                value,
                stderr,
            })
            .collect(),
        rms_residual: (r.iter().map(|x| x * x).sum::<f64>() / m as f64).sqrt(),
        points: m,
        iterations,
    })
}
