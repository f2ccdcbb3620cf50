//! Thresholds of docs/model.md section 4 (equation numbers are that document's), no time stepping: the catastrophic-thinning field E_c (4.1) of a
//! constrained film, incompressible or self-consistently compressible; the homogeneous branch
//! E0 (4.2) of an unconstrained film, its Hessian (snap-through) peak and its first crossing with
//! the E_c curve; which failure comes first and which direction goes unstable; and the
//! homogeneous state lambda3^0(E) of a film on which they rest ([`Film::homogeneous_lambda3`]),
//! refused beyond an unconstrained film's branch ([`Branch::largest_field`]).

use serde::Serialize;

use super::error::{positive, ModelError, Result};
use super::film::{Closure, Film};
use super::jet::Jet;
use super::material::Material;
use super::roots::{brent, scan, toward_edge, Edge, Named};

/// 2/sqrt(3).
const TWO_OVER_SQRT3: f64 = 1.154_700_538_379_251_5;

/// Direction of the wavevectors that go unstable first: the gradient coefficient a_i that
/// vanishes first is the one multiplying (d_i lambda3)^2.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Direction {
    /// a1 vanishes first (lambda2 > lambda1): wavevectors along X1.
    X1,
    /// a2 vanishes first (lambda1 > lambda2): wavevectors along X2, stripes along X1.
    X2,
    /// a1 = a2: an isotropic ring of wavevectors.
    Both,
}

impl Direction {
    /// a1 carries lambda2^2 and a2 carries lambda1^2: the larger in-plane stretch decides.
    pub fn from_stretches(lambda1: f64, lambda2: f64) -> Self {
        if lambda1 > lambda2 {
            Direction::X2
        } else if lambda2 > lambda1 {
            Direction::X1
        } else {
            Direction::Both
        }
    }
}

/// Which instability ends the homogeneous loading path first.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mechanism {
    /// E0 meets the E_c curve before any peak of E0.
    CatastrophicThinning,
    /// E0 peaks (Hessian loss of convexity) before it meets the E_c curve.
    SnapThrough,
}

impl Mechanism {
    /// Its name in JSON, CSV and reports: `catastrophic-thinning` or `snap-through`.
    pub fn name(self) -> &'static str {
        match self {
            Mechanism::CatastrophicThinning => "catastrophic-thinning",
            Mechanism::SnapThrough => "snap-through",
        }
    }
}

/// Serialised as its [`Mechanism::name`].
impl Serialize for Mechanism {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

/// E_c of (4.1) for an incompressible film with in-plane stretches `lambda1`, `lambda2`:
/// (2/sqrt 3) sqrt(W'(I)) / max(lambda1, lambda2), I = l1^2 + l2^2 + (l1 l2)^-2.
pub fn ec_incompressible(material: &Material, lambda1: f64, lambda2: f64) -> Result<f64> {
    positive("lambda1", lambda1)?;
    positive("lambda2", lambda2)?;
    let l3 = 1.0 / (lambda1 * lambda2);
    let i = lambda1 * lambda1 + lambda2 * lambda2 + l3 * l3;
    Ok(TWO_OVER_SQRT3 * material.w1(i)?.sqrt() / lambda1.max(lambda2))
}

/// E_c for the uniaxially pre-stretched constrained film of the paper's Fig. 4:
/// lambda1 = lambda, lambda2 = lambda3 = lambda^(-1/2).
pub fn ec_uniaxial_creasing(material: &Material, lambda: f64) -> Result<f64> {
    ec_incompressible(material, lambda, positive("lambda", lambda)?.powf(-0.5))
}

/// Onset of catastrophic thinning of a constrained film.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ConstrainedOnset {
    /// the critical field
    pub e_c: f64,
    /// pre-stretch along X1
    pub lambda1: f64,
    /// pre-stretch along X2
    pub lambda2: f64,
    /// homogeneous thickness stretch at onset
    pub lambda3: f64,
    /// which wavevectors go unstable
    pub unstable_direction: Direction,
}

/// E_c of a constrained film. Without `kappa`: the incompressible formula (4.1). With `kappa`:
/// the compressible threshold a_i(lambda3^0(E), E) = 0 of (3.3), i.e. the root of
/// E = (2/sqrt 3) sqrt(W'(Ibar)) J^(1/6) / max(l1, l2) at the homogeneous state of the same E,
/// solved by Brent's method on E to 1e-13.
pub fn constrained_onset(
    material: &Material,
    lambda1: f64,
    lambda2: f64,
    kappa: Option<f64>,
) -> Result<ConstrainedOnset> {
    let unstable_direction = Direction::from_stretches(lambda1, lambda2);
    let Some(kappa) = kappa else {
        return Ok(ConstrainedOnset {
            e_c: ec_incompressible(material, lambda1, lambda2)?,
            lambda1,
            lambda2,
            lambda3: 1.0 / (lambda1 * lambda2),
            unstable_direction,
        });
    };
    let film = Film::constrained(*material, lambda1, lambda2, kappa)?;
    let lmax = lambda1.max(lambda2);
    let j = lambda1 * lambda2;
    // g(E): the right-hand side at the homogeneous state of E
    let g = |e: f64| -> Result<(f64, f64)> {
        let l3 = film.homogeneous_lambda3(e)?;
        let big_j = j * l3;
        let ibar = (lambda1 * lambda1 + lambda2 * lambda2 + l3 * l3) * big_j.powf(-2.0 / 3.0);
        Ok((
            TWO_OVER_SQRT3 * material.w1(ibar)?.sqrt() * big_j.powf(1.0 / 6.0) / lmax,
            l3,
        ))
    };
    let name = Named {
        what: "compressible creasing threshold",
        variable: "E",
    };
    let f = |e: f64| g(e).map(|(ge, _)| e - ge);
    let e_start = g(0.0)?.0;
    let (a, b) = scan(f, 0.5 * e_start, 1.05, 100.0 * e_start, name)?;
    let e_c = brent(f, a, b, 1e-14, name)?;
    Ok(ConstrainedOnset {
        e_c,
        lambda1,
        lambda2,
        lambda3: g(e_c)?.1,
        unstable_direction,
    })
}

/// The homogeneous loading branch of an unconstrained film, parametrised by its loading stretch
/// lambda (lambda1 = lambda2 = lambda for the equibiaxial closure, lambda2 for fixed-lambda1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Branch {
    material: Material,
    closure: Closure,
}

/// Onset of failure of an unconstrained film along its homogeneous branch.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct UnconstrainedOnset {
    /// the catastrophic-thinning field: E0 at its first crossing with the E_c curve
    pub e_c: f64,
    /// lambda1 at the crossing
    pub lambda1: f64,
    /// lambda2 at the crossing
    pub lambda2: f64,
    /// lambda3 = 1/(lambda1 lambda2) at the crossing
    pub lambda3: f64,
    /// the loading stretch at the crossing (lambda2 for fixed-lambda1)
    pub lambda_at_onset: f64,
    /// which wavevectors go unstable at the crossing
    pub unstable_direction: Direction,
    /// whichever failure comes first on the loading path
    pub mechanism: Mechanism,
    /// the first local maximum of E0 (snap-through), if the branch has one
    pub e_hessian: Option<f64>,
    /// the loading stretch at that maximum
    pub lambda_hessian: Option<f64>,
    /// the loading stretch at E = 0 (set by the dead load)
    pub lambda_unloaded: f64,
}

/// Largest loading stretch the branch searches are allowed to scan.
pub(super) const LAMBDA_MAX: f64 = 100.0;
/// Ratio of the geometric scanning grid along the branch.
pub(super) const SCAN_RATIO: f64 = 1.001;

impl Branch {
    /// The branch of an unconstrained film with this material and closure.
    pub fn new(material: Material, closure: Closure) -> Result<Self> {
        Film::unconstrained(material, closure)?;
        Ok(Self { material, closure })
    }

    /// The branch of an unconstrained film (`None` for a constrained one).
    pub fn of(film: &Film) -> Option<Self> {
        match *film {
            Film::Unconstrained { material, closure } => Some(Self { material, closure }),
            Film::Constrained { .. } => None,
        }
    }

    /// (lambda1, lambda2, lambda3) at loading stretch `lambda`.
    pub fn stretches(&self, lambda: f64) -> (f64, f64, f64) {
        match self.closure {
            Closure::Equibiaxial { .. } => (lambda, lambda, lambda.powi(-2)),
            Closure::FixedLambda1 { lambda1, .. } => (lambda1, lambda, 1.0 / (lambda1 * lambda)),
        }
    }

    /// I, j^2/2 and the work of the loads as jets in the loading stretch.
    fn kinematics(&self, lambda: f64) -> (Jet, Jet, Jet) {
        let l = Jet::var(lambda);
        match self.closure {
            Closure::Equibiaxial { dead_load } => {
                let i = l.square().scale(2.0) + l.powf(-4.0);
                (i, l.powf(4.0).scale(0.5), l.scale(2.0 * dead_load))
            }
            Closure::FixedLambda1 { lambda1, traction } => {
                let i = l.square() + l.square().recip().scale(1.0 / (lambda1 * lambda1)) + lambda1 * lambda1;
                (i, l.square().scale(0.5 * lambda1 * lambda1), l.scale(traction))
            }
        }
    }

    /// E0(lambda)^2 and its derivative in lambda, from d phi/d lambda = 0 with
    /// phi = W(I) - E^2 j^2/2 - work: E0^2 = (W'(I) I' - work') / (j j'). For the equibiaxial
    /// closure this is (4.2); for fixed-lambda1 and neo-Hookean, the SM's closed form.
    pub fn e0_squared(&self, lambda: f64) -> Result<(f64, f64)> {
        positive("lambda", lambda)?;
        let (i, half_j2, work) = self.kinematics(lambda);
        let (_, w1) = self.material.energy_jets(i)?;
        let num = w1.v * i.d - work.d;
        let dnum = w1.d * i.d + w1.v * i.dd - work.dd;
        let (den, dden) = (half_j2.d, half_j2.dd);
        Ok((num / den, (dnum * den - num * dden) / (den * den)))
    }

    /// E0^2 as an affine function of W': E0^2 = a W'(I) - b at loading stretch `lambda`, returned
    /// as (I, a, b) with a = I'/(j j') and b = work'/(j j') (' = d/d lambda; for the equibiaxial
    /// closure a = 2 (lambda^-2 - lambda^-8) and b = s lambda^-3, (4.2)). I, a and b do not
    /// depend on the material, so that a material's parameters enter E0^2 through W' alone.
    pub fn e0_squared_terms(&self, lambda: f64) -> Result<(f64, f64, f64)> {
        positive("lambda", lambda)?;
        let (i, half_j2, work) = self.kinematics(lambda);
        Ok((i.v, i.d / half_j2.d, work.d / half_j2.d))
    }

    /// E0(lambda), or `None` where E0^2 < 0 (below the unloaded stretch).
    pub fn e0(&self, lambda: f64) -> Result<Option<f64>> {
        let (e2, _) = self.e0_squared(lambda)?;
        Ok((e2 >= 0.0).then(|| e2.sqrt()))
    }

    /// E_c (4.1) along the branch at loading stretch `lambda`.
    pub fn ec(&self, lambda: f64) -> Result<f64> {
        let (l1, l2, _) = self.stretches(positive("lambda", lambda)?);
        ec_incompressible(&self.material, l1, l2)
    }

    /// The loading stretch at E = 0: the root of E0^2 that the dead load sets.
    pub fn unloaded_stretch(&self) -> Result<f64> {
        let f = |l: f64| self.e0_squared(l).map(|(e2, _)| e2);
        let name = Named {
            what: "unloaded state (E0 = 0)",
            variable: "lambda",
        };
        let f1 = f(1.0)?;
        if f1 == 0.0 {
            return Ok(1.0);
        }
        let (a, b) = if f1 < 0.0 {
            scan(f, 1.0, 1.01, LAMBDA_MAX, name)?
        } else {
            scan(f, 1.0, 1.0 / 1.01, 1.0 / LAMBDA_MAX, name)?
        };
        brent(f, a, b, 1e-15, name)
    }

    /// The supremum of E0 along the branch above its unloaded stretch, where it is known: the
    /// larger of the first Hessian peak's E0 and [`Branch::limiting_field`]; none where E0 grows
    /// without bound (a material that stiffens, or locks). A field above it has no homogeneous
    /// state ([`ModelError::BeyondBranch`]).
    pub fn largest_field(&self) -> Result<Option<f64>> {
        let Some(limit) = self.limiting_field() else {
            return Ok(None);
        };
        let peak = self.hessian_peak(self.unloaded_stretch()?)?;
        Ok(Some(peak.map_or(limit, |(_, e)| e.max(limit))))
    }

    /// The limit of E0 as the loading stretch grows without bound, for a material whose W' is
    /// a constant (neo-Hookean, W' = 1/2); none for the others, whose W' grows with I (or
    /// diverges at a lock) and with it E0. With E0^2 = a W' - b ([`Branch::e0_squared_terms`]),
    /// b -> 0 for both closures, a = 2 (lambda^-2 - lambda^-8) -> 0 for the equibiaxial one and
    /// a = (2 lambda - 2 lambda^-3 / lambda1^2) / (lambda1^2 lambda) -> 2 / lambda1^2 at fixed
    /// lambda1: the limit is 0, resp. sqrt(2 W') / lambda1 (1 / lambda1 for neo-Hookean).
    pub fn limiting_field(&self) -> Option<f64> {
        if !self.material.is_linear() {
            return None;
        }
        let w1 = self.material.w1(3.0).ok()?;
        Some(match self.closure {
            Closure::Equibiaxial { .. } => 0.0,
            Closure::FixedLambda1 { lambda1, .. } => (2.0 * w1).sqrt() / lambda1,
        })
    }

    /// The first local maximum of E0 above `from`, if any in range: (lambda, E0).
    pub fn hessian_peak(&self, from: f64) -> Result<Option<(f64, f64)>> {
        let slope = |l: f64| self.e0_squared(l).map(|(_, d)| d);
        let name = Named {
            what: "peak of E0",
            variable: "lambda",
        };
        match scan(slope, from, SCAN_RATIO, LAMBDA_MAX, name) {
            Ok((a, b)) => {
                let l = brent(slope, a, b, 1e-14, name)?;
                Ok(self.e0(l)?.map(|e| (l, e)))
            }
            Err(ModelError::NoRoot { .. } | ModelError::DomainTooNarrow { .. }) => Ok(None),
            Err(e) => Err(e),
        }
    }

    /// The first crossing of E0 with the E_c curve above `from`: (lambda, E).
    pub fn crossing(&self, from: f64) -> Result<(f64, f64)> {
        let f = |l: f64| -> Result<f64> {
            let ec = self.ec(l)?;
            Ok(self.e0_squared(l)?.0 - ec * ec)
        };
        let name = Named {
            what: "crossing of E0 with the E_c curve",
            variable: "lambda",
        };
        let (a, b) = scan(f, from, SCAN_RATIO, LAMBDA_MAX, name)?;
        let l = brent(f, a, b, 1e-14, name)?;
        Ok((l, self.ec(l)?))
    }

    /// Onset of failure along the branch: the crossing, the Hessian peak, and which is first.
    pub fn onset(&self) -> Result<UnconstrainedOnset> {
        let lambda_unloaded = self.unloaded_stretch()?;
        let (lc, e_c) = self.crossing(lambda_unloaded)?;
        let peak = self.hessian_peak(lambda_unloaded)?;
        let (lambda1, lambda2, lambda3) = self.stretches(lc);
        let mechanism = match peak {
            Some((lh, _)) if lh < lc => Mechanism::SnapThrough,
            _ => Mechanism::CatastrophicThinning,
        };
        Ok(UnconstrainedOnset {
            e_c,
            lambda1,
            lambda2,
            lambda3,
            lambda_at_onset: lc,
            unstable_direction: Direction::from_stretches(lambda1, lambda2),
            mechanism,
            e_hessian: peak.map(|p| p.1),
            lambda_hessian: peak.map(|p| p.0),
            lambda_unloaded,
        })
    }
}

impl Film {
    /// The homogeneous thickness stretch lambda3^0(E): the largest root of d phi/d lambda3 = 0,
    /// which is the stable branch connected to the unloaded state (thinning lowers lambda3).
    ///
    /// Scans down from above the reference state on a 0.5% geometric grid and refines with
    /// Brent. Beyond a snap-through (no stable root) the result is [`ModelError::NoRoot`], for
    /// an unconstrained film [`ModelError::BeyondBranch`] with the largest field its branch
    /// reaches ([`Branch::largest_field`]).
    pub fn homogeneous_lambda3(&self, e: f64) -> Result<f64> {
        self.homogeneous_lambda3_from(e, self.reference_lambda3())
    }

    /// [`Film::homogeneous_lambda3`] continued from `prev`, the state of a nearby field (the
    /// previous one on a ramp): the scan starts at 1.2 `prev`, or, where that lies beyond the
    /// material's domain, between `prev` and the domain's edge (where `d phi / d lambda3` first
    /// changes sign from its value at `prev`, or at the edge).
    pub fn homogeneous_lambda3_near(&self, e: f64, prev: f64) -> Result<f64> {
        let mut dphi = |l3: f64| self.density(l3, e).map(|d| d.phi.d);
        let mut start = 1.2 * prev;
        if let Err(ModelError::OutsideDomain { .. }) = dphi(start) {
            let f_prev = dphi(prev)?;
            start = match toward_edge(&mut dphi, prev, f_prev, start)? {
                Edge::Bracket(_, b) => b,
                Edge::Reached(last) => last,
            };
        }
        self.homogeneous_lambda3_from(e, start)
    }

    /// [`Film::homogeneous_lambda3`] scanning from `start`.
    pub fn homogeneous_lambda3_from(&self, e: f64, start: f64) -> Result<f64> {
        let mut dphi = |l3: f64| self.density(l3, e).map(|d| d.phi.d);
        let name = Named {
            what: "homogeneous state (d phi / d lambda3 = 0)",
            variable: "lambda3",
        };
        let hi = climb(&mut dphi, start, name)?;
        let (a, b) = scan(&mut dphi, hi, 0.995, 1e-6 * start, name).map_err(|err| self.beyond_branch(e, err))?;
        brent(dphi, b, a, 1e-15 * a, name)
    }

    /// The error of a scan that found no homogeneous state at `e`: for an unconstrained film
    /// [`ModelError::BeyondBranch`], with the largest field of its branch where known.
    fn beyond_branch(&self, e: f64, err: ModelError) -> ModelError {
        match (err, Branch::of(self)) {
            (ModelError::NoRoot { .. }, Some(branch)) => ModelError::BeyondBranch {
                e,
                largest: branch.largest_field().ok().flatten(),
            },
            (err, _) => err,
        }
    }

    /// The model's E_c for the film: the constrained onset (creasing) or the onset of the
    /// unconstrained branch (pull-in), or the typed error of the search.
    pub fn onset_field(&self) -> Result<f64> {
        match *self {
            Film::Constrained {
                material,
                lambda1,
                lambda2,
                kappa,
            } => constrained_onset(&material, lambda1, lambda2, Some(kappa)).map(|o| o.e_c),
            Film::Unconstrained { material, closure } => Branch::new(material, closure)?.onset().map(|o| o.e_c),
        }
    }

    /// [`Film::onset_field`], none where its search finds no root in range (other errors,
    /// such as a state past a lock, are returned).
    pub fn onset_in_range(&self) -> Result<Option<f64>> {
        match self.onset_field() {
            Ok(e_c) => Ok(Some(e_c)),
            Err(ModelError::NoRoot { .. } | ModelError::DomainTooNarrow { .. }) => Ok(None),
            Err(e) => Err(e),
        }
    }

    /// [`Film::onset_field`], none where the model finds no crossing.
    pub fn threshold(&self) -> Option<f64> {
        self.onset_field().ok()
    }
}

/// The least point at or above `start` where `dphi` > 0, walking up by 5%: the top of the
/// homogeneous scan (the largest root lies below it). A step past the material's domain is
/// bisected back towards the edge, where `dphi` often diverges to +infinity (a lock).
fn climb<F>(dphi: &mut F, start: f64, name: Named) -> Result<f64>
where
    F: FnMut(f64) -> Result<f64>,
{
    let (mut hi, mut f_hi) = (start, dphi(start)?);
    while f_hi <= 0.0 {
        let next = hi * 1.05;
        if next > 1e3 * start {
            return Err(ModelError::NoRoot {
                what: name.what,
                variable: name.variable,
                from: start,
                to: next,
            });
        }
        match dphi(next) {
            Ok(v) => (hi, f_hi) = (next, v),
            Err(e @ ModelError::OutsideDomain { .. }) => {
                return match toward_edge(dphi, hi, f_hi, next)? {
                    Edge::Bracket(_, b) => Ok(b),
                    Edge::Reached(_) => Err(e),
                }
            }
            Err(e) => return Err(e),
        }
    }
    Ok(hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The branch's largest field against its closed forms: fixed lambda1, neo-Hookean,
    /// E0^2 = (1 - 1/(lambda1^2 lambda2^4) - s2/lambda2) / lambda1^2 rises to 1/lambda1^2 for s2 >= 0
    /// (no peak); equibiaxial, E0^2 = lambda^-2 - lambda^-8 peaks at lambda^6 = 4, E0 =
    /// sqrt(3)/2 2^(-1/3); a negative traction adds a peak above the limit, at lambda2^3 =
    /// -4/(lambda1^2 s2); stiffening and locking materials have none.
    #[test]
    fn the_largest_field_of_a_branch_is_its_closed_form() {
        let nh = Material::NeoHookean;
        let largest = |closure| Branch::new(nh, closure).unwrap().largest_field().unwrap().unwrap();
        for lambda1 in [1.5, 2.0, 3.0] {
            for traction in [0.0, 0.3] {
                let got = largest(Closure::FixedLambda1 { lambda1, traction });
                assert_eq!(got, 1.0 / lambda1, "lambda1 = {lambda1}, s2 = {traction}");
            }
        }
        let peak = largest(Closure::Equibiaxial { dead_load: 0.0 });
        let want = 3f64.sqrt() / 2.0 * 2f64.powf(-1.0 / 3.0);
        assert!((peak - want).abs() < 1e-12, "{peak} vs {want}");
        let (lambda1, s2) = (2.0f64, -0.5f64);
        let l2 = (-4.0 / (lambda1 * lambda1 * s2)).cbrt();
        let want = ((1.0 - 1.0 / (lambda1 * lambda1 * l2.powi(4)) - s2 / l2) / (lambda1 * lambda1)).sqrt();
        let got = largest(Closure::FixedLambda1 { lambda1, traction: s2 });
        assert!(got > 1.0 / lambda1 && (got - want).abs() < 1e-12, "{got} vs {want}");
        for m in [Material::gent(97.2).unwrap(), Material::arruda_boyce(2.0).unwrap()] {
            let b = Branch::new(m, Closure::Equibiaxial { dead_load: 0.0 }).unwrap();
            assert_eq!(b.largest_field().unwrap(), None, "{m}");
        }
    }
}
