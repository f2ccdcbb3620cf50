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
/// A sign change counts only when it stands clear of `f`'s rounding noise: where `f` is a
/// difference of large terms that cancel, round-off alone can flip its sign, and such a flip is
/// no root; the walk goes on past it. The larger |f| at the bracket's ends must exceed 1000 times
/// the noise's standard deviation, estimated beside the end nearer the root from second
/// differences of `f` on 16 points 1e-8 of the bracket apart (Moré and Wild 2011).
///
/// `f` may refuse a point (say, beyond a material's lock): the walk then bisects towards the edge
/// of `f`'s domain ([`toward_edge`]), since `f` may change sign between its last point and the
/// edge (it often diverges there), and reports no root in the range it could scan, or, when that
/// is its very first step, [`ModelError::DomainTooNarrow`].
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
            Err(e @ ModelError::OutsideDomain { .. }) => {
                return match toward_edge(&mut f, x, fx, next)? {
                    Edge::Bracket(a, b) => Ok((a, b)),
                    Edge::Reached(_) if x == x0 => Err(ModelError::DomainTooNarrow {
                        what: name.what,
                        variable: name.variable,
                        from: x0,
                        step: next,
                        domain: e.to_string(),
                    }),
                    Edge::Reached(last) => Err(no_root(last)),
                }
            }
            Err(e) => return Err(e),
        };
        if (fx == 0.0 || fnext.signum() != fx.signum()) && resolved(&mut f, (x, fx), (next, fnext)) {
            return Ok((x, next));
        }
        x = next;
        fx = fnext;
    }
}

/// Where [`toward_edge`] stopped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Edge {
    /// a resolved sign change of `f` on the way: the bracket (last point before it, first after)
    Bracket(f64, f64),
    /// none up to the edge: the last point found inside the domain
    Reached(f64),
}

/// Bisect from `inside` (in `f`'s domain, `f(inside) = f_inside`) towards `outside` (beyond the
/// domain's edge) until the two meet to round-off, stopping at the first resolved sign change
/// of `f` on the way. Any error of `f` other than [`ModelError::OutsideDomain`] is returned.
pub fn toward_edge<F>(f: &mut F, mut inside: f64, mut f_inside: f64, mut outside: f64) -> Result<Edge>
where
    F: FnMut(f64) -> Result<f64>,
{
    loop {
        let mid = 0.5 * (inside + outside);
        if mid == inside || mid == outside {
            return Ok(Edge::Reached(inside));
        }
        match f(mid) {
            Ok(fm)
                if (f_inside == 0.0 || fm.signum() != f_inside.signum())
                    && resolved(f, (inside, f_inside), (mid, fm)) =>
            {
                return Ok(Edge::Bracket(inside, mid))
            }
            Ok(fm) => (inside, f_inside) = (mid, fm),
            Err(ModelError::OutsideDomain { .. }) => outside = mid,
            Err(e) => return Err(e),
        }
    }
}

/// How far above `f`'s rounding noise a sign change must stand to count as a root (in units of
/// the noise's estimated standard deviation).
const NOISE_MARGIN: f64 = 1e3;

/// Points of [`noise`]'s difference table.
const NOISE_POINTS: usize = 16;

/// Does the sign change of `f` between `(a, fa)` and `(b, fb)` stand clear of `f`'s rounding
/// noise? The larger of |fa|, |fb| must exceed [`NOISE_MARGIN`] times the noise [`noise`]
/// estimates beside the end nearer the root. A genuine root on a scan's grid passes by many
/// orders of magnitude (the ends differ by the slope times the step); a flip of round-off
/// leaves both ends within a few standard deviations of zero. An estimate that is not a number
/// (f infinite or NaN there) decides nothing: the sign change stands.
fn resolved<F>(f: &mut F, (a, fa): (f64, f64), (b, fb): (f64, f64)) -> bool
where
    F: FnMut(f64) -> Result<f64>,
{
    let (near, f_near, far) = if fa.abs() <= fb.abs() { (a, fa, b) } else { (b, fb, a) };
    let floor = NOISE_MARGIN * noise(f, near, f_near, far);
    floor.is_nan() || fa.abs().max(fb.abs()) > floor
}

/// The standard deviation of `f`'s rounding noise near `x` (`f(x) = fx`), estimated from second
/// differences on [`NOISE_POINTS`] points x + k h, h = 1e-8 (toward - x), k = 0, 1, ...: over
/// so short a span the smooth part of a second difference (about h^2 f'') is far below
/// round-off, while the points lie thousands of ulps apart, so that their rounding errors are
/// independent; a second difference of independent noise of deviation s has deviation
/// s sqrt(6) (Moré and Wild 2011, "Estimating computational noise", SIAM J. Sci. Comput. 33).
/// NaN where `f` refuses one of the points.
fn noise<F>(f: &mut F, x: f64, fx: f64, toward: f64) -> f64
where
    F: FnMut(f64) -> Result<f64>,
{
    let h = 1e-8 * (toward - x);
    let mut values = [fx; NOISE_POINTS];
    for (k, v) in values.iter_mut().enumerate().skip(1) {
        *v = f(x + k as f64 * h).unwrap_or(f64::NAN);
    }
    let sum: f64 = values.windows(3).map(|w| (w[0] - 2.0 * w[1] + w[2]).powi(2)).sum();
    (sum / ((NOISE_POINTS - 2) as f64 * 6.0)).sqrt()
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

    /// d phi / d lambda3 of the fixed-lambda1 neo-Hookean film (lambda1 = 2) at E = 1/lambda1:
    /// exactly x + (E^2 - 1/lambda1^2)/x^3 = x > 0, but computed as a sum of terms of size
    /// 1/(4 x^3) whose round-off flips its sign below x ~ 1e-4. The walk takes no flip for a root
    /// and reaches its limit; a genuine root there (at E a little lower) stands clear of the noise.
    #[test]
    fn scan_walks_past_a_sign_change_of_round_off() {
        use crate::model::{Closure, Film, Material};
        let closure = Closure::FixedLambda1 {
            lambda1: 2.0,
            traction: 0.0,
        };
        let film = Film::unconstrained(Material::NeoHookean, closure).unwrap();
        let dphi = |e: f64| move |x: f64| film.density(x, e).map(|d| d.phi.d);
        let flips = (0..3000)
            .map(|k| 1e-3 * 0.995f64.powi(k))
            .filter(|&x| dphi(0.5)(x).unwrap() < 0.0)
            .count();
        assert!(flips > 10, "the test function flips its sign {flips} times");
        assert!(matches!(
            scan(dphi(0.5), 1.0, 0.995, 1e-7, N),
            Err(ModelError::NoRoot { from, .. }) if from == 1e-7
        ));
        // lambda3^4 = 1/4 - E^2 = 1e-8: the root at 1e-2
        let e = (0.25f64 - 1e-8).sqrt();
        let (a, b) = scan(dphi(e), 1.0, 0.995, 1e-7, N).unwrap();
        assert!(b <= 1e-2 && 1e-2 <= a, "[{b}, {a}]");
    }

    /// A root between the last grid point and the edge of f's domain (f diverging there, as
    /// d phi / d lambda3 at a Gent lock) is bracketed by bisecting towards the edge.
    #[test]
    fn scan_finds_a_root_between_its_grid_and_the_domain_edge() {
        let f = |x: f64| {
            if x >= 1.0 {
                Err(ModelError::OutsideDomain {
                    material: "test".into(),
                    excess: x,
                    allowed: "x < 1".into(),
                })
            } else {
                Ok(1.0 - 1e-9 / (1.0 - x))
            }
        };
        let (a, b) = scan(f, 0.5, 1.05, 10.0, N).unwrap();
        let root = brent(f, a, b, 1e-16, N).unwrap();
        assert!((root - (1.0 - 1e-9)).abs() < 1e-15, "{root}");
        let positive = |x: f64| f(x).map(|v| v.abs() + 1.0);
        assert!(matches!(
            scan(positive, 0.5, 1.05, 10.0, N),
            Err(ModelError::NoRoot { to, .. }) if to > 1.0 - 1e-15 && to < 1.0
        ));
    }
}
