//! The data behind the paper's figures, computed from the model (MODEL 4) and kept as plain
//! structs, so that CSV writing and plotting never touch the physics:
//! - [`creasing_uniaxial`]: Fig. 4, E_c / sqrt(2/3) of a constrained film under uniaxial pre-stretch;
//! - [`pullin_deadload`]: Fig. 5, the equibiaxial branches E0(lambda) (4.2) under dead loads, the
//!   E_c curve (4.1), their first crossings and the Hessian peaks;
//! - [`pullin_fixed_lambda1`]: the supplementary figure, E0(lambda2) and E_c(lambda2) at fixed lambda1.
//!
//! The pull-in figures come dimensionless, or given [`PhysicalUnits`] in kV with their loads in
//! kPa ([`FigureUnits`]): the same figure, its fields and loads scaled and relabelled.
//!
//! The helpers that frame a pull-in figure (its stretch window, markers and headroom) serve the
//! figure of a calibration too (`crate::report::fit_figure`).

use serde::Serialize;

use super::units::PhysicalUnits;
use crate::model::{
    ec_uniaxial_creasing, Branch, Closure, Material, ModelError, ModelWarning, Result, UnconstrainedOnset,
};
use crate::number::Num;

/// sqrt(2/3), the neo-Hookean E_c without pre-stretch: the normalisation of Fig. 4.
const SQRT_TWO_THIRDS: f64 = 0.816_496_580_927_726;

/// Stretch range of Fig. 4.
const CREASING_STRETCH: (f64, f64) = (1.0, 6.0);

/// How far past the last marked event the pull-in figures extend, as a fraction of the span
/// from the unloaded stretch to that event.
const OVERSHOOT: f64 = 0.3;

/// How far above the highest marked event the pull-in figures' field axis extends. E0 and E_c
/// grow without bound near a locking stretch, so the view is set by the events, not the curves.
pub(crate) const HEADROOM: f64 = 1.35;

/// What a curve shows; serialised as its CSV name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum CurveKind {
    /// E_c / sqrt(2/3) of the constrained film (Fig. 4)
    EcNormalised,
    /// the homogeneous branch E0 of an unconstrained film
    E0,
    /// the catastrophic-thinning threshold E_c (4.1) along a branch
    Ec,
    /// measured points (drawn as dots, not joined)
    Data,
}

impl CurveKind {
    /// The name used in CSV files.
    pub fn name(self) -> &'static str {
        match self {
            CurveKind::EcNormalised => "ec-normalised",
            CurveKind::E0 => "e0",
            CurveKind::Ec => "ec",
            CurveKind::Data => "data",
        }
    }
}

/// One sampled curve: (loading stretch, field) pairs in increasing stretch.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Curve {
    /// what it shows
    pub kind: CurveKind,
    /// the parameter that tells it from its siblings, e.g. `s=0.5` (empty if it has none)
    pub param: String,
    /// its legend entry
    pub legend: String,
    /// (lambda, E) samples
    pub points: Vec<(f64, f64)>,
}

/// What a marked point is; serialised as its CSV name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum MarkerKind {
    /// first crossing of E0 with the E_c curve: onset of catastrophic thinning
    Crossing,
    /// first local maximum of E0: the Hessian (snap-through) prediction
    Hessian,
}

impl MarkerKind {
    /// The name used in CSV files.
    pub fn name(self) -> &'static str {
        match self {
            MarkerKind::Crossing => "crossing",
            MarkerKind::Hessian => "hessian",
        }
    }
}

/// A marked point on a branch.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Marker {
    /// what it is
    pub kind: MarkerKind,
    /// the branch it belongs to (the `param` of its E0 curve)
    pub param: String,
    /// loading stretch
    pub lambda: f64,
    /// field
    pub e: f64,
}

/// A figure's data and the window it is best looked at through (`thinning curve --json` writes it
/// as it is: points as `[lambda, e]` pairs, kinds by their CSV names).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Figure {
    /// title, naming the material
    pub title: String,
    /// the loading stretch by name (`lambda`, or `lambda2` for fixed-lambda1)
    pub x_name: &'static str,
    /// horizontal axis label
    pub x_label: &'static str,
    /// vertical axis label
    pub y_label: &'static str,
    /// horizontal view range
    pub x_range: (f64, f64),
    /// vertical view range
    pub y_range: (f64, f64),
    /// the curves
    pub curves: Vec<Curve>,
    /// crossings and Hessian points
    pub markers: Vec<Marker>,
    /// the physical units of the fields and loads; none where they are dimensionless
    #[serde(skip_serializing_if = "Option::is_none")]
    pub units: Option<FigureUnits>,
}

/// What a figure in physical units holds: fields in kV (curve points, markers, the vertical
/// range), branch parameters that are loads in kPa, and the names of their CSV columns.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FigureUnits {
    /// the column of the branch parameters: [`DEAD_LOAD_KPA`] where each is a dead load in kPa,
    /// else `param`
    pub param: &'static str,
    /// the column of the fields: [`VOLTAGE_KV`]
    pub value: &'static str,
    /// the factors the fields and loads were scaled by
    #[serde(flatten)]
    pub factors: PhysicalUnits,
}

/// The column of a figure's voltages in kV.
pub const VOLTAGE_KV: &str = "voltage_kv";
/// The column of a figure's branch parameter where it is an equibiaxial dead load in kPa.
pub const DEAD_LOAD_KPA: &str = "dead_load_kpa";

impl Figure {
    /// The figure in `units`, if any: every field (curve points, markers, the vertical range)
    /// in kV, the vertical axis relabelled; `param` names the column of the branch parameters
    /// (the builder writes them in kPa where they are loads).
    fn in_units(mut self, units: Option<PhysicalUnits>, param: &'static str) -> Self {
        let Some(u) = units else {
            return self;
        };
        for c in &mut self.curves {
            for p in &mut c.points {
                p.1 = u.kv(p.1);
            }
        }
        for m in &mut self.markers {
            m.e = u.kv(m.e);
        }
        self.y_range = (u.kv(self.y_range.0), u.kv(self.y_range.1));
        self.y_label = "voltage V (kV)";
        self.units = Some(FigureUnits {
            param,
            value: VOLTAGE_KV,
            factors: u,
        });
        self
    }

    /// The branch `param` as a summary names it: `S = 10.25 kPa` where it is a dead load in kPa.
    pub fn branch_name(&self, param: &str) -> String {
        match self.units {
            Some(u) if u.param == DEAD_LOAD_KPA => format!("S = {param} kPa"),
            _ => param.to_string(),
        }
    }
}

/// A load `s` named `name` (`s`, `s2`) as a legend or title writes it: `s = 0.5`, or in kPa
/// `S = 10.25 kPa` (the name capitalised, as stresses are).
fn load_text(name: &str, s: f64, units: Option<PhysicalUnits>) -> String {
    match units {
        None => format!("{name} = {s}"),
        Some(u) => format!("{} = {} kPa", name.to_uppercase(), Num(u.kpa(s))),
    }
}

/// A figure needs at least one branch (or material).
fn at_least_one<T>(name: &'static str, items: &[T]) -> Result<()> {
    if items.is_empty() {
        Err(ModelError::InvalidParameter {
            name,
            value: 0.0,
            allowed: "a figure needs at least one",
        })
    } else {
        Ok(())
    }
}

/// `n >= 2` equally spaced points from `a` to `b`.
pub(super) fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    let n = n.max(2);
    (0..n).map(|k| a + (b - a) * k as f64 / (n - 1) as f64).collect()
}

/// Sample `f` on `n` points of `[a, b]`, dropping the points where it has no value (`None`) and
/// ending the curve where the material's domain ends ([`ModelError::OutsideDomain`]).
pub(crate) fn sample<F>(f: F, a: f64, b: f64, n: usize) -> Result<Vec<(f64, f64)>>
where
    F: Fn(f64) -> Result<Option<f64>>,
{
    let mut points = Vec::with_capacity(n);
    for x in linspace(a, b, n) {
        match f(x) {
            Ok(Some(y)) => points.push((x, y)),
            Ok(None) => {}
            Err(ModelError::OutsideDomain { .. }) => break,
            Err(e) => return Err(e),
        }
    }
    Ok(points)
}

/// The stretch at which Fig. 4's state (I = lambda^2 + 2/lambda) reaches the 8-chain lock I = 3n
/// of an Arruda-Boyce `material`, if it does within the figure's range: the largest root of
/// lambda^3 - 3n lambda + 2 = 0, lambda = 2 sqrt(n) cos(acos(-n^(-3/2)) / 3) (n >= 1; below,
/// the reference state I = 3 is already past the lock: lambda = 1).
fn uniaxial_chain_lock(material: &Material) -> Option<f64> {
    let lock = material.chain_lock()?;
    let n = lock / 3.0;
    let lambda = if n >= 1.0 {
        2.0 * n.sqrt() * ((-n.powf(-1.5)).acos() / 3.0).cos()
    } else {
        CREASING_STRETCH.0
    };
    (lambda < CREASING_STRETCH.1).then_some(lambda)
}

/// What Fig. 4 computes but cannot vouch for: each Arruda-Boyce curve that passes the 8-chain
/// lock within lambda = 1..6 ([`ModelWarning::PastChainLock`]).
pub fn creasing_uniaxial_warnings(materials: &[Material]) -> Vec<ModelWarning> {
    let b = CREASING_STRETCH.1;
    materials
        .iter()
        .filter_map(|m| {
            let from = uniaxial_chain_lock(m)?;
            Some(ModelWarning::PastChainLock {
                material: m.to_string(),
                lock: m.chain_lock()?,
                variable: "lambda",
                from,
                reached: b * b + 2.0 / b,
            })
        })
        .collect()
}

/// Fig. 4's legend entry of `material`: its spec, and where an Arruda-Boyce curve passes the
/// 8-chain lock ([`creasing_uniaxial_warnings`]).
fn creasing_legend(material: &Material) -> String {
    match uniaxial_chain_lock(material) {
        Some(from) => format!("{material} (past the chain lock I = 3n from λ = {from:.2})"),
        None => material.to_string(),
    }
}

/// Fig. 4: E_c / sqrt(2/3) against lambda = 1..6 for lambda1 = lambda, lambda2 = lambda3 = lambda^(-1/2),
/// one curve per material (each ends at its lock, if it has one; an Arruda-Boyce curve's legend
/// says where it passes the 8-chain lock, past which the five-term series is no longer the
/// 8-chain model, [`creasing_uniaxial_warnings`]).
pub fn creasing_uniaxial(materials: &[Material], points: usize) -> Result<Figure> {
    at_least_one("number of materials", materials)?;
    let (a, b) = CREASING_STRETCH;
    let curves = materials
        .iter()
        .map(|m| {
            let points = sample(
                |l| ec_uniaxial_creasing(m, l).map(|e| Some(e / SQRT_TWO_THIRDS)),
                a,
                b,
                points,
            )?;
            Ok(Curve {
                kind: CurveKind::EcNormalised,
                param: m.to_string(),
                legend: creasing_legend(m),
                points,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let (lo, hi) = value_range(&curves);
    let pad = 0.05 * (hi - lo).max(0.1);
    Ok(Figure {
        title: "Creasing under uniaxial pre-stretch (Fig. 4)".to_string(),
        x_name: "lambda",
        x_label: "pre-stretch λ",
        y_label: "E_c / √(2/3)",
        x_range: (a, b),
        y_range: ((lo - pad).max(0.0), hi + pad),
        curves,
        markers: Vec::new(),
        units: None,
    })
}

/// Fig. 5: for each equibiaxial dead load s, the branch E0(lambda) (4.2), its first crossing with
/// the E_c curve (4.1) and its Hessian peak, if any; one E_c curve (it does not depend on s).
/// In `units`, the branches' parameters are their dead loads in kPa (column [`DEAD_LOAD_KPA`]).
pub fn pullin_deadload(
    material: Material,
    dead_loads: &[f64],
    points: usize,
    units: Option<PhysicalUnits>,
) -> Result<Figure> {
    at_least_one("number of dead loads", dead_loads)?;
    let branches = dead_loads
        .iter()
        .map(|&s| {
            let b = Branch::new(material, Closure::Equibiaxial { dead_load: s })?;
            let param = units.map_or(format!("s={s}"), |u| u.kpa(s).to_string());
            Ok((param, format!("E0, {}", load_text("s", s, units)), b, b.onset()?))
        })
        .collect::<Result<Vec<_>>>()?;
    let (lo, hi) = stretch_window(branches.iter().map(|(_, _, _, o)| o));
    let mut curves = Vec::new();
    for (param, legend, branch, onset) in &branches {
        curves.push(Curve {
            kind: CurveKind::E0,
            param: param.clone(),
            legend: legend.clone(),
            points: sample(
                |l| e0_from_unloaded(branch, onset, l),
                onset.lambda_unloaded,
                hi,
                points,
            )?,
        });
    }
    if let Some((_, _, branch, _)) = branches.first() {
        curves.push(Curve {
            kind: CurveKind::Ec,
            param: String::new(),
            legend: "E_c (4.1)".to_string(),
            points: sample(|l| branch.ec(l).map(Some), lo, hi, points)?,
        });
    }
    let markers = markers(branches.iter().map(|(p, _, _, o)| (p, o)));
    let hi = hi.min(last_stretch(&curves));
    Ok(Figure {
        title: format!("Pull-in under equibiaxial dead loads, {material} (Fig. 5)"),
        x_name: "lambda",
        x_label: "in-plane stretch λ",
        y_label: "E = √(ε/μ) V/h",
        x_range: (lo, hi),
        y_range: (0.0, HEADROOM * highest(&markers, hi)),
        curves,
        markers,
        units: None,
    }
    .in_units(units, DEAD_LOAD_KPA))
}

/// Supplementary figure: for each fixed lambda1 (traction s2 along X2), the branch E0(lambda2),
/// the E_c curve (4.1) along it, their first crossing and the Hessian peak, if any. In `units`,
/// the title gives the traction in kPa.
pub fn pullin_fixed_lambda1(
    material: Material,
    lambda1s: &[f64],
    traction: f64,
    points: usize,
    units: Option<PhysicalUnits>,
) -> Result<Figure> {
    at_least_one("number of lambda1 values", lambda1s)?;
    let branches = lambda1s
        .iter()
        .map(|&lambda1| {
            let b = Branch::new(material, Closure::FixedLambda1 { lambda1, traction })?;
            Ok((format!("lambda1={lambda1}"), lambda1, b, b.onset()?))
        })
        .collect::<Result<Vec<_>>>()?;
    let (lo, hi) = stretch_window(branches.iter().map(|(_, _, _, o)| o));
    let mut curves = Vec::new();
    for (param, lambda1, branch, onset) in &branches {
        curves.push(Curve {
            kind: CurveKind::E0,
            param: param.clone(),
            legend: format!("E0, λ1 = {lambda1}"),
            points: sample(
                |l| e0_from_unloaded(branch, onset, l),
                onset.lambda_unloaded,
                hi,
                points,
            )?,
        });
        curves.push(Curve {
            kind: CurveKind::Ec,
            param: param.clone(),
            legend: format!("E_c, λ1 = {lambda1}"),
            points: sample(|l| branch.ec(l).map(Some), lo, hi, points)?,
        });
    }
    let markers = markers(branches.iter().map(|(p, _, _, o)| (p, o)));
    let hi = hi.min(last_stretch(&curves));
    Ok(Figure {
        title: format!(
            "Pull-in at fixed λ1, traction {}, {material} (SM)",
            load_text("s2", traction, units)
        ),
        x_name: "lambda2",
        x_label: "in-plane stretch λ2",
        y_label: "E = √(ε/μ) V/h",
        x_range: (lo, hi),
        y_range: (0.0, HEADROOM * highest(&markers, hi)),
        curves,
        markers,
        units: None,
    }
    .in_units(units, "param"))
}

/// E0 along a branch, exactly 0 at its unloaded stretch (where rounding could make E0^2 < 0).
pub(crate) fn e0_from_unloaded(branch: &Branch, onset: &UnconstrainedOnset, lambda: f64) -> Result<Option<f64>> {
    if lambda == onset.lambda_unloaded {
        Ok(Some(0.0))
    } else {
        branch.e0(lambda)
    }
}

/// The stretch window of a pull-in figure: from the smallest unloaded stretch to [`OVERSHOOT`]
/// past the last crossing (cut back later to where the curves end, if a lock comes first).
pub(crate) fn stretch_window<'a>(onsets: impl Iterator<Item = &'a UnconstrainedOnset>) -> (f64, f64) {
    let (mut lo, mut last) = (f64::INFINITY, f64::NEG_INFINITY);
    for o in onsets {
        lo = lo.min(o.lambda_unloaded);
        last = last.max(o.lambda_at_onset);
    }
    (lo, last + OVERSHOOT * (last - lo))
}

/// Crossing and Hessian markers of each branch, labelled by the branch's parameter.
pub(crate) fn markers<'a>(branches: impl Iterator<Item = (&'a String, &'a UnconstrainedOnset)>) -> Vec<Marker> {
    let mut out = Vec::new();
    for (param, o) in branches {
        out.push(Marker {
            kind: MarkerKind::Crossing,
            param: param.clone(),
            lambda: o.lambda_at_onset,
            e: o.e_c,
        });
        if let (Some(lambda), Some(e)) = (o.lambda_hessian, o.e_hessian) {
            out.push(Marker {
                kind: MarkerKind::Hessian,
                param: param.clone(),
                lambda,
                e,
            });
        }
    }
    out
}

/// The largest field among the markers that lie inside the stretch window ending at `hi`.
pub(crate) fn highest(markers: &[Marker], hi: f64) -> f64 {
    markers
        .iter()
        .filter(|m| m.lambda <= hi)
        .map(|m| m.e)
        .fold(0.0, f64::max)
}

/// The largest stretch sampled on any curve (curves end early at a lock).
pub(crate) fn last_stretch(curves: &[Curve]) -> f64 {
    curves
        .iter()
        .filter_map(|c| c.points.last().map(|p| p.0))
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Smallest and largest value over all curves.
fn value_range(curves: &[Curve]) -> (f64, f64) {
    curves
        .iter()
        .flat_map(|c| c.points.iter().map(|p| p.1))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), y| (lo.min(y), hi.max(y)))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Fig. 4's state reaches the 8-chain lock where lambda^2 + 2/lambda = 3n: n = 2..7 all within
    /// lambda = 1..6, neo-Hookean and Gent never (no chain lock).
    #[test]
    fn the_uniaxial_chain_lock_solves_its_cubic() {
        for n in 2..=7 {
            let m = Material::arruda_boyce(n as f64).unwrap();
            let l = uniaxial_chain_lock(&m).unwrap();
            assert!(
                (l * l + 2.0 / l - 3.0 * n as f64).abs() < 1e-12,
                "n = {n}: lambda = {l}"
            );
        }
        let far = Material::arruda_boyce(20.0).unwrap();
        assert_eq!(uniaxial_chain_lock(&far), None, "I = 60 lies past lambda = 6");
        let all = [
            Material::NeoHookean,
            Material::gent(10.0).unwrap(),
            Material::arruda_boyce(2.0).unwrap(),
        ];
        assert_eq!(creasing_uniaxial_warnings(&all).len(), 1);
    }

    /// In units, a pull-in figure is the dimensionless one with every field times kV per unit
    /// field and its dead loads in kPa; with none it is the same figure.
    #[test]
    fn a_figure_in_units_scales_its_fields_and_writes_its_loads_in_kilopascals() {
        let units = PhysicalUnits {
            kv_per_e: 2.5,
            kpa_per_s: 20.5,
        };
        let plain = pullin_deadload(Material::NeoHookean, &[0.5], 20, None).unwrap();
        let kv = pullin_deadload(Material::NeoHookean, &[0.5], 20, Some(units)).unwrap();
        assert_eq!(plain.clone().in_units(None, DEAD_LOAD_KPA), plain);
        assert_eq!(plain.units, None);
        assert_eq!(kv.units.map(|u| (u.param, u.value)), Some((DEAD_LOAD_KPA, VOLTAGE_KV)));
        assert_eq!(
            (kv.curves[0].param.as_str(), kv.curves[0].legend.as_str()),
            ("10.25", "E0, S = 10.25 kPa")
        );
        assert_eq!(
            (kv.branch_name("10.25"), plain.branch_name("s=0.5")),
            ("S = 10.25 kPa".to_string(), "s=0.5".to_string())
        );
        for (a, b) in plain.curves.iter().zip(&kv.curves) {
            for (p, q) in a.points.iter().zip(&b.points) {
                assert_eq!((q.0, q.1), (p.0, 2.5 * p.1));
            }
        }
        for (a, b) in plain.markers.iter().zip(&kv.markers) {
            assert_eq!((b.lambda, b.e), (a.lambda, 2.5 * a.e));
        }
        assert_eq!(kv.y_range.1, 2.5 * plain.y_range.1);
    }

    /// JSON (`thinning curve --json`) and CSV name every kind alike.
    #[test]
    fn kinds_serialise_as_their_csv_names() {
        for k in [CurveKind::EcNormalised, CurveKind::E0, CurveKind::Ec, CurveKind::Data] {
            assert_eq!(serde_json::to_value(k).unwrap(), k.name());
        }
        for k in [MarkerKind::Crossing, MarkerKind::Hessian] {
            assert_eq!(serde_json::to_value(k).unwrap(), k.name());
        }
    }
}
