//! The figure of a material calibration ([`crate::study::fit`]): the measured points beside the
//! fitted branches, the E_c curve and each branch's predicted failure, as a [`Figure`] that
//! [`crate::io::plot::render`] draws like the paper's.

use crate::model::{Branch, Mechanism, Result, UnconstrainedOnset};
use crate::paper::figures::{
    e0_from_unloaded, highest, last_stretch, markers, sample, stretch_window, Curve, CurveKind, Figure, Marker,
    MarkerKind, HEADROOM,
};
use crate::study::fit::{Data, Fit, Loading, Units};

/// One fitted branch: its load as the data give it, how the figure names it, and its onset.
struct Fitted {
    /// the load, in the data's units
    load: f64,
    /// the `param` of its curves and markers
    param: String,
    /// its legend entry
    legend: String,
    branch: Branch,
    onset: UnconstrainedOnset,
}

/// A fit's figure: for each load of `data`, its points and the fitted branch E0 (4.2) from its
/// unloaded stretch, the E_c curve (4.1; one for all, it does not depend on the load) and the
/// branch's predicted failure, the first of its crossing with E_c and its Hessian peak. Physical
/// data are drawn in kV (fields times h sqrt(mu/eps) at the fitted mu).
pub fn fitted_branches(fit: &Fit, data: &Data, points: usize) -> Result<Figure> {
    let physical = matches!(data.units(), Units::Physical { .. });
    let to_data = |e: f64| fit.in_data_units(data, e);
    let branches = fitted(fit, data, physical)?;
    let (mut lo, mut hi) = stretch_window(branches.iter().map(|b| &b.onset));
    for p in data.points() {
        lo = lo.min(p.stretch);
        hi = hi.max(p.stretch * 1.05);
    }
    let curves = curves(&branches, data, (lo, hi), points, &to_data)?;
    let markers = failures(&branches, &to_data);
    let hi = hi.min(last_stretch(&curves));
    let highest_point = data.points().iter().map(|p| p.value).fold(0.0, f64::max);
    let (x_label, x_name) = match data.loading() {
        Loading::Equibiaxial => ("in-plane stretch λ", "lambda"),
        Loading::FixedLambda1 { .. } => ("in-plane stretch λ2", "lambda2"),
    };
    Ok(Figure {
        title: title(fit),
        x_name,
        x_label,
        y_label: if physical {
            "voltage V (kV)"
        } else {
            "E = √(ε/μ) V/h"
        },
        x_range: (lo, hi),
        y_range: (0.0, HEADROOM * highest(&markers, hi).max(highest_point)),
        curves,
        markers,
        units: None,
    })
}

/// The fitted branches of `data`'s loads, named and with their onsets.
fn fitted(fit: &Fit, data: &Data, physical: bool) -> Result<Vec<Fitted>> {
    fit.branches(data)?
        .into_iter()
        .map(|(load, branch)| {
            let s = fit.dimensionless_load(load);
            let (param, legend) = match (data.loading(), physical) {
                (Loading::Equibiaxial, false) => (format!("s={load}"), format!("s = {load}")),
                (Loading::FixedLambda1 { .. }, false) => (format!("s2={load}"), format!("s2 = {load}")),
                (_, true) => (
                    format!("load={}kPa", load / 1e3),
                    format!("{} kPa (s = {s:.3})", load / 1e3),
                ),
            };
            let onset = branch.onset()?;
            Ok(Fitted {
                load,
                param,
                legend,
                branch,
                onset,
            })
        })
        .collect()
}

/// Each branch's E0 from its unloaded stretch to `window.1` and its measured points, then the
/// E_c curve over `window` (of the first branch: it does not depend on the load).
fn curves(
    branches: &[Fitted],
    data: &Data,
    window: (f64, f64),
    points: usize,
    to_data: &impl Fn(f64) -> f64,
) -> Result<Vec<Curve>> {
    let (lo, hi) = window;
    let mut curves = Vec::new();
    for b in branches {
        let e0 = sample(
            |l| e0_from_unloaded(&b.branch, &b.onset, l),
            b.onset.lambda_unloaded,
            hi,
            points,
        )?;
        curves.push(Curve {
            kind: CurveKind::E0,
            param: b.param.clone(),
            legend: format!("E0 and data, {}", b.legend),
            points: e0.into_iter().map(|(l, e)| (l, to_data(e))).collect(),
        });
        curves.push(Curve {
            kind: CurveKind::Data,
            param: b.param.clone(),
            // in the legend with its branch, whose colour it has
            legend: String::new(),
            points: data
                .points()
                .iter()
                .filter(|p| p.load == b.load)
                .map(|p| (p.stretch, p.value))
                .collect(),
        });
    }
    if let Some(first) = branches.first() {
        curves.push(Curve {
            kind: CurveKind::Ec,
            param: String::new(),
            legend: "E_c (4.1)".to_string(),
            points: sample(|l| first.branch.ec(l).map(|e| Some(to_data(e))), lo, hi, points)?,
        });
    }
    Ok(curves)
}

/// Each branch's predicted failure, in the data's units: the crossing unless the Hessian peak
/// comes first.
fn failures(branches: &[Fitted], to_data: &impl Fn(f64) -> f64) -> Vec<Marker> {
    let mut markers = markers(branches.iter().map(|b| (&b.param, &b.onset)));
    markers.retain(|m| {
        let onset = &branches
            .iter()
            .find(|b| b.param == m.param)
            .expect("a marker's branch")
            .onset;
        (m.kind == MarkerKind::Hessian) == (onset.mechanism == Mechanism::SnapThrough)
    });
    for m in &mut markers {
        m.e = to_data(m.e);
    }
    markers
}

/// The family, the number of points and the fitted parameters (mu in kPa).
fn title(fit: &Fit) -> String {
    format!(
        "{} fitted to {} points: {}",
        fit.family.name(),
        fit.points,
        fit.parameters
            .iter()
            .map(|p| match p.name {
                "mu" => format!("μ = {:.4} kPa", p.value / 1e3),
                name => format!("{name} = {:.4}", p.value),
            })
            .collect::<Vec<_>>()
            .join(", ")
    )
}
