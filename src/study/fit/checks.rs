//! The checks of a minimum: every parameter determined by the data, none on its bound; and the
//! standard errors, from the QR of the Jacobian.

use faer::linalg::triangular_solve::solve_upper_triangular_in_place;
use faer::{Mat, Parallelism};

use super::error::SIGNIFICANCE;
use super::{FitError, Problem};
use crate::model::material::calibration::Lower;
use crate::number::Num;

/// A standard error below this fraction of a unit column's length means a numerically singular
/// Jacobian: the parameter's column is a combination of the earlier ones.
const RANK_TOLERANCE: f64 = 1e-10;
/// A parameter this close to its lower bound (relative) is on it, whatever its standard error.
const AT_BOUND: f64 = 1e-6;

/// The column `k` of `jac` and its length.
fn column(jac: &Mat<f64>, k: usize) -> (Vec<f64>, f64) {
    let c: Vec<f64> = (0..jac.nrows()).map(|i| jac[(i, k)]).collect();
    let norm = c.iter().map(|x| x * x).sum::<f64>().sqrt();
    (c, norm)
}

/// Refuse a minimum on a lower bound: the parameter within [`AT_BOUND`] of it, or within
/// [`SIGNIFICANCE`] standard errors (the data cannot tell it from the bound: a point held at the
/// lock fits any field there).
pub(super) fn check_bounds(problem: &Problem<'_>, theta: &[f64], stderrs: &[f64]) -> Result<(), FitError> {
    for (k, (spec, lower)) in problem.specs.iter().zip(&problem.lowers).enumerate() {
        let Some(bound) = *lower else { continue };
        let gap = theta[k] - bound;
        if gap <= AT_BOUND * theta[k].abs().max(1.0) || gap <= SIGNIFICANCE * stderrs[k] {
            return Err(FitError::AtBound {
                parameter: spec.name,
                value: theta[k],
                stderr: stderrs[k],
                bound,
                set_by: match spec.lower {
                    Lower::Lock => problem.lock_at,
                    _ => None,
                },
            });
        }
    }
    Ok(())
}

/// Each parameter, in the determination order (mu, then the family's), must be fixed by the data
/// beyond what the earlier ones explain.
///
/// Numerically: with the columns of J scaled to unit length and QR-factored in that order, R_kk is
/// the part of column k outside the span of the earlier ones; below [`RANK_TOLERANCE`] the
/// Jacobian is singular. Statistically: for each nested model (the first k parameters free, the
/// others held), every standard error must be within 1/[`SIGNIFICANCE`] of its parameter's scale;
/// the first model that fails names its newest parameter, the one the data cannot fix beside the
/// earlier ones (WLC-Gent's b beside jm: Gent is determined where WLC-Gent is not).
pub(super) fn check_determined(
    problem: &Problem<'_>,
    theta: &[f64],
    variance: f64,
    jac: &Mat<f64>,
) -> Result<(), FitError> {
    let k = problem.materials();
    let mut order: Vec<usize> = (k..problem.specs.len()).collect();
    order.extend(problem.family.determination_order());
    let m = jac.nrows();
    let norms: Vec<f64> = order.iter().map(|&j| column(jac, j).1).collect();
    let scaled = Mat::<f64>::from_fn(m, order.len(), |i, j| {
        if norms[j] > 0.0 {
            jac[(i, order[j])] / norms[j]
        } else {
            0.0
        }
    });
    let rr = scaled.qr().compute_thin_r();
    let names = |upto: usize| order[..upto].iter().map(|&e| problem.specs[e].name).collect::<Vec<_>>();
    for (pos, &j) in order.iter().enumerate() {
        let spec = &problem.specs[j];
        if norms[pos] == 0.0 || rr[(pos, pos)].abs() < RANK_TOLERANCE {
            let like = if pos == 0 {
                "the residuals do not change with it".to_string()
            } else {
                format!("the residuals change with it only as with {}", names(pos).join(" and "))
            };
            return Err(FitError::Undetermined {
                parameter: spec.name,
                detail: format!("{like} (the Jacobian is singular); {}", spec.hint),
            });
        }
        let nested = Mat::<f64>::from_fn(m, pos + 1, |i, c| jac[(i, order[c])]);
        let errors = standard_errors(&nested, variance);
        let worst = order[..=pos]
            .iter()
            .zip(&errors)
            .find(|(&e, &err)| SIGNIFICANCE * err > problem.specs[e].scale.at(theta[e]));
        if let Some((&e, &err)) = worst {
            let with = if pos == 0 {
                String::new()
            } else {
                format!("with {} beside {}, ", spec.name, names(pos).join(" and "))
            };
            let other = &problem.specs[e];
            return Err(FitError::Undetermined {
                parameter: spec.name,
                detail: format!(
                    "{with}they fix {} = {:.4} only to ± {:.4}, more than half of {} = {:.4}; {}",
                    other.name,
                    Num(theta[e]),
                    Num(err),
                    other.scale.describe(other.name),
                    Num(other.scale.at(theta[e])),
                    spec.hint
                ),
            });
        }
    }
    Ok(())
}

/// sqrt(diag(s^2 (J^T J)^-1)) = s |row k of R^-1|, from the QR of J (faer).
pub(super) fn standard_errors(jac: &Mat<f64>, variance: f64) -> Vec<f64> {
    let p = jac.ncols();
    let r = jac.qr().compute_thin_r();
    let mut inverse = Mat::<f64>::identity(p, p);
    solve_upper_triangular_in_place(r.as_ref(), inverse.as_mut(), Parallelism::None);
    (0..p)
        .map(|k| (variance * (0..p).map(|j| inverse[(k, j)].powi(2)).sum::<f64>()).sqrt())
        .collect()
}
