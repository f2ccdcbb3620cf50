//! Levenberg-Marquardt for small nonlinear least-squares problems, min 1/2 ||r(q)||^2
//! (Moré 1978's scaled trust region in Marquardt's damped form, Nielsen 1999's damping update).
//!
//! Each step solves the damped linear problem
//!
//! ```text
//!     min || [ J ; sqrt(lambda) D ] delta + [ r ; 0 ] ||^2
//! ```
//!
//! by a Householder QR of the stacked (m + p) x p matrix (faer), never forming J^T J; D holds the
//! largest column norms of J seen so far (Marquardt's scaling, invariant to rescaled parameters).
//! A trial point that the problem refuses (outside a material's domain) is a rejected step, like
//! one that raises the cost: the damping grows and the step shrinks until it stays admissible.

use faer::prelude::SpSolverLstsq;
use faer::Mat;

/// Iterations before giving up.
const MAX_ITERATIONS: usize = 500;
/// Converged when every column of J is this close to orthogonal to r (cosine).
const GRADIENT_TOLERANCE: f64 = 1e-12;
/// Converged when the scaled step is this small relative to the scaled parameters.
const STEP_TOLERANCE: f64 = 1e-13;
/// Converged when an accepted step lowers the cost by less than this fraction, as predicted.
const COST_TOLERANCE: f64 = 1e-15;
/// Damping of the first step, relative to D^2.
const FIRST_DAMPING: f64 = 1e-3;

/// The residuals and their Jacobian at `q`, written into `r` (m) and `jac` (m x p); `false` if
/// `q` is not admissible.
pub trait Residuals {
    /// Evaluate at `q`.
    fn eval(&self, q: &[f64], r: &mut [f64], jac: &mut Mat<f64>) -> bool;
}

/// The minimum found.
#[derive(Clone, Debug, PartialEq)]
pub struct Minimum {
    /// where
    pub q: Vec<f64>,
    /// the residuals there
    pub residuals: Vec<f64>,
    /// accepted and rejected steps taken
    pub iterations: usize,
}

/// No convergence within [`MAX_ITERATIONS`].
#[derive(Clone, Debug, PartialEq)]
pub struct NotConverged {
    /// the last point reached
    pub q: Vec<f64>,
    /// steps taken
    pub iterations: usize,
    /// the root-mean-square residual reached
    pub rms: f64,
}

fn sum_of_squares(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum()
}

/// Minimise from the admissible start `q0` with `m` residuals. Converged when the residuals
/// vanish to rounding (`floor`: an rms below it is exact), when r is orthogonal to every column of
/// J, when the step or the cost reduction is negligible.
///
/// Panics if the problem refuses `q0` (the caller's contract: starts are admissible).
pub fn minimise(problem: &impl Residuals, q0: Vec<f64>, m: usize, floor: f64) -> Result<Minimum, NotConverged> {
    let p = q0.len();
    let mut q = q0;
    let mut r = vec![0.0; m];
    let mut jac = Mat::<f64>::zeros(m, p);
    assert!(
        problem.eval(&q, &mut r, &mut jac),
        "the start of a fit must be admissible"
    );
    let mut cost = sum_of_squares(&r);
    let mut d = vec![0.0f64; p];
    let (mut trial_r, mut trial_jac) = (vec![0.0; m], Mat::<f64>::zeros(m, p));
    let mut damping = FIRST_DAMPING;
    let mut growth = 2.0;
    let done = |q: Vec<f64>, residuals: Vec<f64>, iterations| {
        Ok(Minimum {
            q,
            residuals,
            iterations,
        })
    };
    for iteration in 0..MAX_ITERATIONS {
        let column_norms: Vec<f64> = (0..p)
            .map(|k| (0..m).map(|i| jac[(i, k)] * jac[(i, k)]).sum::<f64>().sqrt())
            .collect();
        for (dk, nk) in d.iter_mut().zip(&column_norms) {
            *dk = dk.max(*nk);
        }
        let rms = (cost / m as f64).sqrt();
        let orthogonal = (0..p).all(|k| {
            let dot: f64 = (0..m).map(|i| jac[(i, k)] * r[i]).sum();
            dot.abs() <= GRADIENT_TOLERANCE * column_norms[k] * cost.sqrt()
        });
        if rms <= floor || orthogonal {
            return done(q, r, iteration);
        }
        let step = damped_step(&jac, &r, &d, damping);
        let scaled = |v: &[f64]| v.iter().zip(&d).map(|(x, dk)| (x * dk).powi(2)).sum::<f64>().sqrt();
        if scaled(&step) <= STEP_TOLERANCE * (scaled(&q) + STEP_TOLERANCE) {
            return done(q, r, iteration);
        }
        let predicted = cost - linear_cost(&jac, &r, &step);
        let trial: Vec<f64> = q.iter().zip(&step).map(|(a, b)| a + b).collect();
        let admissible = problem.eval(&trial, &mut trial_r, &mut trial_jac);
        let trial_cost = sum_of_squares(&trial_r);
        if admissible && trial_cost < cost && predicted > 0.0 {
            let gain = (cost - trial_cost) / predicted;
            let negligible = cost - trial_cost <= COST_TOLERANCE * cost && predicted <= COST_TOLERANCE * cost;
            q = trial;
            std::mem::swap(&mut r, &mut trial_r);
            std::mem::swap(&mut jac, &mut trial_jac);
            cost = trial_cost;
            if negligible {
                return done(q, r, iteration + 1);
            }
            damping *= (1.0 - (2.0 * gain - 1.0).powi(3)).max(1.0 / 3.0);
            growth = 2.0;
        } else {
            damping *= growth;
            growth *= 2.0;
        }
    }
    Err(NotConverged {
        q,
        iterations: MAX_ITERATIONS,
        rms: (cost / m as f64).sqrt(),
    })
}

/// The Levenberg-Marquardt step delta: the least-squares solution of [J; sqrt(damping) D] delta
/// = [-r; 0], D the diagonal scales `d`.
fn damped_step(jac: &Mat<f64>, r: &[f64], d: &[f64], damping: f64) -> Vec<f64> {
    let (m, p) = (jac.nrows(), jac.ncols());
    let stacked = Mat::<f64>::from_fn(m + p, p, |i, k| {
        if i < m {
            jac[(i, k)]
        } else if i - m == k {
            damping.sqrt() * d[k]
        } else {
            0.0
        }
    });
    let rhs = Mat::<f64>::from_fn(m + p, 1, |i, _| if i < m { -r[i] } else { 0.0 });
    let delta = stacked.qr().solve_lstsq(&rhs);
    (0..p).map(|k| delta[(k, 0)]).collect()
}

/// The cost the linear model predicts after `step`: ||r + J delta||^2.
fn linear_cost(jac: &Mat<f64>, r: &[f64], step: &[f64]) -> f64 {
    let (m, p) = (jac.nrows(), jac.ncols());
    (0..m)
        .map(|i| r[i] + (0..p).map(|k| jac[(i, k)] * step[k]).sum::<f64>())
        .map(|x| x * x)
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rosenbrock as least squares, r = (10 (q1 - q0^2), 1 - q0): the minimum (1, 1) from (-1.2, 1).
    struct Rosenbrock;

    impl Residuals for Rosenbrock {
        fn eval(&self, q: &[f64], r: &mut [f64], jac: &mut Mat<f64>) -> bool {
            r[0] = 10.0 * (q[1] - q[0] * q[0]);
            r[1] = 1.0 - q[0];
            jac[(0, 0)] = -20.0 * q[0];
            jac[(0, 1)] = 10.0;
            jac[(1, 0)] = -1.0;
            jac[(1, 1)] = 0.0;
            true
        }
    }

    #[test]
    fn finds_the_rosenbrock_minimum() {
        let min = minimise(&Rosenbrock, vec![-1.2, 1.0], 2, 1e-15).unwrap();
        assert!(
            (min.q[0] - 1.0).abs() < 1e-12 && (min.q[1] - 1.0).abs() < 1e-12,
            "{:?}",
            min.q
        );
    }

    /// r = ln q - ln 0.6, admissible for q > 0.5: the Gauss-Newton step from q = 5 lands at
    /// q = -5.6, so the minimum is reached only through refused, then damped, steps.
    struct Walled;

    impl Residuals for Walled {
        fn eval(&self, q: &[f64], r: &mut [f64], jac: &mut Mat<f64>) -> bool {
            if q[0] <= 0.5 {
                return false;
            }
            r[0] = q[0].ln() - 0.6f64.ln();
            jac[(0, 0)] = 1.0 / q[0];
            true
        }
    }

    #[test]
    fn refused_points_are_rejected_steps() {
        let min = minimise(&Walled, vec![5.0], 1, 1e-15).unwrap();
        assert!((min.q[0] - 0.6).abs() < 1e-12, "{:?}", min.q);
    }
}
