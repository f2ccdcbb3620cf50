//! The linear theory of a homogeneous state (docs/model.md 5.2): growth rates, the neutral and
//! the fastest wavenumbers, the shape of the failure precursors, the paper's closed form for
//! their wavenumber, and the energy density (3.1) along the unstable direction (Fig. 6).
//!
//! About the homogeneous state lambda3^0 of field E (d phi / d lambda3 = 0), a mode
//! exp(i k.X + sigma t) grows at (5.2)
//!
//! ```text
//! sigma(k) = -[phi'' + 2 a1 k1^2 + 2 a2 k2^2 + 2 beta |k|^4].
//! ```
//!
//! Along the unstable direction (wavevectors along X_i for the a_i = a that vanishes first) this is
//! sigma(k) = -(phi'' + 2 a k^2 + 2 beta k^4). Above E_c (a < 0):
//! - beta = 0: sigma(k_n) = 0 at k_n^2 = phi'' / (-2 a), the neutral wavenumber; every k > k_n grows;
//! - beta > 0: d sigma / d(k^2) = -(2 a + 4 beta k^2) vanishes at k_f^2 = -a / (2 beta), the
//!   fastest mode, with sigma(k_f) = -phi'' + a^2 / (2 beta).
//!
//! The stationary linearised equation with beta = 0, phi'' w - 2 a1 w_11 - 2 a2 w_22 = 0, is the
//! paper's Helmholtz equation for the precursors (SM, "failure precursors"): for a1 = a2 = a < 0 its
//! bounded radial solution is w = J0(k_n rho), for a2 < 0 < a1 the stripes w = cos(k_n X2) (and
//! along X1 for a1 < 0 < a2).

use serde::Serialize;

use super::error::Result;
use super::film::Film;
use super::material::Material;
use super::threshold::Direction;

/// The largest wavenumber of the model's long-wave range, k h <= 1 (lengths in undeformed
/// thicknesses h): the film energy (3.1) is an expansion in the thickness over the wavelength, so
/// it stands for the 3-D film only for wavelengths of 2 pi thicknesses and more.
pub const LONG_WAVE_K: f64 = 1.0;

/// phi'', a1, a2 at the homogeneous state of one field: everything (5.2) needs.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Linearisation {
    /// the field E
    pub e: f64,
    /// the homogeneous thickness stretch lambda3^0(E)
    pub lambda3: f64,
    /// phi''(lambda3^0) (through the closure for an unconstrained film)
    pub phi2: f64,
    /// a1(lambda3^0), (3.3) or (3.5)
    pub a1: f64,
    /// a2(lambda3^0)
    pub a2: f64,
    /// which wavevectors the smaller coefficient multiplies
    pub direction: Direction,
}

/// The fastest-growing mode of a regularised film (beta > 0).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Fastest {
    /// k_f = sqrt(-a / (2 beta))
    pub wavenumber: f64,
    /// sigma(k_f) = -phi'' + a^2 / (2 beta)
    pub growth_rate: f64,
}

impl Linearisation {
    /// The linearisation about the homogeneous state of `film` at field `e`
    /// ([`Film::homogeneous_lambda3`]); none beyond a snap-through.
    pub fn at(film: &Film, e: f64) -> Result<Self> {
        Self::of_state(film, e, film.homogeneous_lambda3(e)?)
    }

    /// The linearisation about the state `lambda3` of `film` at field `e`, which the caller
    /// vouches is homogeneous (d phi / d lambda3 = 0), as a point of an unconstrained film's
    /// branch is at its own field E0.
    pub fn of_state(film: &Film, e: f64, lambda3: f64) -> Result<Self> {
        let d = film.density(lambda3, e)?;
        let (l1, l2) = film.in_plane(lambda3);
        Ok(Self {
            e,
            lambda3,
            phi2: d.phi.dd,
            a1: d.a1.v,
            a2: d.a2.v,
            direction: Direction::from_stretches(l1, l2),
        })
    }

    /// The gradient coefficient a of the unstable direction: a1 for X1 (and for both), a2 for X2.
    pub fn unstable_coefficient(&self) -> f64 {
        unstable(self.direction, self.a1, self.a2)
    }

    /// sigma(k) of (5.2) for the wavevector (k1, k2).
    pub fn sigma(&self, beta: f64, k1: f64, k2: f64) -> f64 {
        let q = k1 * k1 + k2 * k2;
        -(self.phi2 + 2.0 * self.a1 * k1 * k1 + 2.0 * self.a2 * k2 * k2 + 2.0 * beta * q * q)
    }

    /// sigma(k) along the unstable direction: -(phi'' + 2 a k^2 + 2 beta k^4).
    pub fn sigma_along(&self, beta: f64, k: f64) -> f64 {
        let q = k * k;
        -(self.phi2 + 2.0 * self.unstable_coefficient() * q + 2.0 * beta * q * q)
    }

    /// The neutral wavenumber of beta = 0, k_n = sqrt(phi'' / (-2 a)): none unless a < 0 < phi''
    /// (below E_c every mode decays; with phi'' <= 0 the homogeneous state itself is unstable).
    pub fn neutral_wavenumber(&self) -> Option<f64> {
        let a = self.unstable_coefficient();
        (a < 0.0 && self.phi2 > 0.0).then(|| (self.phi2 / (-2.0 * a)).sqrt())
    }

    /// The fastest mode along the unstable direction for `beta` > 0: none for beta <= 0 (the
    /// rate grows without bound) or a >= 0 (the slowest decay is the homogeneous k = 0).
    pub fn fastest(&self, beta: f64) -> Option<Fastest> {
        let a = self.unstable_coefficient();
        (beta > 0.0 && a < 0.0).then(|| Fastest {
            wavenumber: (-a / (2.0 * beta)).sqrt(),
            growth_rate: -self.phi2 + a * a / (2.0 * beta),
        })
    }

    /// The fastest wavelength 2 pi / k_f (in thicknesses) of a mode that grows: none unless
    /// [`Linearisation::fastest`] has one and sigma(k_f) > 0.
    pub fn fastest_wavelength(&self, beta: f64) -> Option<f64> {
        self.fastest(beta)
            .filter(|f| f.growth_rate > 0.0)
            .map(|f| std::f64::consts::TAU / f.wavenumber)
    }

    /// The largest growth rate of a mode with 0 < |k| <= [`LONG_WAVE_K`] (wavelengths of at least
    /// 2 pi thicknesses), in closed form. For |k|^2 = q, 2 a1 k1^2 + 2 a2 k2^2 is least, 2 a q with
    /// a = min(a1, a2), along the axis of the smaller coefficient, so that the rate is
    /// -g(q), g(q) = phi'' + 2 a q + 2 beta q^2, a quadratic in q whose least value on [0, 1] lies at
    /// an end or, for beta > 0, at its vertex q = -a / (2 beta) when that is inside. Where it lies at
    /// q = 0 (a >= 0: the rate -phi'' is approached as k -> 0, not reached) the supremum is
    /// returned; on a stable homogeneous state (phi'' >= 0) it is then <= 0.
    pub fn long_wave_growth(&self, beta: f64) -> f64 {
        let a = self.a1.min(self.a2);
        let q_max = LONG_WAVE_K * LONG_WAVE_K;
        let g = |q: f64| self.phi2 + 2.0 * a * q + 2.0 * beta * q * q;
        let vertex = if beta > 0.0 {
            (-a / (2.0 * beta)).clamp(0.0, q_max)
        } else {
            0.0
        };
        -g(0.0).min(g(q_max)).min(g(vertex))
    }

    /// The precursor's shape: J0 rings for a1 = a2, cosine stripes otherwise; none below E_c.
    pub fn shape(&self) -> Option<Shape> {
        self.neutral_wavenumber().map(|_| match self.direction {
            Direction::Both => Shape::BesselJ0,
            Direction::X1 | Direction::X2 => Shape::Cosine,
        })
    }
}

fn unstable(direction: Direction, a1: f64, a2: f64) -> f64 {
    match direction {
        Direction::X1 | Direction::Both => a1,
        Direction::X2 => a2,
    }
}

/// The shape of a failure precursor.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Shape {
    /// w = J0(k rho), rho the distance from the spot's centre (a1 = a2)
    BesselJ0,
    /// w = cos(k X_i) along the unstable direction X_i: stripes across it
    Cosine,
}

impl Shape {
    /// The precursor field of unit amplitude at (x1, x2) (in thicknesses, the spot centred at
    /// the origin) with wavenumber `k` along `direction`.
    pub fn field(self, direction: Direction, k: f64, x1: f64, x2: f64) -> f64 {
        match (self, direction) {
            (Shape::BesselJ0, _) => libm::j0(k * x1.hypot(x2)),
            (Shape::Cosine, Direction::X2) => (k * x2).cos(),
            (Shape::Cosine, Direction::X1 | Direction::Both) => (k * x1).cos(),
        }
    }
}

/// The SM's closed form for the precursor wavenumber of a compressible neo-Hookean constrained
/// film, from its Helmholtz equation with lambda3^0 taken as 1/(lambda1 lambda2):
///
/// ```text
/// omega = sqrt(Gamma / (E^2 - 2/(3 l^2))) / l,   l = max(lambda1, lambda2),
/// Gamma = [16 + l1^2 l2^2 (6 kappa - 4 l1^2 - 4 l2^2 + 5 l1^2 l2^2 E^2)] / 3,
/// ```
///
/// which is the paper's omega = sqrt(Gamma/(E^2 - 2/3)) of the spots at l1 = l2 = 1 and its
/// stripes' omega = sqrt(Gamma/(E^2 - E_c^2))/l1 for l1 > l2. It applies to the constrained
/// neo-Hookean film only, above the paper's threshold E = sqrt(2/3)/l (none otherwise, and none
/// for Gamma <= 0); it approximates [`Linearisation::neutral_wavenumber`], whose Gamma is 2 J phi''.
pub fn paper_omega(film: &Film, e: f64) -> Option<f64> {
    let Film::Constrained {
        material: Material::NeoHookean,
        lambda1,
        lambda2,
        kappa,
    } = *film
    else {
        return None;
    };
    let (s1, s2) = (lambda1 * lambda1, lambda2 * lambda2);
    let j2 = s1 * s2;
    let gamma = (16.0 + j2 * (6.0 * kappa - 4.0 * s1 - 4.0 * s2 + 5.0 * j2 * e * e)) / 3.0;
    let l_sq = s1.max(s2);
    let excess = e * e - 2.0 / (3.0 * l_sq);
    (excess > 0.0 && gamma > 0.0).then(|| (gamma / excess).sqrt() / l_sq.sqrt())
}

/// What the linear theory says about one field: the pinned record of `thinning precursor`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Precursor {
    /// the field E
    pub e: f64,
    /// the film's catastrophic-thinning field; none where the model finds none in range (say, a
    /// material that locks before the film creases)
    pub e_c: Option<f64>,
    /// lambda3^0(E)
    pub lambda3: f64,
    /// phi''(lambda3^0)
    pub phi2: f64,
    /// a1(lambda3^0)
    pub a1: f64,
    /// a2(lambda3^0)
    pub a2: f64,
    /// the unstable direction
    pub direction: Direction,
    /// k_n (beta = 0); none below E_c
    pub neutral_wavenumber: Option<f64>,
    /// 2 pi / k_n, in thicknesses
    pub neutral_wavelength: Option<f64>,
    /// J0 rings or cosine stripes; none below E_c
    pub shape: Option<Shape>,
    /// with beta > 0: the fastest mode (both fields null below its band)
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub fastest: Option<FastestFields>,
    /// the SM's closed form for k_n ([`paper_omega`]); none where it does not apply
    pub paper_omega: Option<f64>,
}

/// The fastest mode as `thinning precursor --beta` reports it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FastestFields {
    /// k_f = sqrt(-a / (2 beta)); null for a >= 0
    pub fastest_wavenumber: Option<f64>,
    /// sigma(k_f) = -phi'' + a^2 / (2 beta); null for a >= 0
    pub fastest_growth_rate: Option<f64>,
}

impl Precursor {
    /// The precursor of `film` at field `e`, with the fastest mode for `beta` > 0 (`None` or
    /// `Some(0)` leaves it out); the film's E_c from [`Film::onset_in_range`].
    pub fn new(film: &Film, e: f64, beta: Option<f64>) -> Result<Self> {
        let lin = Linearisation::at(film, e)?;
        let e_c = film.onset_in_range()?;
        let k_n = lin.neutral_wavenumber();
        let fastest = beta.filter(|&b| b > 0.0).map(|b| {
            let f = lin.fastest(b);
            FastestFields {
                fastest_wavenumber: f.map(|f| f.wavenumber),
                fastest_growth_rate: f.map(|f| f.growth_rate),
            }
        });
        Ok(Self {
            e,
            e_c,
            lambda3: lin.lambda3,
            phi2: lin.phi2,
            a1: lin.a1,
            a2: lin.a2,
            direction: lin.direction,
            neutral_wavenumber: k_n,
            neutral_wavelength: k_n.map(|k| std::f64::consts::TAU / k),
            shape: lin.shape(),
            fastest,
            paper_omega: paper_omega(film, e),
        })
    }

    /// The linearisation the record was made from.
    pub fn linearisation(&self) -> Linearisation {
        Linearisation {
            e: self.e,
            lambda3: self.lambda3,
            phi2: self.phi2,
            a1: self.a1,
            a2: self.a2,
            direction: self.direction,
        }
    }
}

/// psi / mu = phi(lambda3) + a(lambda3) g^2 of (3.1) for a uniform gradient of size `g` along the
/// unstable direction `direction` (the beta term, a curvature, left out), at field `e`: the
/// surface of the paper's Fig. 6.
pub fn energy_along(film: &Film, direction: Direction, e: f64, lambda3: f64, g: f64) -> Result<f64> {
    let d = film.density(lambda3, e)?;
    Ok(d.phi.v + unstable(direction, d.a1.v, d.a2.v) * g * g)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The closed form of the long-wave growth rate against the largest sigma(k1, k2) on a polar
    /// grid of the disc 0 < |k| <= 1, for the vertex inside and outside (0, 1], a1 != a2 either
    /// way round and both coefficients positive (the supremum -phi'' at k -> 0).
    #[test]
    fn the_long_wave_growth_is_the_largest_sigma_on_the_unit_disc() {
        let lin = |a1: f64, a2: f64| Linearisation {
            e: 1.0,
            lambda3: 1.0,
            phi2: 0.3,
            a1,
            a2,
            direction: Direction::from_stretches(1.0, 1.0),
        };
        for (a1, a2, beta) in [
            (-0.5, 0.2, 0.0),
            (0.2, -0.5, 1.0),
            (-0.5, -0.5, 0.1),
            (-0.05, 0.1, 0.1),
            (0.1, 0.2, 0.5),
        ] {
            let l = lin(a1, a2);
            let mut best = f64::NEG_INFINITY;
            for i in 1..=2000 {
                let k = i as f64 / 2000.0;
                for j in 0..360 {
                    let t = (j as f64).to_radians();
                    best = best.max(l.sigma(beta, k * t.cos(), k * t.sin()));
                }
            }
            let got = l.long_wave_growth(beta);
            let tol = if a1.min(a2) >= 0.0 { 1e-5 } else { 1e-6 };
            assert!(
                got >= best - 1e-12 && got - best < tol,
                "{a1} {a2} {beta}: {got} vs {best}"
            );
        }
    }

    /// The spot's profile is J0 of the distance (libm's j0): tabulated values at k = 1, and a
    /// spot the same on every ray.
    #[test]
    fn the_spot_is_j0_of_the_distance() {
        let j0 = |r: f64| Shape::BesselJ0.field(Direction::Both, 1.0, r, 0.0);
        // Abramowitz & Stegun, Table 9.1, and the first two zeros (9.5)
        for (x, want) in [
            (0.0, 1.0),
            (1.0, 0.765_197_686_557_966_6),
            (5.0, -0.177_596_771_314_338_3),
            (10.0, -0.245_935_764_451_348_3),
            (2.404_825_557_695_773, 0.0),
            (5.520_078_110_286_311, 0.0),
        ] {
            assert!((j0(x) - want).abs() < 1e-14, "J0({x}) = {} vs {want}", j0(x));
        }
        assert!((j0(60.0) - j0(-60.0)).abs() < 1e-15);
        let ray = Shape::BesselJ0.field(Direction::Both, 2.0, 0.6, 0.8);
        assert!((ray - j0(2.0)).abs() < 1e-15);
    }
}
