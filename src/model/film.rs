//! Film energies of MODEL 3: psi = phi(l3) + a1(l3) (d1 l3)^2 + a2(l3) (d2 l3)^2 + beta (Lap l3)^2.
//!
//! A [`Film`] gives phi, a1, a2 as [`Jet`]s in lambda3 (value, first and second derivative at
//! fixed E), which is all the flow (5.1), its linearisation (5.2) and the thresholds need.
//!
//! Derivation (checked against the paper's thin-film expansion, to O(h^3)): with
//! F = G + l3 i3 (x) i3 + x3 i3 (x) grad l3, I = l1^2 + l2^2 + l3^2 + x3^2 |grad l3|^2 and
//! J = l1 l2 l3 exactly; Nanson's formula gives the electrode area stretch
//! sqrt(j^2 + x3^2 (l2^2 l3,1^2 + l1^2 l3,2^2)). Integrating x3^2 over [0, h] (constrained, 1/3)
//! or [-h/2, h/2] (unconstrained, 1/12, electrode at x3 = h/2) and dividing by mu h gives
//! (3.3): a_i = W'(Ibar) J^(-2/3)/3 - E^2 l_other^2/(4J) = [4 J^(1/3) W' - 3 E^2 l_other^2]/(12 J),
//! and (3.5): a_i = W'/12 - E^2 l_other^2/16 = [4 W' - 3 E^2 l_other^2]/48 (the paper prints a_i without the
//! factor 1/(12 J), resp. 1/48; it is positive, so E_c is unchanged, but growth rates and wavelengths
//! need it: docs/model.md, correction 3a).

use super::error::{finite, positive, ModelError, Result};
use super::jet::Jet;
use super::material::Material;

/// The in-plane closure of an unconstrained film (MODEL 3b).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Closure {
    /// lambda1 = lambda2 = lambda3^(-1/2), equal dead loads s1 = s2 = `dead_load` (over mu).
    Equibiaxial {
        /// s, nominal edge stress over mu
        dead_load: f64,
    },
    /// lambda1 fixed, lambda2 = 1/(lambda1 lambda3), traction s2 = `traction` (over mu).
    FixedLambda1 {
        /// the fixed in-plane stretch lambda1
        lambda1: f64,
        /// s2, nominal edge stress along X2 over mu
        traction: f64,
    },
}

/// A film: which one, its material and its loading.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Film {
    /// One-side constrained, slightly compressible film (3a): creasing.
    Constrained {
        /// strain energy
        material: Material,
        /// fixed pre-stretch along X1
        lambda1: f64,
        /// fixed pre-stretch along X2
        lambda2: f64,
        /// bulk modulus over mu
        kappa: f64,
    },
    /// Unconstrained, incompressible film with an in-plane closure (3b): pull-in.
    Unconstrained {
        /// strain energy
        material: Material,
        /// how lambda1, lambda2 follow lambda3
        closure: Closure,
    },
}

/// phi, a1, a2 of (3.1) as jets in lambda3 at fixed E.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Density {
    /// phi(l3), phi', phi''
    pub phi: Jet,
    /// a1(l3), a1', a1''
    pub a1: Jet,
    /// a2(l3), a2', a2''
    pub a2: Jet,
}

/// Phi(J) = (J^2 + J^-2 - 2)/8 (MODEL 3a): Phi(1) = Phi'(1) = 0, Phi''(1) = 1.
fn volumetric(j: Jet) -> Jet {
    (j.square() + j.square().recip() - 2.0).scale(0.125)
}

impl Film {
    /// A constrained film; stretches and kappa must be finite and > 0.
    pub fn constrained(material: Material, lambda1: f64, lambda2: f64, kappa: f64) -> Result<Self> {
        Ok(Film::Constrained {
            material,
            lambda1: positive("lambda1", lambda1)?,
            lambda2: positive("lambda2", lambda2)?,
            kappa: positive("kappa", kappa)?,
        })
    }

    /// An unconstrained film; the fixed lambda1 must be > 0, loads finite.
    pub fn unconstrained(material: Material, closure: Closure) -> Result<Self> {
        let closure = match closure {
            Closure::Equibiaxial { dead_load } => Closure::Equibiaxial {
                dead_load: finite("dead_load", dead_load)?,
            },
            Closure::FixedLambda1 { lambda1, traction } => Closure::FixedLambda1 {
                lambda1: positive("lambda1", lambda1)?,
                traction: finite("traction", traction)?,
            },
        };
        Ok(Film::Unconstrained { material, closure })
    }

    /// The film's material.
    pub fn material(&self) -> Material {
        match self {
            Film::Constrained { material, .. } | Film::Unconstrained { material, .. } => *material,
        }
    }

    /// In-plane stretches (lambda1, lambda2) that go with thickness stretch `l3`.
    pub fn in_plane(&self, l3: f64) -> (f64, f64) {
        match *self {
            Film::Constrained { lambda1, lambda2, .. } => (lambda1, lambda2),
            Film::Unconstrained { closure, .. } => match closure {
                Closure::Equibiaxial { .. } => (l3.powf(-0.5), l3.powf(-0.5)),
                Closure::FixedLambda1 { lambda1, .. } => (lambda1, 1.0 / (lambda1 * l3)),
            },
        }
    }

    /// A natural starting guess for the homogeneous lambda3: the incompressible unloaded state.
    pub fn reference_lambda3(&self) -> f64 {
        match *self {
            Film::Constrained { lambda1, lambda2, .. } => 1.0 / (lambda1 * lambda2),
            Film::Unconstrained { closure, .. } => match closure {
                Closure::Equibiaxial { .. } => 1.0,
                Closure::FixedLambda1 { lambda1, .. } => 1.0 / lambda1,
            },
        }
    }

    /// phi, a1, a2 and their lambda3-derivatives at thickness stretch `l3` and field `e`:
    /// (3.2)-(3.3) for the constrained film, (3.4)-(3.5) through the closure otherwise.
    pub fn density(&self, l3: f64, e: f64) -> Result<Density> {
        if !(l3.is_finite() && l3 > 0.0) {
            return Err(ModelError::InvalidParameter {
                name: "lambda3",
                value: l3,
                allowed: "the thickness stretch must be finite and > 0",
            });
        }
        let x = Jet::var(l3);
        let e2 = e * e;
        match *self {
            Film::Constrained {
                material,
                lambda1,
                lambda2,
                kappa,
            } => {
                let j = lambda1 * lambda2;
                let big_j = x.scale(j);
                let i = x.square() + (lambda1 * lambda1 + lambda2 * lambda2);
                let j13 = big_j.cbrt();
                let ibar = i / j13.square();
                let (w, w1) = material.energy_jets(ibar)?;
                let phi = w + volumetric(big_j).scale(kappa) - x.recip().scale(0.5 * e2 * j);
                // (3.3): a_i = [4 J^(1/3) W'(Ibar) - 3 E^2 l_other^2] / (12 J)
                let elastic = j13 * w1 * 4.0;
                let inv_12j = big_j.recip().scale(1.0 / 12.0);
                let a1 = (elastic - 3.0 * e2 * lambda2 * lambda2) * inv_12j;
                let a2 = (elastic - 3.0 * e2 * lambda1 * lambda1) * inv_12j;
                Ok(Density { phi, a1, a2 })
            }
            Film::Unconstrained { material, closure } => {
                // lambda1, lambda2 as jets in l3; work of the edge loads s1 l1 + s2 l2
                let (l1, l2, work) = match closure {
                    Closure::Equibiaxial { dead_load } => {
                        let l = x.rsqrt();
                        (l, l, l.scale(2.0 * dead_load))
                    }
                    Closure::FixedLambda1 { lambda1, traction } => {
                        let l2 = x.recip().scale(1.0 / lambda1);
                        (Jet::constant(lambda1), l2, l2.scale(traction))
                    }
                };
                let i = l1.square() + l2.square() + x.square();
                let (w, w1) = material.energy_jets(i)?;
                // (3.4) with j = 1/l3: phi = W(I) - E^2/(2 l3^2) - s1 l1 - s2 l2
                let phi = w - x.square().recip().scale(0.5 * e2) - work;
                // (3.5)
                let a1 = (w1 * 4.0 - l2.square().scale(3.0 * e2)).scale(1.0 / 48.0);
                let a2 = (w1 * 4.0 - l1.square().scale(3.0 * e2)).scale(1.0 / 48.0);
                Ok(Density { phi, a1, a2 })
            }
        }
    }
}
