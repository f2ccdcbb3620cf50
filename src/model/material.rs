//! Strain energies W(I) of MODEL 2, in units of the infinitesimal shear modulus mu = 2 W'(3).
//!
//! Every material gives W and its first three derivatives in I in closed form (the third is
//! needed for the second lambda3-derivative of the gradient coefficients a_i, which contain W').
//! Every material is normalised so that mu = 2 W'(3) = 1; a state beyond a material's domain is a
//! typed [`ModelError::OutsideDomain`], never NaN.

use std::fmt;
use std::str::FromStr;

use super::error::{ModelError, Result};
use super::jet::Jet;
use crate::number::Num;

/// An isotropic incompressible strain energy W(I), I = tr(F^T F).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Material {
    /// W = (I - 3)/2.
    NeoHookean,
    /// Five-term Arruda-Boyce (paper, SM eq. for W; MODEL 2), normalised by c0.
    ArrudaBoyce {
        /// number of links n of the 8-chain model (> 0)
        n: f64,
        /// c0 with 1/c0 = 1 + 3/(5n) + 99/(175n^2) + 513/(875n^3) + 42039/(67375n^4)
        c0: f64,
    },
    /// Gent: W = -(Jm/2) ln(1 - (I-3)/Jm), domain I - 3 < Jm.
    Gent {
        /// locking parameter Jm (> 0)
        jm: f64,
    },
    /// Worm-like-chain Gent, with the factor 1/2 the paper leaves out (without it WLC-Gent at B = 0
    /// is twice Gent and its mu half the shear modulus; docs/model.md, correction 2a):
    /// W = (1/2) (1+B)/(1+2B) Jm ln( B/(1+B) (I-3)/(Jm-(I-3)) + Jm/(Jm-(I-3)) ).
    WlcGent {
        /// B (B != -1, B != -1/2)
        b: f64,
        /// locking parameter Jm (> 0)
        jm: f64,
    },
}

/// Coefficients of I^k - 3^k, k = 1..5, of the Arruda-Boyce series before normalisation.
fn arruda_boyce_coefficients(n: f64) -> [f64; 5] {
    [
        0.5,
        1.0 / (20.0 * n),
        11.0 / (1050.0 * n * n),
        19.0 / (7000.0 * n.powi(3)),
        519.0 / (673750.0 * n.powi(4)),
    ]
}

impl Material {
    /// Arruda-Boyce with `n` links; `n` must be finite and > 0.
    pub fn arruda_boyce(n: f64) -> Result<Self> {
        if !(n.is_finite() && n > 0.0) {
            return Err(ModelError::InvalidParameter {
                name: "n",
                value: n,
                allowed: "arruda-boyce needs a finite n > 0",
            });
        }
        let inv_c0 = 1.0
            + 3.0 / (5.0 * n)
            + 99.0 / (175.0 * n * n)
            + 513.0 / (875.0 * n.powi(3))
            + 42039.0 / (67375.0 * n.powi(4));
        Ok(Material::ArrudaBoyce { n, c0: 1.0 / inv_c0 })
    }

    /// Gent with locking parameter `jm` > 0.
    pub fn gent(jm: f64) -> Result<Self> {
        check_jm(jm)?;
        Ok(Material::Gent { jm })
    }

    /// WLC-Gent with parameters `b` (not -1 or -1/2) and `jm` > 0.
    pub fn wlc_gent(b: f64, jm: f64) -> Result<Self> {
        check_jm(jm)?;
        if !b.is_finite() || b == -1.0 || b == -0.5 {
            return Err(ModelError::InvalidParameter {
                name: "b",
                value: b,
                allowed: "wlc-gent needs a finite b other than -1 and -0.5",
            });
        }
        Ok(Material::WlcGent { b, jm })
    }

    /// The largest admissible I - 3, if the material locks.
    #[inline]
    pub fn lock_excess(&self) -> Option<f64> {
        match *self {
            Material::NeoHookean | Material::ArrudaBoyce { .. } => None,
            Material::Gent { jm } => Some(jm),
            Material::WlcGent { b, jm } => {
                let bb = b / (1.0 + b);
                // second log argument b x + Jm > 0 restricts x only when bb < 0
                if bb < 0.0 {
                    Some(jm.min(-jm / bb))
                } else {
                    Some(jm)
                }
            }
        }
    }

    /// Is the invariant `i` inside the domain?
    #[inline]
    pub fn admits(&self, i: f64) -> bool {
        i.is_finite() && self.lock_excess().is_none_or(|x| i - 3.0 < x)
    }

    /// [W, W', W'', W'''] at the invariant `i` (derivatives in I).
    pub fn derivatives(&self, i: f64) -> Result<[f64; 4]> {
        if !self.admits(i) {
            return Err(self.outside(i));
        }
        Ok(self.derivatives_unchecked(i))
    }

    /// Is W linear in I (W'' = W''' = 0 everywhere: neo-Hookean)? Closed forms then leave out
    /// their W'' and W''' terms, exact zeros that IEEE arithmetic cannot drop by itself.
    #[inline(always)]
    pub(crate) fn is_linear(&self) -> bool {
        matches!(self, Material::NeoHookean)
    }

    /// [`Material::derivatives`] without the domain check: meaningless (not undefined) outside
    /// the domain, for callers that check [`Material::admits`] themselves.
    #[inline(always)]
    pub(crate) fn derivatives_unchecked(&self, i: f64) -> [f64; 4] {
        let x = i - 3.0;
        match *self {
            Material::NeoHookean => [0.5 * x, 0.5, 0.0, 0.0],
            Material::ArrudaBoyce { n, c0 } => {
                let c = arruda_boyce_coefficients(n);
                let mut w = 0.0;
                let mut w1 = 0.0;
                let mut w2 = 0.0;
                let mut w3 = 0.0;
                for (k, ck) in c.iter().enumerate() {
                    let p = (k + 1) as i32;
                    let kf = p as f64;
                    w += ck * (i.powi(p) - 3f64.powi(p));
                    w1 += ck * kf * i.powi(p - 1);
                    if p >= 2 {
                        w2 += ck * kf * (kf - 1.0) * i.powi(p - 2);
                    }
                    if p >= 3 {
                        w3 += ck * kf * (kf - 1.0) * (kf - 2.0) * i.powi(p - 3);
                    }
                }
                [c0 * w, c0 * w1, c0 * w2, c0 * w3]
            }
            Material::Gent { jm } => {
                let r = 1.0 / (jm - x);
                [
                    -0.5 * jm * (1.0 - x / jm).ln(),
                    0.5 * jm * r,
                    0.5 * jm * r * r,
                    jm * r * r * r,
                ]
            }
            Material::WlcGent { b, jm } => {
                // W = c [ln(bb x + Jm) - ln(Jm - x)], c = (1/2)(1+B) Jm/(1+2B), bb = B/(1+B)
                let c = 0.5 * (1.0 + b) * jm / (1.0 + 2.0 * b);
                let bb = b / (1.0 + b);
                let p = 1.0 / (bb * x + jm);
                let q = 1.0 / (jm - x);
                [
                    c * ((bb * x + jm) * q).ln(),
                    c * (bb * p + q),
                    c * (-bb * bb * p * p + q * q),
                    c * (2.0 * bb.powi(3) * p.powi(3) + 2.0 * q.powi(3)),
                ]
            }
        }
    }

    /// The material's parameters by name, in the order of its spec string: none (neo-Hookean),
    /// `n`, `jm`, or `b, jm`.
    pub fn parameters(&self) -> Vec<(&'static str, f64)> {
        match *self {
            Material::NeoHookean => Vec::new(),
            Material::ArrudaBoyce { n, .. } => vec![("n", n)],
            Material::Gent { jm } => vec![("jm", jm)],
            Material::WlcGent { b, jm } => vec![("b", b), ("jm", jm)],
        }
    }

    /// dW'/dp at the invariant `i` for each parameter p of [`Material::parameters`], in that order,
    /// in closed form (the material's parameters, not I, vary; mu = 2 W'(3) stays 1):
    /// - Arruda-Boyce, W' = c0 S, S = sum_k k a_k n^(1-k) I^(k-1), 1/c0 = D(n):
    ///   dW'/dn = c0 dS/dn - c0^2 D'(n) S;
    /// - Gent, W' = (Jm/2)/(Jm - x), x = I - 3: dW'/dJm = -x / (2 (Jm - x)^2);
    /// - WLC-Gent, W' = c (bb p + q), c = (1+B) Jm / (2 (1+2B)), bb = B/(1+B), p = 1/(bb x + Jm),
    ///   q = 1/(Jm - x): dW'/dB = c_B (bb p + q) + c Jm p^2/(1+B)^2 with c_B = -Jm/(2 (1+2B)^2),
    ///   dW'/dJm = (c/Jm)(bb p + q) - c (bb p^2 + q^2).
    pub fn w1_parameter_gradient(&self, i: f64) -> Result<Vec<f64>> {
        if !self.admits(i) {
            return Err(self.outside(i));
        }
        let x = i - 3.0;
        Ok(match *self {
            Material::NeoHookean => Vec::new(),
            Material::ArrudaBoyce { n, c0 } => {
                let c = arruda_boyce_coefficients(n);
                let (mut s, mut ds) = (0.0, 0.0);
                for (k, ck) in c.iter().enumerate() {
                    // ck k I^(k-1) with ck proportional to n^(-k) (k counted from 0)
                    let term = ck * (k + 1) as f64 * i.powi(k as i32);
                    s += term;
                    ds -= k as f64 * term / n;
                }
                let dd = -3.0 / (5.0 * n * n)
                    - 2.0 * 99.0 / (175.0 * n.powi(3))
                    - 3.0 * 513.0 / (875.0 * n.powi(4))
                    - 4.0 * 42039.0 / (67375.0 * n.powi(5));
                vec![c0 * ds - c0 * c0 * dd * s]
            }
            Material::Gent { jm } => vec![-0.5 * x / ((jm - x) * (jm - x))],
            Material::WlcGent { b, jm } => {
                let c = 0.5 * (1.0 + b) * jm / (1.0 + 2.0 * b);
                let bb = b / (1.0 + b);
                let p = 1.0 / (bb * x + jm);
                let q = 1.0 / (jm - x);
                let c_b = -0.5 * jm / ((1.0 + 2.0 * b) * (1.0 + 2.0 * b));
                vec![
                    c_b * (bb * p + q) + c * jm * p * p / ((1.0 + b) * (1.0 + b)),
                    (c / jm) * (bb * p + q) - c * (bb * p * p + q * q),
                ]
            }
        })
    }

    /// W(I).
    pub fn w(&self, i: f64) -> Result<f64> {
        Ok(self.derivatives(i)?[0])
    }

    /// W'(I).
    pub fn w1(&self, i: f64) -> Result<f64> {
        Ok(self.derivatives(i)?[1])
    }

    /// The shear modulus 2 W'(3) in units of mu: 1 for every material, by construction.
    pub fn shear_modulus(&self) -> f64 {
        2.0 * self.derivatives(3.0).map(|d| d[1]).unwrap_or(f64::NAN)
    }

    /// W(I(x)) and W'(I(x)) as jets in x, given I as a jet in x.
    pub fn energy_jets(&self, i: Jet) -> Result<(Jet, Jet)> {
        let [w, w1, w2, w3] = self.derivatives(i.v)?;
        Ok((i.compose(w, w1, w2), i.compose(w1, w2, w3)))
    }

    fn outside(&self, i: f64) -> ModelError {
        ModelError::OutsideDomain {
            material: self.to_string(),
            excess: i - 3.0,
            allowed: match self.lock_excess() {
                Some(x) => format!("needs I - 3 < {}", Num(x)),
                None => "needs a finite I".to_string(),
            },
        }
    }
}

fn check_jm(jm: f64) -> Result<()> {
    if jm.is_finite() && jm > 0.0 {
        Ok(())
    } else {
        Err(ModelError::InvalidParameter {
            name: "jm",
            value: jm,
            allowed: "jm must be finite and > 0",
        })
    }
}

impl fmt::Display for Material {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Material::NeoHookean => write!(f, "neo-hookean"),
            Material::ArrudaBoyce { n, .. } => write!(f, "arruda-boyce:n={}", Num(*n)),
            Material::Gent { jm } => write!(f, "gent:jm={}", Num(*jm)),
            Material::WlcGent { b, jm } => write!(f, "wlc-gent:b={},jm={}", Num(*b), Num(*jm)),
        }
    }
}

/// Parse `key=value,key=value` into the values of exactly the `keys` given, in that order.
fn parse_params<const K: usize>(spec: &str, body: &str, keys: [&str; K]) -> Result<[f64; K]> {
    let malformed = |reason: String| ModelError::MalformedSpec {
        spec: spec.to_string(),
        reason,
    };
    let expected = keys.join(",");
    let mut out = [f64::NAN; K];
    let mut seen = [false; K];
    for part in body.split(',') {
        let (key, value) = part
            .split_once('=')
            .ok_or_else(|| malformed(format!("expected key=value, got '{part}' (keys: {expected})")))?;
        let slot = keys
            .iter()
            .position(|k| *k == key.trim())
            .ok_or_else(|| malformed(format!("unknown parameter '{key}' (keys: {expected})")))?;
        if seen[slot] {
            return Err(malformed(format!("parameter '{key}' given twice")));
        }
        out[slot] = value
            .trim()
            .parse::<f64>()
            .map_err(|_| malformed(format!("'{value}' is not a number for {key}")))?;
        seen[slot] = true;
    }
    if let Some(missing) = seen.iter().position(|s| !s) {
        return Err(malformed(format!(
            "missing parameter '{}' (keys: {expected})",
            keys[missing]
        )));
    }
    Ok(out)
}

impl FromStr for Material {
    type Err = ModelError;

    /// Parse exactly `neo-hookean`, `arruda-boyce:n=N`, `gent:jm=JM` or `wlc-gent:b=B,jm=JM`.
    fn from_str(spec: &str) -> Result<Self> {
        let s = spec.trim();
        let (family, body) = match s.split_once(':') {
            Some((f, b)) => (f, Some(b)),
            None => (s, None),
        };
        let need_body = |keys: &str| {
            body.ok_or_else(|| ModelError::MalformedSpec {
                spec: spec.to_string(),
                reason: format!("{family} needs parameters: {family}:{keys}"),
            })
        };
        match family {
            "neo-hookean" => match body {
                None => Ok(Material::NeoHookean),
                Some(_) => Err(ModelError::MalformedSpec {
                    spec: spec.to_string(),
                    reason: "neo-hookean takes no parameters".to_string(),
                }),
            },
            "arruda-boyce" => {
                let [n] = parse_params(spec, need_body("n=N")?, ["n"])?;
                Material::arruda_boyce(n)
            }
            "gent" => {
                let [jm] = parse_params(spec, need_body("jm=JM")?, ["jm"])?;
                Material::gent(jm)
            }
            "wlc-gent" => {
                let [b, jm] = parse_params(spec, need_body("b=B,jm=JM")?, ["b", "jm"])?;
                Material::wlc_gent(b, jm)
            }
            _ => Err(ModelError::UnknownMaterial { spec: spec.to_string() }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn all() -> Vec<Material> {
        [
            "neo-hookean",
            "arruda-boyce:n=2",
            "arruda-boyce:n=7",
            "gent:jm=97.2",
            "wlc-gent:b=-5,jm=65",
            "wlc-gent:b=2,jm=30",
        ]
        .iter()
        .map(|s| s.parse().unwrap())
        .collect()
    }

    #[test]
    fn shear_modulus_is_one_for_every_material() {
        for m in all() {
            assert!(
                (m.shear_modulus() - 1.0).abs() < 1e-14,
                "{m}: mu = {}",
                m.shear_modulus()
            );
        }
    }

    #[test]
    fn energy_vanishes_in_the_reference_state() {
        for m in all() {
            assert!(m.w(3.0).unwrap().abs() < 1e-14, "{m}");
        }
    }

    /// With the restored factor 1/2, WLC-Gent at B = 0 is exactly Gent.
    #[test]
    fn wlc_gent_at_b_zero_is_gent() {
        let g = Material::gent(40.0).unwrap();
        let w = Material::wlc_gent(0.0, 40.0).unwrap();
        for i in [3.0, 5.0, 20.0, 42.5] {
            let (a, b) = (g.derivatives(i).unwrap(), w.derivatives(i).unwrap());
            for k in 0..4 {
                assert!((a[k] - b[k]).abs() < 1e-12 * a[k].abs().max(1.0), "k={k} I={i}");
            }
        }
    }

    /// The parameter gradient of W' against central differences of W' in each parameter.
    #[test]
    fn w1_parameter_gradient_matches_finite_differences() {
        let rebuild = |m: &Material, values: &[f64]| -> Material {
            let spec = m
                .parameters()
                .iter()
                .zip(values)
                .map(|((name, _), v)| format!("{name}={v}"))
                .collect::<Vec<_>>()
                .join(",");
            let family = m.to_string();
            let family = family.split(':').next().unwrap();
            format!("{family}:{spec}").parse().unwrap()
        };
        for m in all().into_iter().skip(1) {
            for i in [3.0, 4.5, 12.0, 25.0] {
                let grad = m.w1_parameter_gradient(i).unwrap();
                let values: Vec<f64> = m.parameters().iter().map(|p| p.1).collect();
                assert_eq!(grad.len(), values.len());
                for (k, g) in grad.iter().enumerate() {
                    let h = 1e-5 * values[k].abs().max(1.0);
                    let mut up = values.clone();
                    up[k] += h;
                    let mut down = values.clone();
                    down[k] -= h;
                    let fd = (rebuild(&m, &up).w1(i).unwrap() - rebuild(&m, &down).w1(i).unwrap()) / (2.0 * h);
                    assert!(
                        (g - fd).abs() < 1e-7 * fd.abs().max(1e-3),
                        "{m} I={i} k={k}: {g} vs {fd}"
                    );
                }
            }
        }
    }

    #[test]
    fn gent_lock_is_a_typed_error() {
        let g = Material::gent(10.0).unwrap();
        assert!(matches!(g.w(13.0), Err(ModelError::OutsideDomain { .. })));
        assert!(g.w(12.999).unwrap().is_finite());
    }

    #[test]
    fn specs_round_trip_and_bad_specs_are_rejected() {
        for m in all() {
            assert_eq!(m.to_string().parse::<Material>().unwrap(), m);
        }
        for bad in [
            "rubber",
            "gent",
            "gent:jm=-1",
            "gent:n=3",
            "arruda-boyce:n=0",
            "wlc-gent:b=1",
            "neo-hookean:n=2",
            "gent:jm=x",
        ] {
            assert!(bad.parse::<Material>().is_err(), "{bad} accepted");
        }
    }
}
