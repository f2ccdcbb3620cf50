//! The film densities of [`Film::density`] in closed form, prepared once per field value for
//! evaluation at every grid point: the flow's pointwise pass.
//!
//! [`Film::density`] composes forward jets, which keeps the chain rules out of sight and is the
//! reference every threshold uses, but too slow for a pass over every grid point (BENCHMARKS.md,
//! "Step cost"). Here the same phi, a1, a2 (value, first and second lambda3-derivative) are
//! written out once by hand, with every factor that depends on the film and on E alone computed
//! in [`Film::pointwise`], one division and one division-free inverse cube root per point, and a2
//! not computed at all when the in-plane stretches make it equal to a1. The tests check every
//! component against the jets to round-off, on every material and both films.
//!
//! Derivation, with x = lambda3 and r = 1/x:
//!
//! *Constrained film* (3.2)-(3.3), j = l1 l2, c = l1^2 + l2^2, q = j^(-2/3), m = x^(-2/3):
//! ```text
//! Ibar   = q (x^2 + c) m
//! Ibar'  = q m r (4/3 x^2 - 2/3 c)                       (x^(-5/3) = m r)
//! Ibar'' = q m (4/9 + 10/9 c r^2)                         (x^(-8/3) = m r^2)
//! phi    = W(Ibar) + kappa Phi(j x) - (E^2 j / 2) r,       Phi(J) = (J^2 + J^-2 - 2)/8
//! phi'   = W1 Ibar' + kappa j (J - J^-3)/4 + (E^2 j/2) r^2
//! phi''  = W2 Ibar'^2 + W1 Ibar'' + kappa j^2 (1 + 3 J^-4)/4 - E^2 j r^3
//! a_i    = (q/3) f - b_i r,   f = m W1(Ibar),   b_i = E^2 l_other^2 / (4 j)
//! f'     = m (W2 Ibar' - 2/3 r W1)
//! f''    = m (W3 Ibar'^2 + W2 Ibar'' - 4/3 r W2 Ibar' + 10/9 r^2 W1)
//! ```
//! (a_i = J^(-2/3) W1/3 - E^2 l_other^2/(4J) is (3.3) divided through by 12 J.)
//!
//! *Unconstrained film* (3.4)-(3.5): a_i = W1(I)/12 - (E^2/16) l_other^2 and
//! phi = W(I) - (E^2/2) r^2 - work, with, for the equibiaxial closure (l1 = l2 = x^(-1/2), dead
//! load s on both edges, work = 2 s x^(-1/2))
//! ```text
//! I = 2 r + x^2,  I' = 2 x - 2 r^2,  I'' = 2 + 4 r^3,  l_other^2 = r
//! ```
//! and for the fixed-lambda1 closure (l2 = r/L, traction s2, work = s2 r / L)
//! ```text
//! I = L^2 + r^2/L^2 + x^2,  I' = 2 x - 2 r^3/L^2,  I'' = 2 + 6 r^4/L^2,
//! l_other^2 = r^2/L^2 for a1, L^2 for a2.
//! ```

use super::error::Result;
use super::film::{Closure, Density, Film};
use super::jet::Jet;
use super::material::Material;

/// phi, a1, a2 of one film at one field E, ready for [`Pointwise::density`] at many points.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pointwise {
    /// the film and field, for points the closed forms leave to the jets ([`Pointwise::density`])
    film: Film,
    e: f64,
    geometry: Geometry,
    /// a2 = a1 identically (equal in-plane stretches, or the equibiaxial closure)
    equal: bool,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Geometry {
    Constrained(Constrained),
    Equibiaxial(Equibiaxial),
    FixedLambda1(FixedLambda1),
}

/// The constrained film's factors that depend on the film and E alone.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Constrained {
    /// l1^2 + l2^2
    c: f64,
    /// j^(-2/3)
    q: f64,
    /// j
    j: f64,
    /// 1 / j
    inv_j: f64,
    /// kappa
    kappa: f64,
    /// E^2 j / 2
    p: f64,
    /// E^2 l2^2 / (4 j), E^2 l1^2 / (4 j)
    b: [f64; 2],
}

/// The equibiaxial closure's factors.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Equibiaxial {
    /// E^2
    e2: f64,
    /// dead load s
    s: f64,
}

/// The fixed-lambda1 closure's factors.
#[derive(Clone, Copy, Debug, PartialEq)]
struct FixedLambda1 {
    /// L^2
    l_sq: f64,
    /// 1 / L^2
    inv_l_sq: f64,
    /// E^2
    e2: f64,
    /// s2 / L
    t: f64,
}

/// A point's roots, the start of its closed forms' longest chain of dependent operations: 1/x
/// and the geometry's fractional power of x (x^(-1/3) for the constrained film, x^(-1/2) for
/// the equibiaxial closure, unused for the fixed-lambda1 closure).
pub type Roots = [f64; 2];

/// Code generic over a per-point kernel, handed one by [`Pointwise::visit`].
pub trait Visit {
    /// what the visitor returns
    type Output;
    /// Run with `roots` and `kernel`: `kernel(x, roots(x))` is the closed forms at x and
    /// whether they apply (the pair behind [`Pointwise::closed_form`]). A loop over many points
    /// may take the roots of all of them first: a short loop whose iterations overlap, where
    /// the whole closed form in one loop waits on each point's chain of roots.
    fn visit(
        self,
        roots: impl Fn(f64) -> Roots + Copy + Send + Sync,
        kernel: impl Fn(f64, Roots) -> (Density, bool) + Copy + Send + Sync,
    ) -> Self::Output;
}

impl Film {
    /// The film's densities at field `e`, prepared for evaluation at many points.
    pub fn pointwise(&self, e: f64) -> Pointwise {
        let e2 = e * e;
        let (geometry, equal) = match *self {
            Film::Constrained {
                lambda1,
                lambda2,
                kappa,
                ..
            } => {
                let j = lambda1 * lambda2;
                let geometry = Geometry::Constrained(Constrained {
                    c: lambda1 * lambda1 + lambda2 * lambda2,
                    q: j.cbrt().powi(-2),
                    j,
                    inv_j: 1.0 / j,
                    kappa,
                    p: 0.5 * e2 * j,
                    b: [0.25 * e2 * lambda2 * lambda2 / j, 0.25 * e2 * lambda1 * lambda1 / j],
                });
                (geometry, lambda1 == lambda2)
            }
            Film::Unconstrained { closure, .. } => match closure {
                Closure::Equibiaxial { dead_load } => (Geometry::Equibiaxial(Equibiaxial { e2, s: dead_load }), true),
                Closure::FixedLambda1 { lambda1, traction } => {
                    let l_sq = lambda1 * lambda1;
                    let geometry = Geometry::FixedLambda1(FixedLambda1 {
                        l_sq,
                        inv_l_sq: 1.0 / l_sq,
                        e2,
                        t: traction / lambda1,
                    });
                    (geometry, false)
                }
            },
        };
        Pointwise {
            film: *self,
            e,
            geometry,
            equal,
        }
    }
}

impl Pointwise {
    /// The field E.
    pub fn field(&self) -> f64 {
        self.e
    }

    /// Does the film have a2 = a1 identically? Then [`Pointwise::density`] computes one.
    pub fn equal_coefficients(&self) -> bool {
        self.equal
    }

    /// Compute a2 on its own even when it equals a1 (to check the shortcut).
    pub fn without_shortcut(self) -> Self {
        Self { equal: false, ..self }
    }

    /// phi, a1, a2 with their lambda3-derivatives at `l3`: [`Film::density`], in closed form
    /// where [`Pointwise::closed_form`] takes the point, through the jets (which return the
    /// value or the typed error) where it does not.
    #[inline]
    pub fn density(&self, l3: f64) -> Result<Density> {
        match self.closed_form(l3) {
            Some(d) => Ok(d),
            None => self.film.density(l3, self.e),
        }
    }

    /// The closed forms at `l3`, if they take it: l3 in [`NORMAL`] and its invariant inside the
    /// material's domain.
    #[inline]
    pub fn closed_form(&self, l3: f64) -> Option<Density> {
        match self.unchecked(l3) {
            (d, true) => Some(d),
            (_, false) => None,
        }
    }

    /// The closed forms at `x`, and whether they apply: x in [`NORMAL`] and the invariant in
    /// the material's domain.
    #[inline(always)]
    fn unchecked(&self, x: f64) -> (Density, bool) {
        let (m, equal) = (self.film.material(), self.equal);
        match self.geometry {
            Geometry::Constrained(g) => g.closed_form(m, equal, x, Constrained::roots(x)),
            Geometry::Equibiaxial(g) => g.closed_form(m, equal, x, Equibiaxial::roots(x)),
            Geometry::FixedLambda1(g) => g.closed_form(m, equal, x, FixedLambda1::roots(x)),
        }
    }

    /// `v` run with the kernel of [`Pointwise::closed_form`], compiled once per geometry and
    /// material: inside the kernel both are constants, so that a loop over points has no
    /// branch on them and the compiler can vectorise it. The kernel's results are those of
    /// [`Pointwise::closed_form`] bit for bit.
    pub fn visit<V: Visit>(&self, v: V) -> V::Output {
        match self.film.material() {
            Material::NeoHookean => self.visit_geometry(
                v,
                #[inline(always)]
                || Material::NeoHookean,
            ),
            Material::ArrudaBoyce { n, c0 } => self.visit_geometry(
                v,
                #[inline(always)]
                move || Material::ArrudaBoyce { n, c0 },
            ),
            Material::Gent { jm } => self.visit_geometry(
                v,
                #[inline(always)]
                move || Material::Gent { jm },
            ),
            Material::WlcGent { b, jm } => self.visit_geometry(
                v,
                #[inline(always)]
                move || Material::WlcGent { b, jm },
            ),
        }
    }

    /// [`Pointwise::visit`] for the material that `material` makes.
    #[inline(always)]
    fn visit_geometry<V: Visit>(&self, v: V, material: impl Fn() -> Material + Copy + Send + Sync) -> V::Output {
        let equal = self.equal;
        match self.geometry {
            Geometry::Constrained(g) => v.visit(
                Constrained::roots,
                #[inline(always)]
                move |x, roots| g.closed_form(material(), equal, x, roots),
            ),
            Geometry::Equibiaxial(g) => v.visit(
                Equibiaxial::roots,
                #[inline(always)]
                move |x, roots| g.closed_form(material(), equal, x, roots),
            ),
            Geometry::FixedLambda1(g) => v.visit(
                FixedLambda1::roots,
                #[inline(always)]
                move |x, roots| g.closed_form(material(), equal, x, roots),
            ),
        }
    }
}

impl Constrained {
    /// 1/x and x^(-1/3).
    #[inline(always)]
    fn roots(x: f64) -> Roots {
        [1.0 / x, inv_cbrt(x)]
    }

    /// The closed forms of the constrained film at `x` with its [`Constrained::roots`] for
    /// material `m`, and whether they apply.
    #[inline(always)]
    fn closed_form(&self, m: Material, equal: bool, x: f64, [r, y]: Roots) -> (Density, bool) {
        let Self {
            c,
            q,
            j,
            inv_j,
            kappa,
            p,
            b,
        } = *self;
        let m2 = y * y;
        let x2 = x * x;
        let i0 = q * (x2 + c) * m2;
        let i1 = q * m2 * r * (4.0 / 3.0 * x2 - 2.0 / 3.0 * c);
        let i2 = q * m2 * (4.0 / 9.0 + 10.0 / 9.0 * c * r * r);
        let [w, w1, w2, w3] = m.derivatives_unchecked(i0);
        let linear = m.is_linear();
        // J = j x and its inverse powers
        let big_j = j * x;
        let ij = r * inv_j;
        let ij2 = ij * ij;
        let phi = Jet {
            v: w + 0.125 * kappa * (big_j * big_j + ij2 - 2.0) - p * r,
            d: w1 * i1 + 0.25 * kappa * j * (big_j - ij2 * ij) + p * r * r,
            dd: plus(linear, || w2 * i1 * i1, w1 * i2) + 0.25 * kappa * j * j * (1.0 + 3.0 * ij2 * ij2)
                - 2.0 * p * r * r * r,
        };
        let f = Jet {
            v: m2 * w1,
            d: m2 * minus(linear, || w2 * i1, 2.0 / 3.0 * r * w1),
            dd: m2
                * plus(
                    linear,
                    || w3 * i1 * i1 + w2 * i2 - 4.0 / 3.0 * r * w2 * i1,
                    10.0 / 9.0 * r * r * w1,
                ),
        };
        let g = Jet {
            v: r,
            d: -r * r,
            dd: 2.0 * r * r * r,
        };
        let a = |b: f64| f.scale(q / 3.0) - g.scale(b);
        (pair(equal, phi, a(b[0]), || a(b[1])), takes(m, x, i0))
    }
}

impl Equibiaxial {
    /// 1/x and x^(-1/2).
    #[inline(always)]
    fn roots(x: f64) -> Roots {
        let r = 1.0 / x;
        [r, r.sqrt()]
    }

    /// The closed forms of the equibiaxial closure at `x` with its [`Equibiaxial::roots`] for
    /// material `m`, and whether they apply.
    #[inline(always)]
    fn closed_form(&self, m: Material, equal: bool, x: f64, [r, h]: Roots) -> (Density, bool) {
        let Self { e2, s } = *self;
        // h = x^(-1/2) and its derivatives for the work of the dead loads
        let i = Jet {
            v: 2.0 * r + x * x,
            d: 2.0 * x - 2.0 * r * r,
            dd: 2.0 + 4.0 * r * r * r,
        };
        let (w, w1) = energy(m, i);
        let electric = Jet {
            v: r * r,
            d: -2.0 * r * r * r,
            dd: 6.0 * r * r * r * r,
        };
        let work = Jet {
            v: h,
            d: -0.5 * h * r,
            dd: 0.75 * h * r * r,
        };
        let phi = w - electric.scale(0.5 * e2) - work.scale(2.0 * s);
        let other = Jet {
            v: r,
            d: -r * r,
            dd: 2.0 * r * r * r,
        };
        let a1 = (w1 - other.scale(0.75 * e2)).scale(1.0 / 12.0);
        (pair(equal, phi, a1, || a1), takes(m, x, i.v))
    }
}

impl FixedLambda1 {
    /// 1/x (and nothing in the second root).
    #[inline(always)]
    fn roots(x: f64) -> Roots {
        [1.0 / x, 0.0]
    }

    /// The closed forms of the fixed-lambda1 closure at `x` with its [`FixedLambda1::roots`]
    /// for material `m`, and whether they apply.
    #[inline(always)]
    fn closed_form(&self, m: Material, equal: bool, x: f64, [r, _]: Roots) -> (Density, bool) {
        let Self { l_sq, inv_l_sq, e2, t } = *self;
        let r2 = r * r;
        let i = Jet {
            v: l_sq + r2 * inv_l_sq + x * x,
            d: 2.0 * x - 2.0 * r2 * r * inv_l_sq,
            dd: 2.0 + 6.0 * r2 * r2 * inv_l_sq,
        };
        let (w, w1) = energy(m, i);
        let electric = Jet {
            v: r2,
            d: -2.0 * r2 * r,
            dd: 6.0 * r2 * r2,
        };
        let recip = Jet {
            v: r,
            d: -r2,
            dd: 2.0 * r2 * r,
        };
        let phi = w - electric.scale(0.5 * e2) - recip.scale(t);
        let a1 = (w1 - electric.scale(0.75 * e2 * inv_l_sq)).scale(1.0 / 12.0);
        let a2 = || (w1 - 0.75 * e2 * l_sq).scale(1.0 / 12.0);
        (pair(equal, phi, a1, a2), takes(m, x, i.v))
    }
}

/// W(I) and W'(I) of material `m` as jets through the jet of the invariant I (unchecked).
#[inline(always)]
fn energy(m: Material, i: Jet) -> (Jet, Jet) {
    let [w, w1, w2, w3] = m.derivatives_unchecked(i.v);
    if m.is_linear() {
        let w = Jet {
            v: w,
            d: w1 * i.d,
            dd: w1 * i.dd,
        };
        return (w, Jet { v: w1, d: 0.0, dd: 0.0 });
    }
    (i.compose(w, w1, w2), i.compose(w1, w2, w3))
}

/// `term() + rest`, or `rest` alone when `zero` says the term is an exact zero (a W'' or W'''
/// term of a material linear in I): the same value (0 + t = t), without the term's operations.
#[inline(always)]
fn plus(zero: bool, term: impl FnOnce() -> f64, rest: f64) -> f64 {
    if zero {
        rest
    } else {
        term() + rest
    }
}

/// `term() - rest`, or `-rest` when `zero` says the term is an exact zero (0 - t = -t).
#[inline(always)]
fn minus(zero: bool, term: impl FnOnce() -> f64, rest: f64) -> f64 {
    if zero {
        -rest
    } else {
        term() - rest
    }
}

/// Do the closed forms take thickness stretch `x` with invariant `i` of material `m`? (Both
/// tests are evaluated, without a branch.)
#[inline(always)]
fn takes(m: Material, x: f64, i: f64) -> bool {
    NORMAL.contains(&x) & m.admits(i)
}

/// The density with a2 = a1 when `equal`, else a2 from `a2`.
#[inline(always)]
fn pair(equal: bool, phi: Jet, a1: Jet, a2: impl FnOnce() -> Jet) -> Density {
    let a2 = if equal { a1 } else { a2() };
    Density { phi, a1, a2 }
}

/// The thickness stretches the closed forms take: far inside the normal floats, so that
/// `inv_cbrt`'s bit-level guess holds and no power overflows. Others (non-positive, NaN,
/// infinite, absurdly thin or thick) go through the jets.
pub const NORMAL: std::ops::RangeInclusive<f64> = 1e-30..=1e30;

/// x^(-1/3) for x in [`NORMAL`], without a division: a bit-level first guess (exponent divided
/// by -3, relative error below 4%) and four Newton steps y <- y (4 - x y^3)/3, each squaring the
/// relative error (with a factor 2); the last leaves round-off only.
///
/// The guess works on the upper 32 bits (sign, exponent, 20 bits of mantissa): a 32-bit
/// division by 3 vectorises, a 64-bit one does not.
#[inline(always)]
fn inv_cbrt(x: f64) -> f64 {
    let mut y = first_guess(x);
    for _ in 0..4 {
        y *= (4.0 - x * y * y * y) * (1.0 / 3.0);
    }
    y
}

/// [`inv_cbrt`]'s first guess: bits(x^(-1/3)) ~ (4/3) bits(1) - bits(x)/3, tuned, on the upper
/// word.
#[inline(always)]
fn first_guess(x: f64) -> f64 {
    f64::from_bits(u64::from(MAGIC.wrapping_sub(upper(x) / 3)) << 32)
}

/// The upper word of the tuned constant of [`inv_cbrt`]'s first guess, ~ (4/3) bits(1).
const MAGIC: u32 = 0x553e_f0ff;

/// The upper 32 bits of `x`.
#[inline(always)]
fn upper(x: f64) -> u32 {
    (x.to_bits() >> 32) as u32
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Relative error in units of the unit roundoff.
    fn ulps(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs() / f64::EPSILON
    }

    #[test]
    fn inv_cbrt_is_accurate_to_a_few_ulps() {
        let mut worst: f64 = 0.0;
        let mut x: f64 = *NORMAL.start();
        while x < *NORMAL.end() {
            worst = worst.max(ulps(inv_cbrt(x), 1.0 / x.cbrt()));
            x *= 1.0001;
        }
        assert!(worst < 4.0, "worst {worst} ulps");
    }

    #[test]
    fn the_magic_guess_is_within_four_percent() {
        let mut x: f64 = *NORMAL.start();
        while x < *NORMAL.end() {
            assert!((first_guess(x) * x.cbrt() - 1.0).abs() < 0.04, "{x}");
            x *= 1.0123;
        }
    }
}
