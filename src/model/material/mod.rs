//! Strain energies W(I) of MODEL 2, in units of the infinitesimal shear modulus mu = 2 W'(3).
//!
//! Every material gives W and its first three derivatives in I in closed form (the third is
//! needed for the second lambda3-derivative of the gradient coefficients a_i, which contain W').
//! Every material is normalised so that mu = 2 W'(3) = 1; a state beyond a material's domain is a
//! typed [`ModelError::OutsideDomain`], never NaN.
//!
//! One file per material: its closed forms, its constructor and its entry of the table
//! [`MATERIALS`], from which parsing, the unknown-material message, the command line's help
//! texts and the fit's families take their lists.

use std::fmt;
use std::str::FromStr;

use super::error::{ModelError, Result};
use super::jet::Jet;
use crate::number::Num;

mod arruda_boyce;
pub mod calibration;
mod gent;
mod neo_hookean;
mod wlc_gent;

use calibration::Calibration;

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

/// A material family: what its spec string, its messages and its calibration say of it.
#[derive(Clone, Copy, Debug)]
pub struct MaterialInfo {
    /// its name in a spec string, e.g. `wlc-gent`
    pub name: &'static str,
    /// its name in prose, e.g. `WLC-Gent`
    pub title: &'static str,
    /// its parameters, in the order of the spec string (`b`, `jm`); a calibrated family's are its
    /// calibration's names, in that order
    pub parameters: &'static [&'static str],
    /// the material with these parameter values, one per name of `parameters` ([`Self::build`]
    /// checks the count)
    pub(super) make: fn(&[f64]) -> Result<Material>,
    /// how `thinning fit` calibrates it, if it can
    pub calibration: Option<Calibration>,
}

/// Every material family, in the order of messages and help texts.
pub const MATERIALS: [&MaterialInfo; 4] = [&neo_hookean::INFO, &arruda_boyce::INFO, &gent::INFO, &wlc_gent::INFO];

impl MaterialInfo {
    /// The material with parameter values `values`, one per name of [`Self::parameters`] in that
    /// order, each checked by the family's constructor.
    pub fn build(&self, values: &[f64]) -> Result<Material> {
        if values.len() != self.parameters.len() {
            return Err(ModelError::MalformedSpec {
                spec: self.name.to_string(),
                reason: format!(
                    "{} values given; it takes {} ({})",
                    values.len(),
                    self.parameters.len(),
                    self.parameters.join(", ")
                ),
            });
        }
        (self.make)(values)
    }

    /// The family of spec name `name`.
    pub fn named(name: &str) -> Option<&'static MaterialInfo> {
        MATERIALS.into_iter().find(|m| m.name == name)
    }

    /// Its parameters as a spec string wants them: `b=B,jm=JM` (empty without parameters).
    pub fn keys(&self) -> String {
        self.parameters
            .iter()
            .map(|p| format!("{p}={}", p.to_uppercase()))
            .collect::<Vec<_>>()
            .join(",")
    }

    /// Its spec string's form: `neo-hookean`, `gent:jm=JM`, `wlc-gent:b=B,jm=JM`.
    pub fn syntax(&self) -> String {
        match self.parameters {
            [] => self.name.to_string(),
            _ => format!("{}:{}", self.name, self.keys()),
        }
    }
}

/// Every family's [`MaterialInfo::syntax`], separated by commas, the last by `last`
/// (`neo-hookean, arruda-boyce:n=N, gent:jm=JM or wlc-gent:b=B,jm=JM`).
pub fn syntaxes(last: &str) -> String {
    let all: Vec<String> = MATERIALS.iter().map(|m| m.syntax()).collect();
    match all.split_last() {
        Some((tail, rest)) if !rest.is_empty() => format!("{}{last}{tail}", rest.join(", ")),
        _ => all.join(""),
    }
}

impl Material {
    /// Arruda-Boyce with `n` links; `n` must be finite and > 0.
    pub fn arruda_boyce(n: f64) -> Result<Self> {
        arruda_boyce::new(n)
    }

    /// Gent with locking parameter `jm` > 0.
    pub fn gent(jm: f64) -> Result<Self> {
        gent::new(jm)
    }

    /// WLC-Gent with parameters `b` (not -1 or -1/2) and `jm` > 0.
    pub fn wlc_gent(b: f64, jm: f64) -> Result<Self> {
        wlc_gent::new(b, jm)
    }

    /// The material's family in the table.
    pub fn info(&self) -> &'static MaterialInfo {
        match self {
            Material::NeoHookean => &neo_hookean::INFO,
            Material::ArrudaBoyce { .. } => &arruda_boyce::INFO,
            Material::Gent { .. } => &gent::INFO,
            Material::WlcGent { .. } => &wlc_gent::INFO,
        }
    }

    /// The largest admissible I - 3, if the material locks.
    #[inline]
    pub fn lock_excess(&self) -> Option<f64> {
        match *self {
            Material::NeoHookean | Material::ArrudaBoyce { .. } => None,
            Material::Gent { jm } => Some(jm),
            Material::WlcGent { b, jm } => Some(wlc_gent::lock_excess(b, jm)),
        }
    }

    /// The invariant I = 3n of the 8-chain lock behind the five-term Arruda-Boyce series (none
    /// for the other materials): the series is defined past it, but no longer the 8-chain model.
    pub fn chain_lock(&self) -> Option<f64> {
        match *self {
            Material::ArrudaBoyce { n, .. } => Some(3.0 * n),
            _ => None,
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
            Material::NeoHookean => neo_hookean::derivatives(x),
            Material::ArrudaBoyce { n, c0 } => arruda_boyce::derivatives(n, c0, i),
            Material::Gent { jm } => gent::derivatives(jm, x),
            Material::WlcGent { b, jm } => wlc_gent::derivatives(b, jm, x),
        }
    }

    /// The material's parameters by name, in the order of its spec string: none (neo-Hookean),
    /// `n`, `jm`, or `b, jm`.
    pub fn parameters(&self) -> Vec<(&'static str, f64)> {
        let values = match *self {
            Material::NeoHookean => Vec::new(),
            Material::ArrudaBoyce { n, .. } => vec![n],
            Material::Gent { jm } => vec![jm],
            Material::WlcGent { b, jm } => vec![b, jm],
        };
        self.info().parameters.iter().copied().zip(values).collect()
    }

    /// dW'/dp at the invariant `i` for each parameter p of [`Material::parameters`], in that
    /// order, in closed form (the material's parameters, not I, vary; mu = 2 W'(3) stays 1);
    /// each material's file gives its derivation.
    pub fn w1_parameter_gradient(&self, i: f64) -> Result<Vec<f64>> {
        if !self.admits(i) {
            return Err(self.outside(i));
        }
        let x = i - 3.0;
        Ok(match *self {
            Material::NeoHookean => Vec::new(),
            Material::ArrudaBoyce { n, c0 } => arruda_boyce::w1_gradient(n, c0, i),
            Material::Gent { jm } => gent::w1_gradient(jm, x),
            Material::WlcGent { b, jm } => wlc_gent::w1_gradient(b, jm, x),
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

impl fmt::Display for Material {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.info().name)?;
        for (k, (name, value)) in self.parameters().into_iter().enumerate() {
            let separator = if k == 0 { ':' } else { ',' };
            write!(f, "{separator}{name}={}", Num(value))?;
        }
        Ok(())
    }
}

/// Parse `key=value,key=value` into the values of exactly the `keys` given, in that order.
fn parse_params(spec: &str, body: &str, keys: &[&str]) -> Result<Vec<f64>> {
    let malformed = |reason: String| ModelError::MalformedSpec {
        spec: spec.to_string(),
        reason,
    };
    let expected = keys.join(",");
    let mut out = vec![f64::NAN; keys.len()];
    let mut seen = vec![false; keys.len()];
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

    /// Parse exactly one of the forms of [`MATERIALS`]: `neo-hookean`, `arruda-boyce:n=N`,
    /// `gent:jm=JM` or `wlc-gent:b=B,jm=JM`.
    fn from_str(spec: &str) -> Result<Self> {
        let s = spec.trim();
        let (family, body) = match s.split_once(':') {
            Some((f, b)) => (f, Some(b)),
            None => (s, None),
        };
        let info = MaterialInfo::named(family).ok_or_else(|| ModelError::UnknownMaterial {
            spec: spec.to_string(),
            allowed: syntaxes(", "),
        })?;
        let malformed = |reason: String| ModelError::MalformedSpec {
            spec: spec.to_string(),
            reason,
        };
        match (info.parameters, body) {
            ([], None) => info.build(&[]),
            ([], Some(_)) => Err(malformed(format!("{family} takes no parameters"))),
            (_, None) => Err(malformed(format!(
                "{family} needs parameters: {family}:{}",
                info.keys()
            ))),
            (keys, Some(body)) => info.build(&parse_params(spec, body, keys)?),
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

    /// Each material's entry is found by its name, builds the material its spec parses to, and
    /// every entry of the table is among the materials tested here.
    #[test]
    fn the_table_holds_every_material_once() {
        for m in all() {
            let info = m.info();
            assert_eq!(MATERIALS.iter().filter(|t| t.name == info.name).count(), 1, "{m}");
            let values: Vec<f64> = m.parameters().iter().map(|p| p.1).collect();
            assert_eq!(info.build(&values).unwrap(), m);
        }
        for info in MATERIALS {
            assert!(
                all().iter().any(|m| m.info().name == info.name),
                "{} untested",
                info.name
            );
        }
        let wrong = MATERIALS[3].build(&[2.0]).unwrap_err();
        assert_eq!(
            wrong.to_string(),
            "malformed material spec 'wlc-gent': 1 values given; it takes 2 (b, jm)"
        );
        let unknown = "rubber".parse::<Material>().unwrap_err();
        assert_eq!(
            unknown.to_string(),
            "unknown material 'rubber': allowed are neo-hookean, arruda-boyce:n=N, gent:jm=JM, wlc-gent:b=B,jm=JM"
        );
        assert_eq!(
            syntaxes(" or "),
            "neo-hookean, arruda-boyce:n=N, gent:jm=JM or wlc-gent:b=B,jm=JM"
        );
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
