//! Bracketing root finding that never fails silently.
//!
//! [`brent`] refines a sign-changing bracket (Brent 1973: inverse quadratic interpolation with
//! bisection fallback, guaranteed convergence). [`scan`] walks a geometric grid until the sign of
//! `f` changes and reports "no root in range" as a typed error instead of guessing.

use super::error::{ModelError, Result};

/// What the caller calls the root and its variable, for error messages.
#[derive(Clone, Copy, Debug)]
pub struct Named {
    /// what is sought, e.g. "crossing of E0 with E_c"
    pub what: &'static str,
    /// the variable scanned, e.g. "lambda"
    pub variable: &'static str,
}

/// The root of `f` in `[a, b]`, where `f(a)` and `f(b)` have opposite signs (or one vanishes),
/// to an absolute tolerance `tol` in x (plus a few ulps).
pub fn brent<F>(mut f: F, mut a: f64, mut b: f64, tol: f64, name: Named) -> Result<f64>
where
    F: FnMut(f64) -> Result<f64>,
{
    let mut fa = f(a)?;
    let mut fb = f(b)?;
    if fa == 0.0 {
        return Ok(a);
    }
    if fb == 0.0 {
        return Ok(b);
    }
    if fa.signum() == fb.signum() {
        return Err(ModelError::NoRoot {
            what: name.what,
            variable: name.variable,
            from: a.min(b),
            to: a.max(b),
        });
    }
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut e = d;
    for _ in 0..200 {
        if fb.signum() == fc.signum() {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol1 = 2.0 * f64::EPSILON * b.abs() + 0.5 * tol;
        let xm = 0.5 * (c - b);
        if xm.abs() <= tol1 || fb == 0.0 {
            return Ok(b);
        }
        if e.abs() >= tol1 && fa.abs() > fb.abs() {
            // inverse quadratic interpolation (secant when a == c)
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * xm * s;
                q = 1.0 - s;
            } else {
                let qq = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * xm * qq * (qq - r) - (b - a) * (r - 1.0));
                q = (qq - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            }
            p = p.abs();
            let min1 = 3.0 * xm * q - (tol1 * q).abs();
            let min2 = (e * q).abs();
            if 2.0 * p < min1.min(min2) {
                e = d;
                d = p / q;
            } else {
                d = xm;
                e = d;
            }
        } else {
            d = xm;
            e = d;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol1 { d } else { tol1.copysign(xm) };
        fb = f(b)?;
    }
    Ok(b)
}

/// Walk `x0, x0 r, x0 r^2, ...` (r > 1 walks up, r < 1 walks down) until `f` changes sign, and
/// return the bracket `(previous, current)`; `Err(NoRoot)` once `x` passes `limit`.
///
/// `f` may refuse a point (say, beyond a material's lock): the walk then stops there and reports
/// no root in the range it could scan, or, when that is its very first step,
/// [`ModelError::DomainTooNarrow`].
pub fn scan<F>(mut f: F, x0: f64, ratio: f64, limit: f64, name: Named) -> Result<(f64, f64)>
where
    F: FnMut(f64) -> Result<f64>,
{
    let no_root = |to: f64| ModelError::NoRoot {
        what: name.what,
        variable: name.variable,
        from: x0.min(to),
        to: x0.max(to),
    };
    let mut x = x0;
    let mut fx = f(x)?;
    loop {
        let next = x * ratio;
        if (ratio > 1.0 && next > limit) || (ratio < 1.0 && next < limit) {
            return Err(no_root(limit));
        }
        let fnext = match f(next) {
            Ok(v) => v,
            Err(e @ ModelError::OutsideDomain { .. }) if x == x0 => {
                return Err(ModelError::DomainTooNarrow {
                    what: name.what,
                    variable: name.variable,
                    from: x0,
                    step: next,
                    domain: e.to_string(),
                })
            }
            Err(ModelError::OutsideDomain { .. }) => return Err(no_root(x)),
            Err(e) => return Err(e),
        };
        if fx == 0.0 || fnext.signum() != fx.signum() {
            return Ok((x, next));
        }
        x = next;
        fx = fnext;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const N: Named = Named {
        what: "root",
        variable: "x",
    };

    #[test]
    fn brent_finds_cube_root_of_two() {
        let r = brent(|x| Ok(x * x * x - 2.0), 0.0, 3.0, 1e-15, N).unwrap();
        assert!((r - 2f64.cbrt()).abs() < 1e-15);
    }

    #[test]
    fn brent_refuses_a_non_bracket() {
        assert!(matches!(
            brent(|x| Ok(x * x + 1.0), -1.0, 2.0, 1e-12, N),
            Err(ModelError::NoRoot { .. })
        ));
    }

    #[test]
    fn scan_brackets_and_reports_no_root() {
        let (a, b) = scan(|x| Ok(x - 5.0), 1.0, 1.1, 100.0, N).unwrap();
        assert!(a < 5.0 && b >= 5.0);
        assert!(matches!(
            scan(|x| Ok(x - 500.0), 1.0, 1.1, 100.0, N),
            Err(ModelError::NoRoot { .. })
        ));
    }
}
